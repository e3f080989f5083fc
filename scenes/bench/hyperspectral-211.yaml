# Benchmark (docs/BENCHMARKS.md, issue 16): scenes/hyperspectral.yaml with 211 bands, a 24 x 24
# nadir image at 64 spp, all 211 bands (27 passes); the cost per band against the 8-band file
# (hyperspectral-8.yaml).
name: hyperspectral-211
seed: 7
scene:
  extent: [[0, 6], [0, 6]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [1.2, 1.2, 1.5]}}
        offset: [0, 0, 2.5]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 2
        material: leaf
      placement:
        random: {count: 3, min_distance: 2.5}
materials:
  soil:
    optics: {reflectance: {file: ../../data/spectra/soil-prosail-dry.csv}}
  leaf:
    optics:
      prospect: {N: 1.5, cab: 40, car: 8, ant: 0, cbrown: 0, cw: 0.01, cm: 0.009}
bands: {srf: ../data/hyperspectral-211.csv, direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 135}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.25}   # 24 x 24 pixels
    spp: 64
output: ../../out/bench-hyperspectral-211
