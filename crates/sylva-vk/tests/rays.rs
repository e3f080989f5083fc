//! One meaning of `Render::rays` on both backends: one per trace call of the path loop
//! (primary, continuation and shadow rays), a ray wrapped through the periodic prism's side
//! faces counting once however many segments it has.

mod common;

use common::*;
use glam::{Affine3A, Quat, Vec3};
use sylva_render::{Render, RenderSpec};
use sylva_scene::{Boundary, Instance, Mesh, Scene};

fn both(scene: &Scene, spec: &RenderSpec) -> Option<(Render, Render)> {
    Some(render_on_both(&mut renderer()?, scene, spec))
}

/// Flat Lambertian ground: every sample is one primary ray, one shadow ray and one continuation
/// that escapes (min_depth 3, so no roulette before it), on both backends exactly. The periodic
/// tile is only 2 m wide, so that grazing continuations wrap through the side faces.
#[test]
fn flat_ground_counts_three_rays_per_sample_on_both_backends() {
    for boundary in [Boundary::Periodic, Boundary::Open] {
        let mut scene = ground_scene(boundary, material("soil", &[("red", 0.3, 0.0)], None));
        scene.tile.x = [0.0, 2.0];
        scene.tile.y = [0.0, 2.0];
        let spp = 16u64;
        let spec = spec(
            vec![reflective("red", 0.8)],
            (30.0, 45.0),
            ortho_sensor(0.25, 0.0, 0.0, spp as u32),
            11,
        );
        let Some((v, c)) = both(&scene, &spec) else {
            return;
        };
        let pixels = (v.views[0].width * v.views[0].height) as u64;
        assert_eq!(pixels, 64);
        assert_eq!(v.views[0].nodata, 0);
        assert_eq!(c.rays, 3 * pixels * spp, "cpu, {boundary:?}");
        assert_eq!(v.rays, 3 * pixels * spp, "vulkan, {boundary:?}");
    }
}

/// Leaves in a small periodic tile (many wraps): the counts agree to within 1 % (they differ
/// only where a hit differs by rounding, in rare pixels).
#[test]
fn leaf_scene_counts_agree_across_backends() {
    let mut scene = Scene::new(small_tile());
    let soil = scene.add_material(material("soil", &[("nir", 0.25, 0.0)], None));
    let leaf = scene.add_material(material("leaf", &[("nir", 0.45, 0.42)], None));
    scene.add_flat_ground(0.0, soil);
    let id = scene.add_mesh(Mesh {
        name: "leaf".into(),
        positions: vec![
            Vec3::new(-0.4, -0.4, 0.0),
            Vec3::new(0.4, -0.4, 0.0),
            Vec3::new(0.4, 0.4, 0.0),
            Vec3::new(-0.4, 0.4, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![leaf, leaf],
    });
    for (x, y, z, a) in [
        (0.5f32, 0.6f32, 1.0f32, 0.3f32),
        (1.8, 1.2, 2.0, 1.1),
        (1.1, 1.6, 3.0, -0.7),
    ] {
        scene.instances.push(Instance {
            mesh: id,
            transform: Affine3A::from_rotation_translation(
                Quat::from_rotation_x(a),
                Vec3::new(x, y, z),
            ),
        });
    }
    let spec = spec(
        vec![reflective("nir", 0.8)],
        (50.0, 30.0),
        ortho_sensor(0.25, 30.0, 100.0, 32),
        4,
    );
    let Some((v, c)) = both(&scene, &spec) else {
        return;
    };
    let pixels = (v.views[0].width * v.views[0].height) as u64;
    // More than primary + shadow + one continuation per sample: the leaves scatter.
    assert!(c.rays > 3 * pixels * 32, "{}", c.rays);
    let rel = (v.rays as f64 - c.rays as f64).abs() / c.rays as f64;
    assert!(
        rel < 0.01,
        "vulkan {} vs cpu {} rays ({rel:.4})",
        v.rays,
        c.rays
    );
}

/// A 2 m periodic tile.
fn small_tile() -> sylva_scene::Tile {
    sylva_scene::Tile {
        x: [0.0, 2.0],
        y: [0.0, 2.0],
        boundary: Boundary::Periodic,
    }
}
