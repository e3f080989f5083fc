# A georeferenced plot, as users' field data come: a 30 m x 30 m tile whose south-west corner is
# 412000 E, 4312000 N in WGS 84 / UTM zone 50N, a GeoTIFF DEM (about 1500 m above sea level) and
# a tree list in the same coordinates (both synthetic: scenes/georef/README.md). Every
# orthographic view is also written as a GeoTIFF in EPSG:32650 that lies where the plot is in
# QGIS or GDAL (docs/EXPERIMENTS.md, "Outputs"; cameras are recorded with their world pose).
#   sylva run scenes/georef/utm-plot.yaml
name: utm-plot
seed: 14
crs: EPSG:32650                      # the coordinates below, the DEM's and the tree list's
scene:
  extent: [[412000, 412030], [4312000, 4312030]]   # UTM easting and northing (m)
  boundary: open                     # a real plot: no periodic copies around it
  ground: {material: soil, dem: data/utm-dem.tif}  # GeoTIFF, EPSG:32650, 2 m cells
  objects:
    - name: trees
      tree:
        height: 7.5                  # the list's `height` and `crown_diameter` scale each tree
        crown_base: 2.5
        crown_diameter: 3.5
        crown: ellipsoid
        lai: 4
        leaf: {shape: disc, radius: 0.04, lad: spherical}
        trunk_diameter: 0.2
        materials: {leaf: leaf, trunk: bark}
      placement: {file: data/utm-trees.csv}        # x,y (UTM),height,crown_diameter
materials:
  soil:
    optics:
      red: {reflectance: 0.14}
      nir: {reflectance: 0.24}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 315.0, shaded: 301.0}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.44, transmittance: 0.42}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 300.0, shaded: 296.5}
  bark:
    optics:
      red: {reflectance: 0.12}
      nir: {reflectance: 0.30}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 305.0, shaded: 299.0}
bands:
  red: {range_um: [0.62, 0.69], direct_fraction: 0.88}
  nir: {range_um: [0.76, 0.90], direct_fraction: 0.92}
  tir: {range_um: [8.0, 14.0], thermal: {sky_temperature: 265.0}}
illumination:
  sun: {zenith: 35, azimuth: 130}
sensors:
  nadir:                             # nadir.tif: 6 bands (red, red.stderr, nir, ... tir.bt, tir.stderr)
    orthographic: {resolution: 0.5}  # 60 x 60 pixels over the tile
    spp: 32
  oblique:                           # 30 deg from the west; the footprint's west strip sees past
    orthographic: {zenith: 30, azimuth: 270, resolution: 0.5}   # the tile: no-data there
    footprint: [[411995, 412030], [4312000, 4312030]]
    spp: 32
  uav:                               # a camera: not a map; run.json gives its pose in UTM
    perspective: {position: [412015, 4312015, 1560], look_at: [412015, 4312015, 1500], fov: 40, pixels: [64, 64]}
    spp: 16
output: out/utm-plot
