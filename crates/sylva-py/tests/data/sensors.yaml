# Sensors with tables for the Python package's tests: a fisheye looking up (a `gap` channel
# and fish.gap.csv), directional-BRF sensors over a small hemisphere and a principal plane
# (dirs.brf.csv, pp.brf.csv), and a thermal band with its band-centre temperature (radiance
# and bt_band_centre channels).
name: sensors
seed: 5
scene:
  extent: [[0, 6], [0, 6]]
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
      tir: {emissivity: 0.95}
    temperature: {sunlit: 315, shaded: 300}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 303, shaded: 299}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 260, band_centre: true}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  fish:
    fisheye: {position: [3, 3, 0.1], direction: up, pixels: 16, rings: 3}
    spp: 4
  dirs:
    brf: {cells: 8, hemisphere: {zenith_step: 30, azimuth_step: 120, max_zenith: 60}}
    spp: 2
  pp:
    brf: {cells: 8, principal_plane: {zeniths: [-30, 30, 30]}}
    spp: 2
output: out
