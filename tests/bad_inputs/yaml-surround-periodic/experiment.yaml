# bad input: a black surround around a periodic tile, which has no outside
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  surround: black
  ground: {material: soil}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
output: out
