# The sparse forest of scenes/forest385.yaml seen by Sentinel-2A MSI: all 13 bands with ESA's
# spectral response functions, PROSPECT-D leaves, PROSAIL's dry soil spectrum, one nadir image
# at the 10 m of MSI's finest bands. 13 bands are two passes (8 + 5) over the same scene.
#
# The leaf's PROSPECT-D parameters are those of a typical green broadleaf (Féret et al. 2017's
# calibration leaves span them); the bark spectrum is Sylva's assumption (a dark visible
# plateau rising at the red edge). One direct fraction serves all bands (a clear sky).
#
# Run:  sylva run scenes/forest385-sentinel2.yaml
# A LUT over chlorophyll: sweep materials.leaf.optics.prospect.cab (docs/SWEEPS.md).
name: forest385-sentinel2
seed: 42
scene:
  extent: [[0, 100], [0, 100]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: trees
      tree:
        height: 8.0
        crown_base: 2.0
        crown_diameter: 4.0
        crown: ellipsoid
        lai: 3.0
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        trunk_diameter: 0.2
        variants: 4
        materials: {leaf: leaf, trunk: bark}
      placement:
        random: {count: 385, min_distance: 3.0, random_rotation: true}
materials:
  soil:
    optics: {reflectance: {file: ../data/spectra/soil-prosail-dry.csv}}
  leaf:
    optics:
      # N: structure; cab, car, ant: pigments (ug/cm2); cbrown: brown pigments; cw: water (cm);
      # cm: dry matter (g/cm2).
      prospect: {N: 1.5, cab: 40, car: 8, ant: 0, cbrown: 0, cw: 0.012, cm: 0.009}
  bark:
    optics:
      reflectance: {wavelength_nm: [400, 680, 750, 1400, 1900, 2500], value: [0.06, 0.10, 0.28, 0.32, 0.25, 0.22]}
bands: {sensor: sentinel-2a-msi, direct_fraction: 0.85}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 10.0}   # 10 x 10 pixels
    spp: 256
output: ../out/forest385-sentinel2
