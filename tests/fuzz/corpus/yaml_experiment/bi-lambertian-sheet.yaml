# A continuous bi-Lambertian sheet (rho_l 0.4, tau_l 0.3) 0.5 m above a Lambertian soil, both
# covering the periodic tile. Adding method: image BRF = rho_l + tau_l^2 rho_s / (1 - rho_l rho_s)
# for every view and sun; the three bands carry soils rho_s = 0, 0.5 and 1 in one pass:
# expected 0.4, 0.45625 and 0.55.
# The sheet is one horizontal disc leaf of radius 7.5 m (sheet.def) centred on the 10 m tile:
# its 12-gon covers the whole tile, and under the periodic boundary only the part inside the
# tile's prism is traced.
name: bi-lambertian-sheet
seed: 11
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: sheet
      leaf_cloud: {file: sheet.def, material: sheet}
      placement: {at: [[5, 5, 0.5]]}
materials:
  soil:
    optics: {s0: {reflectance: 0.0}, s50: {reflectance: 0.5}, s100: {reflectance: 1.0}}
  sheet:
    optics:
      s0: {reflectance: 0.4, transmittance: 0.3}
      s50: {reflectance: 0.4, transmittance: 0.3}
      s100: {reflectance: 0.4, transmittance: 0.3}
bands:
  s0: {direct_fraction: 0.7}
  s50: {direct_fraction: 0.7}
  s100: {direct_fraction: 0.7}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 256
  oblique:
    orthographic: {zenith: 40, azimuth: 90, resolution: 1}
    spp: 256
output: ../../out/validation/bi-lambertian-sheet
