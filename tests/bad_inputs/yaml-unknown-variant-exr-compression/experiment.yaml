# bad input: output.exr_compression: zip2
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        offset: [0, 0, 2]
        leaf: {shape: square, size: 0.1, lad: spherical}
        lai: 2
        material: leaf
      placement: {at: [[5, 5]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.3}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.05}, nir: {reflectance: 0.45, transmittance: 0.4}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  nir: {range_um: [0.8, 0.9], direct_fraction: 0.85}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
output:
  dir: out
  exr_compression: zip2
