# The sparse forest of scenes/forest385.yaml seen by Landsat 8 TIRS: bands B10 and B11 with
# NASA's tabulated spectral responses (data/spectra/srf/landsat-8-tirs.csv), so emission, sky
# and brightness temperature are all response-weighted (docs/PHYSICS.md, "Thermal bands").
#
# Emissivities and temperatures are Sylva's assumptions for a sunny afternoon: leaves
# ε = 0.98 at 300 K sunlit and 297 K shaded, dry soil ε = 0.95 at 318 K sunlit and 303 K
# shaded, bark ε = 0.95, and a clear sky of 250 K brightness temperature in both bands.
#
# Run:  sylva run scenes/forest385-landsat8-tirs.yaml
name: forest385-landsat8-tirs
seed: 42
scene:
  extent: [[0, 100], [0, 100]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: trees
      tree:
        height: 8.0
        crown_base: 2.0
        crown_diameter: 4.0
        crown: ellipsoid
        lai: 3.0
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        trunk_diameter: 0.2
        variants: 4
        materials: {leaf: leaf, trunk: bark}
      placement:
        random: {count: 385, min_distance: 3.0, random_rotation: true}
materials:
  soil:
    optics: {emissivity: 0.95}
    temperature: {sunlit: 318, shaded: 303}
  leaf:
    optics: {emissivity: 0.98}
    temperature: {sunlit: 300, shaded: 297}
  bark:
    optics: {emissivity: 0.95}
    temperature: {sunlit: 305, shaded: 299}
bands: {sensor: landsat-8-tirs, thermal: {sky_temperature: 250, band_centre: true}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 10.0}   # 10 x 10 pixels
    spp: 64
output: ../out/forest385-landsat8-tirs
