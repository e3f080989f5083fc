# The seed paper's sparse forest (scenes/forest385.yaml) seen in the 31 directions of the solar
# principal plane (view zeniths -75...75 deg in steps of 5 deg, + on the sun's side) by ONE
# directional-BRF sensor (issue 9): every sample starts on a 128 x 128 grid over the tile along
# one of the 31 directions, its first hit is tested for visibility from the other 30, and one
# backward radiance estimate serves every direction that sees it (docs/PHYSICS_CHOICES.md,
# "Directional BRF"). The result is each direction's image-mean BRF (red, NIR) and brightness
# temperature (TIR) with its standard error (principal_plane.brf.csv and summary.csv), which
# must agree with the means of forest385.yaml's 31 orthographic images within noise.
#
# The scene is forest385.yaml's, unchanged.
#
# Run:  sylva run scenes/forest385-brf.yaml
name: forest385-brf
seed: 42                             # every random choice (positions, leaves, pixel samples)
scene:
  extent: [[0, 100], [0, 100]]       # 100 m x 100 m tile
  boundary: periodic                 # the tile repeats without end (no forest edge)
  ground: {material: soil}           # flat soil at z = 0
  objects:
    - name: trees
      tree:
        height: 8.0                  # tree top above the ground (m)
        crown_base: 2.0              # crown bottom (m); the trunk runs from 0 to here
        crown_diameter: 4.0          # crown width (m)
        crown: ellipsoid             # an ellipsoid of revolution, 4 m wide and 6 m tall
        lai: 3.0                     # crown LAI: leaf area / crown cross-section (pi 2^2 m^2)
        leaf:
          shape: disc                # flat disc leaves ...
          radius: 0.05               # ... 5 cm in radius (4,800 per tree)
          lad: spherical             # leaf normals uniform on the sphere (G = 0.5)
        trunk_diameter: 0.2          # an opaque 8-sided prism, 20 cm wide
        variants: 4                  # 4 differently seeded crowns, assigned round robin
        materials: {leaf: leaf, trunk: bark}
      placement:
        # 385 trees uniform in the tile, at least 3 m apart (periodic distance), each turned
        # about z at random; origins on the ground.
        random: {count: 385, min_distance: 3.0, random_rotation: true}
materials:
  soil:
    optics:
      red: {reflectance: 0.12}
      nir: {reflectance: 0.25}
      tir: {emissivity: 0.95}        # opaque: rho = 1 - eps
    temperature: {sunlit: 318.0, shaded: 301.0}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.45}
      tir: {reflectance: 0.02, transmittance: 0.01}   # eps = 0.97
    temperature: {sunlit: 303.0, shaded: 298.0}
  bark:
    optics:
      red: {reflectance: 0.10}
      nir: {reflectance: 0.30}
      tir: {emissivity: 0.95}
    temperature: {sunlit: 306.0, shaded: 299.0}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
  tir: {range_um: [7.5, 14.0], thermal: {sky_temperature: 260.0}}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  principal_plane:
    brf:
      cells: 320                                   # start cells per tile side (fills a GPU)
      principal_plane: {zeniths: [-75, 75, 5]}     # 31 directions, + on the sun's side
    spp: 8                                         # samples per cell
    stderr_target: {brf: 0.001, bt: 0.05, max_spp: 64}   # more samples until every direction's
                                                   # BRF standard error is below 0.001 and its
                                                   # BT's below 0.05 K (or 64 per cell)
output: ../out/forest385-brf
