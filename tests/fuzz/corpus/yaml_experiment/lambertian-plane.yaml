# Flat Lambertian ground, rho = 0.3 in three bands whose direct fractions are 0, 0.5 and 1:
# the image BRF is 0.3 in every band and every view direction, for any sun (PHYSICS.md,
# "Illumination"). Change the sun zenith (0, 30, 60) and the boundary (periodic, open) by hand;
# every summary.csv row must be within 3 standard errors of 0.3.
name: lambertian-plane
seed: 7
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: white30}
materials:
  white30:
    optics: {f0: {reflectance: 0.3}, f50: {reflectance: 0.3}, f100: {reflectance: 0.3}}
bands:
  f0: {range_um: [0.6, 0.7], direct_fraction: 0.0}
  f50: {range_um: [0.6, 0.7], direct_fraction: 0.5}
  f100: {range_um: [0.6, 0.7], direct_fraction: 1.0}
illumination:
  sun: {zenith: 30, azimuth: 45}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 64
  oblique:
    orthographic: {zenith: 50, azimuth: 200, resolution: 1}
    spp: 64
  pp:
    principal_plane: {zeniths: [-60, 60, 30]}
    resolution: 2
    spp: 64
output: ../../out/validation/lambertian-plane
