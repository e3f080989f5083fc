# A tiny experiment for the Python package's tests: two leaf-cloud crowns on a 6 m tile in UTM
# coordinates, red, NIR and a thermal band, a 12 x 12 nadir map and a 3-view principal plane.
name: tiny
seed: 3
crs: EPSG:32631
scene:
  extent: [[500000, 500006], [4500000, 4500006]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [1, 1, 1.2]}}
        offset: [0, 0, 2]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 3
        material: leaf
      placement:
        random: {count: 2, min_distance: 2}
materials:
  soil:
    optics:
      red: {reflectance: 0.12}
      nir: {reflectance: 0.25}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 315, shaded: 300}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.40}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 303, shaded: 299}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 260}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.5}
    spp: 4
  pp:
    principal_plane: {zeniths: [-30, 30, 30]}
    resolution: 2
    spp: 2
output: out
