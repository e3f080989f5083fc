# RAMI-3 HET01 "floating spheres" (tests/data/rami/, exact geometry): 15 spheres of
# radius 10 m, each the same 49,999 disc leaves (radius 0.1 m, LAI 5 per sphere) from
# het01_UNI_sphere.def.gz, centred at the positions of het01_UNI_instances.def, over a
# Lambertian soil in a periodic 100 m tile. NIR: leaf rho 0.4957 / tau 0.4409, soil 0.159; sun
# zenith 20, direct light only. RAMI measures azimuth from +x, so its sun (azimuth 0) is at
# Sylva's azimuth 90 and the principal plane is the x-z plane.
# Compare the sweep with eradiate_het01_brfpp_ref.csv, flipping the sign of its view zenith
# (there, negative is the hotspot side); RAMI's tolerance is 3 % of the reference.
name: rami-het01
seed: 1
scene:
  extent: [[-50, 50], [-50, 50]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: spheres
      leaf_cloud:
        file: ../../tests/data/rami/scenes/het01_UNI_sphere.def.gz
        offset: [0, 0, 0]              # leaves are relative to the sphere centre
        material: leaf
      placement:
        at:                            # sphere centres (x y z), het01_UNI_instances.def
          - [-24.8302, 11.6110, 15.6210]
          - [-38.3380, -9.06342, 17.6094]
          - [-31.3562, 32.5297, 14.3051]
          - [11.9126, 8.32062, 12.1220]
          - [39.4855, 37.1247, 16.3647]
          - [-8.30999, -4.39422, 14.4241]
          - [12.2769, -25.1402, 12.4492]
          - [32.4756, -26.9023, 16.3684]
          - [-7.46991, -32.2138, 12.6678]
          - [-27.4794, -32.0266, 15.9146]
          - [33.5709, -6.31039, 14.5332]
          - [-5.24326, 39.8405, 16.8247]
          - [18.1699, 35.8223, 11.5683]
          - [-5.26569, 18.9618, 17.2535]
          - [37.8226, 14.6769, 11.5936]
materials:
  soil:
    optics: {nir: {reflectance: 0.159}}
  leaf:
    optics: {nir: {reflectance: 0.4957, transmittance: 0.4409}}
bands:
  nir: {range_um: [0.85, 1.0], direct_fraction: 1.0}
illumination:
  sun: {zenith: 20, azimuth: 90}
sensors:
  brfpp:
    principal_plane: {zeniths: [-75, 75, 2]}
    resolution: 2
    spp: 32
output: ../../out/validation/rami-het01
