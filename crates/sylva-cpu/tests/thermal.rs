//! Thermal bands: emission with sunlit and shaded temperatures, reflected sky, Kirchhoff.

mod common;

use common::*;
use glam::Vec3;
use sylva_optics::rng::Rng;
use sylva_optics::thermal::band_radiance;
use sylva_scene::{Boundary, Mesh};

const TIR: [f64; 2] = [8.0, 14.0];

/// A flat ground of emissivity ε (ρ = 1 − ε) at T under a sky at T_sky has radiance
/// ε L(T) + (1 − ε) L(T_sky) in every direction. The ground is always sunlit here, so its sunlit
/// temperature is the one that counts. Each sample is deterministic: tolerance 3 SE plus f32
/// rounding (2e-6 relative).
#[test]
fn flat_ground_emits_and_reflects_the_sky() {
    let (t_sunlit, t_shaded, t_sky) = (305.0, 290.0, 250.0);
    let views = [(0.0, 0.0), (50.0, 30.0), (75.0, 200.0)];
    for eps in [1.0f32, 0.96, 0.7, 0.2] {
        for boundary in [Boundary::Periodic, Boundary::Open] {
            let mut s = scene([0.0, 5.0], [0.0, 5.0], boundary);
            let g = s.add_material(material(
                "ground",
                &[("tir", 1.0 - eps, 0.0)],
                Some((t_sunlit, t_shaded)),
            ));
            s.add_flat_ground(0.0, g);
            let sp = spec(
                vec![thermal("tir", TIR, t_sky)],
                (30.0, 0.0),
                &views,
                0.5,
                None,
                4,
                7,
            );
            let r = render(&s, &sp, None);
            let e = eps as f64;
            let want = e * band_radiance(TIR, t_sunlit) + (1.0 - e) * band_radiance(TIR, t_sky);
            for (img, view) in r.views.iter().zip(&views) {
                let (m, se) = img.bands[0].image_mean();
                let what = format!("eps {eps} {boundary:?} view {view:?}");
                assert_close(&what, m, se, want, 3.0, 2e-6 * want);
            }
        }
    }
}

/// Isothermal enclosure: ground, a layer of leaves and the sky all at T, with any emissivities,
/// give radiance L(T) (Kirchhoff: what is not emitted is reflected or transmitted from an
/// environment at the same T). Two thermal bands with different optics share each path, so the
/// lobe weights are not 1 − ε per band and only the expectation is exact; roulette too.
/// Tolerance 3 SE.
#[test]
fn isothermal_enclosure_gives_the_planck_radiance() {
    let t = 300.0;
    let bands = [[8.0, 10.0], [10.0, 13.0]];
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
    let ground = s.add_material(material(
        "ground",
        &[("t1", 0.3, 0.0), ("t2", 0.05, 0.0)],
        Some((t, t)),
    ));
    let leaf = s.add_material(material(
        "leaf",
        &[("t1", 0.25, 0.2), ("t2", 0.02, 0.01)],
        Some((t, t)),
    ));
    s.add_flat_ground(0.0, ground);
    let mut rng = Rng::new(3, 0, 0, 0);
    add_static(
        &mut s,
        leaf_box(
            &mut rng,
            2000,
            Vec3::new(0.0, 0.0, 0.2),
            Vec3::new(4.0, 4.0, 1.2),
            0.08,
            leaf,
        ),
    );
    let sp = spec(
        vec![thermal("t1", bands[0], t), thermal("t2", bands[1], t)],
        (40.0, 90.0),
        &[(0.0, 0.0), (55.0, 270.0)],
        0.25,
        None,
        8,
        9,
    );
    let r = render(&s, &sp, None);
    for (b, range) in bands.iter().enumerate() {
        let want = band_radiance(*range, t);
        for v in 0..2 {
            let (m, se) = r.views[v].bands[b].image_mean();
            assert!(
                se > 0.0,
                "band {b}: the paths are random, the SE cannot be 0"
            );
            assert_close(&format!("band {b} view {v}"), m, se, want, 3.0, 0.0);
        }
    }
}

/// Sunlit and shaded temperatures follow the shadow ray: over a periodic 4 m tile, a black
/// plate at 1 m covers x ∈ [0, 2]; the sun at 45° from the east shades the ground for
/// x ∈ [3, 4] ∪ [0, 1]. At nadir the image shows the sunlit plate top (x < 2), sunlit ground
/// (2 to 3) and shaded ground (3 to 4): radiance ½ L(T_plate) + ¼ L(T_sunlit) + ¼ L(T_shaded)
/// exactly (everything is black, so each sample is deterministic); tolerance f32 rounding.
#[test]
fn sunlit_and_shaded_temperatures_follow_the_shadow_ray() {
    let mut s = scene([0.0, 4.0], [0.0, 4.0], Boundary::Periodic);
    let ground = s.add_material(material(
        "ground",
        &[("tir", 0.0, 0.0)],
        Some((320.0, 300.0)),
    ));
    let plate = s.add_material(material(
        "plate",
        &[("tir", 0.0, 0.0)],
        Some((310.0, 280.0)),
    ));
    s.add_flat_ground(0.0, ground);
    add_static(
        &mut s,
        Mesh {
            name: "plate".into(),
            positions: vec![
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(2.0, 0.0, 1.0),
                Vec3::new(2.0, 4.0, 1.0),
                Vec3::new(0.0, 4.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![plate, plate],
        },
    );
    let sp = spec(
        vec![thermal("tir", TIR, 200.0)],
        (45.0, 90.0),
        &[(0.0, 0.0)],
        0.25,
        None,
        4,
        1,
    );
    let r = render(&s, &sp, None);
    let l = |k| band_radiance(TIR, k);
    let want = 0.5 * l(310.0) + 0.25 * l(320.0) + 0.25 * l(300.0);
    let (m, _) = r.views[0].bands[0].image_mean();
    assert!((m - want).abs() < 1e-5 * want, "{m} vs {want}");
    // Column by column: plate, sunlit ground, shaded ground.
    let img = &r.views[0].bands[0].mean;
    for col in 0..16 {
        let want = if col < 8 {
            l(310.0)
        } else if col < 12 {
            l(320.0)
        } else {
            l(300.0)
        };
        let got = img[5 * 16 + col] as f64;
        assert!(
            (got - want).abs() < 1e-5 * want,
            "column {col}: {got} vs {want}"
        );
    }
}
