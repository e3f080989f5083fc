# bad input: a stderr_target without a target value
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: soil}
materials:
  soil: {optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.3}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  nir: {range_um: [0.8, 0.9], direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    stderr_target: {per_pixel: true, max_spp: 256}
    spp: 4
output: out
