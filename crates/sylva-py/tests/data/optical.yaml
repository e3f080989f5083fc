# The smallest experiment of the Python package's loop tests and benchmark: one leaf-cloud
# crown on a 4 m periodic tile, red and NIR, a 4 x 4 nadir image at 1 sample per pixel.
name: optical
seed: 5
scene:
  extent: [[0, 4], [0, 4]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {ellipsoid: {radii: [1, 1, 1]}}
        offset: [0, 0, 2]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 3
        material: leaf
      placement:
        random: {count: 1, min_distance: 1}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.40}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
illumination:
  sun: {zenith: 30, azimuth: 120}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 1
output: out
