# bad input: a perspective camera with a 180 degree field of view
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
  uav:
    perspective: {position: [5, 5, 100], look_at: [5, 5, 0], fov: 180, pixels: [64, 48]}
    spp: 4
output: out
