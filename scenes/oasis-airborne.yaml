# A wide-angle airborne frame camera over the HiWATER Zhangye oasis (issue 9): a WIDAS-like
# imager with a 60 deg horizontal field of view, 1000 m from the ground, tilted 20 deg off nadir
# toward the sun. The frame's vertical axis lies in the solar principal plane and spans view
# zeniths from about -1 deg (bottom edge, just past nadir) to 41 deg (top edge) on the sun's
# side, across the hotspot (34.4 deg, above the image centre); the 60 deg axis runs across the
# plane. The multi-angle BRF of one frame is what such cameras are flown for.
#
# Why not scenes/oasis.yaml itself: its plot is 50 m x 50 m and `open` (its sloping DEM would step
# at periodic seams). A 60 deg frame from 1000 m covers about 1.2 km x 0.8 km of ground, so the
# plot would fill 0.2 % of the image and the rest would be no-data. This variant keeps the
# oasis's objects, materials, bands and sun but puts them on FLAT ground and a PERIODIC tile: the
# 50 m field of corn rows between poplar shelter belts repeats without end, like the
# landscape of fields and belts around the real site. (The trees of the two belts at y = 1.5-4.5 m
# and 45.5-48.5 m meet across the seam as one four-line belt every 50 m.)
#
# One pixel is about 2.4 m at the image centre (1000 m x 2 tan 30 deg / 480 pixels), so
# corn rows and single crowns are sub-pixel: each pixel mixes soil, corn and belt in the
# proportions of the landscape, as in a real airborne image. Pixels that see above the horizon
# would be sky (no-data); at this tilt the steepest ray is 55 deg from nadir, so none do.
#
# SYNTHETIC INPUTS as in scenes/oasis.yaml (tree list, temperatures): see that file.
#
# Run:  sylva run scenes/oasis-airborne.yaml
name: oasis-airborne
seed: 2012
scene:
  extent: [[0, 50], [0, 50]]
  boundary: periodic                 # the 50 m oasis tile repeats in x and y
  ground: {material: soil}           # flat soil at z = 0 (the DEM's 0.5 m slope left out)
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
      placement: {file: data/oasis-trees.csv, species: poplar}   # height, crown_diameter, rotation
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
  widas:
    perspective:
      target: [25, 25, 0]            # the point at the image centre, on the ground
      distance: 1000                 # m from the target to the camera
      zenith: 20                     # camera 20 deg off nadir ...
      azimuth: 122.8                 # ... on the sun's side (sun azimuth): the hotspot is in view
      up: [0, 0, 1]                  # image top away from the camera (the far side of the frame)
      fov: 60                        # horizontal field of view (deg)
      pixels: [480, 320]             # 3:2 frame; vertical field of view 42 deg
    spp: 16
output: ../out/oasis-airborne
