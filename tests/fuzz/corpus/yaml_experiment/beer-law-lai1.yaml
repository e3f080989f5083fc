# Beer's law: a homogeneous 1 m layer of small black square leaves (0.03 m, spherical leaf
# angles, LAI 1) between 0.5 and 1.5 m over a white soil, sun only (direct fraction 1) at the
# zenith. Nadir BRF = exp(-0.5 LAI) exactly (the view retraces the sun's path: the hotspot).
# Views off nadir see the bidirectional gap probability; far from the hotspot it tends to the
# no-hotspot value exp(-0.5 LAI (1 + 1/cos vz)) for leaves small against the layer.
name: beer-law-lai1
seed: 5
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: white}
  objects:
    - name: layer
      leaf_cloud:
        shape: {box: {size: [10, 10, 1]}}   # covers the tile: box LAI = canopy LAI
        offset: [0, 0, 1]
        leaf: {shape: square, size: 0.03, lad: spherical}
        lai: 1
        material: black
      placement: {at: [[5, 5]]}
materials:
  white: {optics: {vis: {reflectance: 1.0}}}
  black: {optics: {vis: {reflectance: 0.0, transmittance: 0.0}}}
bands:
  vis: {range_um: [0.6, 0.7], direct_fraction: 1.0}
illumination:
  sun: {zenith: 0, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.5}
    spp: 256
  pp:
    principal_plane: {zeniths: [-60, 60, 20]}
    resolution: 1
    spp: 256
output: ../../out/validation/beer-law-lai1
