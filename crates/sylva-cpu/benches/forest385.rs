//! The issue-2 benchmark scene, built in code, rendered once on the CPU renderer.
//!
//! A 100 m periodic tile with 385 trees at seeded random positions, each an ellipsoid crown 4 m
//! wide and 5 m tall spanning 3–8 m above the ground, filled with 3,769 square leaves of 0.1 m
//! side with spherical leaf angles (one crown mesh instanced 385 times); soil ρ red 0.12 / NIR
//! 0.25; leaves ρ/τ red 0.06/0.03, NIR 0.45/0.45; sun zenith 34.4°, azimuth 122.8°; direct
//! fractions 0.876 / 0.923; a 100 × 100 nadir image at 1 m, 64 spp, red and NIR in one pass.
//!
//! Run with `cargo bench -p sylva-cpu`; `SYLVA_BENCH_THREADS=n` sets the thread count.

use glam::{Affine3A, Quat, Vec3};
use std::collections::BTreeMap;
use std::time::Instant;
use sylva_cpu::CpuRenderer;
use sylva_optics::rng::Rng;
use sylva_optics::surface::Optics;
use sylva_render::{
    Band, BandKind, NoProgress, RenderSpec, Renderer, Sensor, SensorKind, Sun, View,
};
use sylva_scene::{Boundary, Instance, Material, Mesh, Scene, Tile};

fn material(name: &str, red: (f32, f32), nir: (f32, f32)) -> Material {
    let o = |(r, t): (f32, f32)| Optics {
        reflectance: r,
        transmittance: t,
    };
    Material {
        name: name.into(),
        optics: BTreeMap::from([("red".to_string(), o(red)), ("nir".to_string(), o(nir))]),
        temperature: None,
    }
}

/// 3,769 square leaves of 0.1 m, centres uniform in the ellipsoid of semi-axes 2, 2, 2.5 m,
/// normals uniform on the sphere, random rotation in their plane.
fn crown(leaf: u32, rng: &mut Rng) -> Mesh {
    let radii = Vec3::new(2.0, 2.0, 2.5);
    let mut m = Mesh {
        name: "crown".into(),
        ..Mesh::default()
    };
    let mut placed = 0;
    while placed < 3769 {
        let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if u.length_squared() > 1.0 {
            continue;
        }
        let c = u * radii;
        let z = 1.0 - 2.0 * rng.next_f32();
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let n = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        let (t, b) = sylva_optics::frame::basis(n);
        let (s, co) = (std::f32::consts::TAU * rng.next_f32()).sin_cos();
        let (du, dv) = ((t * co + b * s) * 0.05, (b * co - t * s) * 0.05);
        let base = m.positions.len() as u32;
        m.positions
            .extend_from_slice(&[c - du - dv, c + du - dv, c + du + dv, c - du + dv]);
        m.triangles
            .extend_from_slice(&[[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        m.materials.extend_from_slice(&[leaf, leaf]);
        placed += 1;
    }
    m
}

fn forest385() -> Scene {
    let mut s = Scene::new(Tile {
        x: [0.0, 100.0],
        y: [0.0, 100.0],
        boundary: Boundary::Periodic,
    });
    let soil = s.add_material(material("soil", (0.12, 0.0), (0.25, 0.0)));
    let leaf = s.add_material(material("leaf", (0.06, 0.03), (0.45, 0.45)));
    s.add_flat_ground(0.0, soil);
    let mut rng = Rng::new(2026, 0, 0, 0);
    let mesh = s.add_mesh(crown(leaf, &mut rng));
    for _ in 0..385 {
        let (x, y) = (100.0 * rng.next_f32(), 100.0 * rng.next_f32());
        let rot = Quat::from_rotation_z(std::f32::consts::TAU * rng.next_f32());
        s.instances.push(Instance {
            mesh,
            transform: Affine3A::from_rotation_translation(rot, Vec3::new(x, y, 5.5)),
        });
    }
    s
}

fn spec() -> RenderSpec {
    let band = |name: &str, f: f64| Band {
        name: name.into(),
        range_um: None,
        srf: None,
        kind: BandKind::Reflective { direct_fraction: f },
    };
    RenderSpec {
        bands: vec![band("red", 0.876), band("nir", 0.923)],
        sun: Sun {
            zenith_deg: 34.4,
            azimuth_deg: 122.8,
        },
        sensors: vec![Sensor {
            name: "nadir_1m".into(),
            kind: SensorKind::Orthographic {
                resolution_m: 1.0,
                footprint: None,
                z_ref: None,
            },
            views: vec![View::nadir()],
            spp: 64,
            stderr_target: None,
        }],
        min_depth: sylva_optics::estimator::DEFAULT_MIN_DEPTH,
        max_depth: sylva_optics::estimator::DEFAULT_MAX_DEPTH,
        seed: 1,
        surround: sylva_render::Surround::NoData,
    }
}

fn main() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let threads = std::env::var("SYLVA_BENCH_THREADS")
        .ok()
        .and_then(|v| v.parse().ok());
    let t = Instant::now();
    let scene = forest385();
    let stats = scene.stats();
    println!(
        "forest385: {} instances, {} unique / {} instanced triangles, leaf LAI {:.3}, scene built in {:.3} s",
        stats.instances,
        stats.unique_triangles,
        stats.instanced_triangles,
        stats.materials[1].area_index,
        t.elapsed().as_secs_f64()
    );
    let accel =
        sylva_cpu::Accel::build(&scene.meshes, &scene.traced_instances()).expect("valid scene");
    let a = accel.stats();
    println!(
        "accel: {} BLAS, {} triangles, {} traced instances, {} nodes, {:.2} MB",
        a.blas,
        a.triangles,
        a.instances,
        a.nodes,
        a.bytes as f64 / 1e6
    );
    let mut r = CpuRenderer::new(threads);
    println!(
        "device: {}; load average before: {}",
        r.device(),
        load.trim()
    );
    let out = r
        .resolve_and_render(&scene, &spec(), &NoProgress)
        .expect("render");
    let secs = |stage: &str| {
        out.timings
            .iter()
            .find(|t| t.stage == stage)
            .map_or(f64::NAN, |t| t.seconds)
    };
    let (bvh, trace) = (secs("bvh_build"), secs("trace"));
    let img = &out.views[0];
    let pi = std::f64::consts::PI;
    let (red, red_se) = img.bands[0].image_mean();
    let (nir, nir_se) = img.bands[1].image_mean();
    println!("bvh_build: {bvh:.4} s");
    println!("render:    {trace:.3} s (target <= 2.94 s)");
    println!(
        "rays:      {} ({:.2} M rays/s, {:.1} rays per sample)",
        out.rays,
        out.rays as f64 / trace / 1e6,
        out.rays as f64 / (img.width as f64 * img.height as f64 * img.spp as f64)
    );
    println!(
        "image BRF: red {:.5} ± {:.5}, nir {:.5} ± {:.5}, nodata {}",
        pi * red,
        pi * red_se,
        pi * nir,
        pi * nir_se,
        img.nodata
    );
    println!(
        "load average after: {}",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}
