# bad input: a corn leaf area of 1e30 m² per plant (leaves wider than the scene)
seed: 1
scene:
  extent: [[0, 20], [0, 20]]
  ground: {material: soil}
  objects:
    - name: plant
      corn: {height: 2, mean_inclination: 40, leaf_area: 1e30, materials: {leaf: leaf, stem: bark}}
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
