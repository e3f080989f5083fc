//! A LUT over PROSPECT-D's chlorophyll (issue 16): `materials.leaf.optics.prospect.cab` is a
//! sweep parameter like any key path; the 13 Sentinel-2 bands render in two passes per point,
//! the scene and the CPU BVH are built once, and the red band darkens as chlorophyll rises.

mod common;

use common::*;
use sylva_cpu::CpuRenderer;
use sylva_sweep::{run_sweep, SweepOptions};

const LEAVES: &str = "\
seed: 3
scene:
  extent: [[0, 4], [0, 4]]
  ground: {material: soil}
  objects:
    - name: layer
      leaf_cloud:
        shape: {box: {size: [4, 4, 1]}}
        offset: [2, 2, 1]
        leaf: {shape: square, size: 0.1, lad: spherical}
        lai: 3
        material: leaf
      placement: {at: [[0, 0]]}
materials:
  soil: {optics: {reflectance: 0.15}}
  leaf:
    optics:
      prospect: {N: 1.5, cab: 40, car: 8, cw: 0.01, cm: 0.009}
bands: {sensor: sentinel-2a-msi, direct_fraction: 0.8}
illumination: {sun: {zenith: 30}}
sensors:
  nadir: {orthographic: {zenith: 0, resolution: 1}, spp: 8}
";

#[test]
fn a_lut_over_prospect_cab_sweeps_by_key_path_and_builds_the_scene_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{LEAVES}sweep:
  parameters:
    cab: {{path: materials.leaf.optics.prospect.cab, values: [10, 40, 80]}}
"
    );
    let s = sweep(dir.path(), "lut.yaml", &text);
    assert!(s.parameters.iter().all(|p| !p.changes_geometry));
    let mut r = CpuRenderer::new(Some(2));
    let report = run_sweep(
        &s,
        &mut r,
        &SweepOptions {
            output: Some(dir.path().join("out")),
            ..SweepOptions::default()
        },
    )
    .expect("runs");
    assert_eq!(report.renders, 3);
    assert_eq!(report.scene_builds, 1);
    assert_eq!(r.accel_builds(), 1, "two passes per point, one BVH");
    let band = |name: &str| -> Vec<f64> {
        report
            .table
            .rows
            .iter()
            .filter(|row| row.band == name)
            .map(|row| row.value)
            .collect()
    };
    assert_eq!(report.table.rows.len(), 3 * 13);
    let red = band("B4");
    assert!(
        red[0] > red[1] && red[1] > red[2],
        "B4 against cab: {red:?}"
    );
    // Chlorophyll does not absorb in the SWIR: B11 hardly moves.
    let swir = band("B11");
    assert!(
        (swir[0] - swir[2]).abs() < 0.2 * (red[0] - red[2]),
        "{swir:?} vs {red:?}"
    );
}
