//! Outputs of the issue-9 sensors from a synthetic render: perspective images like orthographic
//! ones (sky pixels excluded from the means), the fisheye's `gap` channel and `SENSOR.gap.csv`,
//! the directional-BRF sensor's `SENSOR.brf.csv` and summary rows (no images), and run.json's
//! `spp_used`, `target` and `achieved_error` (equal to `sylva_render::rounds::achieved_error`).

use std::path::Path;
use sylva_exp::{ExecuteOptions, Experiment, RunOptions};
use sylva_optics::thermal::band_radiance;
use sylva_render::{
    rounds, BandImage, BandKind, NoProgress, Pass, PassCamera, Progress, Render, Renderer,
    ViewImage,
};
use sylva_scene::Scene;

const EXP: &str = r#"
name: cameras
seed: 9
scene:
  extent: [[0, 4], [0, 4]]
  boundary: periodic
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
  cam:
    perspective: {position: [2, 2, 50], look_at: [2, 2, 0], fov: 40, pixels: [6, 4]}
    stderr_target: {brf: 0.01, bt: 0.5, max_spp: 64}
    spp: 4
  fish:
    fisheye: {position: [2, 2, 0.1], direction: up, pixels: 20, rings: 3}
    spp: 8
  dirs:
    brf: {cells: 4, principal_plane: {zeniths: [-30, 30, 30]}}
    stderr_target: {brf: 0.001, per_pixel: true}
    spp: 2
output: out
"#;

/// The gap fraction of a pixel at angle `a` (radians) from the axis: exp(−0.5 / cos a), so that
/// the ring means are known.
fn gap_of(a: f32) -> f32 {
    (-0.5 / a.cos().max(0.05)).exp()
}

/// Known images: a perspective view whose column 0 is sky (NaN) and whose pixel i has BRF
/// 0.1 + 0.01 i; a fisheye whose radiance and gap follow [`gap_of`] inside the circle; brf
/// directions with BRF 0.2 + 0.01 k and the band radiance of 300 + k K. Views report the spp the target would stop
/// at (16 for the camera).
struct Synthetic;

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
        for pv in &pass.views {
            // A brf direction is one value (its grid holds the start cells).
            let (w, h) = match pv.camera {
                PassCamera::Brf => (1, 1),
                _ => (pv.grid.width, pv.grid.height),
            };
            let n = (w * h) as usize;
            let sensor = &spec.sensors[pv.sensor];
            let thermal = |b: usize| matches!(spec.bands[b].kind, BandKind::Thermal { .. });
            let (bands, gap, nodata, spp): (Vec<BandImage>, _, u64, u32) = match pv.camera {
                PassCamera::Pinhole(_) => {
                    let mut nodata = 0;
                    let mut img = |b: usize| {
                        let mut mean = Vec::new();
                        let mut stderr = Vec::new();
                        for i in 0..n {
                            if i % w as usize == 0 {
                                mean.push(f32::NAN);
                                stderr.push(f32::NAN);
                                nodata += u64::from(b == 0);
                            } else if thermal(b) {
                                mean.push(band_radiance([8.0, 14.0], 290.0 + i as f64) as f32);
                                stderr.push(0.02);
                            } else {
                                mean.push((0.1 + 0.01 * i as f32) / std::f32::consts::PI);
                                stderr.push(0.003);
                            }
                        }
                        BandImage { mean, stderr }
                    };
                    let bands = (0..spec.bands.len()).map(&mut img).collect();
                    (bands, None, nodata, 16)
                }
                PassCamera::Fisheye(fish) => {
                    let mut g = BandImage::default();
                    for row in 0..h {
                        for col in 0..w {
                            match fish.pixel_axis_angle(col, row) {
                                Some(a) => {
                                    g.mean.push(gap_of(a));
                                    g.stderr.push(0.01);
                                }
                                None => {
                                    g.mean.push(f32::NAN);
                                    g.stderr.push(f32::NAN);
                                }
                            }
                        }
                    }
                    let bands = (0..spec.bands.len()).map(|_| g.clone()).collect();
                    let outside = g.mean.iter().filter(|m| m.is_nan()).count() as u64;
                    (bands, Some(g), outside, pv.spp)
                }
                PassCamera::Brf => {
                    let bands = (0..spec.bands.len())
                        .map(|b| {
                            if thermal(b) {
                                BandImage {
                                    mean: vec![
                                        band_radiance([8.0, 14.0], 300.0 + pv.view as f64) as f32
                                    ],
                                    stderr: vec![0.02],
                                }
                            } else {
                                BandImage {
                                    mean: vec![
                                        (0.2 + 0.01 * pv.view as f32) / std::f32::consts::PI,
                                    ],
                                    stderr: vec![0.0005],
                                }
                            }
                        })
                        .collect();
                    (bands, None, 0, 64)
                }
                PassCamera::Ortho => unreachable!("no orthographic sensor here"),
            };
            views.push(ViewImage {
                sensor: sensor.name.clone(),
                view: sensor.views[pv.view].clone(),
                width: w,
                height: h,
                spp,
                bands,
                nodata,
                gap,
            });
        }
        Ok(Render {
            backend: "synthetic".into(),
            device: "a test double".into(),
            views,
            timings: Vec::new(),
            rays: 1,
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
        execute: ExecuteOptions::new(&NoProgress),
    };
    sylva_exp::run::run(exp, &mut Synthetic, &opts).expect("run")
}

fn channel(img: &exr::prelude::FlatImage, name: &str) -> Vec<f32> {
    let ch = img.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    ch.sample_data.values_as_f32().collect()
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn files_of_each_sensor_kind() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    let report = run_into(&exp, &out);
    let mut names: Vec<String> = report
        .outputs
        .files
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.pop().as_deref(), Some("run.json"));
    names.sort();
    assert_eq!(
        names,
        [
            "cam.exr",
            "cam.png",
            "cam.tir.png",
            "dirs.brf.csv",
            "fish.exr",
            "fish.gap.csv",
            "fish.png",
            "fish.tir.png",
            "summary.csv"
        ]
    );
    // The perspective image: the usual channels, sky pixels NaN.
    let img = exr::prelude::read_all_flat_layers_from_file(out.join("cam.exr")).expect("exr");
    assert_eq!(
        (img.layer_data[0].size.x(), img.layer_data[0].size.y()),
        (6, 4)
    );
    let red = channel(&img, "red");
    assert!(red[0].is_nan() && red[6].is_nan());
    assert!((red[1] - (0.1 + 0.01)).abs() < 1e-6);
    assert!(channel(&img, "tir.bt")[1].is_finite());
    // The fisheye: its gap channel beside the bands.
    let img = exr::prelude::read_all_flat_layers_from_file(out.join("fish.exr")).expect("exr");
    let gap = channel(&img, "gap");
    let gap_se = channel(&img, "gap.stderr");
    assert_eq!(gap.len(), 400);
    assert!(gap[0].is_nan(), "the corner lies outside the image circle");
    assert!((gap[10 * 20 + 10] - gap_of(0.0)).abs() < 0.05);
    assert_eq!(gap_se[10 * 20 + 10], 0.01);
}

#[test]
fn summary_rows_exclude_sky_pixels_and_cover_brf_directions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let rows = csv_rows(&out.join("summary.csv"));
    // cam: red brf, tir bt; fish: red brf, tir bt; dirs: 3 directions × (red brf, tir bt).
    assert_eq!(rows.len(), 1 + 2 + 2 + 6, "{rows:?}");
    // The camera's red mean over the 20 pixels of columns 1..6 (column 0 is sky).
    let valid: Vec<usize> = (0..24).filter(|i| i % 6 != 0).collect();
    let mean = valid
        .iter()
        .map(|&i| (std::f32::consts::PI * ((0.1 + 0.01 * i as f32) / std::f32::consts::PI)) as f64)
        .sum::<f64>()
        / valid.len() as f64;
    assert_eq!(rows[1][0], "cam");
    assert_eq!(rows[1][3..5], ["red", "brf"]);
    assert!((num(&rows[1][5]) - mean).abs() < 1e-6, "{:?}", rows[1]);
    let se = std::f64::consts::PI * 0.003 * (valid.len() as f64).sqrt() / valid.len() as f64;
    assert!((num(&rows[1][6]) - se).abs() < 1e-7);
    // The brf directions: signed zeniths −30, 0, 30 at azimuths 300 (anti-solar), 120, 120.
    let dirs: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[0] == "dirs" && r[3] == "red")
        .collect();
    let angles: Vec<(&str, &str, &str)> = dirs
        .iter()
        .map(|r| (r[1].as_str(), r[2].as_str(), r[4].as_str()))
        .collect();
    assert_eq!(
        angles,
        [
            ("30", "300", "brf"),
            ("0", "120", "brf"),
            ("30", "120", "brf")
        ]
    );
    for (k, r) in dirs.iter().enumerate() {
        assert!((num(&r[5]) - (0.2 + 0.01 * k as f64)).abs() < 1e-6, "{r:?}");
        assert!((num(&r[6]) - std::f64::consts::PI * 0.0005).abs() < 1e-8);
    }
    // Their thermal band: the brightness temperature of the mean radiance, 300 + k K.
    let tir: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[0] == "dirs" && r[3] == "tir")
        .collect();
    assert_eq!(tir.len(), 3);
    for (k, r) in tir.iter().enumerate() {
        assert_eq!(r[4], "bt");
        assert!((num(&r[5]) - (300.0 + k as f64)).abs() < 0.01, "{r:?}");
        assert!(num(&r[6]) > 0.0 && num(&r[6]) < 1.0, "{r:?}");
    }
}

#[test]
fn brf_csv_has_a_row_per_direction_and_band() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let rows = csv_rows(&out.join("dirs.brf.csv"));
    assert_eq!(
        rows[0],
        [
            "label",
            "zenith",
            "azimuth",
            "signed_zenith",
            "band",
            "quantity",
            "value",
            "stderr"
        ]
    );
    assert_eq!(rows.len(), 7, "a row per direction and band: {rows:?}");
    assert_eq!(rows[1][..6], ["vz-30", "30", "300", "-30", "red", "brf"]);
    assert_eq!(rows[2][..6], ["vz-30", "30", "300", "-30", "tir", "bt"]);
    assert_eq!(rows[3][..6], ["vz+00", "0", "120", "0", "red", "brf"]);
    assert_eq!(rows[5][..6], ["vz+30", "30", "120", "30", "red", "brf"]);
    assert!((num(&rows[5][6]) - 0.22).abs() < 1e-6);
    assert!((num(&rows[5][7]) - std::f64::consts::PI * 0.0005).abs() < 1e-8);
    assert!((num(&rows[6][6]) - 302.0).abs() < 0.01, "{:?}", rows[6]);
    assert!(!out.join("dirs.exr").exists() && !out.join("dirs_vz+30.exr").exists());
}

#[test]
fn gap_csv_gives_the_ring_means_of_the_gap_image() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let rows = csv_rows(&out.join("fish.gap.csv"));
    assert_eq!(
        rows[0],
        [
            "ring",
            "zenith_lo_deg",
            "zenith_hi_deg",
            "pixels",
            "gap_fraction",
            "stderr"
        ]
    );
    assert_eq!(rows.len(), 4);
    // Independently: pixels of the 20 × 20 image by their centre's angle from the axis.
    let (mut sum, mut count) = ([0.0f64; 3], [0u64; 3]);
    for row in 0..20 {
        for col in 0..20 {
            let ex = 2.0 * (col as f64 + 0.5) / 20.0 - 1.0;
            let ey = 1.0 - 2.0 * (row as f64 + 0.5) / 20.0;
            let r = (ex * ex + ey * ey).sqrt();
            if r > 1.0 {
                continue;
            }
            let a = r * std::f64::consts::FRAC_PI_2;
            let k = ((a / (std::f64::consts::FRAC_PI_2 / 3.0)) as usize).min(2);
            sum[k] += gap_of(a as f32) as f64;
            count[k] += 1;
        }
    }
    assert_eq!(count.iter().sum::<u64>(), 316);
    for k in 0..3 {
        let r = &rows[k + 1];
        assert_eq!(r[0], k.to_string());
        assert!((num(&r[1]) - 30.0 * k as f64).abs() < 1e-4, "{r:?}");
        assert!((num(&r[2]) - 30.0 * (k + 1) as f64).abs() < 1e-4, "{r:?}");
        assert_eq!(num(&r[3]) as u64, count[k]);
        assert!(
            (num(&r[4]) - sum[k] / count[k] as f64).abs() < 1e-6,
            "{r:?}"
        );
        let se = 0.01 * (count[k] as f64).sqrt() / count[k] as f64;
        assert!((num(&r[5]) - se).abs() < 1e-7, "{r:?}");
    }
}

#[test]
fn run_json_records_spp_targets_and_achieved_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    run_into(&exp, &out);
    let text = std::fs::read_to_string(out.join("run.json")).expect("run.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    let sensors = json["sensors"].as_array().expect("sensors");
    let kinds: Vec<&str> = sensors
        .iter()
        .map(|s| s["kind"].as_str().expect("kind"))
        .collect();
    assert_eq!(kinds, ["perspective", "fisheye", "brf"]);
    assert_eq!(sensors[1]["table"], "fish.gap.csv");
    assert_eq!(sensors[2]["table"], "dirs.brf.csv");
    assert!(sensors[0].get("table").is_none());

    // The same achieved errors as the rounds' own function, for the render's images.
    let scene = exp.build_scene().expect("scene");
    let spec = exp.render_spec(None);
    let pass = Pass::new(&scene, &spec).expect("pass");
    let render = Synthetic
        .resolve_and_render(&scene, &spec, &NoProgress)
        .expect("render");

    let cam = &sensors[0]["views"][0];
    assert_eq!(cam["spp_used"], 16);
    assert_eq!(cam["exr"], "cam.exr");
    assert_eq!(cam["target"]["brf"], 0.01);
    assert_eq!(cam["target"]["bt"], 0.5);
    assert_eq!(cam["target"]["per_pixel"], false);
    assert_eq!(cam["target"]["max_spp"], 64);
    let expect = rounds::achieved_error(&pass, &render.views[0].bands, false);
    for (b, band) in ["red", "tir"].iter().enumerate() {
        let got = cam["achieved_error"][band].as_f64().expect("number");
        assert!(
            (got / expect[b] - 1.0).abs() < 1e-12,
            "{band}: {got} vs {}",
            expect[b]
        );
    }
    let t = spec.sensors[0].stderr_target.expect("target");
    assert_eq!(
        cam["target_met"].as_bool(),
        Some(rounds::target_met(&pass, &t, &render.views[0].bands))
    );

    // No target: spp only.
    let fish = &sensors[1]["views"][0];
    assert_eq!(fish["spp_used"], 8);
    assert!(fish.get("target").is_none() && fish.get("achieved_error").is_none());

    // The brf directions: per pixel (one value each), in both bands.
    let dirs = sensors[2]["views"].as_array().expect("views");
    assert_eq!(dirs.len(), 3);
    for (k, v) in dirs.iter().enumerate() {
        assert_eq!(v["exr"], "");
        assert_eq!(v["spp_used"], 64);
        assert_eq!(v["target"]["per_pixel"], true);
        assert_eq!(v["target"]["max_spp"], 128);
        let expect = rounds::achieved_error(&pass, &render.views[2 + k].bands, true);
        let red = v["achieved_error"]["red"].as_f64().expect("number");
        assert!((red / expect[0] - 1.0).abs() < 1e-12);
        let tir = v["achieved_error"]["tir"].as_f64().expect("number");
        assert!((tir / expect[1] - 1.0).abs() < 1e-12);
        // π · 0.0005 = 0.00157 > 0.001: not met (the render stopped at its cap).
        assert_eq!(v["target_met"], false);
    }
}

/// A render that does not give a fisheye its gap image is refused, not written half.
#[test]
fn a_fisheye_view_without_a_gap_image_is_an_output_error() {
    struct NoGap;
    impl Renderer for NoGap {
        fn backend(&self) -> &'static str {
            "nogap"
        }
        fn device(&self) -> String {
            String::new()
        }
        fn render(
            &mut self,
            scene: &Scene,
            pass: &Pass,
            p: &dyn Progress,
        ) -> sylva_render::Result<Render> {
            let mut r = Synthetic.render(scene, pass, p)?;
            for v in &mut r.views {
                v.gap = None;
            }
            Ok(r)
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let out = dir.path().join("out");
    let opts = RunOptions {
        output: Some(out.clone()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    match sylva_exp::run::run(&exp, &mut NoGap, &opts) {
        Err(sylva_exp::Error::Output { message, .. }) => {
            assert!(message.contains("gap image"), "{message}")
        }
        other => panic!("expected an output error, got {other:?}"),
    }
    assert!(!out.join("run.json").exists());
}

/// End to end with the CPU reference renderer: an upward fisheye under a leaf layer gives
/// ring gap fractions near Beer's law, a camera looking at the horizon has sky no-data pixels
/// that the image mean skips, a target stops between its first round and its cap, and a brf
/// sensor writes a finite BRF per direction.
#[test]
fn cpu_render_of_every_new_sensor_kind() {
    const CPU_EXP: &str = r#"
name: cpu-sensors
seed: 4
scene:
  extent: [[0, 4], [0, 4]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: layer
      leaf_cloud:
        shape: {box: {size: [4, 4, 1]}}
        offset: [0, 0, 1]
        leaf: {shape: square, size: 0.05, lad: spherical}
        lai: 1
        material: black
      placement: {at: [[2, 2]]}
materials:
  soil: {optics: {vis: {reflectance: 0.3}}}
  black: {optics: {vis: {reflectance: 0.0}}}
bands:
  vis: {range_um: [0.6, 0.7], direct_fraction: 0.0}
illumination: {sun: {zenith: 30, azimuth: 0}}
sensors:
  hemi:
    fisheye: {position: [2, 2, 0.1], direction: up, pixels: 32, rings: 3}
    spp: 32
  horizon:
    perspective: {position: [2, 2, 3], look: [0, 1, 0], up: [0, 0, 1], fov: 60, pixels: [12, 8]}
    stderr_target: {brf: 0.5, max_spp: 8}
    spp: 2
  dirs:
    brf: {cells: 8, directions: [[0, 0], [40, 90]]}
    spp: 4
output: out
"#;
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, CPU_EXP).expect("write");
    let exp = sylva_exp::load(&file).expect("valid");
    let out = dir.path().join("out");
    let opts = RunOptions {
        output: Some(out.clone()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    sylva_exp::run::run(&exp, &mut cpu, &opts).expect("cpu run");

    // Beer's law for black spherical leaves, LAI 1: P(θ) = exp(−0.5 / cos θ), averaged over
    // each 30° ring by the pixels' solid angles (∝ sin θ in the equidistant projection). The
    // tolerance allows for the leaves' finite size and the layer's one random realisation.
    let rows = csv_rows(&out.join("hemi.gap.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows[1..3] {
        let (lo, hi) = (num(&r[1]).to_radians(), num(&r[2]).to_radians());
        let n = 200;
        let (mut s, mut w) = (0.0, 0.0);
        for i in 0..n {
            let t = lo + (hi - lo) * (i as f64 + 0.5) / n as f64;
            s += (-0.5 / t.cos()).exp() * t.sin().max(1e-9);
            w += t.sin().max(1e-9);
        }
        let beer = s / w;
        let gap = num(&r[4]);
        eprintln!("ring {}: gap {gap} ± {}, Beer {beer}", r[0], r[5]);
        assert!(
            (gap - beer).abs() < 0.08,
            "ring {r:?}: gap {gap}, Beer {beer}"
        );
    }
    // The outer ring (60–90°) sees almost no sky.
    assert!(num(&rows[3][4]) < 0.2, "{:?}", rows[3]);

    let text = std::fs::read_to_string(out.join("run.json")).expect("run.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    let horizon = &json["sensors"][1]["views"][0];
    let spp = horizon["spp_used"].as_u64().expect("spp");
    assert!((2..=8).contains(&spp), "{spp}");
    let nodata = horizon["nodata_pixels"].as_u64().expect("nodata");
    assert!(
        nodata > 0 && nodata < 96,
        "the upper rows see the sky: {nodata}"
    );
    let img = exr::prelude::read_all_flat_layers_from_file(out.join("horizon.exr")).expect("exr");
    let vis = channel(&img, "vis");
    assert_eq!(vis.iter().filter(|v| v.is_nan()).count() as u64, nodata);
    assert!(vis[..12].iter().all(|v| v.is_nan()), "the top row is sky");
    let summary = csv_rows(&out.join("summary.csv"));
    let h = summary.iter().find(|r| r[0] == "horizon").expect("row");
    assert!(num(&h[5]).is_finite());

    let brf = csv_rows(&out.join("dirs.brf.csv"));
    assert_eq!(brf.len(), 3);
    for r in &brf[1..] {
        assert_eq!(r[5], "brf");
        let (v, se) = (num(&r[6]), num(&r[7]));
        assert!(v > 0.0 && v < 0.3 && se > 0.0 && se < 0.1, "{r:?}");
    }
}
