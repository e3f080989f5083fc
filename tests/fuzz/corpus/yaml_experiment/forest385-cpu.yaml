# Benchmark of issue 2 (docs/BENCHMARKS.md): a 100 m periodic tile with 385 trees at seeded
# random positions, each an ellipsoid crown 4 m wide and 5 m tall spanning 3-8 m above the
# ground, filled with 3,769 square leaves of 0.1 m side (spherical leaf angles, no trunk; one
# crown mesh instanced 385 times); red and NIR in one pass; a 100 x 100 nadir image at 1 m,
# 64 samples per pixel.
name: forest385-cpu
seed: 42
scene:
  extent: [[0, 100], [0, 100]]
  boundary: periodic
  ground:
    material: soil
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [2, 2, 2.5]}}
        offset: [0, 0, 5.5]
        leaf: {shape: square, size: 0.1, lad: spherical}
        count: 3769
        material: leaf
      placement:
        random: {count: 385, min_distance: 3.0}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}}
  leaf:
    optics: {red: {reflectance: 0.06, transmittance: 0.03},
             nir: {reflectance: 0.45, transmittance: 0.45}}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir_1m:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1.0}
    spp: 64
output: ../../out/bench/forest385-cpu
