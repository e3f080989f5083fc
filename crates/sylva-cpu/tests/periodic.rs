//! The periodic boundary against an open 3 × 3 copy, determinism across threads and runs, and
//! no-data accounting.

mod common;

use common::*;
use glam::{Affine3A, Quat, Vec3};
use sylva_optics::rng::Rng;
use sylva_scene::{Boundary, Instance, Mesh, Scene};

const W: f64 = 8.0;

/// Clump centres (x, y, z) in the tile [0, 8]²; several cross the tile's edges or corner.
const CLUMPS: [(f32, f32, f32); 6] = [
    (0.2, 4.0, 1.0),
    (7.8, 7.7, 1.1),
    (4.0, 0.3, 0.9),
    (3.0, 5.0, 1.2),
    (6.0, 2.5, 0.8),
    (1.5, 1.5, 1.0),
];

fn clump_mesh(leaf: u32) -> Mesh {
    let mut rng = Rng::new(99, 0, 0, 0);
    leaf_ball(&mut rng, 400, 0.6, 0.1, leaf)
}

/// The clump scene over [x0, x0 + n·W]² with the clumps repeated `n` × `n` times from x0.
fn clump_scene(boundary: Boundary, copies: i32) -> Scene {
    let lo = -W * ((copies - 1) / 2) as f64;
    let hi = lo + W * copies as f64;
    let mut s = scene([lo, hi], [lo, hi], boundary);
    let soil = s.add_material(material(
        "soil",
        &[("red", 0.12, 0.0), ("nir", 0.25, 0.0)],
        None,
    ));
    let leaf = s.add_material(material(
        "leaf",
        &[("red", 0.08, 0.04), ("nir", 0.45, 0.42)],
        None,
    ));
    s.add_flat_ground(0.0, soil);
    let mesh = s.add_mesh(clump_mesh(leaf));
    let half = (copies - 1) / 2;
    for i in -half..=half {
        for j in -half..=half {
            for (k, &(x, y, z)) in CLUMPS.iter().enumerate() {
                let shift = Vec3::new(i as f32 * W as f32, j as f32 * W as f32, 0.0);
                s.instances.push(Instance {
                    mesh,
                    transform: Affine3A::from_rotation_translation(
                        Quat::from_rotation_z(k as f32 * 1.1),
                        Vec3::new(x, y, z) + shift,
                    ),
                });
            }
        }
    }
    s
}

/// The periodic tile and the central tile of an open 3 × 3 copy of it have the same image-mean
/// BRF, within 3 combined standard errors, in both bands and for a nadir and an oblique view.
/// Clumps cross the tile's edges, so without ghost instances or with a wrong wrap the periodic
/// image would lose or misplace their edge parts. (The open copy lacks what lies beyond its
/// outer ring, one full tile away; paths from the central tile reach it only below about 1.8 m
/// over more than 8 m, a bias far under the standard error.)
#[test]
fn periodic_tile_matches_the_centre_of_an_open_three_by_three_copy() {
    let periodic = clump_scene(Boundary::Periodic, 1);
    let open = clump_scene(Boundary::Open, 3);
    assert!(periodic.traced_instances().len() > periodic.instances.len());
    let views = [(0.0, 0.0), (45.0, 200.0)];
    let mk = |seed| {
        spec(
            vec![reflective("red", 0.876), reflective("nir", 0.923)],
            (40.0, 60.0),
            &views,
            0.25,
            Some([[0.0, W], [0.0, W]]),
            16,
            seed,
        )
    };
    let rp = render(&periodic, &mk(1), None);
    let ro = render(&open, &mk(2), None);
    for v in 0..views.len() {
        assert_eq!((rp.views[v].nodata, ro.views[v].nodata), (0, 0));
        assert_eq!(rp.views[v].width, 32);
        for b in 0..2 {
            let (p, sp) = brf(&rp, v, b);
            let (o, so) = brf(&ro, v, b);
            let se = (sp * sp + so * so).sqrt();
            assert_close(&format!("view {v} band {b}"), p, se, o, 3.0, 0.0);
        }
    }
}

fn bits(r: &sylva_render::Render) -> Vec<Vec<u32>> {
    r.views
        .iter()
        .flat_map(|v| v.bands.iter())
        .map(|b| {
            b.mean
                .iter()
                .chain(&b.stderr)
                .map(|x| x.to_bits())
                .collect()
        })
        .collect()
}

/// Identical images, bit for bit, for 1 and 2 threads and for two runs; the ray count too.
#[test]
fn images_are_bit_identical_across_threads_and_runs() {
    let s = clump_scene(Boundary::Periodic, 1);
    let sp = spec(
        vec![reflective("red", 0.876), reflective("nir", 0.923)],
        (30.0, 100.0),
        &[(0.0, 0.0), (30.0, 10.0)],
        0.5,
        None,
        6,
        42,
    );
    let one = render(&s, &sp, Some(1));
    let two = render(&s, &sp, Some(2));
    let again = render(&s, &sp, Some(2));
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(bits(&two), bits(&again));
    assert_eq!(one.rays, two.rays);
    // A different seed changes the noise: the comparison above is not vacuous.
    let mut other = sp.clone();
    other.seed = 43;
    assert_ne!(bits(&render(&s, &other, Some(2))), bits(&one));
    assert_eq!(one.backend, "cpu");
    assert!(one.timings.iter().any(|t| t.stage == "bvh_build"));
    assert!(one.timings.iter().any(|t| t.stage == "trace"));
}

/// Pixels whose primary rays miss everything are NaN and counted: an open tile whose ground
/// covers only its western half, seen at nadir.
#[test]
fn pixels_without_ground_are_nodata() {
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Open);
    let soil = s.add_material(material("soil", &[("red", 0.3, 0.0)], None));
    s.add_flat_ground(0.0, soil);
    let g = s.ground_mesh.expect("ground") as usize;
    for p in &mut s.meshes[g].positions {
        p.x = p.x.min(2.0);
    }
    let sp = spec(
        vec![reflective("red", 0.5)],
        (20.0, 0.0),
        &[(0.0, 0.0)],
        0.5,
        None,
        4,
        1,
    );
    let r = render(&s, &sp, Some(2));
    let img = &r.views[0];
    assert_eq!(img.nodata, 32);
    for row in 0..8 {
        for col in 0..8 {
            let m = img.bands[0].mean[row * 8 + col];
            assert_eq!(m.is_nan(), col >= 4, "pixel {col},{row}: {m}");
        }
    }
    let (b, _) = brf(&r, 0, 0);
    assert!((b - 0.3).abs() < 1e-5, "{b}");
}

/// Bad specs are errors, not panics.
#[test]
fn zero_spp_is_an_error() {
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
    let soil = s.add_material(material("soil", &[("red", 0.3, 0.0)], None));
    s.add_flat_ground(0.0, soil);
    let sp = spec(
        vec![reflective("red", 0.5)],
        (20.0, 0.0),
        &[(0.0, 0.0)],
        0.5,
        None,
        0,
        1,
    );
    use sylva_render::Renderer;
    let err = sylva_cpu::CpuRenderer::new(Some(1))
        .resolve_and_render(&s, &sp, &sylva_render::NoProgress)
        .unwrap_err();
    assert!(err.to_string().contains("spp"), "{err}");
}

/// Progress: one stage per view, named after the sensor and view label, whose advances add up
/// to width × height × spp.
#[test]
fn progress_counts_every_sample() {
    use std::sync::Mutex;
    #[derive(Default)]
    struct Log(Mutex<Vec<(String, u64, u64, bool)>>);
    impl sylva_render::Progress for Log {
        fn start(&self, what: &str, total: u64) {
            self.0
                .lock()
                .expect("lock")
                .push((what.to_string(), total, 0, false));
        }
        fn advance(&self, n: u64) {
            self.0.lock().expect("lock").last_mut().expect("started").2 += n;
        }
        fn finish(&self) {
            self.0.lock().expect("lock").last_mut().expect("started").3 = true;
        }
    }
    let s = clump_scene(Boundary::Periodic, 1);
    let sp = spec(
        vec![reflective("red", 0.5)],
        (30.0, 100.0),
        &[(0.0, 0.0), (30.0, 10.0)],
        0.5,
        None,
        3,
        1,
    );
    let log = Log::default();
    use sylva_render::Renderer;
    sylva_cpu::CpuRenderer::new(Some(2))
        .resolve_and_render(&s, &sp, &log)
        .expect("render");
    let stages = log.0.into_inner().expect("lock");
    assert_eq!(
        stages,
        vec![
            ("render cam_v0".to_string(), 16 * 16 * 3, 16 * 16 * 3, true),
            ("render cam_v1".to_string(), 16 * 16 * 3, 16 * 16 * 3, true),
        ]
    );
}
