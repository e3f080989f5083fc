# A hyperspectral imager: 211 bands of 10 nm from 400 to 2500 nm (scenes/data/
# hyperspectral-211.csv) over a few PROSPECT-D crowns on PROSAIL's dry soil. More bands than one
# pass carries (8): Sylva renders them in 27 passes over the same scene and acceleration
# structures, and the outputs are those of one pass (docs/EXPERIMENTS.md, "Spectra"). A tiny
# image, so that it runs in seconds on the CPU and on lavapipe.
#
# Run:  sylva run scenes/hyperspectral.yaml
name: hyperspectral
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
    optics: {reflectance: {file: ../data/spectra/soil-prosail-dry.csv}}
  leaf:
    optics:
      prospect: {N: 1.5, cab: 40, car: 8, ant: 0, cbrown: 0, cw: 0.01, cm: 0.009}
bands: {srf: data/hyperspectral-211.csv, direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 135}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1.5}    # 4 x 4 pixels
    spp: 16
output: ../out/hyperspectral
