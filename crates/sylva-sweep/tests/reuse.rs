//! Reuse: a sweep over optics, temperatures and the sun builds the scene and the CPU renderer's
//! BVH once; a sweep over LAI builds them once per value; progress is reported per point.

mod common;

use common::*;
use std::sync::Mutex;
use std::time::Duration;
use sylva_cpu::CpuRenderer;
use sylva_sweep::{run_sweep, PointsAsProgress, SweepOptions, SweepProgress};

#[derive(Default)]
struct Record(Mutex<Vec<(usize, usize)>>);

impl SweepProgress for Record {
    fn start(&self, total: usize) {
        self.0.lock().expect("lock").push((usize::MAX, total));
    }
    fn point_done(&self, done: usize, total: usize, _: Duration) {
        self.0.lock().expect("lock").push((done, total));
    }
}

#[test]
fn a_sweep_over_optics_builds_the_accel_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{FOREST}sweep:
  parameters:
    leaf_nir: {{path: materials.leaf.optics.nir.reflectance, values: [0.3, 0.4, 0.5]}}
    t_leaf: {{path: materials.leaf.temperature.sunlit, values: [300, 310]}}
    sun: {{path: illumination.sun.zenith, values: [20, 45]}}
"
    );
    let s = sweep(dir.path(), "optics.yaml", &text);
    assert!(s.parameters.iter().all(|p| !p.changes_geometry));
    let mut r = CpuRenderer::new(Some(2));
    let progress = Record::default();
    let report = run_sweep(
        &s,
        &mut r,
        &SweepOptions {
            output: Some(dir.path().join("out")),
            progress: &progress,
            ..SweepOptions::default()
        },
    )
    .expect("runs");
    assert_eq!(report.renders, 12);
    assert_eq!(report.scene_builds, 1);
    assert_eq!(report.accel_builds, 1);
    assert_eq!(r.accel_builds(), 1);
    let seen = progress.0.lock().expect("lock").clone();
    let mut want = vec![(usize::MAX, 12)];
    want.extend((1..=12).map(|d| (d, 12)));
    assert_eq!(seen, want);
    // The optics really changed the numbers (reuse did not freeze the materials).
    let nir: Vec<f64> = report
        .table
        .rows
        .iter()
        .filter(|r| r.sensor == "nadir" && r.band == "nir")
        .map(|r| r.value)
        .collect();
    assert_eq!(nir.len(), 12);
    assert!(nir[0] < nir[4] && nir[4] < nir[8], "{nir:?}");
    let bt: Vec<f64> = report
        .table
        .rows
        .iter()
        .filter(|r| r.sensor == "nadir" && r.quantity == "bt")
        .map(|r| r.value)
        .collect();
    assert!(bt[0] < bt[2], "{bt:?}");
}

#[test]
fn a_sweep_over_lai_rebuilds_once_per_value_and_drives_a_render_progress() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{FOREST}sweep:
  parameters:
    leaf_red: {{path: materials.leaf.optics.red.reflectance, values: [0.05, 0.1]}}
    lai: {{path: 'scene.objects[0].leaf_cloud.lai', values: [1, 2, 3]}}
"
    );
    let s = sweep(dir.path(), "lai.yaml", &text);
    assert!(s.parameters[1].changes_geometry && !s.parameters[0].changes_geometry);
    struct Bar(Mutex<(u64, u64, bool)>);
    impl sylva_render::Progress for Bar {
        fn start(&self, what: &str, total: u64) {
            assert_eq!(what, "sweep");
            self.0.lock().expect("lock").0 = total;
        }
        fn advance(&self, n: u64) {
            self.0.lock().expect("lock").1 += n;
        }
        fn finish(&self) {
            self.0.lock().expect("lock").2 = true;
        }
    }
    let bar = Bar(Mutex::new((0, 0, false)));
    let mut r = CpuRenderer::new(Some(2));
    let report = run_sweep(
        &s,
        &mut r,
        &SweepOptions {
            output: Some(dir.path().join("out")),
            progress: &PointsAsProgress(&bar),
            ..SweepOptions::default()
        },
    )
    .expect("runs");
    assert_eq!(report.scene_builds, 3);
    assert_eq!(report.accel_builds, 3);
    assert_eq!(r.accel_builds(), 3);
    assert_eq!(*bar.0.lock().expect("lock"), (6, 6, true));
}
