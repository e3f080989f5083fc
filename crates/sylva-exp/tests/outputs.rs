//! Output files from a synthetic render: EXR channels read back equal the data, summary rows are
//! the image means, run.json describes the run, writes leave no temporaries, bytes are
//! reproducible.

use std::path::Path;
use sylva_exp::{Error, ExecuteOptions, Experiment, RunInfo, RunOptions};
use sylva_optics::thermal::{band_radiance, PlanckTable};
use sylva_render::{
    BandImage, BandKind, NoProgress, Pass, Progress, Render, Renderer, Timing, ViewImage,
};
use sylva_scene::Scene;

const EXP: &str = r#"
name: synthetic
seed: 3
scene:
  extent: [[0, 4], [0, 3]]
  ground: {material: soil}
materials:
  soil:
    optics: {red: {reflectance: 0.2}, tir: {emissivity: 0.95}}
    temperature: 300
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250}}
illumination: {sun: {zenith: 30, azimuth: 120}}
sensors:
  n:
    orthographic: {resolution: 1}
    spp: 4
  pp:
    principal_plane: {zeniths: [-10, 10, 10]}
    resolution: 1
    spp: 2
output: out
"#;

/// A renderer that returns known images: reflective radiance (0.1 + 0.001 i + 0.01 v)/π and
/// thermal radiance L(290 + 0.5 i + v) for pixel i of view v; pixel 3 of view 0 is no-data.
struct Synthetic;

fn reflective(i: usize, v: usize) -> f32 {
    (0.1 + 0.001 * i as f32 + 0.01 * v as f32) / std::f32::consts::PI
}
fn thermal_t(i: usize, v: usize) -> f64 {
    290.0 + 0.5 * i as f64 + v as f64
}

impl Renderer for Synthetic {
    fn backend(&self) -> &'static str {
        "synthetic"
    }
    fn device(&self) -> String {
        "a test double".into()
    }
    fn render(
        &mut self,
        _scene: &Scene,
        pass: &Pass,
        _progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
        let spec = &pass.spec;
        let mut views = Vec::new();
        for (v, pv) in pass.views.iter().enumerate() {
            let n = (pv.grid.width * pv.grid.height) as usize;
            let sensor = &spec.sensors[pv.sensor];
            let bands = spec
                .bands
                .iter()
                .map(|b| match (&b.kind, b.range_um) {
                    (BandKind::Thermal { .. }, Some(r)) => BandImage {
                        mean: (0..n)
                            .map(|i| band_radiance(r, thermal_t(i, v)) as f32)
                            .collect(),
                        stderr: vec![0.01; n],
                    },
                    _ => BandImage {
                        mean: (0..n).map(|i| reflective(i, v)).collect(),
                        stderr: vec![0.001; n],
                    },
                })
                .map(|mut b| {
                    if v == 0 {
                        b.mean[3] = f32::NAN;
                        b.stderr[3] = f32::NAN;
                    }
                    b
                })
                .collect();
            views.push(ViewImage {
                sensor: sensor.name.clone(),
                view: sensor.views[pv.view].clone(),
                width: pv.grid.width,
                height: pv.grid.height,
                spp: pv.spp,
                bands,
                nodata: u64::from(v == 0),
                gap: None,
            });
        }
        Ok(Render {
            backend: "synthetic".into(),
            device: "a test double".into(),
            views,
            timings: vec![Timing {
                stage: "trace".into(),
                seconds: 0.0,
            }],
            rays: 42,
        })
    }
}

fn experiment(dir: &Path) -> Experiment {
    let file = dir.join("exp.yaml");
    std::fs::write(&file, EXP).expect("write");
    sylva_exp::load(&file).expect("valid experiment")
}

fn run_into(exp: &Experiment, out: &Path) -> sylva_exp::RunReport {
    let opts = RunOptions {
        output: Some(out.to_path_buf()),
        execute: ExecuteOptions {
            info: RunInfo {
                notes: vec!["a note".into()],
                ..RunInfo::default()
            },
            ..ExecuteOptions::new(&NoProgress)
        },
    };
    sylva_exp::run::run(exp, &mut Synthetic, &opts).expect("run")
}

fn channel(img: &exr::prelude::FlatImage, name: &str) -> Vec<f32> {
    let layer = &img.layer_data[0];
    let ch = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    ch.sample_data.values_as_f32().collect()
}

#[test]
fn exr_channels_read_back_equal_the_data() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    let report = run_into(&exp, &out);

    let img = exr::prelude::read_all_flat_layers_from_file(out.join("n.exr")).expect("readable");
    let layer = &img.layer_data[0];
    assert_eq!((layer.size.x(), layer.size.y()), (4, 3));
    let mut names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "red",
            "red.stderr",
            "tir.bt",
            "tir.radiance",
            "tir.radiance.stderr",
            "tir.stderr"
        ]
    );
    let red = channel(&img, "red");
    let tir_bt = channel(&img, "tir.bt");
    let tir_l = channel(&img, "tir.radiance");
    let tir_se = channel(&img, "tir.stderr");
    for i in 0..12 {
        if i == 3 {
            assert!(red[i].is_nan() && tir_bt[i].is_nan() && tir_l[i].is_nan());
            continue;
        }
        assert_eq!(red[i], std::f32::consts::PI * reflective(i, 0));
        assert_eq!(tir_l[i], band_radiance([8.0, 14.0], thermal_t(i, 0)) as f32);
        assert!(
            (tir_bt[i] as f64 - thermal_t(i, 0)).abs() < 1e-3,
            "{}",
            tir_bt[i]
        );
        // Delta method: σ_T = σ_L / (dL/dT).
        let expected = 0.01 / sylva_optics::thermal::band_radiance_dt([8.0, 14.0], thermal_t(i, 0));
        assert!((tir_se[i] as f64 / expected - 1.0).abs() < 1e-4);
    }
    assert_eq!(channel(&img, "red.stderr")[0], std::f32::consts::PI * 0.001);

    // The sweep writes one file per view.
    for label in ["vz-10", "vz+00", "vz+10"] {
        assert!(out.join(format!("pp_{label}.exr")).is_file(), "{label}");
        assert!(out.join(format!("pp_{label}.png")).is_file(), "{label}");
        assert!(out.join(format!("pp_{label}.tir.png")).is_file(), "{label}");
    }
    assert!(out.join("n.png").is_file() && out.join("n.tir.png").is_file());
    assert_eq!(report.outputs.nodata, 1);
    assert_eq!(
        report
            .outputs
            .files
            .last()
            .map(|p| p.file_name().expect("name").to_owned()),
        Some("run.json".into())
    );
    // No temporary file is left.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("listable")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn summary_rows_are_image_means() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("summary");
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0],
        [
            "sensor",
            "view_zenith",
            "view_azimuth",
            "band",
            "quantity",
            "value",
            "stderr"
        ]
    );
    // 4 views × 2 bands, then the sweep's 3 directional-anisotropy rows.
    assert_eq!(rows.len(), 1 + 8 + 3, "{csv}");
    let table = PlanckTable::new([8.0, 14.0]);
    // Sensor n: 11 valid pixels (pixel 3 is no-data).
    let valid: Vec<usize> = (0..12).filter(|&i| i != 3).collect();
    let brf: f64 = valid
        .iter()
        .map(|&i| (std::f32::consts::PI * reflective(i, 0)) as f64)
        .sum::<f64>()
        / 11.0;
    let r = &rows[1];
    assert_eq!(&r[..5], ["n", "0", "0", "red", "brf"]);
    assert!((r[5].parse::<f64>().expect("number") - brf).abs() < 1e-7);
    // Image stderr: sqrt(Σ σ²)/N with σ = π · 0.001.
    let se = std::f64::consts::PI * 0.001 * (11f64).sqrt() / 11.0;
    assert!((r[6].parse::<f64>().expect("number") - se).abs() < 1e-7);
    // Image BT is the inverse of the mean radiance, not the mean BT.
    let mean_l: f64 = valid
        .iter()
        .map(|&i| band_radiance([8.0, 14.0], thermal_t(i, 0)) as f32 as f64)
        .sum::<f64>()
        / 11.0;
    let r = &rows[2];
    assert_eq!(&r[..5], ["n", "0", "0", "tir", "bt"]);
    let bt = r[5].parse::<f64>().expect("number");
    assert!((bt - table.temperature(mean_l)).abs() < 2e-6, "{bt}");
    let mean_t = valid.iter().map(|&i| thermal_t(i, 0)).sum::<f64>() / 11.0;
    assert!(
        bt > mean_t,
        "Planck is convex: BT of the mean radiance exceeds the mean BT"
    );
    // Sweep views: signed −10 is zenith 10 at the sun's azimuth + 180.
    assert_eq!(&rows[3][..5], ["pp", "10", "300", "red", "brf"]);
    assert_eq!(&rows[7][..5], ["pp", "10", "120", "red", "brf"]);
    // Anisotropy: BT(view) − mean BT over the sweep; they sum to zero.
    let da: Vec<f64> = rows[9..]
        .iter()
        .map(|r| {
            assert_eq!(&r[3..5], ["tir", "da"]);
            r[5].parse::<f64>().expect("number")
        })
        .collect();
    assert!(da.iter().sum::<f64>().abs() < 1e-6, "{da:?}");
    assert!(
        (da[2] - da[0] - 2.0).abs() < 1e-3,
        "views differ by 2 K: {da:?}"
    );
}

#[test]
fn run_json_describes_the_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let text = std::fs::read_to_string(out.join("run.json")).expect("run.json");
    let j: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(j["sylva_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(j["experiment"]["name"], "synthetic");
    assert_eq!(j["experiment"]["hash"], exp.hash);
    assert_eq!(j["backend"], "synthetic");
    assert_eq!(j["device"], "a test double");
    assert_eq!(j["nodata_pixels"], 1);
    assert_eq!(j["rays"], 42);
    assert_eq!(j["min_depth"], 3);
    assert_eq!(j["max_depth"], 256);
    assert_eq!(j["sensors"][0]["spp"], 4);
    assert_eq!(j["sensors"][1]["views"][0]["label"], "vz-10");
    assert_eq!(j["notes"][0], "a note");
    let stages: Vec<&str> = j["timings"]
        .as_array()
        .expect("timings")
        .iter()
        .map(|t| t["stage"].as_str().expect("stage"))
        .collect();
    // The caller's stages (with the whole render, and the scene's hash computed alongside it),
    // then the backend's, then the writing.
    assert_eq!(
        stages,
        [
            "generate",
            "check_render",
            "render",
            "scene_hash",
            "trace",
            "write_outputs"
        ]
    );
    assert_eq!(j["timings"][3]["during"], "render");
    // `stages_seconds` sums the top-level stages that ran on their own (all but the hash,
    // which ran during the render, and the backend's `trace`); without a process start from
    // the caller there is no wall time.
    let seconds = |i: usize| j["timings"][i]["seconds"].as_f64().expect("seconds");
    let top = seconds(0) + seconds(1) + seconds(2) + seconds(5);
    let sum = j["stages_seconds"].as_f64().expect("stages_seconds");
    assert!((sum - top).abs() <= 1e-12 * top.max(1.0), "{sum} vs {top}");
    assert!(j["wall_seconds"].is_null(), "{}", j["wall_seconds"]);
    let scene_hash = exp.build_scene().expect("scene").content_hash();
    assert_eq!(j["scene_hash"], scene_hash);
    // The thermal quick look's colour range is recorded: sensor n spans 290..295.5 K.
    let ql = j["quicklooks"]
        .as_array()
        .expect("quicklooks")
        .iter()
        .find(|q| q["file"] == "n.tir.png")
        .expect("thermal quick look");
    let lo = ql["range_k"][0].as_f64().expect("lo");
    let hi = ql["range_k"][1].as_f64().expect("hi");
    assert!(
        (lo - 290.0).abs() < 1e-3 && (hi - 295.5).abs() < 1e-3,
        "{lo} {hi}"
    );
}

#[test]
fn outputs_other_than_run_json_are_byte_identical_across_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let ra = run_into(&exp, &a);
    run_into(&exp, &b);
    for f in &ra.outputs.files {
        let name = f.file_name().expect("name");
        if name == "run.json" {
            continue;
        }
        let x = std::fs::read(a.join(name)).expect("a");
        let y = std::fs::read(b.join(name)).expect("b");
        assert!(x == y, "{name:?} differs");
    }
    // A rerun into the same folder replaces the files and clears stale temporaries.
    std::fs::write(a.join(".sylva-zzz.tmp"), b"partial").expect("write");
    let again = run_into(&exp, &a);
    assert_eq!(again.outputs.removed_temporaries, 1);
}

#[test]
fn a_render_that_does_not_match_the_experiment_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let scene = exp.build_scene().expect("scene");
    let mut render = Synthetic
        .resolve_and_render(&scene, &exp.render_spec(None), &NoProgress)
        .expect("render");
    render.views.pop();
    let frame = sylva_exp::georef::SceneFrame::of(&scene);
    let r = sylva_exp::RunResult::new(&exp, "hash", &frame, &render, &RunInfo::default());
    assert!(matches!(r, Err(Error::Output { .. })), "{r:?}");
}
