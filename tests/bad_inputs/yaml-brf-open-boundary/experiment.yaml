# bad input: a brf sensor on an open tile
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  boundary: open
  ground: {material: soil}
materials:
  soil: {optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.3}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  nir: {range_um: [0.8, 0.9], direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  all_angles:
    brf: {directions: [[0, 0], [30, 0], [30, 180]]}
    spp: 4
output: out
