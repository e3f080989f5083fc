//! The GLSL mirror (`shaders/include/optics.glsl`) against `sylva_optics`: the same inputs give
//! the same random streams bit for bit and the same geometry to 1e-6 (camera rays, whose
//! trigonometry and normalisation the device may round differently, to 1e-5 relative; points
//! along them to 1e-5 of max(1, |coordinate|)).

mod common;

use glam::Vec3;
use sylva_optics::boundary::{Exit, Prism};
use sylva_optics::estimator::roulette;
use sylva_optics::rng::{pcg_hash, seed_key, Rng};
use sylva_optics::sensor::{camera_start, ortho_start, Fisheye, OrthoGrid, Pinhole};
use sylva_optics::surface::{
    choose_lobe, facing_normal, offset_origin, refine_back, reflect_probability, sample_cosine,
    sun_bsdf, Lobe, Optics,
};
use sylva_optics::{frame, MAX_BANDS};
use sylva_vk::mirror::{evaluate_optics_mirror, CASE_WORDS, RESULT_WORDS};

const PRISM: Prism = Prism {
    x: [-5.0, 15.0],
    y: [2.0, 12.0],
    z: [-1.0, 10.0],
};
const GRID: OrthoGrid = OrthoGrid {
    x: [-5.0, 15.0],
    y: [2.0, 12.0],
    width: 20,
    height: 10,
    z_ref: 0.0,
};

struct Case {
    keys: [u32; 4],
    u: [f32; 4],
    n: Vec3,
    p: Vec3,
    cam: Pinhole,
    fish: Fisheye,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut src = Rng::new(12345, 0, 0, 0);
    for i in 0..512u32 {
        let mut u = [0.0f32; 4];
        for v in &mut u {
            *v = src.next_f32();
        }
        u[2] *= 0.9; // keeps sample_cosine(+z, u3, u4) well above the horizon
        let n = sample_cosine(
            Vec3::new(
                src.next_f32() - 0.5,
                src.next_f32() - 0.5,
                src.next_f32() - 0.5,
            )
            .normalize_or(Vec3::Z),
            src.next_f32(),
            src.next_f32(),
        );
        // Axis-aligned and signed-zero normals exercise basis() and the prism's parallel faces.
        let n = match i % 16 {
            0 => Vec3::Z,
            1 => -Vec3::Z,
            2 => Vec3::new(0.0, 0.0, -0.0).max(Vec3::X),
            3 => Vec3::new(0.6, -0.8, -0.0),
            _ => n,
        };
        let p = Vec3::new(
            -30.0 + 60.0 * src.next_f32(),
            -30.0 + 60.0 * src.next_f32(),
            -0.9 + 10.8 * src.next_f32(),
        );
        // Cameras above, inside and (open boundary) beside the prism, looking down or up.
        let position = Vec3::new(p.x, p.y, p.z + 15.0 * u[3] - 2.0);
        let axis = if i % 3 == 0 { Vec3::Z } else { -Vec3::Z };
        let look = sample_cosine(axis, u[2], u[3]);
        let fov = 30.0 + (i % 5) as f32 * 30.0;
        let cam = Pinhole::new(position, look, Vec3::Y, fov, 40, 20).expect("valid camera");
        let fish = Fisheye {
            position,
            looking_up: i % 2 == 0,
            half_fov: (0.3 + 0.7 * u[1]) * std::f32::consts::FRAC_PI_2,
            size: 24,
        };
        out.push(Case {
            keys: [seed_key(i as u64 * 7919), i >> 2, i * 31, i % 5],
            u,
            n,
            p,
            cam,
            fish,
        });
    }
    out
}

fn encode(c: &Case) -> [u32; CASE_WORDS] {
    let mut w = [0u32; CASE_WORDS];
    w[..4].copy_from_slice(&c.keys);
    for k in 0..4 {
        w[4 + k] = c.u[k].to_bits();
    }
    for k in 0..3 {
        w[8 + k] = c.n[k].to_bits();
        w[11 + k] = c.p[k].to_bits();
        w[16 + k] = c.cam.position[k].to_bits();
        w[19 + k] = c.cam.forward[k].to_bits();
        w[22 + k] = c.cam.right[k].to_bits();
        w[25 + k] = c.cam.up[k].to_bits();
    }
    w[28] = c.cam.tan_half_x.to_bits();
    w[29] = c.cam.tan_half_y.to_bits();
    w[30] = c.fish.half_fov.to_bits();
    w[31] = c.fish.looking_up as u32;
    w
}

/// The mirrored camera functions of case `i` (words 56–89, see `sylva_vk::mirror`).
fn check_cameras(i: usize, c: &Case, out: &[u32; RESULT_WORDS]) {
    let f = |k: usize| f32::from_bits(out[k]);
    let [u1, u2, _, _] = c.u;
    let pixel = c.keys[2];
    let tol = 1e-5f32;
    let dp = c.cam.ray_dir(pixel % 40, (pixel / 40) % 20, u1, u2);
    close3("pinhole ray_dir", i, out, 56, dp, tol);
    let (fc, fr) = (pixel % 24, (pixel / 7) % 24);
    // Points within rounding of the image circle may fall either side of it.
    let n = c.fish.size as f32;
    let (ex, ey) = (
        2.0 * (fc as f32 + u1) / n - 1.0,
        1.0 - 2.0 * (fr as f32 + u2) / n,
    );
    let near_edge = ((ex * ex + ey * ey).sqrt() - 1.0).abs() < 1e-5;
    let df = c.fish.ray_dir(fc, fr, u1, u2);
    if !near_edge {
        assert_eq!(out[62], df.is_some() as u32, "case {i} fisheye ray_dir ok");
        if let Some(df) = df {
            close3("fisheye ray_dir", i, out, 59, df, tol);
        }
    }
    let a = c.fish.pixel_axis_angle(fc, fr);
    assert_eq!(out[64], a.is_some() as u32, "case {i} pixel_axis_angle ok");
    if let Some(a) = a {
        close("pixel_axis_angle", i, f(63), a, tol);
    }
    let starts = |d: Vec3, at: usize| {
        for (periodic, base) in [(true, at), (false, at + 4)] {
            let got = camera_start(c.cam.position, d, &PRISM, periodic);
            assert_eq!(
                out[base + 3],
                got.is_some() as u32,
                "case {i} camera_start periodic {periodic} from {} along {d}: {got:?}",
                c.cam.position
            );
            if let Some(q) = got {
                // The start is position + d·t (then wrapped): its rounding scales with the
                // operands, |position| and t, not with the result. Devices that fuse or
                // approximate the division (NVIDIA) differ from the host by ~|position|·ε.
                let scale = c.cam.position.abs().max_element().max(1.0);
                close3("camera_start", i, out, base, q, tol * scale);
            }
        }
    };
    starts(dp, 65);
    if let (Some(df), false) = (df, near_edge) {
        starts(df, 73);
    }
}

fn close(what: &str, i: usize, gpu: f32, cpu: f32, tol: f32) {
    let scale = 1.0f32.max(cpu.abs());
    assert!(
        (gpu - cpu).abs() <= tol * scale,
        "case {i} {what}: glsl {gpu} rust {cpu}"
    );
}

fn close3(what: &str, i: usize, out: &[u32], at: usize, cpu: Vec3, tol: f32) {
    for k in 0..3 {
        close(what, i, f32::from_bits(out[at + k]), cpu[k], tol);
    }
}

#[test]
fn glsl_mirror_matches_sylva_optics() {
    let cases = cases();
    let input: Vec<[u32; CASE_WORDS]> = cases.iter().map(encode).collect();
    let Some(results) = common::device_or_skip(|s| evaluate_optics_mirror(s, &input)) else {
        return;
    };
    assert_eq!(results.len(), cases.len());
    let f = |out: &[u32; RESULT_WORDS], k: usize| f32::from_bits(out[k]);
    let tol = 1e-6f32;
    for (i, (c, out)) in cases.iter().zip(&results).enumerate() {
        let [key, stream, pixel, sample] = c.keys;
        let [u1, u2, u3, u4] = c.u;
        // Random streams: bit for bit.
        let mut rng = Rng::new(key, stream, pixel, sample);
        for (k, &word) in out[..4].iter().enumerate() {
            assert_eq!(word, rng.next_u32(), "case {i} next_u32 {k}");
        }
        assert_eq!(f(out, 4), rng.next_f32(), "case {i} next_f32");
        assert_eq!(f(out, 5), rng.next_f32(), "case {i} next_f32");
        let seed = ((stream as u64) << 32) | key as u64;
        assert_eq!(out[54], seed_key(seed), "case {i} seed_key");
        assert_eq!(pcg_hash(0), 129_708_002);

        close3("sample_cosine", i, out, 6, sample_cosine(c.n, u1, u2), tol);
        let (t, b) = frame::basis(c.n);
        close3("basis t", i, out, 9, t, tol);
        close3("basis b", i, out, 12, b, tol);
        close3("offset_origin", i, out, 15, offset_origin(c.p, c.n), tol);
        close3(
            "facing_normal",
            i,
            out,
            18,
            facing_normal(c.n, c.p.normalize()),
            0.0,
        );

        let mut optics = [Optics::default(); MAX_BANDS];
        optics[0] = Optics {
            reflectance: u3 * 0.5,
            transmittance: u4 * 0.4,
        };
        optics[1] = Optics {
            reflectance: u4 * 0.5,
            transmittance: u3 * 0.3,
        };
        let mut beta = [1.0f32; MAX_BANDS];
        let lobe = match choose_lobe(&optics, 2, u1, &mut beta) {
            None => 0,
            Some(Lobe::Reflect) => 1,
            Some(Lobe::Transmit) => 2,
        };
        assert_eq!(out[21], lobe, "case {i} choose_lobe");
        close("choose_lobe beta0", i, f(out, 22), beta[0], tol);
        close("choose_lobe beta1", i, f(out, 23), beta[1], tol);
        close(
            "reflect_probability",
            i,
            f(out, 24),
            reflect_probability(&optics, 2),
            tol,
        );
        let mut beta = [1.0f32; MAX_BANDS];
        beta[0] = u3;
        beta[1] = u4;
        let survived = roulette(&mut beta, 2, u2);
        assert_eq!(out[25], survived as u32, "case {i} roulette");
        close("roulette beta0", i, f(out, 26), beta[0], tol);
        close("roulette beta1", i, f(out, 27), beta[1], tol);
        let (fb, ac) = sun_bsdf(&optics, 2, c.n.z);
        close("sun_bsdf f0", i, f(out, 28), fb[0], tol);
        close("sun_bsdf f1", i, f(out, 29), fb[1], tol);
        close("sun_bsdf |c|", i, f(out, 30), ac, tol);

        let w = PRISM.wrap_point(c.p);
        close3("wrap_point", i, out, 31, w, tol);
        let (kind, t, axis) = match PRISM.exit(w, c.n) {
            Exit::Top(t) => (0, t, 2),
            Exit::Bottom(t) => (1, t, 2),
            Exit::Side { t, axis } => (2, t, axis as u32),
        };
        assert_eq!(out[34], kind, "case {i} exit kind");
        close("exit t", i, f(out, 35), t, 1e-5);
        assert_eq!(out[36], axis, "case {i} exit axis");
        if kind == 2 {
            let q = PRISM.wrap_through(w + c.n * t, c.n, axis as usize);
            close3("wrap_through", i, out, 37, q, 1e-5);
        }
        let cp = GRID.cell_point(pixel % 20, (pixel / 20) % 10, u1, u2);
        close3("cell_point", i, out, 48, cp, tol);
        let v = sample_cosine(Vec3::Z, u3, u4);
        let s = ortho_start(cp, v, &PRISM, true).expect("periodic always starts");
        assert_eq!(out[43], 1);
        close3("ortho_start periodic", i, out, 40, s, 1e-5);
        match ortho_start(cp, v, &PRISM, false) {
            Some(s) => {
                assert_eq!(out[47], 1, "case {i} ortho_start open");
                close3("ortho_start open", i, out, 44, s, 1e-5);
            }
            None => assert_eq!(out[47], 0, "case {i} ortho_start open"),
        }
        close3("dir", i, out, 51, frame::dir(u1 * 1.5, u2 * 6.0), tol);
        check_cameras(i, c, out);
        match refine_back(c.cam.position, 100.0 * u1, c.p) {
            Some(back) => {
                assert_eq!(out[81], 1, "case {i} refine_back");
                close("refine_back", i, f(out, 82), back, 1e-6);
            }
            None => assert_eq!(out[81], 0, "case {i} refine_back"),
        }
    }
    // The cases reach every branch of the camera functions.
    let count = |k: usize| results.iter().filter(|o| o[k] == 1).count();
    for (k, what) in [
        (62, "fisheye rays inside the circle"),
        (64, "fisheye pixels inside the circle"),
        (68, "periodic camera starts"),
        (72, "open camera starts"),
        (81, "refined hits"),
    ] {
        let c = count(k);
        assert!(
            c > 20 && c < cases.len() - 20,
            "{what}: {c} of {}",
            cases.len()
        );
    }
    // View connections through the reflected and the transmitted side.
    let transmitted = cases
        .iter()
        .filter(|c| c.n.dot(sample_cosine(Vec3::Z, c.u[2], c.u[3])) < 0.0)
        .count();
    assert!(
        transmitted > 20 && transmitted < cases.len() - 20,
        "{transmitted}"
    );
}
