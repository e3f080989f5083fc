# Performance sweep (the seed paper's Table 1): 300,000 instanced procedural trees at a fixed
# density of 0.05 trees per m^2 (one per 20 m^2), so the tile grows with the count
# (2449.4897 m square); a 1000 x 1000-pixel nadir image in red, NIR and TIR at 16 spp.
# 16 spp: the timing is per path, and 16 paths per pixel give a stable image-mean BRF (stderr
# below 1e-4) while keeping the CPU row of the table within minutes.
#
# Four differently seeded trees of 942 square leaves each (1,900 triangles with the trunk) are
# instanced round robin: memory is 4 meshes plus one transform per tree.
# Run:  sylva run scenes/perf/trees-300k.yaml
name: trees-300k
seed: 1
scene:
  extent: [[0, 2449.4897], [0, 2449.4897]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: trees
      tree:
        height: 6.0                  # m
        crown_base: 2.0              # m
        crown_diameter: 3.0          # m
        crown: ellipsoid
        lai: 3.0                     # crown LAI
        leaf: {shape: square, size: 0.15, lad: spherical}
        trunk_diameter: 0.15         # m
        variants: 4
        materials: {leaf: leaf, trunk: bark}
      placement:
        random: {count: 300000, min_distance: 2.0, random_rotation: true}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}, tir: {emissivity: 0.95}}
    temperature: {sunlit: 318.0, shaded: 301.0}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.45}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 303.0, shaded: 298.0}
  bark:
    optics: {red: {reflectance: 0.10}, nir: {reflectance: 0.30}, tir: {emissivity: 0.95}}
    temperature: {sunlit: 306.0, shaded: 299.0}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
  tir: {range_um: [7.5, 14.0], thermal: {sky_temperature: 260.0}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 2.4494897}   # 1000 x 1000 pixels
    spp: 16
output: ../../out/perf/trees-300k
