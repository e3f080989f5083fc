# A 1000-point look-up table over the HiWATER oasis scene (scenes/oasis.yaml, with its synthetic
# DEM and tree list; read the notes there): corn leaf NIR reflectance and transmittance and red
# reflectance drawn by Latin hypercube, at 10 corn LAIs, one 100 x 100 px nadir image at 16 spp
# in red, NIR and TIR per point. The experiment part is scenes/oasis.yaml with the paths made
# relative to this folder and one nadir sensor. Run it sharded on a cluster (docs/CLUSTER.md).
name: oasis-lut
seed: 2012
scene:
  extent: [[0, 50], [0, 50]]
  # The DEM slopes (0.5 m over the tile), so its opposite edges differ and a periodic tile would
  # show steps at its seams: the plot is rendered on its own (`open`), and the sensors image its
  # central 40 m x 40 m so that oblique views do not look past its edges.
  boundary: open
  ground: {material: soil, dem: ../data/oasis-dem.asc}
  objects:
    - name: corn
      corn:
        height: 1.6                  # plant top above the ground (m), paper value
        leaves: 12                   # leaves per plant (an assumption; typical of July maize)
        leaf_length: 0.8             # blade length of the longest leaf (m) (assumption)
        leaf_width: 0.085            # starting blade width (m); rescaled to meet the LAI
        mean_inclination: 57.3       # area-weighted mean leaf inclination (deg), paper value
        target_lai: 2.6              # paper value; per 0.5 m x 0.25 m of ground (the rows below)
        curvature: 50                # bending of each blade from base to tip (deg) (assumption)
        azimuth_jitter: 10           # +/- deg of each leaf's azimuth, per variant
        size_jitter: 0.05            # +/- relative size of each blade, per variant
        variants: 8                  # 8 differently seeded plants, each calibrated ...
        assign: random               # ... spread at random over the rows
        materials: {stem: corn_stem, leaf: corn_leaf}
      placement:
        rows:
          row_width: 0.5             # paper value (m)
          plant_spacing: 0.25        # paper value (m)
          azimuth: 0                 # rows run north-south
          region: {extent: [[0, 50], [7, 43]]}   # the field between the two tree belts
          jitter: 0.02               # +/- 2 cm along and across the row (seeded)
    - name: tree_belts
      tree:
        height: 8.4                  # paper value (m); the tree list's `height` column too
        crown_base: 3.0              # bottom of the crown (m) (assumption)
        crown_diameter: 3.0          # (m) (assumption); the list's `crown_diameter` column
        crown: ellipsoid
        lai: 5.7                     # crown LAI, paper value
        leaf: {shape: disc, radius: 0.04, lad: {mean_inclination: 26.76}}   # paper inclination
        trunk_diameter: 0.25         # (m) (assumption)
        variants: 4
        materials: {leaf: tree_leaf, trunk: bark}
      placement: {file: ../data/oasis-trees.csv, species: poplar}   # height, crown_diameter, rotation
materials:
  soil:
    optics:
      red: {reflectance: 0.16}
      nir: {reflectance: 0.24}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 318.0, shaded: 303.0}
  corn_leaf:
    optics:
      red: {reflectance: 0.05, transmittance: 0.03}
      nir: {reflectance: 0.46, transmittance: 0.44}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 301.5, shaded: 297.5}
  corn_stem:
    optics:
      red: {reflectance: 0.08}
      nir: {reflectance: 0.40}
      tir: {emissivity: 0.96}
    temperature: {sunlit: 302.0, shaded: 298.0}
  tree_leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.44, transmittance: 0.42}
      tir: {reflectance: 0.02, transmittance: 0.01}
    temperature: {sunlit: 300.0, shaded: 296.5}
  bark:
    optics:
      red: {reflectance: 0.12}
      nir: {reflectance: 0.30}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 305.0, shaded: 299.0}
bands:
  red: {range_um: [0.62, 0.69], direct_fraction: 0.876}   # paper's direct fraction
  nir: {range_um: [0.76, 0.90], direct_fraction: 0.923}   # paper's direct fraction
  tir: {range_um: [8.0, 14.0], thermal: {sky_temperature: 265.0}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}                      # paper values
sensors:
  nadir:                             # 100 x 100 pixels
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.4, footprint: [[5, 45], [5, 45]]}
    spp: 16
output: ../../out/sweeps/oasis-lut
sweep:
  # 100 Latin-hypercube draws of the corn leaves' optics, each at 10 corn LAIs: 1000 points.
  # LAI changes the geometry and varies slowest, so the scene and its acceleration structures
  # are built 10 times and the other 990 points only re-render (the issue's benchmark,
  # docs/BENCHMARKS.md).
  samples: 100
  seed: 2012
  parameters:
    corn_lai:   {path: 'scene.objects[0].corn.target_lai', range: [1.0, 3.7, 0.3]}
    leaf_r_nir: {path: materials.corn_leaf.optics.nir.reflectance, random: {min: 0.35, max: 0.50}}
    leaf_t_nir: {path: materials.corn_leaf.optics.nir.transmittance, random: {min: 0.35, max: 0.45}}
    leaf_r_red: {path: materials.corn_leaf.optics.red.reflectance, random: {min: 0.03, max: 0.08}}
  combine: grid
