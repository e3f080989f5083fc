# bad input: crowns 5000 m above a 2 m periodic tile, sun at 60°: a shadow ray would cross the
# tile's sides 4336 times, more than the 4096 a ray may make
seed: 1
scene:
  extent: [[0, 2], [0, 2]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {sphere: {radius: 0.5}}
        offset: [0, 0, 5000]
        leaf: {shape: disc, radius: 0.1, lad: spherical}
        lai: 1
        material: leaf
      placement: {at: [[1, 1]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.05}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 60, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 1
