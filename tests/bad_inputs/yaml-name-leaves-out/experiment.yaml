# bad input: an experiment name that would put the default output outside out/
name: ../../elsewhere
seed: 1
scene:
  extent: [[0, 10], [0, 10]]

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
