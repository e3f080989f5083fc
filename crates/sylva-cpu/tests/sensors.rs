//! Issue 9 sensors on the CPU renderer: perspective and fisheye cameras, the directional-BRF
//! sensor and sampling toward a target standard error (docs/PHYSICS_CHOICES.md, "Cameras",
//! "Directional BRF", "Target error"). Each test states its tolerance and why.

mod common;

use common::*;
use glam::Vec3;
use std::f64::consts::PI;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::Pinhole;
use sylva_render::rounds::{achieved_error, gap_rings};
use sylva_render::{
    NoProgress, Pass, PassCamera, Render, RenderSpec, Renderer, SensorKind, StderrTarget,
};
use sylva_scene::{Boundary, Scene};

/// A flat Lambertian ground (red ρ 0.2, NIR ρ 0.45) over a 10 m tile.
fn plane(boundary: Boundary) -> Scene {
    let mut s = scene([0.0, 10.0], [0.0, 10.0], boundary);
    let soil = s.add_material(material(
        "soil",
        &[("red", 0.2, 0.0), ("nir", 0.45, 0.0)],
        None,
    ));
    s.add_flat_ground(0.0, soil);
    s
}

fn perspective(
    pos: [f64; 3],
    look: [f64; 3],
    up: [f64; 3],
    fov: f64,
    w: u32,
    h: u32,
) -> SensorKind {
    SensorKind::Perspective {
        position: pos,
        look,
        up,
        fov_deg: fov,
        width: w,
        height: h,
    }
}

/// The camera the pass builds for a perspective kind (same f32 conversions).
fn pinhole_of(kind: &SensorKind) -> Pinhole {
    let SensorKind::Perspective {
        position,
        look,
        up,
        fov_deg,
        width,
        height,
    } = kind
    else {
        panic!("not a perspective kind");
    };
    let v = |a: &[f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
    Pinhole::new(
        v(position),
        v(look),
        v(up),
        *fov_deg as f32,
        *width,
        *height,
    )
    .expect("valid")
}

/// The four corner directions of a camera pixel.
fn corners(cam: &Pinhole, col: u32, row: u32) -> [Vec3; 4] {
    [
        cam.ray_dir(col, row, 0.0, 0.0),
        cam.ray_dir(col, row, 1.0, 0.0),
        cam.ray_dir(col, row, 0.0, 1.0),
        cam.ray_dir(col, row, 1.0, 1.0),
    ]
}

/// A flat Lambertian plane under a periodic or open boundary seen by a pinhole camera: every
/// ground pixel's apparent BRF π·L equals ρ in both bands, sky pixels (periodic, camera tilted
/// to see the horizon) and pixels beside the open tile are no-data.
///
/// Tolerance: every sample of a ground pixel is exactly ρ/π (the sun term ρ/π · f, the one
/// continuation escapes to the sky with β = ρ and adds ρ(1 − f)/π; nothing shadows or
/// interreflects), so the Monte Carlo standard error is 0 and the check is f32 rounding,
/// 1e-5 absolute on π·L, with the pixel's standard error below 1e-5 too.
#[test]
fn perspective_camera_over_a_lambertian_plane_sees_rho() {
    let bands = || vec![reflective("red", 0.8), reflective("nir", 0.6)];
    let rho = [0.2f64, 0.45];
    let check_ground = |r: &Render, i: usize, what: &str| {
        for (b, &rb) in rho.iter().enumerate() {
            let (m, e) = (r.views[0].bands[b].mean[i], r.views[0].bands[b].stderr[i]);
            let got = PI * m as f64;
            assert!(
                (got - rb).abs() <= 1e-5 && e <= 1e-5,
                "{what} pixel {i} band {b}: π·L = {got} ± {e}, want {rb}"
            );
        }
    };
    // Periodic: the camera 20 m up looks north 70° from nadir; its upper rows see the sky.
    let kind = perspective(
        [5.0, 5.0, 20.0],
        [0.0, 0.94, -0.342],
        [0.0, 0.0, 1.0],
        80.0,
        24,
        18,
    );
    let cam = pinhole_of(&kind);
    let sp = sensor_spec(bands(), (35.0, 120.0), kind, &[(70.0, 0.0)], 4, None, 11);
    let r = render(&plane(Boundary::Periodic), &sp, Some(2));
    let (mut ground, mut sky) = (0, 0);
    for row in 0..cam.height {
        for col in 0..cam.width {
            let i = (row * cam.width + col) as usize;
            let c = corners(&cam, col, row);
            if c.iter().all(|d| d.z < -0.05) {
                check_ground(&r, i, "periodic ground");
                ground += 1;
            } else if c.iter().all(|d| d.z > 0.0) {
                for b in 0..2 {
                    assert!(
                        r.views[0].bands[b].mean[i].is_nan(),
                        "sky pixel {i} must be NaN"
                    );
                }
                sky += 1;
            }
        }
    }
    assert!(
        ground > 150 && sky > 40,
        "ground {ground}, sky {sky} pixels checked"
    );
    // Pixels straddling the horizon are no-data too (some of their samples go up).
    assert!(r.views[0].nodata as usize >= sky);

    // Open: a nadir camera 15 m over the 10 m tile sees beyond its edges (no-data there).
    let kind = perspective(
        [5.0, 5.0, 15.0],
        [0.0, 0.0, -1.0],
        [0.0, 1.0, 0.0],
        50.0,
        20,
        20,
    );
    let cam = pinhole_of(&kind);
    let sp = sensor_spec(bands(), (35.0, 120.0), kind, &[(0.0, 0.0)], 4, None, 12);
    let r = render(&plane(Boundary::Open), &sp, Some(2));
    let (mut inside, mut outside) = (0, 0);
    for row in 0..cam.height {
        for col in 0..cam.width {
            let i = (row * cam.width + col) as usize;
            let hits: Vec<Vec3> = corners(&cam, col, row)
                .iter()
                .map(|d| cam.position + *d * (-cam.position.z / d.z))
                .collect();
            let m = 0.05;
            if hits
                .iter()
                .all(|p| p.x > m && p.x < 10.0 - m && p.y > m && p.y < 10.0 - m)
            {
                check_ground(&r, i, "open ground");
                inside += 1;
            } else if hits.iter().all(|p| p.x < -m)
                || hits.iter().all(|p| p.x > 10.0 + m)
                || hits.iter().all(|p| p.y < -m)
                || hits.iter().all(|p| p.y > 10.0 + m)
            {
                assert!(
                    r.views[0].bands[0].mean[i].is_nan(),
                    "pixel {i} beside the tile"
                );
                outside += 1;
            }
        }
    }
    assert!(
        inside > 150 && outside > 100,
        "inside {inside}, outside {outside}"
    );
}

/// Pinhole geometry: a small bright horizontal square (ρ = 1) over a black ground lands in the
/// pixel `Pinhole::project` gives for its centre; every other pixel is exactly 0. The pixel's
/// mean is the marker's projected area in pixel units (the shoelace area of its projected
/// corners: jitter is uniform on the image plane, and a plane quad projects to a quad) times
/// 1/π (sun at zenith carrying all the irradiance).
///
/// Tolerance: 4 standard errors of that pixel's mean (256 samples, binomial).
#[test]
fn a_marker_lands_in_the_projected_pixel() {
    let mut s = scene([-20.0, 20.0], [-20.0, 20.0], Boundary::Open);
    let black = s.add_material(material("black", &[("nir", 0.0, 0.0)], None));
    let white = s.add_material(material("white", &[("nir", 1.0, 0.0)], None));
    s.add_flat_ground(0.0, black);
    let p = Vec3::new(2.3, 1.7, 0.5);
    let h = 0.04;
    let quad = [
        p + Vec3::new(-h, -h, 0.0),
        p + Vec3::new(h, -h, 0.0),
        p + Vec3::new(h, h, 0.0),
        p + Vec3::new(-h, h, 0.0),
    ];
    let mut m = sylva_scene::Mesh {
        name: "marker".into(),
        ..Default::default()
    };
    m.positions.extend_from_slice(&quad);
    m.triangles = vec![[0, 1, 2], [0, 2, 3]];
    m.materials = vec![white, white];
    add_static(&mut s, m);
    let pos = [-3.0, -4.0, 9.0];
    let look = [
        p.x as f64 - pos[0] + 0.3,
        p.y as f64 - pos[1] - 0.2,
        p.z as f64 - pos[2],
    ];
    let kind = perspective(pos, look, [0.0, 0.0, 1.0], 40.0, 40, 30);
    let cam = pinhole_of(&kind);
    let (pc, pr) = cam.project(p).expect("in front");
    let (col, row) = (pc.floor() as u32, pr.floor() as u32);
    let pq: Vec<(f32, f32)> = quad
        .iter()
        .map(|q| cam.project(*q).expect("front"))
        .collect();
    for &(c, r) in &pq {
        assert!(
            c.floor() as u32 == col && r.floor() as u32 == row,
            "test geometry: the marker must project inside one pixel ({pc}, {pr}) vs ({c}, {r})"
        );
    }
    let area = 0.5
        * (0..4)
            .map(|i| {
                let (a, b) = (pq[i], pq[(i + 1) % 4]);
                (a.0 * b.1 - b.0 * a.1) as f64
            })
            .sum::<f64>()
            .abs();
    let sp = sensor_spec(
        vec![reflective("nir", 1.0)],
        (0.0, 0.0),
        kind,
        &[(0.0, 0.0)],
        256,
        None,
        5,
    );
    let r = render(&s, &sp, Some(2));
    let img = &r.views[0].bands[0];
    assert_eq!(r.views[0].nodata, 0);
    for i in 0..img.mean.len() {
        if i != (row * cam.width + col) as usize {
            assert_eq!(img.mean[i], 0.0, "pixel {i} away from the marker");
        }
    }
    let i = (row * cam.width + col) as usize;
    assert!(img.mean[i] > 0.0);
    assert_close(
        &format!("marker pixel ({col}, {row}) mean"),
        img.mean[i] as f64,
        img.stderr[i] as f64,
        area / PI,
        4.0,
        0.0,
    );
}

const FISH_TILE: f64 = 2.0;
const FISH_SIDE: f32 = 0.01;

/// A periodic 2 m tile with a 1 m layer (0.2 to 1.2 m) of black square leaves of side 1 cm with
/// spherical normals, no ground.
fn black_layer(lai: f64, seed: u32) -> Scene {
    let mut s = scene([0.0, FISH_TILE], [0.0, FISH_TILE], Boundary::Periodic);
    let black = s.add_material(material("black", &[("nir", 0.0, 0.0)], None));
    let count = (lai * FISH_TILE * FISH_TILE / (FISH_SIDE as f64).powi(2)).round() as usize;
    let mut rng = Rng::new(seed, 0, 0, 0);
    let t = FISH_TILE as f32;
    let leaves = leaf_box(
        &mut rng,
        count,
        Vec3::new(0.0, 0.0, 0.2),
        Vec3::new(t, t, 1.2),
        FISH_SIDE,
        black,
    );
    add_static(&mut s, leaves);
    s
}

/// An upward fisheye below a homogeneous layer of black leaves: the gap fraction of each
/// zenith ring equals the pixel-weighted mean of Beer's law exp(−G·LAI/cos θ), G = 1/2, over
/// the ring's pixels (each pixel's value averaged over an 8 × 8 grid of its jitter positions
/// with the renderer's fallback to the centre).
///
/// Tolerance: 4 combined standard errors plus 0.005 absolute.
/// - Monte Carlo: the ring's standard error from `gap_rings`.
/// - The layer is one realisation: a ring's rays cross the layer through a bundle whose
///   cross-section at mid-layer (1.3 m above the camera) has area A = π h² (tan²θ₂ − tan²θ₁)
///   (at most the tile's); a Boolean layer's gap fraction over an area A varies between
///   realisations with variance ≈ P² (e^m − 1) · 2s²/(3A) (tests/beer.rs; m = −ln P), added.
/// - 0.005: finite leaves — a fixed leaf count (binomial, not Poisson: relative N(a/A)²/2 ≈
///   1e-5) and leaves poking over the tile's edge, whose share of the leaf area is about
///   perimeter · s/4 / area ≈ 0.5 %, shifting P by at most 0.005 · m · P < 0.003.
///   Rings beyond 70° (paths of 3+ tiles, P < 0.05 at LAI 2) are not checked.
#[test]
fn upward_fisheye_gap_fraction_follows_beers_law() {
    let rings = 9u32;
    for (lai, spp) in [(1.0f64, 24u32), (2.0, 24)] {
        let s = black_layer(lai, 40 + lai as u32);
        let kind = SensorKind::Fisheye {
            position: [1.0, 1.0, -0.6],
            looking_up: true,
            fov_deg: 180.0,
            size: 64,
            rings,
        };
        let sp = sensor_spec(
            vec![reflective("nir", 1.0)],
            (0.0, 0.0),
            kind,
            &[(0.0, 0.0)],
            spp,
            None,
            9,
        );
        let pass = Pass::new(&s, &sp).expect("valid spec");
        let PassCamera::Fisheye(fish) = pass.views[0].camera else {
            panic!("a fisheye view");
        };
        let r = render(&s, &sp, Some(2));
        let v = &r.views[0];
        let gap = v.gap.as_ref().expect("a fisheye has a gap image");
        // Pixels outside the circle are no-data in every image.
        let outside = (0..64 * 64)
            .filter(|&i| fish.pixel_axis_angle(i % 64, i / 64).is_none())
            .count() as u64;
        assert_eq!(v.nodata, outside);
        assert!(outside > 0);
        let got = gap_rings(&fish, rings, gap);
        // Expected per ring: pixel-weighted Beer's law.
        let width = fish.half_fov as f64 / rings as f64;
        let mut want = vec![(0.0f64, 0u64); rings as usize];
        for row in 0..64 {
            for col in 0..64 {
                let Some(a) = fish.pixel_axis_angle(col, row) else {
                    continue;
                };
                let centre = fish.ray_dir(col, row, 0.5, 0.5).expect("inside");
                let mut p = 0.0;
                for j in 0..64 {
                    let (u, w) = (
                        (j % 8) as f32 / 8.0 + 1.0 / 16.0,
                        (j / 8) as f32 / 8.0 + 1.0 / 16.0,
                    );
                    let d = fish.ray_dir(col, row, u, w).unwrap_or(centre);
                    p += (-0.5 * lai / d.z as f64).exp() / 64.0;
                }
                let k = ((a as f64 / width) as usize).min(rings as usize - 1);
                want[k].0 += p;
                want[k].1 += 1;
            }
        }
        for (k, ring) in got.iter().enumerate().take(7) {
            assert_eq!(ring.pixels, want[k].1);
            let p = want[k].0 / want[k].1 as f64;
            let (t1, t2) = (
                ring.zenith_lo_deg.to_radians().tan(),
                ring.zenith_hi_deg.to_radians().tan(),
            );
            let area = (PI * 1.3f64.powi(2) * (t2 * t2 - t1 * t1)).min(FISH_TILE * FISH_TILE);
            let m = -p.ln();
            let s2 = (FISH_SIDE as f64).powi(2);
            let var_real = p * p * m.exp_m1() * 2.0 * s2 / (3.0 * area);
            let se = (ring.stderr.powi(2) + var_real).sqrt();
            assert_close(
                &format!(
                    "LAI {lai} ring {:.0}-{:.0}°",
                    ring.zenith_lo_deg, ring.zenith_hi_deg
                ),
                ring.gap_fraction,
                se,
                p,
                4.0,
                0.005,
            );
        }
    }
}

/// A small periodic leaf-cloud scene with soil: a ball of 600 square leaves (side 10 cm,
/// radius 1 m) centred 1.6 m up on a 4 m tile.
fn cloud_scene(soil: (f32, f32), seed: u32) -> Scene {
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
    let soil = s.add_material(material(
        "soil",
        &[("red", soil.0, 0.0), ("nir", soil.1, 0.0)],
        None,
    ));
    let leaf = s.add_material(material(
        "leaf",
        &[("red", 0.06, 0.03), ("nir", 0.45, 0.45)],
        None,
    ));
    s.add_flat_ground(0.0, soil);
    let mut rng = Rng::new(seed, 0, 0, 0);
    let mesh = leaf_ball(&mut rng, 600, 1.0, 0.1, leaf);
    let id = s.add_mesh(mesh);
    s.instances.push(sylva_scene::Instance {
        mesh: id,
        transform: glam::Affine3A::from_translation(Vec3::new(2.0, 2.0, 1.6)),
    });
    s
}

fn red_nir() -> Vec<sylva_render::Band> {
    vec![reflective("red", 0.85), reflective("nir", 0.9)]
}

/// The directional-BRF sensor agrees with orthographic images' means at four directions
/// (nadir; 40° toward the sun and 55° away from it in the principal plane; 35° out of it).
///
/// Tolerance: |a − b| ≤ 3 sqrt(σa² + σb²) per direction and band (independent estimators of
/// the same tile-mean BRF of the periodic scene, each with its own image-mean standard error).
#[test]
fn brf_sensor_matches_orthographic_image_means() {
    let s = cloud_scene((0.1, 0.3), 3);
    let sun = (30.0, 120.0);
    let dirs = [(0.0, 0.0), (40.0, 120.0), (55.0, 300.0), (35.0, 210.0)];
    let ortho = spec(red_nir(), sun, &dirs, 0.25, None, 32, 21);
    let brf_spec = sensor_spec(
        red_nir(),
        sun,
        SensorKind::Brf { cells: 32 },
        &dirs,
        8,
        None,
        22,
    );
    let a = render(&s, &ortho, Some(2));
    let b = render(&s, &brf_spec, Some(2));
    assert_eq!(b.views.len(), dirs.len());
    for (k, dir) in dirs.iter().enumerate() {
        let v = &b.views[k];
        assert_eq!((v.width, v.height, v.spp, v.nodata), (1, 1, 8, 0));
        assert!(v.gap.is_none());
        for band in 0..2 {
            let (ma, sa) = brf(&a, k, band);
            let (mb, sb) = brf(&b, k, band);
            assert!(sb > 0.0 && sb < 0.02, "brf stderr {sb}");
            assert_close(
                &format!("direction {dir:?} band {band}: brf sensor vs ortho"),
                mb,
                (sa * sa + sb * sb).sqrt(),
                ma,
                3.0,
                0.0,
            );
        }
    }
}

/// A brf sensor's thermal band is the tile-mean band radiance, as orthographic images give
/// it: over a leaf ball with distinct sunlit and shaded leaf and soil temperatures, at nadir
/// and 50° on either side of the principal plane, within 3 combined standard errors (the
/// brightness temperature is a monotone function of it). The sunlit–shaded contrast (320 K
/// against 295 K soil) makes the shared sun test at each hit matter.
#[test]
fn brf_sensor_thermal_band_matches_orthographic_means() {
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
    let soil = s.add_material(material(
        "soil",
        &[("red", 0.1, 0.0), ("tir", 0.05, 0.0)],
        Some((320.0, 295.0)),
    ));
    let leaf = s.add_material(material(
        "leaf",
        &[("red", 0.06, 0.03), ("tir", 0.02, 0.0)],
        Some((306.0, 300.0)),
    ));
    s.add_flat_ground(0.0, soil);
    let mut rng = Rng::new(5, 0, 0, 0);
    let mesh = leaf_ball(&mut rng, 600, 1.0, 0.1, leaf);
    let id = s.add_mesh(mesh);
    s.instances.push(sylva_scene::Instance {
        mesh: id,
        transform: glam::Affine3A::from_translation(Vec3::new(2.0, 2.0, 1.6)),
    });
    let bands = vec![reflective("red", 0.85), thermal("tir", [8.0, 14.0], 260.0)];
    let sun = (30.0, 0.0);
    let dirs = [(0.0, 0.0), (50.0, 0.0), (50.0, 180.0)];
    let ortho = spec(bands.clone(), sun, &dirs, 0.25, None, 16, 41);
    let brf_spec = sensor_spec(
        bands,
        sun,
        SensorKind::Brf { cells: 32 },
        &dirs,
        8,
        None,
        42,
    );
    let a = render(&s, &ortho, Some(2));
    let b = render(&s, &brf_spec, Some(2));
    for (k, dir) in dirs.iter().enumerate() {
        let (ma, sa) = a.views[k].bands[1].image_mean();
        let (mb, sb) = b.views[k].bands[1].image_mean();
        assert!(mb.is_finite() && sb > 0.0, "direction {k}: {mb} ± {sb}");
        assert_close(
            &format!("direction {dir:?} tir radiance: brf sensor vs ortho"),
            mb,
            (sa * sa + sb * sb).sqrt(),
            ma,
            3.0,
            0.0,
        );
    }
    // The contrast is visible: the sunlit-side view is warmer than the shaded-side view.
    let hot = b.views[1].bands[1].image_mean().0;
    let cold = b.views[2].bands[1].image_mean().0;
    assert!(hot > cold, "hot spot side {hot} vs shaded side {cold}");
}

fn nadir_target(scene_spec: &mut RenderSpec, target: StderrTarget) {
    scene_spec.sensors[0].stderr_target = Some(target);
}

/// A brighter, smoother scene (soil ρ 0.5 under a sparse clump of 20 bright leaves) reaches a
/// BRF target error with fewer samples than a darker, rougher one (soil ρ 0.35 under a dense
/// clump of 400 black leaves: dark leaves and their shadows make a high-contrast image); both
/// reach it, and the round before did not; an unreachable target stops at `max_spp`; a brf
/// sensor's directions stop together. Rounds double: 2, 4, 8, ….
///
/// No statistical tolerance: the checks are of the stopping rule on achieved errors, which are
/// recomputed from the returned images (and from a plain render at half the spp).
#[test]
fn target_error_needs_fewer_samples_for_a_smoother_scene() {
    let mk = |soil: f32, leaf: (f32, f32), count: usize| {
        let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
        let soil = s.add_material(material("soil", &[("nir", soil, 0.0)], None));
        let leaf = s.add_material(material("leaf", &[("nir", leaf.0, leaf.1)], None));
        s.add_flat_ground(0.0, soil);
        let mut rng = Rng::new(8, 0, 0, 0);
        let mesh = leaf_ball(&mut rng, count, 1.0, 0.1, leaf);
        let id = s.add_mesh(mesh);
        s.instances.push(sylva_scene::Instance {
            mesh: id,
            transform: glam::Affine3A::from_translation(Vec3::new(2.0, 2.0, 1.6)),
        });
        s
    };
    let smooth = mk(0.5, (0.45, 0.45), 20);
    let rough = mk(0.35, (0.0, 0.0), 400);
    let target = StderrTarget {
        brf: Some(0.002),
        bt_k: None,
        per_pixel: false,
        max_spp: 512,
    };
    let mut sp = spec(
        vec![reflective("nir", 0.9)],
        (40.0, 0.0),
        &[(0.0, 0.0)],
        0.5,
        None,
        2,
        4,
    );
    nadir_target(&mut sp, target);
    let mut used = Vec::new();
    let mut means = Vec::new();
    for (what, s) in [("smooth", &smooth), ("rough", &rough)] {
        let r = render(s, &sp, Some(2));
        let pass = Pass::new(s, &sp).expect("valid");
        let spp = r.views[0].spp;
        let err = achieved_error(&pass, &r.views[0].bands, false)[0];
        let mean = brf(&r, 0, 0).0;
        eprintln!("{what}: BRF {mean:.4}, {spp} spp, image-mean BRF stderr {err:.5}");
        means.push(mean);
        assert!(
            spp.is_power_of_two() && spp < target.max_spp,
            "{what}: {spp} spp"
        );
        assert!(err <= 0.002, "{what}: error {err}");
        // The previous round did not meet the target: the render at half the spp misses it.
        let mut half = sp.clone();
        half.sensors[0].stderr_target = None;
        half.sensors[0].spp = spp / 2;
        if spp / 2 >= 2 {
            let h = render(s, &half, Some(2));
            let e = achieved_error(&pass, &h.views[0].bands, false)[0];
            assert!(e > 0.002, "{what}: already met at {} spp ({e})", spp / 2);
        }
        used.push(spp);
    }
    assert!(
        used[0] < used[1],
        "smooth {} spp vs rough {} spp",
        used[0],
        used[1]
    );

    // Unreachable: stops at max_spp (not a power of two: the last round is capped).
    let mut sp2 = sp.clone();
    nadir_target(
        &mut sp2,
        StderrTarget {
            brf: Some(1e-7),
            max_spp: 12,
            ..target
        },
    );
    let r = render(&rough, &sp2, Some(2));
    assert_eq!(r.views[0].spp, 12);
    let pass = Pass::new(&rough, &sp2).expect("valid");
    assert!(achieved_error(&pass, &r.views[0].bands, false)[0] > 1e-7);

    // A brf sensor's directions stop together, at the spp the slowest one needs.
    let brf_sp = sensor_spec(
        vec![reflective("nir", 0.9)],
        (40.0, 0.0),
        SensorKind::Brf { cells: 8 },
        &[(0.0, 0.0), (60.0, 180.0)],
        2,
        Some(StderrTarget {
            brf: Some(0.004),
            ..target
        }),
        4,
    );
    let r = render(&rough, &brf_sp, Some(2));
    let pass = Pass::new(&rough, &brf_sp).expect("valid");
    assert_eq!(r.views[0].spp, r.views[1].spp);
    let errs: Vec<f64> = r
        .views
        .iter()
        .map(|v| achieved_error(&pass, &v.bands, false)[0])
        .collect();
    eprintln!("brf: {} spp, errors {errs:?}", r.views[0].spp);
    assert!(
        errs.iter().all(|&e| e <= 0.004) && r.views[0].spp < 512,
        "{errs:?}"
    );
}

/// Every sensor kind: a render that stops after rounds 2, 4, 8, 12 (unreachable target,
/// max_spp 12) equals a plain 12-spp render bit for bit, and renders are bit-identical on 1
/// and 2 threads.
#[test]
fn rounds_equal_a_plain_render_and_threads_do_not_matter() {
    let cloud = cloud_scene((0.1, 0.3), 5);
    let mut open = cloud_scene((0.1, 0.3), 5);
    open.tile.boundary = Boundary::Open;
    type Case<'a> = (&'a str, &'a Scene, SensorKind, Vec<(f64, f64)>);
    let kinds: Vec<Case> = vec![
        (
            "ortho open (no-data)",
            &open,
            SensorKind::Orthographic {
                resolution_m: 0.5,
                footprint: Some([[-1.0, 5.0], [0.0, 4.0]]),
                z_ref: None,
            },
            vec![(30.0, 90.0)],
        ),
        (
            "perspective",
            &cloud,
            perspective(
                [-1.0, -1.0, 6.0],
                [1.0, 1.0, -1.0],
                [0.0, 0.0, 1.0],
                60.0,
                12,
                9,
            ),
            vec![(0.0, 0.0)],
        ),
        (
            "fisheye",
            &cloud,
            SensorKind::Fisheye {
                position: [2.2, 1.9, 0.3],
                looking_up: true,
                fov_deg: 180.0,
                size: 12,
                rings: 3,
            },
            vec![(0.0, 0.0)],
        ),
        (
            "brf",
            &cloud,
            SensorKind::Brf { cells: 6 },
            vec![(0.0, 0.0), (50.0, 40.0)],
        ),
    ];
    for (what, s, kind, views) in kinds {
        let target = StderrTarget {
            brf: Some(1e-9),
            bt_k: None,
            per_pixel: true,
            max_spp: 12,
        };
        let rounds = sensor_spec(
            red_nir(),
            (30.0, 120.0),
            kind.clone(),
            &views,
            2,
            Some(target),
            31,
        );
        let plain = sensor_spec(red_nir(), (30.0, 120.0), kind, &views, 12, None, 31);
        let a = render(s, &rounds, Some(2));
        let b = render(s, &plain, Some(2));
        let c = render(s, &plain, Some(1));
        assert!(a.views.iter().all(|v| v.spp == 12), "{what}");
        assert!(same_bits(&a, &b), "{what}: rounds vs plain");
        assert!(same_bits(&b, &c), "{what}: 2 threads vs 1");
        if what.starts_with("ortho") {
            assert!(
                a.views[0].nodata > 0,
                "the open footprint has no-data pixels"
            );
        }
        if what == "fisheye" {
            let g = a.views[0].gap.as_ref().expect("gap image");
            assert!(
                g.mean.iter().any(|&x| x > 0.0 && x < 1.0),
                "some partial gaps"
            );
        }
    }
}

/// Bad camera inputs are clear errors, not panics.
#[test]
fn bad_camera_inputs_are_errors() {
    let s = plane(Boundary::Periodic);
    let bad = [
        perspective(
            [5.0, 5.0, 10.0],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            180.0,
            8,
            8,
        ),
        perspective(
            [5.0, 5.0, 10.0],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            60.0,
            0,
            8,
        ),
        perspective(
            [5.0, 5.0, -1.0],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            60.0,
            8,
            8,
        ),
        SensorKind::Fisheye {
            position: [5.0, 5.0, 1.0],
            looking_up: true,
            fov_deg: 190.0,
            size: 8,
            rings: 2,
        },
    ];
    for kind in bad {
        let sp = sensor_spec(
            vec![reflective("nir", 0.9)],
            (30.0, 0.0),
            kind.clone(),
            &[(0.0, 0.0)],
            2,
            None,
            1,
        );
        let e = sylva_cpu::CpuRenderer::new(Some(1)).resolve_and_render(&s, &sp, &NoProgress);
        match e {
            Ok(_) => panic!("{kind:?} must be rejected"),
            Err(e) => eprintln!("{e}"),
        }
    }
}

/// The pass makes the sensors' world coordinates local (world = local + `Scene::origin`): a
/// plane scene at a UTM origin sees the same camera, footprint and reference plane as the same
/// scene at 0 with the sensors translated back, and a camera too far from the origin for f32
/// is refused with the sensor's name.
#[test]
fn the_pass_makes_world_sensor_coordinates_local() {
    let origin = [412_000.0, 4_312_000.0, 1500.0];
    let mut utm = plane(Boundary::Periodic);
    utm.origin = origin;
    let local = plane(Boundary::Periodic);
    let shift = |p: [f64; 3]| [p[0] + origin[0], p[1] + origin[1], p[2] + origin[2]];
    let cam = |p| perspective(p, [0.1, 0.2, -1.0], [0.0, 1.0, 0.0], 50.0, 8, 6);
    let at = [3.0, 4.0, 12.5];
    let world_spec = sensor_spec(
        red_nir(),
        (30.0, 0.0),
        cam(shift(at)),
        &[(0.0, 0.0)],
        2,
        None,
        1,
    );
    let local_spec = sensor_spec(red_nir(), (30.0, 0.0), cam(at), &[(0.0, 0.0)], 2, None, 1);
    let a = Pass::new(&utm, &world_spec).unwrap();
    let b = Pass::new(&local, &local_spec).unwrap();
    let (PassCamera::Pinhole(ca), PassCamera::Pinhole(cb)) =
        (&a.views[0].camera, &b.views[0].camera)
    else {
        panic!("pinhole cameras");
    };
    assert_eq!(ca.position, Vec3::new(3.0, 4.0, 12.5));
    assert_eq!(ca, cb);
    // An orthographic footprint and z_ref in world coordinates become the local grid.
    let ortho = |fp: [[f64; 2]; 2], z: f64| SensorKind::Orthographic {
        resolution_m: 0.5,
        footprint: Some(fp),
        z_ref: Some(z),
    };
    let fp = [
        [origin[0] + 2.0, origin[0] + 6.0],
        [origin[1] + 1.0, origin[1] + 9.0],
    ];
    let sp = sensor_spec(
        red_nir(),
        (30.0, 0.0),
        ortho(fp, origin[2] + 0.25),
        &[(0.0, 0.0)],
        2,
        None,
        1,
    );
    let g = Pass::new(&utm, &sp).unwrap().views[0].grid;
    assert_eq!((g.x, g.y, g.z_ref), ([2.0, 6.0], [1.0, 9.0], 0.25));
    assert_eq!((g.width, g.height), (8, 16));
    // Rendered, the two scenes give the same pixels bit for bit.
    let mut r = sylva_cpu::CpuRenderer::new(Some(2));
    assert!(same_bits(
        &r.resolve_and_render(&utm, &world_spec, &NoProgress)
            .unwrap(),
        &r.resolve_and_render(&local, &local_spec, &NoProgress)
            .unwrap()
    ));
    // A camera 10⁷ m above the origin cannot be held in f32: refused, naming the sensor.
    let far = sensor_spec(
        red_nir(),
        (30.0, 0.0),
        cam(shift([3.0, 4.0, 1e7])),
        &[(0.0, 0.0)],
        2,
        None,
        1,
    );
    let e = Pass::new(&utm, &far).unwrap_err().to_string();
    assert!(e.contains("sensor `cam`: the camera position"), "{e}");
    assert!(
        e.contains("lies 10000000 m from the scene's local origin"),
        "{e}"
    );
}
