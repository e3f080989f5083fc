//! Vulkan against the CPU reference per pixel (issue 3): a periodic leaf-cloud scene with two
//! instanced clumps (one rotated and non-uniformly scaled, one crossing the tile's edge), oblique
//! sun and view, red + NIR in one pass.

mod common;

use common::*;
use glam::{Affine3A, Quat, Vec3};
use sylva_optics::rng::Rng;
use sylva_render::{NoProgress, Render, Renderer};
use sylva_scene::{Boundary, Instance, Mesh, Scene};

/// A clump of `leaves` equilateral leaf triangles (side `side` m) with uniformly random
/// orientations and centres uniform in a ball of radius `radius` about the origin.
fn clump(leaves: usize, radius: f32, side: f32, material: u32, seed: u32) -> Mesh {
    let mut rng = Rng::new(seed, 0, 0, 0);
    let mut mesh = Mesh {
        name: "clump".into(),
        ..Mesh::default()
    };
    while mesh.triangles.len() < leaves {
        let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if c.length() > 1.0 {
            continue;
        }
        let c = c * radius;
        let n = sylva_optics::surface::sample_cosine(Vec3::Z, rng.next_f32(), rng.next_f32())
            * if rng.next_f32() < 0.5 { 1.0 } else { -1.0 };
        let (t, b) = sylva_optics::frame::basis(n);
        let spin = rng.next_f32() * std::f32::consts::TAU;
        let r = side / 3.0f32.sqrt();
        let base = mesh.positions.len() as u32;
        for k in 0..3 {
            let a = spin + k as f32 * std::f32::consts::TAU / 3.0;
            mesh.positions.push(c + (t * a.cos() + b * a.sin()) * r);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.materials.push(material);
    }
    mesh
}

fn leaf_cloud_scene() -> Scene {
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material(
        "soil",
        &[("red", 0.12, 0.0), ("nir", 0.25, 0.0)],
        None,
    ));
    let leaf = scene.add_material(material(
        "leaf",
        &[("red", 0.07, 0.04), ("nir", 0.45, 0.42)],
        None,
    ));
    scene.add_flat_ground(0.0, soil);
    let mesh = scene.add_mesh(clump(200, 1.6, 0.3, leaf, 17));
    scene.instances.push(Instance {
        mesh,
        transform: Affine3A::from_translation(Vec3::new(3.5, 3.0, 2.6)),
    });
    // Rotated, non-uniformly scaled and crossing the east edge of the tile (ghost copies).
    scene.instances.push(Instance {
        mesh,
        transform: Affine3A::from_scale_rotation_translation(
            Vec3::new(1.2, 0.8, 1.1),
            Quat::from_rotation_z(0.7) * Quat::from_rotation_x(0.4),
            Vec3::new(9.3, 6.5, 2.4),
        ),
    });
    scene
}

fn render(r: &mut dyn Renderer, scene: &Scene, seed: u64) -> Render {
    let spec = spec(
        vec![reflective("red", 0.876), reflective("nir", 0.923)],
        (40.0, 135.0),
        ortho_sensor(0.25, 30.0, 300.0, 32),
        seed,
    );
    r.resolve_and_render(scene, &spec, &NoProgress)
        .expect("render")
}

#[test]
fn vulkan_matches_cpu_per_pixel_on_a_leaf_cloud() {
    let Some(mut vk) = renderer() else { return };
    let scene = leaf_cloud_scene();
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    // Independent streams for the statistics ...
    let v = render(&mut vk, &scene, 1);
    let c = render(&mut cpu, &scene, 2);
    // ... and the same stream once, where the paths coincide but for rounding.
    let c_same = render(&mut cpu, &scene, 1);
    let (vv, cv, cs) = (&v.views[0], &c.views[0], &c_same.views[0]);
    assert_eq!((vv.width, vv.height), (cv.width, cv.height));
    assert_eq!(vv.nodata, 0);
    assert_eq!(cv.nodata, 0);
    for b in 0..2 {
        let (vb, cb) = (&vv.bands[b], &cv.bands[b]);
        // Pixels whose samples all agree (bare, sunlit soil seen and left without meeting a
        // leaf) have no variance on either side: they must then be equal, and carry no z.
        let mut z = Vec::new();
        for p in 0..vb.mean.len() {
            let (m1, s1, m2, s2) = (
                vb.mean[p] as f64,
                vb.stderr[p] as f64,
                cb.mean[p] as f64,
                cb.stderr[p] as f64,
            );
            let var = s1 * s1 + s2 * s2;
            if var == 0.0 {
                assert!((m1 - m2).abs() <= 1e-6, "band {b} pixel {p}: {m1} vs {m2}");
                continue;
            }
            z.push((m1 - m2) / var.sqrt());
        }
        assert!(
            z.len() * 2 > vb.mean.len(),
            "band {b}: most pixels carry noise"
        );
        let n = z.len() as f64;
        let mean = z.iter().sum::<f64>() / n;
        let sd = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let (mv, sv) = vb.image_mean();
        let (mc, sc) = cb.image_mean();
        let image_z = (mv - mc) / (sv * sv + sc * sc).sqrt();
        eprintln!(
            "band {b}: {} pixels, z mean {mean:.3} sd {sd:.3}; image BRF vulkan {:.5} ± {:.5} cpu {:.5} ± {:.5} (z {image_z:.2})",
            z.len(),
            std::f64::consts::PI * mv,
            std::f64::consts::PI * sv,
            std::f64::consts::PI * mc,
            std::f64::consts::PI * sc,
        );
        assert!(mean.abs() <= 0.1, "band {b}: per-pixel z mean {mean}");
        assert!((0.9..=1.1).contains(&sd), "band {b}: per-pixel z sd {sd}");
        assert!(
            image_z.abs() <= 3.0,
            "band {b}: image means differ by {image_z} SE"
        );

        // With the same random stream most pixels agree to rounding: this ties the order in
        // which both backends draw their random numbers.
        let same = vb
            .mean
            .iter()
            .zip(&cs.bands[b].mean)
            .filter(|(a, b)| (**a - **b).abs() <= 1e-4 * b.abs().max(1e-3))
            .count();
        let frac = same as f64 / vb.mean.len() as f64;
        eprintln!(
            "band {b}: {:.1}% of pixels equal to rounding with the same seed",
            100.0 * frac
        );
        // On other devices sin, cos and fused multiply-adds round differently, so paths can
        // part after a bounce; most pixels still agree.
        assert!(
            frac >= 0.5,
            "band {b}: only {frac} of pixels agree with the same seed"
        );
    }
    eprintln!("vulkan timings {:?} rays {}", v.timings, v.rays);
    eprintln!("cpu timings {:?} rays {}", c.timings, c.rays);
}
