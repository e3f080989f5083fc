//! The renderer's bookkeeping: launch splitting, progress, statistics and no-data pixels.

mod common;

use common::*;
use std::sync::atomic::{AtomicU64, Ordering};
use sylva_render::{NoProgress, Progress, Renderer, StderrTarget, View};
use sylva_scene::{Boundary, Instance, Mesh, Scene};

fn sheet_scene() -> Scene {
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material("soil", &[("red", 0.2, 0.0)], None));
    let leaf = scene.add_material(material("leaf", &[("red", 0.3, 0.3)], None));
    scene.add_flat_ground(0.0, soil);
    let quad = Mesh {
        name: "leaf".into(),
        positions: vec![
            glam::Vec3::new(-1.0, -1.0, 0.0),
            glam::Vec3::new(1.0, -1.0, 0.0),
            glam::Vec3::new(1.0, 1.0, 0.0),
            glam::Vec3::new(-1.0, 1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![leaf, leaf],
    };
    let id = scene.add_mesh(quad);
    for (x, y, a) in [(2.0f32, 3.0f32, 0.3f32), (9.5, 9.5, 1.1), (6.0, 5.0, -0.6)] {
        scene.instances.push(Instance {
            mesh: id,
            transform: glam::Affine3A::from_rotation_translation(
                glam::Quat::from_rotation_x(a),
                glam::Vec3::new(x, y, 1.5),
            ),
        });
    }
    scene
}

#[derive(Default)]
struct Count {
    started: AtomicU64,
    done: AtomicU64,
    finished: AtomicU64,
}

impl Progress for Count {
    fn start(&self, _: &str, total: u64) {
        self.started.fetch_add(total, Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn finish(&self) {
        self.finished.fetch_add(1, Ordering::Relaxed);
    }
}

/// Small launches (one sample of two rows each) and large ones (64 samples per pixel, folded
/// twice into the host sums) give the same image to f32 rounding, and progress adds up.
#[test]
fn launch_splitting_changes_nothing_but_rounding() {
    let Some(mut r) = renderer() else { return };
    let scene = sheet_scene();
    let spec = spec(
        vec![reflective("red", 0.7)],
        (30.0, 60.0),
        ortho_sensor(1.25, 20.0, 200.0, 100),
        9,
    );
    r.set_paths_per_launch(1 << 14);
    let count = Count::default();
    let big = r.resolve_and_render(&scene, &spec, &count).expect("render");
    let pixels = 64u64;
    assert_eq!(count.started.load(Ordering::Relaxed), pixels * 100);
    assert_eq!(count.done.load(Ordering::Relaxed), pixels * 100);
    assert_eq!(count.finished.load(Ordering::Relaxed), 1);
    assert_eq!(r.last_stats().expect("stats").launches, 2);

    r.set_paths_per_launch(20);
    let small = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    // 100 samples × 4 blocks of 2 rows.
    assert_eq!(r.last_stats().expect("stats").launches, 400);
    let (a, b) = (&big.views[0].bands[0], &small.views[0].bands[0]);
    for p in 0..a.mean.len() {
        assert!(
            (a.mean[p] - b.mean[p]).abs() <= 1e-5 * a.mean[p].abs(),
            "pixel {p}"
        );
        assert!(
            (a.stderr[p] - b.stderr[p]).abs() <= 1e-3 * a.stderr[p].abs() + 1e-7,
            "pixel {p}"
        );
    }
    assert_eq!(big.rays, small.rays);
    assert!(a.stderr.iter().any(|&s| s > 0.0));
}

/// The views of one image sensor traced together in one launch give the same images, bit for
/// bit, as one launch per view, also where a target adds rounds (those trace each view alone):
/// their random streams do not depend on the batching.
#[test]
fn views_in_one_launch_are_the_same_as_one_launch_each() {
    let Some(mut r) = renderer() else { return };
    let scene = sheet_scene();
    let mut plane = ortho_sensor(1.25, 0.0, 0.0, 6);
    plane.name = "plane".into();
    plane.views = [-60.0, -30.0, 0.0, 30.0, 60.0]
        .iter()
        .map(|&z: &f64| View {
            label: format!("vz{z:+}"),
            zenith_deg: z.abs(),
            azimuth_deg: if z < 0.0 { 180.0 } else { 0.0 },
            signed_zenith_deg: Some(z),
        })
        .collect();
    let mut targeted = plane.clone();
    targeted.name = "targeted".into();
    targeted.spp = 2;
    targeted.stderr_target = Some(StderrTarget {
        brf: Some(1e-9),
        bt_k: None,
        per_pixel: false,
        max_spp: 5,
    });
    let mut spec = spec(vec![reflective("red", 0.7)], (30.0, 0.0), plane, 4);
    spec.sensors.push(targeted);
    r.set_paths_per_launch(1 << 14);

    let count = Count::default();
    let together = r.resolve_and_render(&scene, &spec, &count).expect("render");
    let launches_together = r.last_stats().expect("stats").launches;
    // 64 pixels × (5 views × 6 spp + 5 views × 5 spp).
    assert_eq!(count.done.load(Ordering::Relaxed), 64 * 5 * (6 + 5));
    assert_eq!(count.started.load(Ordering::Relaxed), 64 * 5 * (6 + 5));
    r.set_max_views_per_launch(1);
    let apart = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let launches_apart = r.last_stats().expect("stats").launches;
    // One launch for the plane's 5 views and one for the targeted sensor's first round, then
    // one per view and round (2 → 4 → 5 spp would be two more rounds: see next_round); apart,
    // each view's first round is its own launch.
    assert_eq!(
        launches_apart - launches_together,
        2 * 4,
        "{launches_apart} {launches_together}"
    );
    assert_eq!(together.views.len(), 10);
    assert_eq!(together.rays, apart.rays);
    for (a, b) in together.views.iter().zip(&apart.views) {
        assert_eq!(
            (&a.sensor, &a.view.label, a.spp),
            (&b.sensor, &b.view.label, b.spp)
        );
        assert_eq!(a.nodata, b.nodata);
        assert_eq!(
            a.bands[0].mean, b.bands[0].mean,
            "{} {}",
            a.sensor, a.view.label
        );
        assert_eq!(
            a.bands[0].stderr, b.bands[0].stderr,
            "{} {}",
            a.sensor, a.view.label
        );
    }
    assert!(together
        .views
        .iter()
        .all(|v| v.sensor != "targeted" || v.spp == 5));
    // The views differ from one another (each has its own direction and stream).
    assert_ne!(
        together.views[0].bands[0].mean,
        together.views[4].bands[0].mean
    );
    assert_ne!(
        together.views[1].bands[0].mean,
        together.views[3].bands[0].mean
    );
}

#[test]
fn stats_report_memory_and_structures() {
    let Some(mut r) = renderer() else { return };
    let scene = sheet_scene();
    let spec = spec(
        vec![reflective("red", 0.7)],
        (30.0, 60.0),
        ortho_sensor(2.5, 0.0, 0.0, 2),
        1,
    );
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let s = r.last_stats().expect("stats");
    assert_eq!(s.timings, out.timings);
    assert_eq!(s.rays, out.rays);
    // The leaf at (9.5, 9.5), tilted about x, crosses only the east edge: one ghost.
    assert_eq!(s.tlas_instances as usize, scene.traced_instances().len());
    assert_eq!(s.tlas_instances, 4 + 1);
    assert!(
        s.blas_bytes > 0 && s.blas_bytes <= s.blas_uncompacted_bytes,
        "{s:?}"
    );
    assert!(
        s.device_memory_trace_bytes >= s.blas_bytes + s.tlas_bytes,
        "{s:?}"
    );
    assert!(
        s.device_memory_peak_bytes >= s.device_memory_trace_bytes,
        "{s:?}"
    );
    assert!(s.device_memory_peak_bytes < 64 << 20, "{s:?}");
}

/// Without ground, pixels whose primary rays miss everything are no-data (NaN), exactly where
/// the CPU renderer finds them with the same random stream.
#[test]
fn pixels_that_see_nothing_are_no_data_as_on_the_cpu() {
    let Some(mut r) = renderer() else { return };
    let mut scene = sheet_scene();
    scene.instances.remove(0);
    scene.ground_mesh = None;
    let spec = spec(
        vec![reflective("red", 0.7)],
        (30.0, 60.0),
        ortho_sensor(0.5, 25.0, 10.0, 4),
        3,
    );
    let v = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let c = sylva_cpu::CpuRenderer::new(Some(2))
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("cpu render");
    let (vv, cv) = (&v.views[0], &c.views[0]);
    assert!(vv.nodata > 0 && vv.nodata < (vv.width * vv.height) as u64);
    assert_eq!(vv.nodata, cv.nodata);
    for (p, (a, b)) in vv.bands[0].mean.iter().zip(&cv.bands[0].mean).enumerate() {
        assert_eq!(a.is_nan(), b.is_nan(), "pixel {p}");
    }
}

/// An empty scene renders: every pixel is no-data.
#[test]
fn an_empty_scene_is_all_no_data() {
    let Some(mut r) = renderer() else { return };
    let scene = Scene::new(tile(Boundary::Open));
    let spec = spec(
        vec![reflective("red", 0.7)],
        (30.0, 60.0),
        ortho_sensor(5.0, 0.0, 0.0, 1),
        3,
    );
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    assert_eq!(out.views[0].nodata, 4);
    assert!(out.views[0].bands[0].mean.iter().all(|m| m.is_nan()));
}
