# Generation benchmark (issue 4): `build_scene` of 300,000 instanced procedural trees (the
# perf/trees-300k.yaml forest) plus 20,000 corn plants in rows in one 50 m x 50 m corner of it
# (where they stand among the trees: this file measures generation, not a plausible landscape).
# Target: under 2 s on the 2-core machine, memory proportional to unique meshes + instances.
# Timed by `cargo run --release -p sylva-exp --example generate_bench -- scenes/bench/generate-300k.yaml`
# (docs/BENCHMARKS.md).
name: generate-300k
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
    - name: corn
      corn:
        height: 1.6
        mean_inclination: 57.3
        target_lai: 2.6              # per 0.5 m x 0.25 m row cell
        variants: 8
        assign: random
        materials: {stem: corn_stem, leaf: corn_leaf}
      placement:
        rows:                        # 100 rows x 200 plants = 20,000 plants
          row_width: 0.5
          plant_spacing: 0.25
          region: {extent: [[0, 50], [0, 50]]}
          jitter: 0.02
materials:
  corn_leaf:
    optics:
      red: {reflectance: 0.05, transmittance: 0.03}
      nir: {reflectance: 0.46, transmittance: 0.44}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 301.5, shaded: 297.5}
  corn_stem:
    optics: {red: {reflectance: 0.08}, nir: {reflectance: 0.40}, tir: {emissivity: 0.96}}
    temperature: {sunlit: 302.0, shaded: 298.0}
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
output: ../../out/bench/generate-300k
