//! Acceleration-structure reuse between renders: the same geometry with other optics reuses the
//! BLASes, TLAS and triangle table and gives exactly the image a fresh renderer gives; another
//! geometry rebuilds.

mod common;

use common::*;
use glam::{Affine3A, Quat, Vec3};
use sylva_render::{NoProgress, Render, RenderSpec, Renderer};
use sylva_scene::{Boundary, Instance, Mesh, Scene};
use sylva_vk::{DeviceSelector, VulkanRenderer};

/// Soil and three tilted square leaves (one crossing the tile's edge), red + NIR optics of the
/// leaf given.
fn scene(leaf_red: (f32, f32), leaf_nir: (f32, f32)) -> Scene {
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material(
        "soil",
        &[("red", 0.12, 0.0), ("nir", 0.25, 0.0)],
        None,
    ));
    let leaf = scene.add_material(material(
        "leaf",
        &[
            ("red", leaf_red.0, leaf_red.1),
            ("nir", leaf_nir.0, leaf_nir.1),
        ],
        None,
    ));
    scene.add_flat_ground(0.0, soil);
    let id = scene.add_mesh(Mesh {
        name: "leaf".into(),
        positions: vec![
            Vec3::new(-1.5, -1.5, 0.0),
            Vec3::new(1.5, -1.5, 0.0),
            Vec3::new(1.5, 1.5, 0.0),
            Vec3::new(-1.5, 1.5, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![leaf, leaf],
    });
    for (x, y, a) in [(2.5f32, 3.0f32, 0.3f32), (9.5, 6.0, 1.0), (6.0, 7.5, -0.5)] {
        scene.instances.push(Instance {
            mesh: id,
            transform: Affine3A::from_rotation_translation(
                Quat::from_rotation_x(a),
                Vec3::new(x, y, 1.5),
            ),
        });
    }
    scene
}

fn the_spec() -> RenderSpec {
    spec(
        vec![reflective("red", 0.85), reflective("nir", 0.9)],
        (35.0, 120.0),
        ortho_sensor(1.0, 20.0, 250.0, 8),
        5,
    )
}

fn timing(r: &Render, stage: &str) -> f64 {
    r.timings
        .iter()
        .find(|t| t.stage == stage)
        .unwrap_or_else(|| panic!("no {stage} timing in {:?}", r.timings))
        .seconds
}

fn assert_same_image(a: &Render, b: &Render) {
    assert_eq!(a.rays, b.rays);
    for (band, (x, y)) in a.views[0].bands.iter().zip(&b.views[0].bands).enumerate() {
        assert_eq!(x.mean, y.mean, "band {band} means");
        assert_eq!(x.stderr, y.stderr, "band {band} standard errors");
    }
}

#[test]
fn same_geometry_reuses_structures_and_matches_a_fresh_renderer() {
    let Some(mut r) = renderer() else { return };
    let spec = the_spec();
    let a = scene((0.07, 0.04), (0.45, 0.42));
    let b = scene((0.15, 0.10), (0.30, 0.20));
    assert_eq!(a.geometry_hash(), b.geometry_hash());
    assert_eq!(r.accel_builds(), 0);

    let ra = r
        .resolve_and_render(&a, &spec, &NoProgress)
        .expect("first render");
    assert_eq!(r.accel_builds(), 1);
    assert!(!r.last_stats().expect("stats").reused_structures);
    assert!(timing(&ra, "blas_build") > 0.0 && timing(&ra, "tlas_build") > 0.0);
    let built = r.last_stats().expect("stats").clone();

    let rb = r
        .resolve_and_render(&b, &spec, &NoProgress)
        .expect("second render");
    assert_eq!(r.accel_builds(), 1, "the second render must not rebuild");
    let s = r.last_stats().expect("stats");
    assert!(s.reused_structures);
    assert_eq!(timing(&rb, "blas_build"), 0.0);
    assert_eq!(timing(&rb, "tlas_build"), 0.0);
    assert_eq!(
        (s.blas_bytes, s.tlas_bytes, s.tlas_instances),
        (built.blas_bytes, built.tlas_bytes, built.tlas_instances)
    );
    // The optics differ enough that a stale material table would show.
    let nir = |x: &Render| x.views[0].bands[1].mean.iter().sum::<f32>();
    assert!((nir(&ra) - nir(&rb)).abs() > 0.05 * nir(&ra).abs());

    for (scene, reused) in [(&a, &ra), (&b, &rb)] {
        let mut fresh = VulkanRenderer::new(DeviceSelector::Index(r.device_info().index))
            .expect("fresh renderer");
        let f = fresh
            .resolve_and_render(scene, &spec, &NoProgress)
            .expect("fresh render");
        assert_eq!(fresh.accel_builds(), 1);
        assert_same_image(reused, &f);
    }

    // Fewer bands (another pipeline) on the same geometry still reuses the structures.
    let red_only = common::spec(
        vec![reflective("red", 0.85)],
        (35.0, 120.0),
        ortho_sensor(1.0, 20.0, 250.0, 8),
        5,
    );
    r.resolve_and_render(&a, &red_only, &NoProgress)
        .expect("one-band render");
    assert_eq!(r.accel_builds(), 1);
    // Forgetting the structures makes the next render build again.
    r.forget_structures();
    r.resolve_and_render(&a, &red_only, &NoProgress)
        .expect("render after forgetting");
    assert_eq!(r.accel_builds(), 2);
    assert!(!r.last_stats().expect("stats").reused_structures);
}

#[test]
fn a_changed_instance_transform_rebuilds() {
    let Some(mut r) = renderer() else { return };
    let spec = the_spec();
    let a = scene((0.07, 0.04), (0.45, 0.42));
    let mut moved = a.clone();
    moved.instances[1].transform.translation.z += 0.5;
    assert_ne!(a.geometry_hash(), moved.geometry_hash());

    r.resolve_and_render(&a, &spec, &NoProgress)
        .expect("render");
    assert_eq!(r.accel_builds(), 1);
    let rm = r
        .resolve_and_render(&moved, &spec, &NoProgress)
        .expect("render moved");
    assert_eq!(r.accel_builds(), 2);
    assert!(!r.last_stats().expect("stats").reused_structures);
    assert!(timing(&rm, "blas_build") > 0.0 && timing(&rm, "tlas_build") > 0.0);
    // Only the last geometry is kept: going back rebuilds too.
    let ra = r
        .resolve_and_render(&a, &spec, &NoProgress)
        .expect("render again");
    assert_eq!(r.accel_builds(), 3);

    // The rebuilt structures are the moved scene's: same image as a fresh renderer.
    let mut fresh =
        VulkanRenderer::new(DeviceSelector::Index(r.device_info().index)).expect("fresh renderer");
    assert_same_image(
        &rm,
        &fresh
            .resolve_and_render(&moved, &spec, &NoProgress)
            .expect("fresh"),
    );
    assert_same_image(
        &ra,
        &fresh
            .resolve_and_render(&a, &spec, &NoProgress)
            .expect("fresh"),
    );
    assert_eq!(fresh.accel_builds(), 2);
}
