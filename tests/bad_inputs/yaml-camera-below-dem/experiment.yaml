# bad input: an upward fisheye 1 m above z = 0 but 9 m under a DEM ground at 10 m
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  boundary: open
  ground: {material: soil, dem: dem.asc}
materials:
  soil: {optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.3}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  nir: {range_um: [0.8, 0.9], direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  hemi:
    fisheye: {position: [5, 5, 1], direction: up, fov: 180, pixels: 32, rings: 3}
    spp: 4
output: out
