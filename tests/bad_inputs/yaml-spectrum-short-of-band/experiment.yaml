# bad input: a soil spectrum that ends inside Sentinel-2 B12's response (2078-2320 nm)
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
materials:
  soil:
    optics: {reflectance: {file: soil.csv}}
bands: {sensor: sentinel-2a-msi, only: [B4, B12], direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
output: out
