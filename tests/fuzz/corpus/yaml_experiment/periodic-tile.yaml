# Periodic tile versus an open 3 x 3 copy of it (open-3x3.yaml): a 10 m periodic tile with three
# crowns, one crossing the tile's corner; the open file holds the 9 copies on a 30 m tile and
# images only its central tile. Both must give the same central-tile BRF (within 3 standard
# errors; light lost through the open scene's outer edges is far from the centre).
name: periodic-tile
seed: 3
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crowns                     # same name and seed in both files: the same crown mesh
      leaf_cloud:
        shape: {sphere: {radius: 1.5}}
        offset: [0, 0, 3]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 3
        material: leaf
      placement:
        at:
          - [2.0, 3.0]
          - [6.0, 7.5]
          - [9.2, 1.0]
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}}
  leaf:
    optics: {red: {reflectance: 0.06, transmittance: 0.03},
             nir: {reflectance: 0.45, transmittance: 0.45}}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
illumination:
  sun: {zenith: 40, azimuth: 60}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.5}
    spp: 64
  oblique:
    orthographic: {zenith: 30, azimuth: 240, resolution: 0.5}
    spp: 64
output: ../../out/validation/periodic-tile
