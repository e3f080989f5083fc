# Isothermal enclosure (Kirchhoff): ground, a dense canopy and the sky all at 300 K, sunlit and
# shaded alike. Whatever the emissivities, every pixel's BT is 300 K in every thermal band
# (within its standard error), and every view's image BT too.
name: isothermal-enclosure
seed: 17
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: canopy
      leaf_cloud:
        shape: {box: {size: [10, 10, 2]}}
        offset: [0, 0, 2]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 4
        material: leaf
      placement: {at: [[5, 5]]}
materials:
  soil:
    optics: {tir: {emissivity: 0.6}, mwir: {reflectance: 0.3}}
    temperature: 300
  leaf:
    optics:
      tir: {reflectance: 0.1, transmittance: 0.05}
      mwir: {reflectance: 0.2, transmittance: 0.2}
    temperature: {sunlit: 300, shaded: 300}
bands:
  tir: {range_um: [8, 14], thermal: {sky_temperature: 300}}
  mwir: {range_um: [3.5, 4.1], thermal: {sky_temperature: 300}}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 64
  oblique:
    orthographic: {zenith: 60, azimuth: 90, resolution: 1}
    spp: 64
output: ../../out/validation/isothermal-enclosure
