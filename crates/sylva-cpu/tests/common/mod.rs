//! Scene and spec builders shared by the crate tests: hand-made scenes with sylva_scene and
//! leaves generated from a seeded sylva_optics::rng::Rng.
#![allow(dead_code)]

use glam::{Affine3A, Vec3};
use std::collections::BTreeMap;
use sylva_cpu::CpuRenderer;
use sylva_optics::rng::Rng;
use sylva_optics::surface::Optics;
use sylva_render::{
    Band, BandKind, NoProgress, Render, RenderSpec, Renderer, Sensor, SensorKind, Sun, View,
};
use sylva_scene::{Boundary, Instance, Material, Mesh, Scene, Temperature, Tile};

/// A material with (band, ρ, τ) optics and optional (sunlit, shaded) temperatures.
pub fn material(name: &str, optics: &[(&str, f32, f32)], temp: Option<(f64, f64)>) -> Material {
    Material {
        name: name.into(),
        optics: optics
            .iter()
            .map(|&(b, r, t)| {
                (
                    b.to_string(),
                    Optics {
                        reflectance: r,
                        transmittance: t,
                    },
                )
            })
            .collect::<BTreeMap<_, _>>(),
        temperature: temp.map(|(s, h)| Temperature {
            sunlit_k: s,
            shaded_k: h,
        }),
    }
}

/// An empty scene over [x0, x1] × [y0, y1].
pub fn scene(x: [f64; 2], y: [f64; 2], boundary: Boundary) -> Scene {
    Scene::new(Tile { x, y, boundary })
}

/// A reflective band.
pub fn reflective(name: &str, direct_fraction: f64) -> Band {
    Band {
        name: name.into(),
        range_um: None,
        srf: None,
        kind: BandKind::Reflective { direct_fraction },
    }
}

/// A thermal band over `range_um` under a sky at `sky_k`.
pub fn thermal(name: &str, range_um: [f64; 2], sky_k: f64) -> Band {
    Band {
        name: name.into(),
        range_um: Some(range_um),
        srf: None,
        kind: BandKind::Thermal {
            sky_temperature_k: sky_k,
        },
    }
}

/// A spec with one orthographic sensor over the tile (or `footprint`) at `resolution_m`, one
/// view per (zenith, azimuth) in degrees.
pub fn spec(
    bands: Vec<Band>,
    sun: (f64, f64),
    views: &[(f64, f64)],
    resolution_m: f64,
    footprint: Option<[[f64; 2]; 2]>,
    spp: u32,
    seed: u64,
) -> RenderSpec {
    RenderSpec {
        bands,
        sun: Sun {
            zenith_deg: sun.0,
            azimuth_deg: sun.1,
        },
        sensors: vec![Sensor {
            name: "cam".into(),
            kind: SensorKind::Orthographic {
                resolution_m,
                footprint,
                z_ref: None,
            },
            views: views
                .iter()
                .enumerate()
                .map(|(i, &(z, a))| View {
                    label: if views.len() > 1 {
                        format!("v{i}")
                    } else {
                        String::new()
                    },
                    zenith_deg: z,
                    azimuth_deg: a,
                    signed_zenith_deg: None,
                })
                .collect(),
            spp,
            stderr_target: None,
        }],
        min_depth: sylva_optics::estimator::DEFAULT_MIN_DEPTH,
        max_depth: sylva_optics::estimator::DEFAULT_MAX_DEPTH,
        seed,
        surround: sylva_render::Surround::NoData,
    }
}

/// Renders on `threads` threads (None: all).
pub fn render(scene: &Scene, spec: &RenderSpec, threads: Option<usize>) -> Render {
    CpuRenderer::new(threads)
        .resolve_and_render(scene, spec, &NoProgress)
        .expect("render succeeds")
}

/// Image-mean BRF (π · mean radiance) and its standard error for band `b` of view `v`.
pub fn brf(r: &Render, v: usize, b: usize) -> (f64, f64) {
    let (m, e) = r.views[v].bands[b].image_mean();
    (std::f64::consts::PI * m, std::f64::consts::PI * e)
}

/// A uniformly distributed unit vector (spherical leaf-normal distribution).
pub fn sphere_dir(rng: &mut Rng) -> Vec3 {
    let z = 1.0 - 2.0 * rng.next_f32();
    let phi = std::f32::consts::TAU * rng.next_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Appends a square leaf of side `side` centred at `c` with unit normal `n` and a random
/// in-plane rotation, as two triangles of material `mat`.
pub fn push_square(mesh: &mut Mesh, rng: &mut Rng, c: Vec3, n: Vec3, side: f32, mat: u32) {
    let (t, b) = sylva_optics::frame::basis(n);
    let psi = std::f32::consts::TAU * rng.next_f32();
    let (s, co) = psi.sin_cos();
    let h = 0.5 * side;
    let u = (t * co + b * s) * h;
    let v = (b * co - t * s) * h;
    let base = mesh.positions.len() as u32;
    mesh.positions
        .extend_from_slice(&[c - u - v, c + u - v, c + u + v, c - u + v]);
    mesh.triangles
        .extend_from_slice(&[[base, base + 1, base + 2], [base, base + 2, base + 3]]);
    mesh.materials.extend_from_slice(&[mat, mat]);
}

/// `count` square leaves with spherical normals, centres uniform in the box [lo, hi].
pub fn leaf_box(rng: &mut Rng, count: usize, lo: Vec3, hi: Vec3, side: f32, mat: u32) -> Mesh {
    let mut m = Mesh {
        name: "leaves".into(),
        ..Mesh::default()
    };
    for _ in 0..count {
        let c = lo + (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let n = sphere_dir(rng);
        push_square(&mut m, rng, c, n, side, mat);
    }
    m
}

/// `count` square leaves with spherical normals, centres uniform in a sphere of `radius` at
/// the origin (a leaf clump).
pub fn leaf_ball(rng: &mut Rng, count: usize, radius: f32, side: f32, mat: u32) -> Mesh {
    let mut m = Mesh {
        name: "clump".into(),
        ..Mesh::default()
    };
    while m.triangles.len() < 2 * count {
        let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if c.length_squared() > 1.0 {
            continue;
        }
        let n = sphere_dir(rng);
        push_square(&mut m, rng, c * radius, n, side, mat);
    }
    m
}

/// Adds `mesh` as one instance with the identity transform.
pub fn add_static(scene: &mut Scene, mesh: Mesh) {
    let id = scene.add_mesh(mesh);
    scene.instances.push(Instance {
        mesh: id,
        transform: Affine3A::IDENTITY,
    });
}

/// Asserts |got − want| ≤ k·se + abs_tol, with a message.
pub fn assert_close(what: &str, got: f64, se: f64, want: f64, k: f64, abs_tol: f64) {
    let z = if se > 0.0 {
        (got - want) / se
    } else {
        f64::NAN
    };
    eprintln!("{what}: got {got:.6} ± {se:.6}, want {want:.6}, z = {z:.2}");
    assert!(
        (got - want).abs() <= k * se + abs_tol,
        "{what}: got {got:.6} ± {se:.6}, want {want:.6} (z = {z:.2}, tolerance {k} SE + {abs_tol})"
    );
}

/// A spec with one sensor of any `kind`, one view per (zenith, azimuth) in degrees (a camera
/// takes one view, whose angles only label it), and an optional target.
pub fn sensor_spec(
    bands: Vec<Band>,
    sun: (f64, f64),
    kind: SensorKind,
    views: &[(f64, f64)],
    spp: u32,
    target: Option<sylva_render::StderrTarget>,
    seed: u64,
) -> RenderSpec {
    let mut s = spec(bands, sun, views, 1.0, None, spp, seed);
    s.sensors[0].kind = kind;
    s.sensors[0].stderr_target = target;
    s
}

/// Whether two renders' views are equal bit for bit (NaN included), with equal ray counts.
pub fn same_bits(a: &Render, b: &Render) -> bool {
    let img = |x: &sylva_render::BandImage, y: &sylva_render::BandImage| {
        x.mean.len() == y.mean.len()
            && x.mean
                .iter()
                .zip(&y.mean)
                .all(|(p, q)| p.to_bits() == q.to_bits())
            && x.stderr
                .iter()
                .zip(&y.stderr)
                .all(|(p, q)| p.to_bits() == q.to_bits())
    };
    a.rays == b.rays
        && a.views.len() == b.views.len()
        && a.views.iter().zip(&b.views).all(|(x, y)| {
            x.sensor == y.sensor
                && x.view == y.view
                && (x.width, x.height, x.spp, x.nodata) == (y.width, y.height, y.spp, y.nodata)
                && x.bands.len() == y.bands.len()
                && x.bands.iter().zip(&y.bands).all(|(p, q)| img(p, q))
                && match (&x.gap, &y.gap) {
                    (None, None) => true,
                    (Some(p), Some(q)) => img(p, q),
                    _ => false,
                }
        })
}
