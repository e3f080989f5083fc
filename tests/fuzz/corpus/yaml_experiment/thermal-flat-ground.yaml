# Flat ground of emissivity e at T = 300 K under a sky at 250 K, in three 8-14 um bands whose
# emissivities are 0.5, 0.9 and 0.98: BT = L^-1(e L(300) + (1 - e) L(250)) in every direction
# (PHYSICS.md, "Thermal bands"). Expected BT: compute it from sylva_optics::thermal; every
# summary.csv row must be within 3 standard errors. The red band checks that a reflective band
# in the same pass is unaffected (BRF 0.2).
name: thermal-flat-ground
seed: 13
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: ground}
materials:
  ground:
    optics:
      red: {reflectance: 0.2}
      e50: {emissivity: 0.5}
      e90: {emissivity: 0.9}
      e98: {emissivity: 0.98}
    temperature: 300                   # sunlit and shaded alike
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  e50: {range_um: [8, 14], thermal: {sky_temperature: 250}}
  e90: {range_um: [8, 14], thermal: {sky_temperature: 250}}
  e98: {range_um: [8, 14], thermal: {sky_temperature: 250, band_centre: true}}
illumination:
  sun: {zenith: 30, azimuth: 150}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 64
  pp:
    principal_plane: {zeniths: [-60, 60, 30]}
    resolution: 2
    spp: 64
output: ../../out/validation/thermal-flat-ground
