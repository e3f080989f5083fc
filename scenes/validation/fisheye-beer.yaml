# Gap fraction from an upward hemispherical photograph (issue 9): a homogeneous 1 m layer of
# small black square leaves (0.03 m, spherical leaf angles, LAI 1) between 0.5 and 1.5 m on a
# periodic tile, photographed from 0.1 m above the ground by an upward fisheye (equidistant
# projection, 180 deg). Beer's law gives the gap fraction at view zenith theta:
#
#     P(theta) = exp(-G LAI / cos theta),   G = 0.5 for spherical leaves,
#
# i.e. 0.61 at the zenith, 0.37 at 60 deg, 0.06 at 80 deg, for leaves small against the layer.
# SENSOR.gap.csv lists the gap fraction of each 10 deg ring (the pixels whose centres fall in it)
# with its standard error, to compare with P averaged over the ring. The innermost rings see only
# a small patch of the layer straight above the camera (a 10 deg cone is 0.25 m wide at the
# layer's top), so they depend on where the leaves fell more than their standard errors (sampling
# errors only) say; from 20 deg outward the rings average over metres of layer. (CPU, 8 spp:
# 0.570 at 20-30 deg against Beer's 0.575, 0.303 at 60-70 deg against 0.303; 0.697 at 0-10 deg
# against 0.605.)
#
# The sky is the only light (direct fraction 0) and the leaves are black, so the image's apparent
# BRF (pi L) equals the gap fraction pixel by pixel too: a gap sees the sky radiance 1/pi, a leaf
# nothing.
#
# Run:  sylva run scenes/validation/fisheye-beer.yaml
name: fisheye-beer
seed: 9
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic                  # the layer has no edge: slant rays cross it at any zenith
  ground: {material: soil}
  objects:
    - name: layer
      leaf_cloud:
        shape: {box: {size: [10, 10, 1]}}   # covers the tile: box LAI = canopy LAI
        offset: [0, 0, 1]                   # from 0.5 to 1.5 m
        leaf: {shape: square, size: 0.03, lad: spherical}
        lai: 1
        material: black
      placement: {at: [[5, 5]]}
materials:
  soil: {optics: {vis: {reflectance: 0.2}}}
  black: {optics: {vis: {reflectance: 0.0, transmittance: 0.0}}}
bands:
  vis: {range_um: [0.6, 0.7], direct_fraction: 0.0}   # diffuse sky only
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  hemi:
    fisheye: {position: [5, 5, 0.1], direction: up, fov: 180, pixels: 180, rings: 9}
    spp: 64
output: ../../out/validation/fisheye-beer
