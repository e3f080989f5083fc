//! Reflective-band closed forms: a Lambertian ground and a bi-Lambertian sheet over soil.

mod common;

use common::*;
use sylva_scene::Boundary;

/// A flat Lambertian ground of ρ = 0.3 has BRF ρ in every direction for every sun and direct
/// fraction, periodic or open. Every sample of this scene is deterministic (the sun term gives
/// ρf, the one bounce to the sky ρ(1 − f)), so the standard error is 0 and the tolerance is
/// 3 SE plus f32 rounding (1e-5).
#[test]
fn lambertian_ground_brf_is_rho() {
    let views = [(0.0, 0.0), (35.0, 100.0), (65.0, 250.0)];
    for boundary in [Boundary::Periodic, Boundary::Open] {
        let mut s = scene([-5.0, 5.0], [20.0, 30.0], boundary);
        let m = s.add_material(material("soil", &[("red", 0.3, 0.0)], None));
        s.add_flat_ground(0.5, m);
        for sun in [0.0, 30.0, 60.0] {
            for f in [0.0, 0.5, 1.0] {
                let sp = spec(
                    vec![reflective("red", f)],
                    (sun, 45.0),
                    &views,
                    0.625,
                    None,
                    4,
                    11,
                );
                let r = render(&s, &sp, None);
                assert_eq!(r.views.len(), views.len());
                for (v, img) in r.views.iter().enumerate() {
                    assert_eq!((img.width, img.height, img.nodata), (16, 16, 0));
                    let (b, se) = brf(&r, v, 0);
                    let what = format!("{boundary:?} sun {sun} f {f} view {:?}", views[v]);
                    assert_close(&what, b, se, 0.3, 3.0, 1e-5);
                }
            }
        }
    }
}

/// A continuous bi-Lambertian sheet (ρl, τl) above a Lambertian soil ρs, both covering the
/// periodic tile: BRF = ρl + τl² ρs / (1 − ρl ρs) (adding method: transmission plus unlimited
/// multiple scattering between sheet and soil), for every sun, view and direct fraction. Two
/// bands share each path; tolerance 3 SE of the image mean.
#[test]
fn bilambertian_sheet_over_soil_follows_the_adding_method() {
    let leaf = [("red", 0.1f32, 0.05f32), ("nir", 0.45, 0.45)];
    for rho_s in [0.0f32, 0.5, 1.0] {
        let mut s = scene([0.0, 10.0], [0.0, 10.0], Boundary::Periodic);
        let soil = s.add_material(material(
            "soil",
            &[("red", rho_s, 0.0), ("nir", rho_s, 0.0)],
            None,
        ));
        let sheet = s.add_material(material("sheet", &leaf, None));
        s.add_flat_ground(0.0, soil);
        // The sheet: a quad at z = 1 exactly covering the tile.
        let mut quad = s.meshes[s.ground_mesh.expect("ground") as usize].clone();
        quad.name = "sheet".into();
        for p in &mut quad.positions {
            p.z = 1.0;
        }
        quad.materials = vec![sheet; 2];
        add_static(&mut s, quad);
        let views = [(0.0, 0.0), (50.0, 300.0)];
        let sp = spec(
            vec![reflective("red", 0.6), reflective("nir", 0.9)],
            (30.0, 120.0),
            &views,
            0.625,
            None,
            16,
            5,
        );
        let r = render(&s, &sp, None);
        for (b, &(name, rl, tl)) in leaf.iter().enumerate() {
            let (rl, tl, rs) = (rl as f64, tl as f64, rho_s as f64);
            let want = rl + tl * tl * rs / (1.0 - rl * rs);
            for (v, view) in views.iter().enumerate() {
                assert_eq!(r.views[v].nodata, 0);
                let (got, se) = brf(&r, v, b);
                let what = format!("sheet {name} rho_s {rho_s} view {view:?}");
                assert_close(&what, got, se, want, 3.0, 1e-6);
            }
        }
    }
}
