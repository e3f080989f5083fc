# bad input: a camera 10^7 m above the plot, where f32 resolves only 1 m
seed: 1
scene:
  extent: [[412000, 412010], [4312000, 4312010]]
  ground: {material: soil}
materials:
  soil: {optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.3}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  nir: {range_um: [0.8, 0.9], direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  far:
    perspective: {position: [412005, 4312005, 10000000], look: [0, 0, -1], up: [0, 1, 0], fov: 1, pixels: [8, 8]}
    spp: 4
output: out
