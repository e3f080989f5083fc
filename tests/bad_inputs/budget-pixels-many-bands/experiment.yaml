# bad input: 100 pixels of 13 Sentinel-2 bands count as 100 × 17/6 = 283 pixels, over max_pixels 200
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
materials:
  soil: {optics: {reflectance: 0.1}}
bands: {sensor: sentinel-2a-msi, direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
limits: {max_pixels: 200}
output: out
