//! The table of a sweep equals the tables of the single runs it stands for, and a grid over a
//! flat Lambertian ground's reflectance gives BRF = ρ at every point.

mod common;

use common::*;
use sylva_cpu::CpuRenderer;
use sylva_exp::{ExecuteOptions, RunOptions};
use sylva_render::NoProgress;
use sylva_sweep::{run_sweep, table_rows, SweepOptions};

fn forest_sweep() -> String {
    format!(
        "{FOREST}sweep:
  parameters:
    leaf_nir: {{path: materials.leaf.optics.nir.reflectance, values: [0.4, 0.5]}}
    lai: {{path: 'scene.objects[0].leaf_cloud.lai', values: [1, 2.5]}}
    sun_zenith: {{path: illumination.sun.zenith, range: [20, 40, 20]}}
"
    )
}

/// Every point's rows are bit for bit the `summary.csv` rows of `sylva run` on the point's
/// experiment, written as a file of its own, and on the base file edited by hand; the
/// geometry parameter (LAI) varies slowest, so the scene is built once per LAI.
#[test]
fn sweep_rows_equal_the_single_runs_they_stand_for() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = forest_sweep();
    let s = sweep(dir.path(), "forest.yaml", &text);
    assert_eq!(s.parameter_names(), ["leaf_nir", "lai", "sun_zenith"]);
    assert_eq!(s.len(), 8);
    // LAI (geometry) varies slowest, then the others in file order.
    let lai: Vec<f64> = s.points.iter().map(|p| p.values[1]).collect();
    assert_eq!(lai, [1.0, 1.0, 1.0, 1.0, 2.5, 2.5, 2.5, 2.5]);
    assert_eq!(s.points[1].values, [0.4, 1.0, 40.0]);
    assert_eq!(s.points[2].values, [0.5, 1.0, 20.0]);

    let out = dir.path().join("sweep-out");
    let report = run(&s, &out, None);
    assert_eq!(report.renders, 8);
    assert_eq!(report.scene_builds, 2);
    assert_eq!(report.accel_builds, 2);
    // Rows per point: nadir (3 bands: brf, brf, bt + bt_band_centre) and 3 pp views (the same)
    // plus 3 `da` rows of the thermal band over the principal plane.
    let per_point = 4 + 3 * 4 + 3;
    assert_eq!(report.table.rows.len(), 8 * per_point);

    for (k, point) in s.points.iter().enumerate() {
        let yaml = s.point_yaml(k);
        let file = write(dir.path(), &format!("point{k}.yaml"), &yaml);
        let exp = sylva_exp::load(&file).expect("the point's YAML is a valid experiment");
        let mut r = CpuRenderer::new(Some(1));
        let single = sylva_exp::run(
            &exp,
            &mut r,
            &RunOptions {
                output: Some(dir.path().join(format!("single{k}"))),
                execute: ExecuteOptions::new(&NoProgress),
            },
        )
        .expect("single run");
        let want = table_rows(k, &point.values, &single.outputs.summary);
        let got: Vec<_> = report
            .table
            .rows
            .iter()
            .filter(|r| r.point == k as u64)
            .cloned()
            .collect();
        assert_eq!(got.len(), per_point);
        assert_eq!(got, want, "point {k}");
    }
    // Thermal, band-centre and directional-anisotropy rows are all there.
    for q in ["brf", "bt", "bt_band_centre", "da"] {
        assert!(report.table.rows.iter().any(|r| r.quantity == q), "{q}");
    }

    // The base file edited by hand for point 7 (nir 0.5, LAI 2.5, sun 40) gives its rows too.
    let edited = FOREST
        .replace(
            "nir: {reflectance: 0.45, transmittance: 0.40}",
            "nir: {reflectance: 0.5, transmittance: 0.40}",
        )
        .replace("        lai: 2\n", "        lai: 2.5\n")
        .replace(
            "sun: {zenith: 30, azimuth: 120}",
            "sun: {zenith: 40, azimuth: 120}",
        );
    assert_eq!(s.points[7].values, [0.5, 2.5, 40.0]);
    let file = write(dir.path(), "edited.yaml", &edited);
    let exp = sylva_exp::load(&file).expect("edited experiment");
    let single = sylva_exp::run(
        &exp,
        &mut CpuRenderer::new(Some(2)),
        &RunOptions {
            output: Some(dir.path().join("edited-out")),
            execute: ExecuteOptions::new(&NoProgress),
        },
    )
    .expect("edited run");
    let want = table_rows(7, &s.points[7].values, &single.outputs.summary);
    let got: Vec<_> = report
        .table
        .rows
        .iter()
        .filter(|r| r.point == 7)
        .cloned()
        .collect();
    assert_eq!(got, want);
}

/// With images on, every point writes the outputs of a plain run into its own folder, and the
/// table is the same as without images.
#[test]
fn images_on_writes_each_points_outputs_and_the_same_table() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{FOREST}sweep:
  parameters:
    leaf_red: {{path: materials.leaf.optics.red.reflectance, values: [0.05, 0.08]}}
"
    );
    let s = sweep(dir.path(), "forest.yaml", &text);
    let plain = run(&s, &dir.path().join("a"), None);
    let mut r = CpuRenderer::new(Some(2));
    let with_images = run_sweep(
        &s,
        &mut r,
        &SweepOptions {
            output: Some(dir.path().join("b")),
            images: Some(true),
            ..SweepOptions::default()
        },
    )
    .expect("runs");
    assert_eq!(plain.table, with_images.table);
    for k in 0..2 {
        let p = sylva_sweep::point_dir(&dir.path().join("b"), k);
        for f in [
            "nadir.exr",
            "nadir.png",
            "pp_vz+30.exr",
            "summary.csv",
            "run.json",
        ] {
            assert!(p.join(f).is_file(), "{}", p.join(f).display());
        }
    }
    assert!(!dir.path().join("a/points").exists());
}

/// A grid over the soil reflectance of a flat Lambertian ground: BRF = ρ in both bands (one
/// half diffuse, one all direct) at every point, within 4 standard errors (plus 1e-6 for
/// float rounding, the estimator being nearly noise-free here).
#[test]
fn a_grid_over_a_lambertian_grounds_reflectance_gives_brf_equal_to_rho() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let s = sylva_sweep::load(&root.join("scenes/sweeps/lambertian-grid.yaml"))
        .expect("the bundled Lambertian sweep loads");
    let names = s.parameter_names();
    let col = |band: &str| {
        names
            .iter()
            .position(|n| *n == format!("rho_{band}"))
            .unwrap_or_else(|| panic!("a `rho_{band}` parameter"))
    };
    assert_eq!(s.len(), 24);
    let dir = tempfile::tempdir().expect("temp dir");
    let mut r = CpuRenderer::new(Some(2));
    let report = run_sweep(
        &s,
        &mut r,
        &SweepOptions {
            output: Some(dir.path().to_path_buf()),
            spp: Some(4),
            ..SweepOptions::default()
        },
    )
    .expect("runs");
    assert_eq!(report.scene_builds, 1);
    assert_eq!(r.accel_builds(), 1);
    let mut checked = 0;
    for row in &report.table.rows {
        assert_eq!(row.quantity, "brf");
        let rho = row.values[col(&row.band)];
        let tol = 4.0 * row.stderr + 1e-6;
        assert!(
            (row.value - rho).abs() <= tol,
            "point {} band {} view {}: BRF {} ± {} against ρ = {rho}",
            row.point,
            row.band,
            row.view_zenith,
            row.value,
            row.stderr
        );
        checked += 1;
    }
    assert!(checked >= s.len() * 2);

    // And the same from the inline flat ground with a grid of two parameters.
    let dir2 = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{FLAT}sweep:
  parameters:
    red_rho: {{path: materials.soil.optics.red.reflectance, values: [0, 0.15, 0.6, 1]}}
    nir_rho: {{path: materials.soil.optics.nir.reflectance, range: [0.1, 0.5, 0.2]}}
"
    );
    let s = sweep(dir2.path(), "flat.yaml", &text);
    assert_eq!(s.len(), 12);
    let report = run(&s, &dir2.path().join("out"), None);
    for row in &report.table.rows {
        let rho = if row.band == "red" {
            row.values[0]
        } else {
            row.values[1]
        };
        assert!(
            (row.value - rho).abs() <= 4.0 * row.stderr + 1e-6,
            "{row:?}"
        );
    }
    // The range's values are the decimals written (0.3, not 0.30000000000000004).
    let nir: Vec<f64> = s.points.iter().take(3).map(|p| p.values[1]).collect();
    assert_eq!(nir, [0.1, 0.3, 0.5]);
}
