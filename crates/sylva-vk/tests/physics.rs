//! Closed-form physics cases on the Vulkan backend (PHYSICS.md): each checks image means
//! within 3 standard errors (plus an f32 rounding floor where the estimator has no variance).

mod common;

use common::*;
use sylva_render::{NoProgress, Renderer};
use sylva_scene::{Boundary, Scene};

/// |got − want| ≤ 3 SE + floor, where `floor` covers f32 rounding of zero-variance estimates.
fn assert_within(got: (f64, f64), want: f64, floor: f64, what: &str) {
    let (m, se) = got;
    assert!(
        (m - want).abs() <= 3.0 * se + floor,
        "{what}: got {m} ± {se}, want {want}"
    );
}

/// The image mean ± standard error of view 0, band 0 of `spec` over `scene`, on `r` and on the
/// CPU renderer.
fn first_band_means_on_both(
    r: &mut sylva_vk::VulkanRenderer,
    scene: &Scene,
    spec: &sylva_render::RenderSpec,
) -> ((f64, f64), (f64, f64)) {
    let (vk, cpu) = render_on_both(r, scene, spec);
    (
        vk.views[0].bands[0].image_mean(),
        cpu.views[0].bands[0].image_mean(),
    )
}

/// lavapipe's and the CPU's estimates agree: |Δ| ≤ k · (their combined SE) + floor.
fn assert_agree(vk: (f64, f64), cpu: (f64, f64), k: f64, floor: f64) {
    let se = (vk.1.powi(2) + cpu.1.powi(2)).sqrt();
    assert!(
        (vk.0 - cpu.0).abs() <= k * se + floor,
        "lavapipe {vk:?} vs cpu {cpu:?}"
    );
}

#[test]
fn lambertian_plane_brf_is_its_reflectance() {
    let Some(mut r) = renderer() else { return };
    let cases = [
        // (boundary, sun zenith, sun azimuth, view zenith, view azimuth, red f, nir f)
        (Boundary::Periodic, 30.0, 120.0, 0.0, 0.0, 0.876, 0.923),
        (Boundary::Periodic, 60.0, 200.0, 45.0, 20.0, 0.3, 1.0),
        (Boundary::Open, 45.0, 10.0, 30.0, 250.0, 0.5, 0.0),
    ];
    for (boundary, sz, sa, vz, va, fr, fn_) in cases {
        let m = material("soil", &[("red", 0.12, 0.0), ("nir", 0.31, 0.0)], None);
        let scene = ground_scene(boundary, m);
        let spec = spec(
            vec![reflective("red", fr), reflective("nir", fn_)],
            (sz, sa),
            ortho_sensor(1.0, vz, va, 8),
            7,
        );
        let out = r
            .resolve_and_render(&scene, &spec, &NoProgress)
            .expect("render");
        let v = &out.views[0];
        assert_eq!(v.nodata, 0);
        for (b, rho) in [(0usize, 0.12f64), (1, 0.31)] {
            let (mean, se) = v.bands[b].image_mean();
            let brf = (std::f64::consts::PI * mean, std::f64::consts::PI * se);
            assert_within(
                brf,
                rho,
                1e-5,
                &format!("{boundary:?} sun {sz} view {vz} band {b}"),
            );
            // Every pixel, not only the mean: the estimator is exact here.
            for &p in &v.bands[b].mean {
                assert!(
                    ((std::f64::consts::PI * p as f64) - rho).abs() < 1e-4,
                    "pixel {p}"
                );
            }
        }
        let stages: Vec<&str> = out.timings.iter().map(|t| t.stage.as_str()).collect();
        assert_eq!(
            stages,
            ["upload", "blas_build", "tlas_build", "trace", "readback"]
        );
        assert!(out.rays > 0);
    }
}

/// A horizontal leaf sheet (ρl, τl) over the whole tile above a Lambertian soil ρs:
/// BRF = ρl + τl² ρs / (1 − ρl ρs) for any sun, view and direct fraction (periodic).
#[test]
fn bi_lambertian_sheet_matches_the_closed_form() {
    let Some(mut r) = renderer() else { return };
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material(
        "soil",
        &[("red", 0.12, 0.0), ("nir", 0.3, 0.0)],
        None,
    ));
    let leaf = scene.add_material(material(
        "leaf",
        &[("red", 0.08, 0.05), ("nir", 0.45, 0.45)],
        None,
    ));
    scene.add_flat_ground(0.0, soil);
    // One triangle of each winding: the normal's sign must not matter.
    add_rect(
        &mut scene,
        "sheet",
        [0.0, 10.0],
        [0.0, 10.0],
        1.0,
        leaf,
        [[0, 1, 2], [0, 3, 2]],
    );
    let spec = spec(
        vec![reflective("red", 0.8), reflective("nir", 0.9)],
        (35.0, 140.0),
        ortho_sensor(1.25, 20.0, 300.0, 64),
        11,
    );
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let v = &out.views[0];
    assert_eq!(v.nodata, 0);
    for (b, (rl, tl, rs)) in [
        (0usize, (0.08f64, 0.05f64, 0.12f64)),
        (1, (0.45, 0.45, 0.3)),
    ] {
        let want = rl + tl * tl * rs / (1.0 - rl * rs);
        let (mean, se) = v.bands[b].image_mean();
        let pi = std::f64::consts::PI;
        eprintln!("sheet band {b}: {} ± {} want {want}", pi * mean, pi * se);
        assert!(se > 0.0, "the sheet makes the estimate random");
        assert_within((pi * mean, pi * se), want, 1e-6, &format!("band {b}"));
    }
}

/// Flat ground in a thermal band: L = ε L(T_sunlit) + (1 − ε) L(T_sky).
#[test]
fn thermal_flat_ground_emits_and_reflects_the_sky() {
    let Some(mut r) = renderer() else { return };
    let range = [8.0, 14.0];
    let eps = 0.95f64;
    let m = material(
        "soil",
        &[("tir", (1.0 - eps) as f32, 0.0)],
        Some((305.0, 290.0)),
    );
    let scene = ground_scene(Boundary::Periodic, m);
    let tir = thermal("tir", range, None, 240.0);
    let spec = spec(vec![tir], (40.0, 90.0), ortho_sensor(2.0, 10.0, 45.0, 4), 3);
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let l = |t: f64| sylva_optics::thermal::band_radiance(range, t);
    let want = eps * l(305.0) + (1.0 - eps) * l(240.0);
    let got = out.views[0].bands[0].image_mean();
    assert_within(got, want, 1e-5 * want, "thermal ground");
}

/// Flat ground in Landsat 9 TIRS-2 B10, a tabulated response: on lavapipe and on the CPU,
/// L = ε L_r(T_sunlit) + (1 − ε) L_r(T_sky) with L_r the response-weighted band radiance, which
/// differs from the box over the response's support by far more than the tolerance.
#[test]
fn thermal_ground_through_a_tabulated_response_agrees_with_the_cpu() {
    use sylva_optics::spectrum::Response;
    use sylva_optics::thermal::response_radiance;
    let Some(mut r) = renderer() else { return };
    let (_, srf) = &sylva_optics::srf::sensor("landsat-9-tirs").expect("bundled")[0];
    let response = Response::Table(srf.clone());
    let eps = 0.9f64;
    let m = material(
        "soil",
        &[("B10", (1.0 - eps) as f32, 0.0)],
        Some((305.0, 290.0)),
    );
    let scene = ground_scene(Boundary::Periodic, m);
    let b10 = thermal("B10", response.support_um(), Some(srf.clone()), 240.0);
    let spec = spec(vec![b10], (40.0, 90.0), ortho_sensor(2.0, 10.0, 45.0, 4), 3);
    let l = |t: f64| response_radiance(&response, t);
    let want = eps * l(305.0) + (1.0 - eps) * l(240.0);
    let boxed = Response::Box {
        range_um: response.support_um(),
    };
    let lb = |t: f64| response_radiance(&boxed, t);
    let want_box = eps * lb(305.0) + (1.0 - eps) * lb(240.0);
    assert!((want_box / want - 1.0).abs() > 1e-3, "{want_box} vs {want}");
    let (got_vk, got_cpu) = first_band_means_on_both(&mut r, &scene, &spec);
    assert_within(got_vk, want, 1e-5 * want, "lavapipe");
    assert_within(got_cpu, want, 1e-5 * want, "cpu");
    assert_agree(got_vk, got_cpu, 3.0, 1e-5 * want);
}

/// A thin leaf sheet (ρl, τl, εl at its sunlit temperature) over the whole tile above a shaded
/// soil (ρs, εs), in Landsat 9 TIRS-2 B11 (a tabulated response), periodic. With L_r the
/// response-weighted band radiance, the soil's upwelling radiance is
/// Ls↑ = (εs L_r(Ts) + ρs (εl L_r(Tl) + τl L_sky)) / (1 − ρs ρl) and the sensor sees
/// εl L_r(Tl) + ρl L_sky + τl Ls↑. The paths are random (ρ and τ split them), so lavapipe and
/// the CPU are compared with the closed form and with each other by their standard errors.
#[test]
fn thermal_sheet_through_a_tabulated_response_matches_the_closed_form_on_both() {
    use sylva_optics::spectrum::Response;
    use sylva_optics::thermal::response_radiance;
    let Some(mut r) = renderer() else { return };
    let (_, srf) = &sylva_optics::srf::sensor("landsat-9-tirs").expect("bundled")[1];
    let response = Response::Table(srf.clone());
    let (rl, tl, rs) = (0.06f64, 0.1f64, 0.2f64);
    let (el, es) = (1.0 - rl - tl, 1.0 - rs);
    let mut scene = Scene::new(tile(Boundary::Periodic));
    // Sunlit soil would be 330 K: it is shaded under the sheet everywhere.
    let soil = scene.add_material(material(
        "soil",
        &[("B11", rs as f32, 0.0)],
        Some((330.0, 295.0)),
    ));
    let leaf = scene.add_material(material(
        "leaf",
        &[("B11", rl as f32, tl as f32)],
        Some((303.0, 280.0)),
    ));
    scene.add_flat_ground(0.0, soil);
    add_rect(
        &mut scene,
        "sheet",
        [0.0, 10.0],
        [0.0, 10.0],
        1.0,
        leaf,
        [[0, 1, 2], [0, 3, 2]],
    );
    let b11 = thermal("B11", response.support_um(), Some(srf.clone()), 230.0);
    let spec = spec(
        vec![b11],
        (30.0, 60.0),
        ortho_sensor(1.25, 15.0, 200.0, 64),
        13,
    );
    let l = |t: f64| response_radiance(&response, t);
    let (ll, ls, lsky) = (l(303.0), l(295.0), l(230.0));
    let soil_up = (es * ls + rs * (el * ll + tl * lsky)) / (1.0 - rs * rl);
    let want = el * ll + rl * lsky + tl * soil_up;
    let (got_vk, got_cpu) = first_band_means_on_both(&mut r, &scene, &spec);
    eprintln!("sheet B11: lavapipe {got_vk:?} cpu {got_cpu:?} want {want}");
    assert!(
        got_vk.1 > 0.0 && got_cpu.1 > 0.0,
        "the sheet makes the estimate random"
    );
    assert_within(got_vk, want, 1e-5 * want, "lavapipe");
    assert_within(got_cpu, want, 1e-5 * want, "cpu");
    assert_agree(got_vk, got_cpu, 4.0, 0.0);
}

/// A black roof strip at z = 5 over x ∈ [0, 3] with the sun from the east at 45°: its shadow
/// falls on x ∈ [5, 8] after wrapping through the periodic boundary, so black ground (ε = 1)
/// there emits at its shaded temperature and elsewhere at its sunlit one.
#[test]
fn thermal_shadow_selects_the_shaded_temperature_through_the_boundary() {
    let Some(mut r) = renderer() else { return };
    let range = [8.0, 14.0];
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material("soil", &[("tir", 0.0, 0.0)], Some((310.0, 290.0))));
    scene.add_flat_ground(0.0, soil);
    let roof_m = scene.add_material(material("roof", &[("tir", 0.0, 0.0)], Some((1.0, 1.0))));
    add_rect(
        &mut scene,
        "roof",
        [0.0, 3.0],
        [0.0, 10.0],
        5.0,
        roof_m,
        [[0, 1, 2], [0, 2, 3]],
    );
    let tir = thermal("tir", range, None, 250.0);
    let mut sensor = ortho_sensor(1.0, 0.0, 0.0, 2);
    if let sylva_render::SensorKind::Orthographic { z_ref, .. } = &mut sensor.kind {
        *z_ref = Some(0.0);
    }
    let spec = spec(vec![tir], (45.0, 90.0), sensor, 5);
    let out = r
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");
    let v = &out.views[0];
    let l = |t: f64| sylva_optics::thermal::band_radiance(range, t);
    // Columns away from the shadow and roof edges: (column, expected radiance).
    let expect = [
        (1u32, 0.0),
        (3, l(310.0)),
        (4, l(310.0)),
        (6, l(290.0)),
        (9, l(310.0)),
    ];
    for row in 0..v.height {
        for &(col, want) in &expect {
            let got = v.bands[0].mean[(row * v.width + col) as usize] as f64;
            assert!(
                (got - want).abs() <= 1e-5 * l(310.0),
                "row {row} column {col}: {got} want {want}"
            );
        }
    }
}
