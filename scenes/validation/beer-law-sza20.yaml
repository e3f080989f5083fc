# Beer's law off the hotspot: the LAI-1 layer of black leaves over a white soil (see
# beer-law-lai1.yaml) with the sun at zenith 20. BRF = bidirectional gap probability; compare
# the principal-plane sweep with column Pgap_bidir_no_hotspot of
# tests/data/analytic/single_scatter_turbid_spherical_blacksoil.csv (sza 20, LAI 1)
# away from the hotspot at +20 (signed zeniths here: positive on the sun's side).
name: beer-law-sza20
seed: 5
scene:
  extent: [[0, 10], [0, 10]]
  boundary: periodic
  ground: {material: white}
  objects:
    - name: layer
      leaf_cloud:
        shape: {box: {size: [10, 10, 1]}}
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
  sun: {zenith: 20, azimuth: 0}
sensors:
  pp:
    principal_plane: {zeniths: [-60, 60, 10]}
    resolution: 1
    spp: 256
output: ../../out/validation/beer-law-sza20
