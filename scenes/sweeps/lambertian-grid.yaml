# A grid over the reflectance of a flat Lambertian ground (docs/SWEEPS.md): at every point the
# BRF equals the band's rho, in both bands (one half diffuse, one all direct), for every view
# and both sun zeniths. 4 x 3 x 2 = 24 points; only optics and the sun change, so the scene and
# the BVH are built once. `sylva sweep scenes/sweeps/lambertian-grid.yaml` writes sweep.csv and
# sweep.parquet into the output folder.
name: lambertian-grid
seed: 7
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: soil}
materials:
  soil:
    optics: {red: {reflectance: 0.3}, nir: {reflectance: 0.3}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.5}
  nir: {range_um: [0.8, 0.9], direct_fraction: 1.0}
illumination:
  sun: {zenith: 30, azimuth: 45}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 2}
    spp: 16
  oblique:
    orthographic: {zenith: 50, azimuth: 200, resolution: 2}
    spp: 16
output: ../../out/sweeps/lambertian-grid
sweep:
  parameters:
    rho_red:                               # the table's column `rho_red`
      path: materials.soil.optics.red.reflectance
      range: [0, 0.9, 0.3]                 # 0, 0.3, 0.6, 0.9
    rho_nir:
      path: materials.soil.optics.nir.reflectance
      values: [0.05, 0.5, 1]
    sun_zenith:
      path: illumination.sun.zenith
      values: [20, 60]
  combine: grid                            # every combination (the default)
