//! The physics tests of the foundation, written once and run on every backend present: the
//! experiments in `scenes/validation/` (the files users run by hand), shrunk to test size.
//! Tolerances are k standard errors of the Monte Carlo estimate (k = 3 unless stated), plus an
//! absolute term only where the closed form itself is approximate, with the reason given.

mod util;

use sylva_render::Renderer;
use sylva_scene::Boundary;
use util::*;

/// spp per backend: lavapipe traces leaf geometry at tens of thousands of rays per second.
fn spp(b: Backend, cpu: u32, vulkan: u32) -> u32 {
    if b == Backend::Cpu {
        cpu
    } else {
        vulkan
    }
}

#[test]
fn lambertian_plane_has_brf_rho_for_every_sun_view_and_direct_fraction() {
    for (b, mut r) in renderers(BOTH) {
        for sza in [0.0, 30.0, 60.0] {
            for boundary in [Boundary::Periodic, Boundary::Open] {
                let mut exp = experiment("validation/lambertian-plane.yaml");
                exp.sun.zenith_deg = sza;
                exp.tile.boundary = boundary;
                shrink(&mut exp, 2.0, 8);
                let render = render(&exp, r.as_mut());
                for (v, view) in render.views.iter().enumerate() {
                    for band in 0..3 {
                        let (m, se) = brf(&render, v, band);
                        // Every sample is exactly ρ here (sun term ρf plus the sky seen after one
                        // bounce, ρ(1 − f)): the deviation is f32 rounding only.
                        let what = format!(
                            "{b:?} sza {sza} {boundary:?} {} {} band {band}",
                            view.sensor, view.view.label
                        );
                        assert_close(&what, m, se, 0.3, 3.0, 2e-5);
                    }
                }
            }
        }
    }
}

#[test]
fn bi_lambertian_sheet_over_soil_follows_the_adding_method() {
    // ρ = ρl + τl² ρs / (1 − ρl ρs), with ρl 0.4, τl 0.3, and ρs 0, 0.5, 1 in the three bands.
    let (rl, tl) = (0.4, 0.3);
    for (b, mut r) in renderers(BOTH) {
        let mut exp = experiment("validation/bi-lambertian-sheet.yaml");
        shrink(&mut exp, 2.0, spp(b, 256, 64));
        let render = render(&exp, r.as_mut());
        for (v, view) in render.views.iter().enumerate() {
            for (band, rs) in [0.0, 0.5, 1.0].into_iter().enumerate() {
                let expected = rl + tl * tl * rs / (1.0 - rl * rs);
                let (m, se) = brf(&render, v, band);
                assert_close(
                    &format!("{b:?} {} ρs {rs}", view.sensor),
                    m,
                    se,
                    expected,
                    3.0,
                    1e-5,
                );
            }
        }
    }
}

#[test]
fn beer_law_at_the_hotspot_for_lai_1_and_3() {
    // Sun at the zenith, nadir view: the soil seen is the soil lit, BRF = P_gap(0) = exp(−G·LAI)
    // with G = 0.5. Besides the Monte Carlo error, one realisation of ~10⁵ leaves of 0.03 m over
    // 100 m² has its own gap fraction, whose spread is ~√(P(1−P)·a/A) ≈ 0.002: allow 0.006.
    for (b, mut r) in renderers(BOTH) {
        for (file, lai) in [
            ("validation/beer-law-lai1.yaml", 1.0f64),
            ("validation/beer-law-lai3.yaml", 3.0),
        ] {
            let mut exp = experiment(file);
            only_sensors(&mut exp, &["nadir"]);
            shrink(&mut exp, spp_res(b), spp(b, 256, 32));
            let render = render(&exp, r.as_mut());
            let (m, se) = brf(&render, 0, 0);
            assert_close(
                &format!("{b:?} LAI {lai}"),
                m,
                se,
                (-0.5 * lai).exp(),
                3.0,
                0.006,
            );
        }
    }
}

fn spp_res(b: Backend) -> f64 {
    if b == Backend::Cpu {
        1.0
    } else {
        2.0
    }
}

#[test]
fn beer_law_away_from_the_hotspot_matches_the_bidirectional_gap_table() {
    // Black leaves over a white soil lit by the sun alone: BRF = bidirectional gap probability.
    // Far from the hotspot it is the no-hotspot value of
    // tests/data/analytic/single_scatter_turbid_spherical_blacksoil.csv. On the
    // anti-solar side at 40–60° the table's own q = 0.05 hotspot term changes it by < 0.005;
    // our leaves (0.03 m in a 1 m layer, q = 0.03) less: allow 3 SE + 0.005.
    let table = std::fs::read_to_string(
        root().join("tests/data/analytic/single_scatter_turbid_spherical_blacksoil.csv"),
    )
    .expect("the validation table is beside the repository");
    let expected = |vza: f64| -> f64 {
        table
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|c| {
                c[0] == "NIR"
                    && c[1] == "20"
                    && c[4] == "1.0"
                    && c[3] == "180"
                    && c[2].parse::<f64>().ok() == Some(vza)
            })
            .map(|c| c[8].parse().expect("a number"))
            .expect("a row for this view")
    };
    for (b, mut r) in renderers(BOTH) {
        let mut exp = experiment("validation/beer-law-sza20.yaml");
        shrink(&mut exp, spp_res(b), spp(b, 128, 24));
        let render = render(&exp, r.as_mut());
        let mut checked = 0;
        for (v, view) in render.views.iter().enumerate() {
            let signed = view.view.signed_zenith_deg.expect("a sweep");
            if (-60.0..=-40.0).contains(&signed) {
                let (m, se) = brf(&render, v, 0);
                assert_close(
                    &format!("{b:?} vz {signed}"),
                    m,
                    se,
                    expected(-signed),
                    3.0,
                    0.005,
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 3, "views −60, −50, −40 are in the sweep");
    }
}

#[test]
fn periodic_tile_equals_the_centre_of_an_open_3x3_copy() {
    for (b, mut r) in renderers(BOTH) {
        let mut periodic = experiment("validation/periodic-tile.yaml");
        let mut open = experiment("validation/open-3x3.yaml");
        shrink(&mut periodic, 1.0, spp(b, 64, 16));
        shrink(&mut open, 1.0, spp(b, 64, 16));
        let p = render(&periodic, r.as_mut());
        let o = render(&open, r.as_mut());
        assert_eq!(p.views.len(), o.views.len());
        for v in 0..p.views.len() {
            for band in 0..2 {
                let (mp, sp) = brf(&p, v, band);
                let (mo, so) = brf(&o, v, band);
                let combined = (sp * sp + so * so).sqrt();
                assert_close(
                    &format!("{b:?} {} band {band}", p.views[v].sensor),
                    mp,
                    combined,
                    mo,
                    3.0,
                    0.0,
                );
            }
        }
    }
}

#[test]
fn thermal_flat_ground_mixes_emission_and_reflected_sky() {
    // BT = L⁻¹(ε L(T) + (1 − ε) L(T_sky)) for ε 0.5, 0.9, 0.98 at T 300 K, sky 250 K.
    use sylva_optics::thermal::band_radiance;
    for (b, mut r) in renderers(BOTH) {
        let mut exp = experiment("validation/thermal-flat-ground.yaml");
        shrink(&mut exp, 2.0, 16);
        let render = render(&exp, r.as_mut());
        for view in &render.views {
            for (band, eps) in [(1usize, 0.5), (2, 0.9), (3, 0.98)] {
                let l = |t: f64| band_radiance([8.0, 14.0], t);
                let expected = eps * l(300.0) + (1.0 - eps) * l(250.0);
                let (m, se) = view.bands[band].image_mean();
                let what = format!("{b:?} {} {} ε {eps}", view.sensor, view.view.label);
                assert_close(&what, m, se, expected, 3.0, 1e-4 * expected);
            }
        }
    }
}

#[test]
fn isothermal_enclosure_is_at_its_temperature_whatever_the_emissivities() {
    // Ground, a dense canopy and the sky all at 300 K: radiance L(300 K) in every band (Kirchhoff).
    use sylva_optics::thermal::band_radiance;
    for (b, mut r) in renderers(BOTH) {
        let mut exp = experiment("validation/isothermal-enclosure.yaml");
        shrink(&mut exp, 2.0, spp(b, 32, 8));
        let render = render(&exp, r.as_mut());
        for view in &render.views {
            for (band, range) in [(0usize, [8.0, 14.0]), (1, [3.5, 4.1])] {
                let expected = band_radiance(range, 300.0);
                let (m, se) = view.bands[band].image_mean();
                // Each path's radiance is exactly L(T) up to Russian roulette's reweighting.
                assert_close(
                    &format!("{b:?} {} band {band}", view.sensor),
                    m,
                    se,
                    expected,
                    3.0,
                    1e-5 * expected,
                );
            }
        }
    }
}

#[test]
#[ignore = "slow: RAMI HET01, 15 spheres of 49,999 leaves, a few minutes on 2 cores"]
fn rami_het01_principal_plane_is_within_3_percent_of_the_reference() {
    // CPU only (lavapipe is far too slow for 750,000 leaves); the full sweep on both backends is
    // in docs/VALIDATION.md. The sweep holds odd zeniths: views near the hotspot (+21), nadir (+1),
    // and both sides at 51°.
    let reference =
        std::fs::read_to_string(root().join("tests/data/rami/eradiate_het01_brfpp_ref.csv"))
            .expect("the RAMI reference is beside the repository");
    let mut exp = experiment("validation/rami-het01.yaml");
    let zeniths = [-51.0, 1.0, 21.0, 51.0];
    for s in &mut exp.sensors {
        s.views
            .retain(|v| zeniths.contains(&v.signed_zenith_deg.expect("a sweep")));
        s.spp = 16;
    }
    let mut cpu = sylva_cpu::CpuRenderer::new(None);
    let render = render(&exp, &mut cpu as &mut dyn Renderer);
    assert_eq!(render.views.len(), zeniths.len());
    for (v, view) in render.views.iter().enumerate() {
        let signed = view.view.signed_zenith_deg.expect("a sweep");
        // The file's negative zenith is the hotspot side: flip its sign.
        let want: f64 = reference
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|c| c.trim().parse::<f64>().unwrap_or(f64::NAN))
                    .collect::<Vec<_>>()
            })
            .find(|c| (c[0] + signed).abs() < 1e-9)
            .map(|c| c[2])
            .expect("a reference row");
        let (m, se) = brf(&render, v, 0);
        assert!(
            se < 0.01 * want,
            "vz {signed}: stderr {se} too large for a 3 % test"
        );
        assert!(
            (m - want).abs() <= 0.03 * want,
            "vz {signed}: BRF {m:.4} ± {se:.4} vs reference {want:.4} ({:+.2} %)",
            100.0 * (m / want - 1.0)
        );
    }
}

#[test]
fn a_black_surround_darkens_exactly_the_pixels_that_see_past_an_open_tile() {
    // A 10 m open tile with a Lambertian ground (ρ 0.3) imaged at nadir over a 20 m footprint
    // of 1 m pixels: the 100 pixels over the tile are exactly ρ (f32 rounding only, as in the
    // Lambertian-plane test) and the 300 around it see nothing: no-data by default, BRF 0 with
    // `surround: black`, so the image mean is ρ · 100 / 400.
    let yaml = |surround: &str| {
        format!(
            "seed: 3
scene:
  extent: [[0, 10], [0, 10]]
  boundary: open
  {surround}
  ground: {{material: white30}}
materials:
  white30: {{optics: {{red: {{reflectance: 0.3}}}}}}
bands:
  red: {{range_um: [0.6, 0.7], direct_fraction: 0.7}}
illumination:
  sun: {{zenith: 30, azimuth: 45}}
sensors:
  nadir:
    orthographic: {{zenith: 0, azimuth: 0, resolution: 1, footprint: [[-5, 15], [-5, 15]]}}
    spp: 4
"
        )
    };
    let nodata = inline("surround-nodata", &yaml(""));
    let black = inline("surround-black", &yaml("surround: black"));
    for (b, mut r) in renderers(BOTH) {
        let inside = |i: usize| {
            let (col, row) = ((i % 20) as f64 + 0.5 - 5.0, (i / 20) as f64 + 0.5 - 5.0);
            (0.0..10.0).contains(&col) && (0.0..10.0).contains(&row)
        };
        let pi = std::f32::consts::PI;
        let n = render(&nodata, r.as_mut());
        let k = render(&black, r.as_mut());
        assert_eq!(
            n.views[0].nodata, 300,
            "{b:?}: no-data pixels around the tile"
        );
        assert_eq!(
            k.views[0].nodata, 0,
            "{b:?}: a black surround leaves no no-data pixel"
        );
        for (i, (&m_n, &m_k)) in n.views[0].bands[0]
            .mean
            .iter()
            .zip(&k.views[0].bands[0].mean)
            .enumerate()
        {
            if inside(i) {
                assert!(
                    (pi * m_n - 0.3).abs() < 2e-5,
                    "{b:?} pixel {i}: {}",
                    pi * m_n
                );
                assert_eq!(m_n.to_bits(), m_k.to_bits(), "{b:?} pixel {i}: same paths");
            } else {
                assert!(m_n.is_nan(), "{b:?} pixel {i}: {m_n} (no-data expected)");
                assert_eq!(m_k, 0.0, "{b:?} pixel {i}: black surround");
            }
        }
        let (m, _) = brf(&k, 0, 0);
        assert!(
            (m - 0.075).abs() < 1e-5,
            "{b:?}: image BRF {m}, expected 0.075"
        );
    }
    let err = sylva_exp::from_str(
        &yaml("surround: black").replace("boundary: open", "boundary: periodic"),
        std::path::Path::new("periodic.yaml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("periodic.yaml:5") && err.contains("scene.surround") && err.contains("open"),
        "{err}"
    );
}

#[test]
fn a_canopy_lifted_by_whole_shadow_periods_over_a_periodic_ground_keeps_its_brf() {
    // Issue 18: black crowns (ρ = τ = 0) over a Lambertian ground on a 20 m periodic tile, sun
    // at 45° zenith from the east (azimuth 90°, all direct), a nadir and a 45° north view. The
    // BRF is ρ_ground · P(a ground point seen is sunlit); the crowns' shadow falls h · tan 45° = h
    // west of them and the north view sees them shifted h north. Lifting the crowns by 500 or
    // 1000 m (25 or 50 tile periods) moves both by whole periods: the periodic scene the sun and
    // the view see is the same, so the BRF must be (other lifts move the shadows against the
    // gaps and change it, physically). Before the hit-point refinement the CPU's ground points
    // under 1000 m of prism lay up to ulp(1000 m) off the ground, beyond the origin offset near
    // the tile's corner, and shadowed themselves: nadir 0.0600 for 0.0760 at 1004 m.
    let yaml = |lift: f64| {
        format!(
            "seed: 5
scene:
  extent: [[0, 20], [0, 20]]
  boundary: periodic
  ground: {{material: soil}}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {{ellipsoid: {{radii: [1.5, 1.5, 2]}}}}
        offset: [0, 0, {lift}]
        leaf: {{shape: disc, radius: 0.1, lad: spherical}}
        lai: 3
        material: black
      placement:
        random: {{count: 12, min_distance: 3}}
materials:
  soil: {{optics: {{red: {{reflectance: 0.12}}}}}}
  black: {{optics: {{red: {{reflectance: 0, transmittance: 0}}}}}}
bands:
  red: {{range_um: [0.6, 0.7], direct_fraction: 1}}
illumination:
  sun: {{zenith: 45, azimuth: 90}}
sensors:
  nadir:
    orthographic: {{zenith: 0, azimuth: 0, resolution: 0.5}}
    spp: 16
  oblique:
    orthographic: {{zenith: 45, azimuth: 0, resolution: 0.5}}
    spp: 16
"
        )
    };
    for (b, mut r) in renderers(BOTH) {
        let run = |lift: f64, r: &mut dyn Renderer| {
            let mut exp = inline(&format!("lifted-{lift}"), &yaml(lift));
            shrink(&mut exp, 0.5, spp(b, 16, 4));
            let out = render(&exp, r);
            [brf(&out, 0, 0), brf(&out, 1, 0)]
        };
        let low = run(4.0, r.as_mut());
        for lift in [504.0, 1004.0] {
            let high = run(lift, r.as_mut());
            for (v, ((m0, s0), (m, s))) in low.iter().zip(high).enumerate() {
                // Not black: the sunlit ground seen between the crowns.
                assert!(*m0 > 0.04 && *m0 < 0.11, "{b:?} view {v}: {m0}");
                assert_close(
                    &format!("{b:?} view {v}: crowns at {lift} m vs 4 m"),
                    m,
                    (s * s + s0 * s0).sqrt(),
                    *m0,
                    4.0,
                    0.0,
                );
            }
        }
    }
}
