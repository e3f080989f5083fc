# The bundled default experiment (`cargo run --release -- run scenes/default.yaml`): a small
# periodic forest of leaf-cloud crowns, red and NIR reflectance and a thermal band, one nadir
# image and a short principal-plane sweep. Renders in seconds on two CPU cores.
name: default
seed: 1
scene:
  extent: [[0, 20], [0, 20]]         # a 20 m x 20 m tile
  boundary: periodic
  ground:
    material: soil
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [1.5, 1.5, 2]}}
        offset: [0, 0, 4]            # crowns span 2-6 m above the ground
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 3
        material: leaf
      placement:
        random: {count: 12, min_distance: 3}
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
      nir: {reflectance: 0.45, transmittance: 0.45}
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
    spp: 16
  pp:
    principal_plane: {zeniths: [-60, 60, 20]}
    resolution: 1
    spp: 8
output: ../out/default
