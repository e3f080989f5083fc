# A look-up table for inversion (docs/SWEEPS.md): a small periodic forest of leaf-cloud crowns,
# swept over the leaves' NIR reflectance and transmittance and the crowns' LAI, 3 x 3 x 3 = 27
# points. LAI changes the geometry, so it varies slowest: the scene and the BVH are built three
# times, and the other 24 points only re-render. Shard it on a cluster with docs/CLUSTER.md.
name: forest-lut
seed: 1
scene:
  extent: [[0, 20], [0, 20]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {ellipsoid: {radii: [1.5, 1.5, 2]}}
        offset: [0, 0, 4]
        leaf: {shape: disc, radius: 0.05, lad: spherical}
        lai: 3
        material: leaf
      placement:
        random: {count: 12, min_distance: 3}
materials:
  soil:
    optics: {red: {reflectance: 0.12}, nir: {reflectance: 0.25}}
  leaf:
    optics:
      red: {reflectance: 0.06, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.40}
bands:
  red: {range_um: [0.59, 0.67], direct_fraction: 0.876}
  nir: {range_um: [0.85, 1.00], direct_fraction: 0.923}
illumination:
  sun: {zenith: 34.4, azimuth: 122.8}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 0.5}
    spp: 16
output: ../../out/sweeps/forest-lut
sweep:
  parameters:
    leaf_r_nir: {path: materials.leaf.optics.nir.reflectance, values: [0.35, 0.45, 0.55]}
    leaf_t_nir: {path: materials.leaf.optics.nir.transmittance, range: [0.3, 0.4, 0.05]}
    lai:        {path: 'scene.objects[0].leaf_cloud.lai', values: [1, 3, 5]}
  combine: grid
  images: false          # the table only (the default); true writes every point's EXR and PNG
