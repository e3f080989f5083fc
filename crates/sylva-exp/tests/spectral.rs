//! The spectral keys (docs/EXPERIMENTS.md, "Spectra"): sensor blocks, spectra from files and
//! inline, PROSPECT-D leaves, their band averages against plain numerical integrations written
//! here, a flat Lambertian ground rendered on the CPU, run.json's record, and the errors of bad
//! spectral inputs (file, line and key).

use std::path::{Path, PathBuf};
use sylva_exp::{ExecuteOptions, RunOptions};
use sylva_render::NoProgress;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A two-column CSV (after its header) as (wavelength nm, value) pairs.
fn pairs(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (c[0], c[1])
        })
        .collect()
}

/// One band of a long SRF table as (wavelength nm, response) pairs.
fn srf_band(sensor: &str, band: &str) -> Vec<(f64, f64)> {
    let text =
        std::fs::read_to_string(repo().join(format!("data/spectra/srf/{sensor}.csv"))).unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0] == band).then(|| (c[1].parse().unwrap(), c[2].parse().unwrap()))
        })
        .collect()
}

/// Linear interpolation in sorted pairs; 0 outside.
fn lerp(t: &[(f64, f64)], x: f64) -> f64 {
    if x < t[0].0 || x > t[t.len() - 1].0 {
        return 0.0;
    }
    let i = t.partition_point(|p| p.0 <= x).clamp(1, t.len() - 1);
    let (a, b) = (t[i - 1], t[i]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// ∫ s r E dλ / ∫ r E dλ by the trapezoid rule on a 0.05 nm grid over the response's table.
fn weighted_mean(s: &[(f64, f64)], r: &[(f64, f64)], e: &[(f64, f64)]) -> f64 {
    let (a, b) = (r[0].0, r[r.len() - 1].0);
    let h = 0.05;
    let n = ((b - a) / h).round() as usize;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..=n {
        let x = a + i as f64 * h;
        let w = if i == 0 || i == n { 0.5 } else { 1.0 };
        let re = lerp(r, x) * lerp(e, x);
        num += w * re * lerp(s, x);
        den += w * re;
    }
    num / den
}

const S2: [&str; 13] = [
    "B1", "B2", "B3", "B4", "B5", "B6", "B7", "B8", "B8A", "B9", "B10", "B11", "B12",
];

fn write_exp(dir: &Path, yaml: &str) -> PathBuf {
    let file = dir.join("exp.yaml");
    std::fs::write(&file, yaml).unwrap();
    file
}

fn soil_yaml(bands: &str) -> String {
    let soil = repo().join("data/spectra/soil-prosail-dry.csv");
    format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: soil}}}}\n\
         materials:\n  soil: {{optics: {{reflectance: {{file: {}}}}}}}\n\
         bands: {bands}\n\
         illumination: {{sun: {{zenith: 30}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 4}}}}\n",
        soil.display()
    )
}

#[test]
fn a_flat_lambertian_ground_gives_the_srf_and_solar_weighted_mean_in_each_sentinel_2_band() {
    let dir = tempfile::tempdir().unwrap();
    let only: Vec<&str> = S2.to_vec();
    let file = write_exp(
        dir.path(),
        &soil_yaml(&format!(
            "{{sensor: sentinel-2a-msi, only: [{}], direct_fraction: 0.8}}",
            only.join(", ")
        )),
    );
    let exp = sylva_exp::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, only);
    let out = dir.path().join("out");
    let opts = RunOptions {
        output: Some(out.clone()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    let report = sylva_exp::run::run(&exp, &mut cpu, &opts).unwrap();

    let soil = pairs(&repo().join("data/spectra/soil-prosail-dry.csv"));
    let solar = pairs(&repo().join("data/spectra/solar-astm-g173-etr.csv"));
    for &band in &only {
        let expected = weighted_mean(&soil, &srf_band("sentinel-2a-msi", band), &solar);
        let row = report
            .outputs
            .summary
            .iter()
            .find(|r| r.band == band)
            .unwrap_or_else(|| panic!("a summary row for {band}"));
        // Every path is deterministic over a flat Lambertian ground (the sun's shadow ray and
        // the bounce to the sky both escape), so BRF = ρ̄ to f32 rounding.
        assert!(
            (row.value - expected).abs() <= 2e-6 + 3.0 * row.stderr,
            "{band}: BRF {} ± {} vs ρ̄ {expected}",
            row.value,
            row.stderr
        );
        // Not merely the value at the band's centre: the weights matter somewhere.
        eprintln!("{band}: BRF {} ρ̄ {expected}", row.value);
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let sp = &run["spectral"];
    assert_eq!(sp["bands"][3]["name"], only[3]);
    assert_eq!(
        sp["bands"][3]["response"],
        format!("sentinel-2a-msi {}", only[3])
    );
    assert!(sp["solar_spectrum"].as_str().unwrap().contains("ASTM G173"));
    assert_eq!(sp["materials"][0]["name"], "soil");
    assert!(sp["materials"][0]["from"][0]
        .as_str()
        .unwrap()
        .contains("soil-prosail-dry.csv"));
}

/// Planck's spectral radiance B_λ (W m⁻² sr⁻¹ µm⁻¹) at `um` (µm) and `t` (K), written here.
fn planck(um: f64, t: f64) -> f64 {
    let (h, c, k) = (6.626_070_15e-34, 299_792_458.0, 1.380_649e-23);
    let l = um * 1e-6;
    2.0 * h * c * c / (l.powi(5) * ((h * c / (l * k * t)).exp() - 1.0)) * 1e-6
}

/// ∫ r B_λ dλ / ∫ r dλ by the midpoint rule on a 0.05 nm grid over the response's table.
fn srf_planck(r: &[(f64, f64)], t: f64) -> f64 {
    let (a, b) = (r[0].0, r[r.len() - 1].0);
    let h = 0.05;
    let n = ((b - a) / h).round() as usize;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let x = a + (i as f64 + 0.5) * h;
        let w = lerp(r, x);
        num += w * planck(x / 1000.0, t);
        den += w;
    }
    num / den
}

/// The temperature whose [`srf_planck`] is `l`, by bisection.
fn srf_bt(r: &[(f64, f64)], l: f64) -> f64 {
    let (mut lo, mut hi) = (150.0, 450.0);
    for _ in 0..45 {
        let mid = 0.5 * (lo + hi);
        if srf_planck(r, mid) < l {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn tirs_yaml(sky: &str, temperature: &str) -> String {
    format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: soil}}}}\n\
         materials:\n  soil: {{optics: {{emissivity: 0.7}}, temperature: {temperature}}}\n\
         bands: {{sensor: landsat-8-tirs, thermal: {sky}}}\n\
         illumination: {{sun: {{zenith: 30}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 4}}}}\n"
    )
}

/// Runs `yaml` on the CPU and returns the summary's (band, BT, stderr) rows.
fn bt_rows(yaml: &str) -> Vec<(String, f64, f64)> {
    let dir = tempfile::tempdir().unwrap();
    let exp = sylva_exp::load(&write_exp(dir.path(), yaml)).unwrap_or_else(|e| panic!("{e}"));
    let opts = RunOptions {
        output: Some(dir.path().join("out")),
        execute: ExecuteOptions::new(&NoProgress),
    };
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    let report = sylva_exp::run::run(&exp, &mut cpu, &opts).unwrap();
    report
        .outputs
        .summary
        .iter()
        .map(|r| (r.band.clone(), r.value, r.stderr))
        .collect()
}

#[test]
fn an_isothermal_scene_through_a_tirs_response_has_bt_equal_to_its_temperature() {
    // Ground and sky at 300 K: ε L(300) + (1 − ε) L_sky(300) = L(300) whatever the weighting,
    // so BT = 300 K exactly (to f32 rounding) only if emission, sky and inversion all use the
    // same response-weighted Planck radiance.
    let rows = bt_rows(&tirs_yaml("{sky_temperature: 300}", "300"));
    assert_eq!(rows.len(), 2);
    for (band, bt, se) in rows {
        assert!((bt - 300.0).abs() < 1e-4, "{band}: BT {bt} ± {se}");
    }
}

#[test]
fn a_thermal_band_through_a_tirs_response_matches_an_independent_integration() {
    // Ground ε = 0.7 at 310 K under a 250 K sky: L = ε L_r(310) + (1 − ε) L_r(250), with L_r
    // the response-weighted band radiance integrated here, and BT its inverse.
    let rows = bt_rows(&tirs_yaml("{sky_temperature: 250}", "310"));
    for (band, bt, se) in rows {
        let r = srf_band("landsat-8-tirs", &band);
        let l = 0.7 * srf_planck(&r, 310.0) + 0.3 * srf_planck(&r, 250.0);
        let want = srf_bt(&r, l);
        assert!(
            (bt - want).abs() <= 1e-4 + 3.0 * se,
            "{band}: BT {bt} ± {se} vs {want}"
        );
        // The response matters: a box over the table's range gives another temperature
        // (by 0.07 K in B10), far outside the tolerance.
        let boxed = [(r[0].0, 1.0), (r[r.len() - 1].0, 1.0)];
        let lb = 0.7 * srf_planck(&boxed, 310.0) + 0.3 * srf_planck(&boxed, 250.0);
        let box_bt = srf_bt(&boxed, lb);
        assert!(
            (box_bt - want).abs() > 0.03,
            "{band}: box {box_bt} vs {want}"
        );
        eprintln!("{band}: BT {bt} ± {se}, independent {want}, box {box_bt}");
    }
}

#[test]
fn a_sky_radiance_is_inverted_through_the_band_response() {
    // `sky_radiance` of a tabulated thermal band (here an `srf:` file) is that band's
    // response-weighted radiance: L_r(260 K) gives a 260 K sky.
    let r: Vec<(f64, f64)> = vec![
        (10_000.0, 0.0),
        (10_500.0, 1.0),
        (11_000.0, 0.5),
        (12_000.0, 0.0),
    ];
    let l = srf_planck(&r, 260.0);
    let dir = tempfile::tempdir().unwrap();
    let csv: String = std::iter::once("wavelength_nm,value".to_string())
        .chain(r.iter().map(|(w, v)| format!("{w},{v}")))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.path().join("t.csv"), csv).unwrap();
    let yaml = format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: soil}}}}\n\
         materials:\n  soil: {{optics: {{emissivity: 1}}, temperature: 300}}\n\
         bands: {{t: {{srf: t.csv, thermal: {{sky_radiance: {l}}}}}}}\n\
         illumination: {{sun: {{zenith: 30}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 1}}}}\n"
    );
    let exp = sylva_exp::load(&write_exp(dir.path(), &yaml)).unwrap_or_else(|e| panic!("{e}"));
    let band = &exp.bands[0];
    assert!(band.srf.is_some(), "the band keeps its table");
    assert_eq!(band.range_um, Some([10.0, 12.0]));
    match band.kind {
        sylva_render::BandKind::Thermal { sky_temperature_k } => {
            assert!(
                (sky_temperature_k - 260.0).abs() < 1e-6,
                "{sky_temperature_k}"
            )
        }
        _ => panic!("a thermal band"),
    }
}

#[test]
fn prospect_leaves_are_band_averaged_like_any_spectrum() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = "scene:\n  extent: [[0, 1], [0, 1]]\n  ground: {material: leaf}\n\
        materials:\n  leaf:\n    optics:\n      prospect: {N: 1.5, cab: 40, car: 8, cw: 0.01, cm: 0.009}\n\
        bands:\n  red: {range_um: [0.64, 0.68], direct_fraction: 0.8}\n  sensor: sentinel-2b-msi\n  only: [B8A]\n  direct_fraction: 0.9\n\
        illumination: {sun: {zenith: 30}}\n\
        sensors: {nadir: {orthographic: {zenith: 0, resolution: 0.5}, spp: 1}}\n";
    let exp = sylva_exp::load(&write_exp(dir.path(), yaml)).unwrap_or_else(|e| panic!("{e}"));
    // The block's bands first, then the named ones.
    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["B8A", "red"]);
    let p = sylva_optics::prospect::ProspectParams {
        n: 1.5,
        cab: 40.0,
        car: 8.0,
        ant: 0.0,
        cbrown: 0.0,
        cw: 0.01,
        cm: 0.009,
    };
    let (r, t) = sylva_optics::prospect::prospect_d(&p);
    let tab = |s: &sylva_optics::spectrum::Spectrum| -> Vec<(f64, f64)> {
        s.wavelengths_nm()
            .iter()
            .copied()
            .zip(s.values().iter().copied())
            .collect()
    };
    let solar = pairs(&repo().join("data/spectra/solar-astm-g173-etr.csv"));
    let boxed = vec![(640.0, 1.0), (680.0, 1.0)];
    let leaf = &exp.materials[0].optics;
    for (band, resp) in [("B8A", srf_band("sentinel-2b-msi", "B8A")), ("red", boxed)] {
        let rho = weighted_mean(&tab(&r), &resp, &solar);
        let tau = weighted_mean(&tab(&t), &resp, &solar);
        let o = leaf[band];
        assert!(
            (o.reflectance as f64 - rho).abs() < 1e-6,
            "{band} ρ {} vs {rho}",
            o.reflectance
        );
        assert!(
            (o.transmittance as f64 - tau).abs() < 1e-6,
            "{band} τ {} vs {tau}",
            o.transmittance
        );
    }
    // A green leaf: dark in the red, bright in the NIR.
    assert!(leaf["red"].reflectance < 0.1 && leaf["B8A"].reflectance > 0.4);
}

#[test]
fn inline_spectra_numbers_and_per_band_overrides_mix() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = "scene:\n  extent: [[0, 1], [0, 1]]\n  ground: {material: soil}\n\
        materials:\n  soil:\n    optics:\n      reflectance: {wavelength_um: [0.4, 1.0], value: [0.1, 0.4]}\n      nir: {reflectance: 0.33}\n  black:\n    optics: {reflectance: 0.0}\n\
        bands:\n  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}\n  nir: {range_um: [0.8, 0.9], direct_fraction: 0.8}\n\
        illumination: {sun: {zenith: 30}, solar_spectrum: {wavelength_nm: [300, 2000], value: [1, 1]}}\n\
        sensors: {nadir: {orthographic: {zenith: 0, resolution: 0.5}, spp: 1}}\n";
    let exp = sylva_exp::load(&write_exp(dir.path(), yaml)).unwrap_or_else(|e| panic!("{e}"));
    let soil = &exp.materials[0].optics;
    // Flat sun, linear spectrum: the box mean is the value at the band's centre, 0.1 + 0.5 · 0.25.
    assert!((soil["red"].reflectance - 0.225).abs() < 1e-7);
    assert_eq!(soil["nir"].reflectance, 0.33);
    assert!(exp.spectral.solar.contains("inline"));
}

/// The diagnostics of loading `yaml` (with `files` written beside it).
fn errors(yaml: &str, files: &[(&str, &str)]) -> String {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    match sylva_exp::load(&write_exp(dir.path(), yaml)) {
        Ok(_) => panic!("{yaml} is accepted"),
        Err(e) => e.to_string(),
    }
}

fn one_band(optics: &str, bands: &str) -> String {
    format!(
        "scene:\n  extent: [[0, 1], [0, 1]]\n  ground: {{material: soil}}\n\
         materials:\n  soil:\n    optics: {optics}\n\
         bands: {bands}\n\
         illumination: {{sun: {{zenith: 30}}}}\n\
         sensors: {{nadir: {{orthographic: {{zenith: 0, resolution: 0.5}}, spp: 1}}}}\n"
    )
}

#[test]
fn bad_spectral_inputs_name_file_line_and_key() {
    let red = "{red: {range_um: [0.6, 0.7], direct_fraction: 0.8}}";
    // A spectrum that does not cover a band's response.
    let e = errors(
        &one_band("{reflectance: {file: soil.csv}}", red),
        &[("soil.csv", "wavelength_nm,value\n400,0.1\n650,0.2\n")],
    );
    assert!(
        e.contains(":6:")
            && e.contains("materials.soil.optics.reflectance")
            && e.contains("band `red`")
            && e.contains("400–650 nm")
            && e.contains("600–700 nm"),
        "{e}"
    );
    // Non-monotonic wavelengths: the CSV's line.
    let e = errors(
        &one_band("{reflectance: {file: soil.csv}}", red),
        &[(
            "soil.csv",
            "wavelength_nm,value\n400,0.1\n800,0.2\n700,0.3\n",
        )],
    );
    assert!(e.contains("soil.csv:4: wavelengths must increase"), "{e}");
    assert!(e.contains("materials.soil.optics.reflectance.file"), "{e}");
    // Values out of [0, 1], in a file and inline (the offending element's key).
    let e = errors(
        &one_band("{reflectance: {file: soil.csv}}", red),
        &[("soil.csv", "wavelength_nm,value\n400,0.1\n800,1.2\n")],
    );
    assert!(
        e.contains("soil.csv:3: value 1.2 at 800 nm must be in [0, 1]"),
        "{e}"
    );
    let e = errors(
        &one_band(
            "{reflectance: {wavelength_nm: [400, 800], value: [-0.1, 0.2]}}",
            red,
        ),
        &[],
    );
    assert!(
        e.contains("materials.soil.optics.reflectance.value[0]"),
        "{e}"
    );
    // An unknown sensor, with a suggestion.
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{sensor: sentinel-2a-mis, direct_fraction: 0.8}",
        ),
        &[],
    );
    assert!(
        e.contains(
            "bands.sensor: unknown sensor `sentinel-2a-mis`; did you mean `sentinel-2a-msi`?"
        ),
        "{e}"
    );
    // A thermal sensor with a direct fraction, a reflective one with a sky, neither, both.
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{sensor: landsat-8-tirs, direct_fraction: 0.8}",
        ),
        &[],
    );
    assert!(
        e.contains("bands.direct_fraction: the bands of `landsat-8-tirs` are thermal"),
        "{e}"
    );
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{sensor: landsat-9-oli, thermal: {sky_temperature: 250}}",
        ),
        &[],
    );
    assert!(
        e.contains("bands.thermal: the bands of `landsat-9-oli` are reflective"),
        "{e}"
    );
    let e = errors(
        &one_band("{reflectance: 0.1}", "{sensor: landsat-9-tirs}"),
        &[],
    );
    assert!(
        e.contains("missing field `thermal`: the bands of `landsat-9-tirs` are thermal"),
        "{e}"
    );
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{srf: r.csv, direct_fraction: 0.8, thermal: {sky_temperature: 250}}",
        ),
        &[(
            "r.csv",
            "band,wavelength_nm,response\nT1,10000,1\nT1,11000,1\n",
        )],
    );
    assert!(e.contains("bands.thermal: give `direct_fraction`"), "{e}");
    let e = errors(
        &one_band("{reflectance: 0.1}", "{thermal: {sky_temperature: 250}}"),
        &[],
    );
    assert!(
        e.contains("bands.thermal: `thermal` belongs to a sensor block"),
        "{e}"
    );
    // An unknown band name.
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{sensor: sentinel-2a-msi, only: [B4, B8a], direct_fraction: 0.8}",
        ),
        &[],
    );
    assert!(
        e.contains("bands.only[1]: unknown band of sentinel-2a-msi `B8a`; did you mean `B8A`?"),
        "{e}"
    );
    // PROSPECT parameters out of range: each at its key.
    let e = errors(
        &one_band(
            "{prospect: {N: 0.5, cab: 40, car: 8, cw: 0.5, cm: 0.01}}",
            red,
        ),
        &[],
    );
    assert!(
        e.contains("materials.soil.optics.prospect.N: PROSPECT-D `N` must be in [1, 4], not 0.5"),
        "{e}"
    );
    assert!(e.contains("materials.soil.optics.prospect.cw"), "{e}");
    // A spectrum in a band without a response; a user SRF file with a bad line.
    let e = errors(
        &one_band(
            "{reflectance: {file: soil.csv}}",
            "{red: {direct_fraction: 0.8}}",
        ),
        &[("soil.csv", "wavelength_nm,value\n400,0.1\n800,0.2\n")],
    );
    assert!(e.contains("band `red` has no `range_um` or `srf`"), "{e}");
    let e = errors(
        &one_band(
            "{reflectance: 0.1}",
            "{red: {srf: red.csv, direct_fraction: 0.8}}",
        ),
        &[("red.csv", "wavelength_nm,response\n600,0\n650,x\n")],
    );
    assert!(
        e.contains("bands.red.srf") && e.contains("red.csv:3: `x` is not a number"),
        "{e}"
    );
}
