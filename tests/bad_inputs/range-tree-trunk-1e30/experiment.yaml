# bad input: a tree trunk 1e30 m wide
seed: 1
scene:
  extent: [[0, 20], [0, 20]]
  ground: {material: soil}
  objects:
    - name: plant
      tree: {height: 10, crown_base: 4, crown_diameter: 4, lai: 2, trunk_diameter: 1e30, leaf: {shape: disc, radius: 0.05, lad: spherical}, materials: {leaf: leaf, trunk: bark}}
      placement: {at: [[10, 10]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.05}}}
  bark: {optics: {red: {reflectance: 0.2}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
