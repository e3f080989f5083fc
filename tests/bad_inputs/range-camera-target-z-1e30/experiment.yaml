# bad input: a camera looking at a target 1e30 m up
seed: 1
scene:
  extent: [[0, 20], [0, 20]]
  ground: {material: soil}
  objects:
    - name: plant
      tree: {height: 10, crown_base: 4, crown_diameter: 4, lai: 2, trunk_diameter: 0.3, leaf: {shape: disc, radius: 0.05, lad: spherical}, materials: {leaf: leaf, trunk: bark}}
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
  cam:
    perspective: {target: [10, 10, 1e30], distance: 50, zenith: 10, fov: 30, pixels: [8, 8]}
    spp: 1
