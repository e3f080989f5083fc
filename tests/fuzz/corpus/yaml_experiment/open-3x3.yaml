# The open 3 x 3 copy of periodic-tile.yaml: the same three crowns repeated on a 30 m open tile;
# the sensors image only the central 10 m tile ([0, 10] x [0, 10]), pixel for pixel like the
# periodic file's.
name: open-3x3
seed: 3
scene:
  extent: [[-10, 20], [-10, 20]]
  boundary: open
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
          - [-8.0, -7.0]
          - [-4.0, -2.5]
          - [-0.8000000000000007, -9.0]
          - [-8.0, 3.0]
          - [-4.0, 7.5]
          - [-0.8000000000000007, 1.0]
          - [-8.0, 13.0]
          - [-4.0, 17.5]
          - [-0.8000000000000007, 11.0]
          - [2.0, -7.0]
          - [6.0, -2.5]
          - [9.2, -9.0]
          - [2.0, 3.0]
          - [6.0, 7.5]
          - [9.2, 1.0]
          - [2.0, 13.0]
          - [6.0, 17.5]
          - [9.2, 11.0]
          - [12.0, -7.0]
          - [16.0, -2.5]
          - [19.2, -9.0]
          - [12.0, 3.0]
          - [16.0, 7.5]
          - [19.2, 1.0]
          - [12.0, 13.0]
          - [16.0, 17.5]
          - [19.2, 11.0]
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
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.5, footprint: [[0, 10], [0, 10]]}
    spp: 64
  oblique:
    orthographic: {zenith: 30, azimuth: 240, resolution: 0.5, footprint: [[0, 10], [0, 10]]}
    spp: 64
output: ../../out/validation/open-3x3
