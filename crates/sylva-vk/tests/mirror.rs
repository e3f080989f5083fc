//! The GLSL mirror (`shaders/include/optics.glsl`) against `sylva_optics`: the same inputs give
//! the same random streams bit for bit and the same geometry to 1e-6.

mod common;

use glam::Vec3;
use sylva_optics::boundary::{Exit, Prism};
use sylva_optics::estimator::roulette;
use sylva_optics::rng::{pcg_hash, seed_key, Rng};
use sylva_optics::sensor::{ortho_start, OrthoGrid};
use sylva_optics::surface::{
    choose_lobe, facing_normal, offset_origin, reflect_probability, sample_cosine, sun_bsdf, Lobe,
    Optics,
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
        out.push(Case {
            keys: [seed_key(i as u64 * 7919), i >> 2, i * 31, i % 5],
            u,
            n,
            p,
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
    }
    w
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
    }
}
