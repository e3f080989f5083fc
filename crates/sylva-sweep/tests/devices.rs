//! Sweeps on several devices (`run_sweep_on`): the table equals the one-device table, and a
//! device that fails mid-sweep gives its unfinished points to the others. The devices here are
//! CPU renderers (bit-identical on any thread count), some wrapped to fail on cue.

mod common;

use common::{sweep, FOREST};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use sylva_cpu::CpuRenderer;
use sylva_render::{Pass, Progress, Render, Renderer};
use sylva_sweep::{run_sweep_on, Error, SweepOptions, Worker};

/// FOREST with 12 points: two LAIs (geometry) times six NIR reflectances (optics only).
fn forest_sweep(dir: &std::path::Path) -> sylva_sweep::Sweep {
    let text = format!(
        "{FOREST}sweep:
  parameters:
    lai:
      path: scene.objects[0].leaf_cloud.lai
      values: [1.5, 2.5]
    nir_rho:
      path: materials.leaf.optics.nir.reflectance
      values: [0.3, 0.35, 0.4, 0.45, 0.5, 0.55]
"
    );
    sweep(dir, "forest-lut.yaml", &text)
}

/// A renderer that fails its `fail_at`-th render (1-based) with `error`, and every one after.
struct Failing {
    inner: CpuRenderer,
    renders: usize,
    fail_at: usize,
    device_error: bool,
}

impl Renderer for Failing {
    fn backend(&self) -> &'static str {
        "cpu"
    }
    fn device(&self) -> String {
        "failing test device".into()
    }
    fn render(
        &mut self,
        scene: &sylva_scene::Scene,
        pass: &Pass,
        progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
        self.renders += 1;
        if self.renders >= self.fail_at {
            return Err(if self.device_error {
                sylva_render::Error::Backend {
                    backend: "vulkan",
                    message: "Vulkan device lost during the trace (injected)".into(),
                }
            } else {
                sylva_render::Error::Spec("a spec the scene cannot take (injected)".into())
            });
        }
        self.inner.render(scene, pass, progress)
    }
}

fn cpu_worker(label: &str, made: Arc<AtomicUsize>) -> Worker {
    Worker {
        label: label.into(),
        make: Box::new(move || {
            made.fetch_add(1, Ordering::SeqCst);
            Ok(Box::new(CpuRenderer::new(Some(1))) as Box<dyn Renderer>)
        }),
    }
}

fn failing_worker(label: &str, fail_at: usize, device_error: bool) -> Worker {
    Worker {
        label: label.into(),
        make: Box::new(move || {
            Ok(Box::new(Failing {
                inner: CpuRenderer::new(Some(1)),
                renders: 0,
                fail_at,
                device_error,
            }) as Box<dyn Renderer>)
        }),
    }
}

fn opts(out: &std::path::Path) -> SweepOptions<'static> {
    SweepOptions {
        output: Some(out.to_path_buf()),
        ..SweepOptions::default()
    }
}

fn csv(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("sweep.csv")).expect("sweep.csv")
}

#[test]
fn several_devices_write_the_one_device_table() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let sw = forest_sweep(dir.path());
    let one = common::run(&sw, &dir.path().join("one"), None);
    let made = Arc::new(AtomicUsize::new(0));
    let workers = (0..3)
        .map(|i| cpu_worker(&format!("worker {i}"), made.clone()))
        .collect();
    let many_dir = dir.path().join("many");
    let many = run_sweep_on(&sw, workers, &opts(&many_dir), Some(2)).expect("the sweep runs");
    assert_eq!(made.load(Ordering::SeqCst), 3, "one renderer per worker");
    assert_eq!(many.table, one.table);
    assert_eq!(csv(&many_dir), csv(&dir.path().join("one")));
    assert_eq!(many.renders, 12);
    assert!(many.notes.is_empty(), "{:?}", many.notes);
    // Each worker builds a scene per geometry it meets, at least the two of the sweep.
    assert!(many.scene_builds >= 2, "{}", many.scene_builds);
    let done = sylva_sweep::read_done(&many_dir.join("sweep.done.json")).expect("done file");
    assert_eq!(done.rows, one.table.rows.len());
    assert_eq!(done.points, vec![[0, 12]]);
}

#[test]
fn a_lost_device_gives_its_unfinished_points_to_the_others() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let sw = forest_sweep(dir.path());
    let one = common::run(&sw, &dir.path().join("one"), None);
    // The failing worker renders two points of its first chunk of four, then loses its device.
    let made = Arc::new(AtomicUsize::new(0));
    let workers = vec![
        failing_worker("worker 0 (flaky)", 3, true),
        cpu_worker("worker 1", made.clone()),
    ];
    let out = dir.path().join("many");
    let many = run_sweep_on(&sw, workers, &opts(&out), Some(4)).expect("the sweep completes");
    assert_eq!(many.table, one.table, "no point lost or duplicated");
    assert_eq!(csv(&out), csv(&dir.path().join("one")));
    assert_eq!(many.notes.len(), 1, "{:?}", many.notes);
    let note = &many.notes[0];
    assert!(
        note.contains("worker 0 (flaky)")
            && note.contains("device lost")
            && note.contains("went back to the queue"),
        "{note}"
    );
    let done = sylva_sweep::read_done(&out.join("sweep.done.json")).expect("done file");
    assert_eq!(done.notes, many.notes);
}

#[test]
fn a_device_that_cannot_start_leaves_the_points_to_the_others() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let sw = forest_sweep(dir.path());
    let one = common::run(&sw, &dir.path().join("one"), None);
    let workers = vec![
        Worker {
            label: "worker 0 (absent)".into(),
            make: Box::new(|| Err("no Vulkan ray-tracing device: none named `H100`".into())),
        },
        cpu_worker("worker 1", Arc::new(AtomicUsize::new(0))),
    ];
    let many = run_sweep_on(&sw, workers, &opts(&dir.path().join("many")), None)
        .expect("the sweep completes");
    assert_eq!(many.table, one.table);
    assert!(
        many.notes[0].contains("worker 0 (absent): could not start"),
        "{:?}",
        many.notes
    );
}

#[test]
fn when_every_device_is_lost_the_error_names_each() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let sw = forest_sweep(dir.path());
    let workers = vec![
        failing_worker("worker 0", 2, true),
        failing_worker("worker 1", 4, true),
    ];
    let out = dir.path().join("many");
    let e = run_sweep_on(&sw, workers, &opts(&out), Some(3)).expect_err("no device is left");
    match &e {
        Error::Devices {
            unfinished,
            failures,
        } => {
            // Worker 0 finishes 1 point, worker 1 three: 8 of 12 remain.
            assert_eq!(*unfinished, 8, "{e}");
            assert_eq!(failures.len(), 2, "{e}");
        }
        other => panic!("expected Error::Devices, got {other}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("worker 0") && text.contains("worker 1"),
        "{text}"
    );
    assert!(
        !out.join("sweep.done.json").exists(),
        "no done file for an unfinished sweep"
    );
}

#[test]
fn a_point_that_fails_on_its_own_fails_the_run_as_on_one_device() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let sw = forest_sweep(dir.path());
    let workers = vec![
        failing_worker("worker 0", 2, false),
        cpu_worker("worker 1", Arc::new(AtomicUsize::new(0))),
    ];
    let out = dir.path().join("many");
    let e = run_sweep_on(&sw, workers, &opts(&out), Some(6)).expect_err("the point is bad");
    let text = e.to_string();
    assert!(matches!(e, Error::Point { point: 1 | 7, .. }), "{text}");
    assert!(text.contains("injected"), "{text}");
    assert!(!out.join("sweep.done.json").exists());
}
