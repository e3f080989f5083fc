//! A quick Vulkan benchmark: N instances of one leaf-cloud tree (about 10k leaf triangles) on a
//! periodic tile that grows with N (3 m mean spacing), a 1000 × 1000 nadir image of the tile,
//! red + NIR, 16 spp. Prints the stage timings, rays and device memory per N.
//!
//! `cargo run --release -p sylva-vk --example vk_bench -- [DEVICE] [N ...]`
//! (DEVICE: `auto`, a name such as `lavapipe`, or an index; default auto. `VK_BENCH_PIXELS`
//! sets the image edge, default 1000.)

use glam::{Affine3A, Quat, Vec3};
use std::collections::BTreeMap;
use sylva_optics::rng::Rng;
use sylva_render::{
    Band, BandKind, NoProgress, RenderSpec, Renderer, Sensor, SensorKind, Sun, View,
};
use sylva_scene::{Boundary, Instance, Material, Mesh, Optics, Scene, Tile};
use sylva_vk::{DeviceSelector, VulkanRenderer};

fn material(name: &str, red: (f32, f32), nir: (f32, f32)) -> Material {
    let mut optics = BTreeMap::new();
    for (band, (r, t)) in [("red", red), ("nir", nir)] {
        optics.insert(
            band.to_string(),
            Optics {
                reflectance: r,
                transmittance: t,
            },
        );
    }
    Material {
        name: name.into(),
        optics,
        temperature: None,
    }
}

/// A tree: `leaves` random leaf triangles in an ellipsoidal crown (radius 1.2 m, half height
/// 1.8 m) centred 3 m above its base.
fn tree(leaves: usize, material: u32) -> Mesh {
    let mut rng = Rng::new(99, 0, 0, 0);
    let mut mesh = Mesh {
        name: "tree".into(),
        ..Mesh::default()
    };
    while mesh.triangles.len() < leaves {
        let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if c.length() > 1.0 {
            continue;
        }
        let c = c * Vec3::new(1.2, 1.2, 1.8) + Vec3::new(0.0, 0.0, 3.0);
        let n = sylva_optics::surface::sample_cosine(Vec3::Z, rng.next_f32(), rng.next_f32());
        let (t, b) = sylva_optics::frame::basis(n);
        let spin = rng.next_f32() * std::f32::consts::TAU;
        let base = mesh.positions.len() as u32;
        for k in 0..3 {
            let a = spin + k as f32 * std::f32::consts::TAU / 3.0;
            mesh.positions.push(c + (t * a.cos() + b * a.sin()) * 0.05);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.materials.push(material);
    }
    mesh
}

fn forest(n: usize) -> Scene {
    let side = (n as f64).sqrt() * 3.0;
    let mut scene = Scene::new(Tile {
        x: [0.0, side],
        y: [0.0, side],
        boundary: Boundary::Periodic,
    });
    let soil = scene.add_material(material("soil", (0.12, 0.0), (0.25, 0.0)));
    let leaf = scene.add_material(material("leaf", (0.07, 0.04), (0.45, 0.42)));
    scene.add_flat_ground(0.0, soil);
    let mesh = scene.add_mesh(tree(10_000, leaf));
    let mut rng = Rng::new(7, 1, 0, 0);
    for _ in 0..n {
        let p = Vec3::new(
            rng.next_f32() * side as f32,
            rng.next_f32() * side as f32,
            0.0,
        );
        let s = 0.8 + 0.4 * rng.next_f32();
        let q = Quat::from_rotation_z(rng.next_f32() * std::f32::consts::TAU);
        scene.instances.push(Instance {
            mesh,
            transform: Affine3A::from_scale_rotation_translation(Vec3::splat(s), q, p),
        });
    }
    scene
}

fn main() {
    let mut args = std::env::args().skip(1);
    let selector = DeviceSelector::parse(&args.next().unwrap_or_else(|| "auto".into()));
    let ns: Vec<usize> = args.map(|a| a.parse().expect("N is a count")).collect();
    let ns = if ns.is_empty() {
        vec![50_000, 300_000]
    } else {
        ns
    };
    let mut r = match VulkanRenderer::new(selector) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!("device: {}", r.device());
    for n in ns {
        let t = std::time::Instant::now();
        let scene = forest(n);
        let side = scene.tile.width();
        let edge: f64 = std::env::var("VK_BENCH_PIXELS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(1000.0);
        let scene_s = t.elapsed().as_secs_f64();
        let spec = RenderSpec {
            bands: ["red", "nir"]
                .iter()
                .zip([0.876, 0.923])
                .map(|(name, f)| Band {
                    name: name.to_string(),
                    range_um: None,
                    srf: None,
                    kind: BandKind::Reflective { direct_fraction: f },
                })
                .collect(),
            sun: Sun {
                zenith_deg: 30.0,
                azimuth_deg: 135.0,
            },
            sensors: vec![Sensor {
                name: "nadir".into(),
                kind: SensorKind::Orthographic {
                    resolution_m: side / edge,
                    footprint: None,
                    z_ref: None,
                },
                views: vec![View::nadir()],
                spp: 16,
                stderr_target: None,
            }],
            min_depth: 3,
            max_depth: 64,
            seed: 1,
            surround: sylva_render::Surround::NoData,
        };
        // Twice: the first render includes the driver's pipeline warm-up. Both rounds build the
        // structures (the renderer would otherwise reuse them for the same geometry).
        for round in 0..2 {
            r.forget_structures();
            let t = std::time::Instant::now();
            let out = r
                .resolve_and_render(&scene, &spec, &NoProgress)
                .expect("render");
            let total = t.elapsed().as_secs_f64();
            let s = r.last_stats().expect("stats");
            let stage = |name: &str| {
                out.timings
                    .iter()
                    .find(|t| t.stage == name)
                    .map_or(f64::NAN, |t| t.seconds)
            };
            let trace = stage("trace");
            let (red, _) = out.views[0].bands[0].image_mean();
            let (nir, _) = out.views[0].bands[1].image_mean();
            println!(
                "N {n} round {round}: scene {scene_s:.2}s upload {:.3}s blas {:.3}s tlas {:.3}s trace {trace:.4}s readback {:.3}s total {total:.2}s | {:.1} Msamples/s {:.3} Grays/s rays {} | device memory peak {:.1} MiB trace {:.1} MiB blas {:.2} MiB (uncompacted {:.2}) tlas {:.1} MiB, {} tlas instances, {} launches | BRF red {:.4} nir {:.4} nodata {}",
                stage("upload"),
                stage("blas_build"),
                stage("tlas_build"),
                stage("readback"),
                edge * edge * 16.0 / trace / 1e6,
                s.rays as f64 / trace / 1e9,
                s.rays,
                s.device_memory_peak_bytes as f64 / 1048576.0,
                s.device_memory_trace_bytes as f64 / 1048576.0,
                s.blas_bytes as f64 / 1048576.0,
                s.blas_uncompacted_bytes as f64 / 1048576.0,
                s.tlas_bytes as f64 / 1048576.0,
                s.tlas_instances,
                s.launches,
                std::f64::consts::PI * red,
                std::f64::consts::PI * nir,
                out.views[0].nodata
            );
        }
    }
}
