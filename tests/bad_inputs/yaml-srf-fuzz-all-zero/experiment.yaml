# bad input: a band response (the spectrum_csv fuzz crash input: a BOM, `wavelength_nm,r`,
# then only zeros); as a response it panicked in `Response::support_nm` when read without the
# response bounds
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
materials:
  soil: {optics: {reflectance: {file: red.csv}}}
bands:
  red: {srf: red.csv, direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
