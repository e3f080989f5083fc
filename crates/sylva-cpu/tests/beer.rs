//! Beer's law: a homogeneous layer of small black leaves with spherical normals over a white
//! soil, sun only, so the BRF is the bidirectional gap probability.
//!
//! Scene: a 2 m × 2 m periodic tile; square leaves of side s = 0.0125 m with centres uniform in a
//! layer 1 m deep (0.2 to 1.2 m), so the leaf size relative to the layer depth is q = 0.0125; the
//! soil has ρ = 1, the leaves ρ = τ = 0, the sun gives all the irradiance (f = 1). The soil is
//! then seen with radiance 1/π exactly where it is seen and lit, so BRF = P_gap(view, sun).
//!
//! Tolerance, and why:
//! - Monte Carlo: 3 standard errors of the image mean (4,096 samples per image).
//! - The scene is one random realisation: its own gap fraction differs from the ensemble value
//!   with variance ≈ P² (e^m − 1) · 2s²/(3A) (Boolean model with projected leaf areas of mean
//!   square s⁴/3, m = −ln P), about a third of the Monte Carlo standard error here; it is added
//!   to the Monte Carlo variance.
//! - With the sun at zenith and the view at nadir the sun ray and the view ray coincide (the
//!   hotspot): the soil seen is the soil lit, P = exp(−G·LAI) with G = 1/2, exactly.
//! - Elsewhere the leaves' finite size keeps a residual hotspot correlation between the two
//!   paths, which raises P above the no-hotspot value of the turbid-medium table. The check is
//!   made far from the hotspot (sun 20°, view 40° on the opposite side, relative azimuth 180°)
//!   and allows, on top of 3 SE, the table's own hotspot excess scaled to this q:
//!   δ = (P_hotspot(q = 0.05) − P_no_hotspot) · q / 0.05 (0.0011 at LAI 1, 0.0003 at LAI 3).

mod common;

use common::*;
use glam::Vec3;
use sylva_optics::rng::Rng;
use sylva_scene::Boundary;

const SIDE: f32 = 0.0125;
const TILE: f64 = 2.0;
const DEPTH: f32 = 1.0;

/// The row of the turbid-medium table for (sza, vza, rel_az, LAI): (P no hotspot, P hotspot
/// q = 0.05).
fn table_row(sza: f64, vza: f64, rel_az: f64, lai: f64) -> (f64, f64) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/analytic/single_scatter_turbid_spherical_blacksoil.csv"
    );
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e} (tests/data of the repository)"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{path}: no column {name}"))
    };
    let (c_sza, c_vza, c_raz, c_lai) = (
        col("sza_deg"),
        col("vza_deg"),
        col("rel_azimuth_deg"),
        col("LAI"),
    );
    let (c_p, c_hs) = (
        col("Pgap_bidir_no_hotspot"),
        col("Pgap_bidir_hotspot_q0.05"),
    );
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let num = |c: usize| f[c].parse::<f64>().expect("number");
        if num(c_sza) == sza && num(c_vza) == vza && num(c_raz) == rel_az && num(c_lai) == lai {
            return (num(c_p), num(c_hs));
        }
    }
    panic!("{path}: no row for sza {sza} vza {vza} rel_az {rel_az} LAI {lai}");
}

fn layer_scene(lai: f64, seed: u32) -> sylva_scene::Scene {
    let mut s = scene([0.0, TILE], [0.0, TILE], Boundary::Periodic);
    let soil = s.add_material(material("soil", &[("nir", 1.0, 0.0)], None));
    let black = s.add_material(material("black", &[("nir", 0.0, 0.0)], None));
    s.add_flat_ground(0.0, soil);
    let count = (lai * TILE * TILE / (SIDE as f64 * SIDE as f64)).round() as usize;
    let mut rng = Rng::new(seed, 0, 0, 0);
    let leaves = leaf_box(
        &mut rng,
        count,
        Vec3::new(0.0, 0.0, 0.2),
        Vec3::new(TILE as f32, TILE as f32, 0.2 + DEPTH),
        SIDE,
        black,
    );
    add_static(&mut s, leaves);
    s
}

/// Variance of one realisation's gap fraction about the ensemble value (see the file's doc).
fn realisation_var(p: f64) -> f64 {
    let m = -p.ln();
    let s = SIDE as f64;
    p * p * m.exp_m1() * 2.0 * s * s / (3.0 * TILE * TILE)
}

#[test]
fn black_leaf_layer_follows_beers_law() {
    for lai in [1.0f64, 3.0] {
        let s = layer_scene(lai, 17 + lai as u32);
        // Hotspot: sun at zenith, nadir view.
        let sp = spec(
            vec![reflective("nir", 1.0)],
            (0.0, 0.0),
            &[(0.0, 0.0)],
            TILE / 32.0,
            None,
            4,
            3,
        );
        let r = render(&s, &sp, None);
        let (got, se) = brf(&r, 0, 0);
        let want = (-0.5 * lai).exp();
        let se = (se * se + realisation_var(want)).sqrt();
        assert_close(&format!("hotspot LAI {lai}"), got, se, want, 3.0, 0.0);

        // Far from the hotspot: sun 20° at azimuth 30°, view 40° at azimuth 210°.
        let (p, p_hs) = table_row(20.0, 40.0, 180.0, lai);
        let mu = |deg: f64| deg.to_radians().cos();
        let closed = (-0.5 * lai * (1.0 / mu(20.0) + 1.0 / mu(40.0))).exp();
        assert!(
            (p - closed).abs() < 1e-5,
            "table {p} vs closed form {closed}"
        );
        let sp = spec(
            vec![reflective("nir", 1.0)],
            (20.0, 30.0),
            &[(40.0, 210.0)],
            TILE / 32.0,
            None,
            4,
            3,
        );
        let r = render(&s, &sp, None);
        let (got, se) = brf(&r, 0, 0);
        let se = (se * se + realisation_var(p)).sqrt();
        let q = SIDE as f64 / DEPTH as f64;
        let delta = (p_hs - p) * q / 0.05;
        assert_close(
            &format!("sun 20 view 40 opposite LAI {lai}"),
            got,
            se,
            p,
            3.0,
            delta,
        );
    }
}
