//! Issue 9's sensors on the Vulkan backend: perspective and fisheye cameras, the directional-BRF
//! sensor and sampling to a target error, against closed forms and against the CPU renderer.
//!
//! Tolerances: closed forms of deterministic samples to 1e-5; statistical comparisons within 4
//! combined standard errors unless stated; per-pixel z = (v − c)/sqrt(σv² + σc²) has a mean
//! within max(0.1, 4/√N) and a standard deviation within 1 ± max(0.1, 4/√(2N)) for N pixels
//! with noise (the existing agreement test's ±0.1 at the pixel counts lavapipe affords here).

mod common;

use common::*;
use glam::Vec3;
use std::f64::consts::PI;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::{Fisheye, Pinhole};
use sylva_render::rounds::gap_rings;
use sylva_render::{
    NoProgress, Pass, PassCamera, Render, RenderSpec, Renderer, Sensor, SensorKind, StderrTarget,
    View,
};
use sylva_scene::{Boundary, Mesh, Scene, Tile};

fn view(zenith_deg: f64, azimuth_deg: f64) -> View {
    View {
        label: format!("vz{zenith_deg}"),
        zenith_deg,
        azimuth_deg,
        signed_zenith_deg: None,
    }
}

fn perspective(
    position: [f64; 3],
    look: [f64; 3],
    fov_deg: f64,
    size: (u32, u32),
    spp: u32,
) -> Sensor {
    Sensor {
        name: "frame".into(),
        kind: SensorKind::Perspective {
            position,
            look,
            up: [0.0, 1.0, 0.0],
            fov_deg,
            width: size.0,
            height: size.1,
        },
        views: vec![view(0.0, 0.0)],
        spp,
        stderr_target: None,
    }
}

fn fisheye(position: [f64; 3], size: u32, rings: u32, spp: u32) -> Sensor {
    Sensor {
        name: "hemi".into(),
        kind: SensorKind::Fisheye {
            position,
            looking_up: true,
            fov_deg: 180.0,
            size,
            rings,
        },
        views: vec![view(0.0, 0.0)],
        spp,
        stderr_target: None,
    }
}

fn brf_sensor(cells: u32, views: &[(f64, f64)], spp: u32) -> Sensor {
    Sensor {
        name: "brf".into(),
        kind: SensorKind::Brf { cells },
        views: views.iter().map(|&(z, a)| view(z, a)).collect(),
        spp,
        stderr_target: None,
    }
}

/// `leaves` equilateral leaves of side `side` m with normals uniform on the sphere (G = 1/2)
/// and centres uniform in the tile × [z0, z1], over soil at z = 0 (none when `soil` is None).
fn leaf_layer(
    tile_m: f64,
    leaves: usize,
    side: f32,
    z: [f32; 2],
    soil: Option<(f32, f32)>,
    seed: u32,
) -> Scene {
    let mut scene = Scene::new(Tile {
        x: [0.0, tile_m],
        y: [0.0, tile_m],
        boundary: Boundary::Periodic,
    });
    let leaf = scene.add_material(material(
        "leaf",
        &[("red", 0.07, 0.04), ("nir", 0.45, 0.42)],
        None,
    ));
    if let Some((red, nir)) = soil {
        let s = scene.add_material(material(
            "soil",
            &[("red", red, 0.0), ("nir", nir, 0.0)],
            None,
        ));
        scene.add_flat_ground(0.0, s);
    }
    let mut rng = Rng::new(seed, 0, 0, 0);
    let mut mesh = Mesh {
        name: "leaves".into(),
        ..Mesh::default()
    };
    let t = tile_m as f32;
    for _ in 0..leaves {
        let c = Vec3::new(
            rng.next_f32() * t,
            rng.next_f32() * t,
            z[0] + rng.next_f32() * (z[1] - z[0]),
        );
        let cz = 1.0 - 2.0 * rng.next_f32();
        let phi = rng.next_f32() * std::f32::consts::TAU;
        let sz = (1.0 - cz * cz).max(0.0).sqrt();
        let n = Vec3::new(sz * phi.cos(), sz * phi.sin(), cz);
        let (tv, bv) = sylva_optics::frame::basis(n);
        let spin = rng.next_f32() * std::f32::consts::TAU;
        let r = side / 3.0f32.sqrt();
        let base = mesh.positions.len() as u32;
        for k in 0..3 {
            let a = spin + k as f32 * std::f32::consts::TAU / 3.0;
            mesh.positions.push(c + (tv * a.cos() + bv * a.sin()) * r);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.materials.push(leaf);
    }
    let m = scene.add_mesh(mesh);
    scene.instances.push(sylva_scene::Instance {
        mesh: m,
        transform: glam::Affine3A::IDENTITY,
    });
    scene
}

fn two_bands() -> Vec<sylva_render::Band> {
    vec![reflective("red", 0.876), reflective("nir", 0.923)]
}

/// Per-pixel z statistics of two images of one band; pixels NaN on both sides are skipped,
/// noise-free pixels must be equal.
fn z_stats(v: &[f32], sv: &[f32], c: &[f32], sc: &[f32]) -> (usize, f64, f64) {
    let mut z = Vec::new();
    for p in 0..v.len() {
        assert_eq!(v[p].is_nan(), c[p].is_nan(), "pixel {p}: no-data differs");
        if v[p].is_nan() {
            continue;
        }
        let var = (sv[p] as f64).powi(2) + (sc[p] as f64).powi(2);
        if var == 0.0 {
            assert!(
                (v[p] - c[p]).abs() <= 1e-6,
                "pixel {p}: {} vs {}",
                v[p],
                c[p]
            );
            continue;
        }
        z.push((v[p] as f64 - c[p] as f64) / var.sqrt());
    }
    let n = z.len() as f64;
    let mean = z.iter().sum::<f64>() / n;
    let sd = (z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (z.len(), mean, sd)
}

fn assert_z(what: &str, (n, mean, sd): (usize, f64, f64)) {
    let nf = n as f64;
    let tol_mean = (4.0 / nf.sqrt()).max(0.1);
    let tol_sd = (4.0 / (2.0 * nf).sqrt()).max(0.1);
    eprintln!("{what}: {n} pixels with noise, z mean {mean:.3} sd {sd:.3}");
    assert!(n >= 100, "{what}: only {n} pixels carry noise");
    assert!(
        mean.abs() <= tol_mean,
        "{what}: z mean {mean} (tolerance {tol_mean})"
    );
    assert!(
        (sd - 1.0).abs() <= tol_sd,
        "{what}: z sd {sd} (tolerance {tol_sd})"
    );
}

fn render(r: &mut dyn Renderer, scene: &Scene, spec: &RenderSpec) -> Render {
    r.resolve_and_render(scene, spec, &NoProgress)
        .expect("render")
}

fn the_pinhole(scene: &Scene, spec: &RenderSpec) -> Pinhole {
    match Pass::new(scene, spec).expect("pass").views[0].camera {
        PassCamera::Pinhole(c) => c,
        other => panic!("not a pinhole: {other:?}"),
    }
}

fn the_fisheye(scene: &Scene, spec: &RenderSpec) -> Fisheye {
    match Pass::new(scene, spec).expect("pass").views[0].camera {
        PassCamera::Fisheye(f) => f,
        other => panic!("not a fisheye: {other:?}"),
    }
}

/// Over a periodic Lambertian plane every sample of a ground pixel is ρ/π exactly (the sun term
/// ρ f/π and, after one bounce, the sky's ρ (1 − f)/π), so π L = ρ to rounding; pixels all of
/// whose rays point above the horizon are no-data, those straddling it too (a no-data sample
/// makes the pixel NaN).
#[test]
fn perspective_camera_over_a_lambertian_plane_sees_rho_and_no_data_sky() {
    let Some(mut r) = renderer() else { return };
    let scene = ground_scene(
        Boundary::Periodic,
        material("soil", &[("red", 0.3, 0.0)], None),
    );
    let s = spec(
        vec![reflective("red", 0.8)],
        (30.0, 120.0),
        perspective([5.0, 5.0, 20.0], [0.0, 1.0, -0.25], 60.0, (16, 12), 4),
        3,
    );
    let out = render(&mut r, &scene, &s);
    let cam = the_pinhole(&scene, &s);
    let v = &out.views[0];
    assert_eq!((v.width, v.height, v.spp), (16, 12, 4));
    let (mut ground, mut sky) = (0, 0);
    for row in 0..12 {
        for col in 0..16 {
            let i = (row * 16 + col) as usize;
            let corners: Vec<f32> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .iter()
                .map(|&(u, w)| cam.ray_dir(col, row, u, w).z)
                .collect();
            let m = v.bands[0].mean[i];
            if corners.iter().all(|&z| z < -1e-3) {
                ground += 1;
                assert!(
                    (std::f32::consts::PI * m - 0.3).abs() < 1e-5,
                    "pixel ({col}, {row}): π L = {}",
                    std::f32::consts::PI * m
                );
                // Deterministic samples: only f32 rounding of the device sums remains.
                assert!(v.bands[0].stderr[i] < 1e-4, "{}", v.bands[0].stderr[i]);
            } else if corners.iter().all(|&z| z > 1e-3) {
                sky += 1;
                assert!(m.is_nan(), "pixel ({col}, {row}) looks at the sky: {m}");
            }
        }
    }
    assert!(ground > 60 && sky > 30, "ground {ground} sky {sky}");
    assert!(v.nodata as usize >= sky);
    assert!(v.gap.is_none());
}

/// A bright marker on a black plane, placed where pixel (7, 15)'s centre ray meets it and
/// smaller than the pixel's footprint, is seen in that pixel only (every other pixel is exactly
/// black), and `Pinhole::project` maps it back there.
#[test]
fn perspective_marker_lands_in_its_pixel() {
    let Some(mut r) = renderer() else { return };
    let (position, look) = ([5.0, 5.0, 8.0], [-0.2, 0.2, -1.0]);
    let cam = Pinhole::new(
        Vec3::new(5.0, 5.0, 8.0),
        Vec3::new(-0.2, 0.2, -1.0),
        Vec3::Y,
        50.0,
        24,
        24,
    )
    .expect("valid camera");
    let d = cam.ray_dir(7, 15, 0.5, 0.5);
    let c = cam.position + d * ((0.01 - cam.position.z) / d.z);
    let mut scene = ground_scene(
        Boundary::Periodic,
        material("black", &[("red", 0.0, 0.0)], None),
    );
    let white = scene.add_material(material("white", &[("red", 0.9, 0.0)], None));
    // 0.16 m across; a pixel spans about 0.32 m of the plane.
    let h = 0.08f32;
    let mesh = scene.add_mesh(Mesh {
        name: "marker".into(),
        positions: vec![
            c + Vec3::new(-h, -h, 0.0),
            c + Vec3::new(h, -h, 0.0),
            c + Vec3::new(h, h, 0.0),
            c + Vec3::new(-h, h, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![white, white],
    });
    scene.instances.push(sylva_scene::Instance {
        mesh,
        transform: glam::Affine3A::IDENTITY,
    });
    let s = spec(
        vec![reflective("red", 1.0)],
        (0.0, 0.0),
        perspective(position, look, 50.0, (24, 24), 16),
        5,
    );
    assert_eq!(the_pinhole(&scene, &s), cam);
    let (pc, pr) = cam.project(c).expect("in front");
    assert_eq!((pc.floor(), pr.floor()), (7.0, 15.0));
    let out = render(&mut r, &scene, &s);
    let img = &out.views[0].bands[0].mean;
    for (i, &m) in img.iter().enumerate() {
        if i == 15 * 24 + 7 {
            // Seen by a share of the samples: (coverage) · 0.9/π.
            assert!(
                m > 0.02 && m < 0.9 / std::f32::consts::PI,
                "marker pixel {m}"
            );
        } else {
            assert_eq!(m, 0.0, "pixel ({}, {}) is black ground", i % 24, i / 24);
        }
    }
}

/// Fisheye gap fraction per zenith ring under a leaf layer of LAI 1 with uniform leaf normals
/// (G = 1/2): Beer's law P(θ) = exp(−G LAI / cos θ) per pixel, averaged over the ring's pixels.
/// A single scene is one realisation: each pixel's gap is a Bernoulli draw of it, so the ring
/// mean carries the scene variance P(1 − P)/pixels besides the Monte Carlo error; the tolerance is
/// 4 of the combined standard deviations. The same image on the CPU agrees ring by ring within 4
/// combined standard errors.
#[test]
fn fisheye_gap_fraction_follows_beers_law_and_the_cpu() {
    let Some(mut r) = renderer() else { return };
    // 4 m tile, LAI = 2000 × (√3/4) 0.136² / 16 = 1.0, the layer between 1 and 2 m.
    let side = 0.136f32;
    let leaves = 2000usize;
    let lai = leaves as f64 * 3f64.sqrt() / 4.0 * (side as f64).powi(2) / 16.0;
    let scene = leaf_layer(4.0, leaves, side, [1.0, 2.0], None, 7);
    let mut s = spec(
        two_bands(),
        (30.0, 90.0),
        fisheye([2.0, 2.0, 0.5], 32, 6, 16),
        11,
    );
    s.max_depth = 1;
    let out = render(&mut r, &scene, &s);
    let fish = the_fisheye(&scene, &s);
    let v = &out.views[0];
    let gap = v.gap.as_ref().expect("fisheye has a gap image");
    // No-data exactly outside the image circle.
    let mut outside = 0;
    for row in 0..32 {
        for col in 0..32 {
            let i = (row * 32 + col) as usize;
            let out_of_circle = fish.pixel_axis_angle(col, row).is_none();
            outside += out_of_circle as u64;
            assert_eq!(gap.mean[i].is_nan(), out_of_circle, "pixel ({col}, {row})");
            assert_eq!(v.bands[0].mean[i].is_nan(), out_of_circle);
        }
    }
    assert_eq!(v.nodata, outside);
    let rings = gap_rings(&fish, 6, gap);
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let c = render(&mut cpu, &scene, &s);
    let cgap = c.views[0].gap.as_ref().expect("cpu gap image");
    let crings = gap_rings(&fish, 6, cgap);
    let g = 0.5f64;
    for (k, (ring, cring)) in rings.iter().zip(&crings).enumerate() {
        // Beer's law at each pixel of the ring, averaged.
        let mut expect = 0.0;
        let mut npx = 0usize;
        for row in 0..32 {
            for col in 0..32 {
                if let Some(a) = fish.pixel_axis_angle(col, row) {
                    // The ring rule of `gap_rings`.
                    let width = fish.half_fov as f64 / 6.0;
                    if ((a as f64 / width) as usize).min(5) == k {
                        expect += (-g * lai / (a as f64).cos()).exp();
                        npx += 1;
                    }
                }
            }
        }
        expect /= npx as f64;
        assert_eq!(npx as u64, ring.pixels);
        let scene_var = expect * (1.0 - expect) / npx as f64;
        let sd = (scene_var + ring.stderr.powi(2)).sqrt();
        let zc = (ring.gap_fraction - cring.gap_fraction)
            / (ring.stderr.powi(2) + cring.stderr.powi(2))
                .sqrt()
                .max(1e-12);
        eprintln!(
            "ring {:>4.1}-{:>4.1}°: {} px, vulkan {:.4} ± {:.4}, cpu {:.4} ± {:.4} (z {zc:.2}), Beer {:.4} (sd {sd:.4})",
            ring.zenith_lo_deg,
            ring.zenith_hi_deg,
            ring.pixels,
            ring.gap_fraction,
            ring.stderr,
            cring.gap_fraction,
            cring.stderr,
            expect
        );
        assert!(
            zc.abs() <= 4.0,
            "ring {k}: vulkan and cpu differ by {zc} SE"
        );
        // Beyond 60° rays cross the periodic tile several times and meet the same leaves again.
        if ring.zenith_hi_deg <= 60.0 + 1e-9 {
            assert!(
                (ring.gap_fraction - expect).abs() <= 4.0 * sd,
                "ring {k}: gap {} vs Beer {expect} (sd {sd})",
                ring.gap_fraction
            );
        }
    }
}

/// Per pixel, Vulkan against the CPU for `sensor` over a leaf layer on soil (full path depth,
/// red + NIR), independent seeds; the gap images too for a fisheye.
fn camera_matches_the_cpu(what: &str, sensor: Sensor) {
    let Some(mut r) = renderer() else { return };
    let scene = leaf_layer(4.0, 600, 0.2, [0.3, 1.5], Some((0.12, 0.25)), 3);
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let v = render(
        &mut r,
        &scene,
        &spec(two_bands(), (35.0, 150.0), sensor.clone(), 21),
    );
    let c = render(
        &mut cpu,
        &scene,
        &spec(two_bands(), (35.0, 150.0), sensor, 22),
    );
    let (vv, cv) = (&v.views[0], &c.views[0]);
    assert_eq!(
        (vv.width, vv.height, vv.nodata),
        (cv.width, cv.height, cv.nodata)
    );
    for b in 0..2 {
        let (vb, cb) = (&vv.bands[b], &cv.bands[b]);
        let stats = z_stats(&vb.mean, &vb.stderr, &cb.mean, &cb.stderr);
        assert_z(&format!("{what} band {b}"), stats);
        let ((mv, sv), (mc, sc)) = (vb.image_mean(), cb.image_mean());
        let z = (mv - mc) / (sv * sv + sc * sc).sqrt();
        eprintln!(
            "{what} band {b}: image BRF vulkan {:.5} ± {:.5} cpu {:.5} ± {:.5} (z {z:.2})",
            PI * mv,
            PI * sv,
            PI * mc,
            PI * sc
        );
        assert!(
            z.abs() <= 3.0,
            "{what} band {b}: image means differ by {z} SE"
        );
    }
    match (&vv.gap, &cv.gap) {
        (Some(vg), Some(cg)) => {
            let stats = z_stats(&vg.mean, &vg.stderr, &cg.mean, &cg.stderr);
            assert_z(&format!("{what} gap"), stats);
        }
        (None, None) => {}
        _ => panic!("{what}: gap images on one backend only"),
    }
}

#[test]
fn perspective_matches_the_cpu_per_pixel() {
    camera_matches_the_cpu(
        "perspective",
        perspective([1.0, 0.5, 6.0], [0.3, 0.4, -1.0], 50.0, (24, 20), 16),
    );
}

#[test]
fn fisheye_matches_the_cpu_per_pixel() {
    camera_matches_the_cpu("fisheye", fisheye([2.0, 2.0, 0.1], 26, 4, 16));
}

/// The directional-BRF sensor's BRF in three directions equals the orthographic images' means
/// within 3 combined standard errors, and the CPU's brf sensor within 3 as well.
#[test]
fn brf_sensor_matches_orthographic_means_and_the_cpu() {
    let Some(mut r) = renderer() else { return };
    let scene = leaf_layer(4.0, 1200, 0.16, [0.3, 1.5], Some((0.12, 0.25)), 5);
    let dirs = [(0.0, 0.0), (30.0, 150.0), (50.0, 330.0)];
    let vb = assert_brf_agrees(&mut r, &scene, two_bands, &dirs, (24, 48), 31);
    assert_eq!(vb.views.len(), 3);
}

/// Renders directions `dirs` of `scene` (sun at 35°, azimuth 150°) three ways: the device's
/// brf sensor (8² cells, `spp.0`), orthographic images on the device (`spp.1`) and the CPU's brf
/// sensor, with seeds `seed`, `seed + 1`, `seed + 2`; checks per direction and band that the
/// device brf sensor lies within 3 combined standard errors of the other two; returns its
/// render.
fn assert_brf_agrees(
    r: &mut dyn Renderer,
    scene: &Scene,
    bands: impl Fn() -> Vec<sylva_render::Band>,
    dirs: &[(f64, f64)],
    spp: (u32, u32),
    seed: u64,
) -> Render {
    let sun = (35.0, 150.0);
    let vb = render(
        r,
        scene,
        &spec(bands(), sun, brf_sensor(8, dirs, spp.0), seed),
    );
    let mut ortho = ortho_sensor(1.0, 0.0, 0.0, spp.1);
    ortho.views = dirs.iter().map(|&(z, a)| view(z, a)).collect();
    let vo = render(r, scene, &spec(bands(), sun, ortho, seed + 1));
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let cb = render(
        &mut cpu,
        scene,
        &spec(bands(), sun, brf_sensor(8, dirs, spp.0), seed + 2),
    );
    let spp = spp.0;
    for k in 0..vb.views.len() {
        let (b, o, c) = (&vb.views[k], &vo.views[k], &cb.views[k]);
        assert_eq!((b.width, b.height, b.spp, b.nodata), (1, 1, spp, 0));
        assert_eq!(b.view, o.view);
        for band in 0..b.bands.len() {
            let (mb, sb) = (b.bands[band].mean[0] as f64, b.bands[band].stderr[0] as f64);
            let (mo, so) = o.bands[band].image_mean();
            let (mc, sc) = (c.bands[band].mean[0] as f64, c.bands[band].stderr[0] as f64);
            let zo = (mb - mo) / (sb * sb + so * so).sqrt();
            let zc = (mb - mc) / (sb * sb + sc * sc).sqrt();
            eprintln!(
                "dir {k} band {band}: brf {:.5} ± {:.5}, ortho {:.5} ± {:.5} (z {zo:.2}), cpu brf {:.5} ± {:.5} (z {zc:.2})",
                PI * mb,
                PI * sb,
                PI * mo,
                PI * so,
                PI * mc,
                PI * sc
            );
            assert!(
                sb > 0.0 && sb < 0.05 * mb,
                "dir {k} band {band}: se {sb} of {mb}"
            );
            assert!(zo.abs() <= 3.0, "dir {k} band {band}: brf vs ortho {zo} SE");
            assert!(
                zc.abs() <= 3.0,
                "dir {k} band {band}: vulkan vs cpu brf {zc} SE"
            );
        }
    }
    vb
}

/// The device brf sensor's thermal band: over a leaf layer and soil with distinct sunlit and
/// shaded temperatures, the band radiance per direction equals the orthographic images' thermal
/// means and the CPU's brf sensor within 3 combined standard errors (the red band is checked
/// alongside).
#[test]
fn brf_sensor_thermal_band_matches_orthographic_means_and_the_cpu() {
    let Some(mut r) = renderer() else { return };
    let mut scene = leaf_layer(4.0, 1200, 0.16, [0.3, 1.5], Some((0.12, 0.25)), 6);
    // Materials: leaf, then soil.
    for (m, (sunlit_k, shaded_k)) in scene
        .materials
        .iter_mut()
        .zip([(305.0, 299.0), (321.0, 296.0)])
    {
        m.optics.insert(
            "tir".into(),
            sylva_scene::Optics {
                reflectance: 0.03,
                transmittance: 0.0,
            },
        );
        m.temperature = Some(sylva_scene::Temperature { sunlit_k, shaded_k });
    }
    let bands = || {
        vec![
            reflective("red", 0.876),
            thermal("tir", [8.0, 14.0], None, 260.0),
        ]
    };
    let dirs = [(0.0, 0.0), (40.0, 150.0), (40.0, 330.0)];
    let vb = assert_brf_agrees(&mut r, &scene, bands, &dirs, (16, 32), 41);
    // The sunlit side is warmer: the view toward the sun's azimuth sees more sunlit soil.
    let hot = vb.views[1].bands[1].mean[0];
    let cold = vb.views[2].bands[1].mean[0];
    assert!(hot > cold, "sun side {hot} vs far side {cold}");
}

fn with_target(mut s: Sensor, brf: f64, max_spp: u32) -> Sensor {
    s.stderr_target = Some(StderrTarget {
        brf: Some(brf),
        bt_k: None,
        per_pixel: false,
        max_spp,
    });
    s
}

/// Sampling to a target: a deterministic plane stops at 2 spp on both backends (the first round
/// with a variance); a noisy leaf layer reaches its target in rounds, uses the same spp as the
/// CPU with the same seed, and equals one render of that many spp (sample indices continue);
/// a brf sensor's directions stop together once all meet the target.
#[test]
fn stderr_target_rounds_reach_the_target_like_the_cpu() {
    let Some(mut r) = renderer() else { return };
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let plane = ground_scene(
        Boundary::Periodic,
        material("soil", &[("red", 0.3, 0.0)], None),
    );
    let s = spec(
        vec![reflective("red", 0.8)],
        (30.0, 0.0),
        with_target(ortho_sensor(2.5, 20.0, 0.0, 1), 1e-3, 64),
        1,
    );
    let (v, c) = (render(&mut r, &plane, &s), render(&mut cpu, &plane, &s));
    assert_eq!((v.views[0].spp, c.views[0].spp), (2, 2));

    let scene = leaf_layer(4.0, 800, 0.16, [0.3, 1.5], Some((0.12, 0.25)), 9);
    let target = 0.004;
    let s = spec(
        two_bands(),
        (35.0, 150.0),
        with_target(ortho_sensor(1.0, 20.0, 60.0, 4), target, 512),
        41,
    );
    let v = render(&mut r, &scene, &s);
    let c = render(&mut cpu, &scene, &s);
    let spp = v.views[0].spp;
    let pass = Pass::new(&scene, &s).expect("pass");
    let err = sylva_render::rounds::achieved_error(&pass, &v.views[0].bands, false);
    eprintln!(
        "target {target}: vulkan {spp} spp, error {err:?}; cpu {} spp",
        c.views[0].spp
    );
    assert!(spp > 4 && spp < 512, "took {spp} spp");
    assert!(err.iter().all(|&e| e <= target), "{err:?}");
    assert_eq!(spp, c.views[0].spp, "same seed, same rounds as the CPU");
    // The rounds equal one render of `spp` samples, to f32 rounding of the device sums.
    let mut once = ortho_sensor(1.0, 20.0, 60.0, spp);
    once.stderr_target = None;
    let o = render(&mut r, &scene, &spec(two_bands(), (35.0, 150.0), once, 41));
    for b in 0..2 {
        for (a, e) in v.views[0].bands[b]
            .mean
            .iter()
            .zip(&o.views[0].bands[b].mean)
        {
            assert!((a - e).abs() <= 1e-5 * e.abs().max(1e-3), "{a} vs {e}");
        }
    }

    let dirs = [(0.0, 0.0), (40.0, 150.0)];
    let s = spec(
        two_bands(),
        (35.0, 150.0),
        with_target(brf_sensor(4, &dirs, 4), 0.006, 256),
        43,
    );
    let v = render(&mut r, &scene, &s);
    let c = render(&mut cpu, &scene, &s);
    let pass = Pass::new(&scene, &s).expect("pass");
    assert_eq!(v.views[0].spp, v.views[1].spp);
    for k in 0..2 {
        let err = sylva_render::rounds::achieved_error(&pass, &v.views[k].bands, false);
        eprintln!(
            "brf dir {k}: vulkan {} spp error {err:?}; cpu {} spp",
            v.views[k].spp, c.views[k].spp
        );
        assert!(err.iter().all(|&e| e <= 0.006), "{err:?}");
        assert_eq!(v.views[k].spp, c.views[k].spp);
    }
    assert!(v.views[0].spp > 4);
}
