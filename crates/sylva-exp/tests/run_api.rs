//! The in-memory run API against the files: on the CPU reference renderer, `execute` gives a
//! `RunResult` whose images are the written EXR channels bit for bit, whose summary, tables
//! and metadata are `summary.csv`, the table files and `run.json`, and `render_scene` writes
//! the same bytes as `execute` then `write_outputs`.

use std::collections::BTreeMap;
use std::path::Path;
use sylva_exp::{execute, ExecuteOptions, Experiment, RunOptions, RunResult, SensorTable};
use sylva_render::NoProgress;

/// Every kind of output: an orthographic map (EXR, GeoTIFF, reflective and thermal quick
/// looks), a principal-plane sweep (anisotropy rows), a fisheye (gap channels and table), a
/// perspective camera and a brf sensor (its table), with a thermal band's band-centre channel.
const EXP: &str = r#"
seed: 11
crs: EPSG:32650
scene:
  extent: [[500000, 500004], [4000000, 4000004]]
  boundary: periodic
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        offset: [0, 0, 1.5]
        leaf: {shape: disc, radius: 0.08, lad: spherical}
        lai: 2
        material: leaf
      placement: {at: [[500002, 4000002]]}
materials:
  soil:
    optics: {red: {reflectance: 0.1}, nir: {reflectance: 0.25}, tir: {emissivity: 0.95}}
    temperature: {sunlit: 310, shaded: 300}
  leaf:
    optics:
      red: {reflectance: 0.05, transmittance: 0.03}
      nir: {reflectance: 0.45, transmittance: 0.4}
      tir: {emissivity: 0.98}
    temperature: 302
bands:
  red: {range_um: [0.62, 0.69], direct_fraction: 0.8}
  nir: {range_um: [0.78, 0.9], direct_fraction: 0.8}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250, band_centre: true}}
illumination: {sun: {zenith: 30, azimuth: 135}}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0}
    resolution: 0.5
    spp: 2
  pp:
    principal_plane: {zeniths: [-30, 30, 30]}
    resolution: 1
    spp: 2
  hemi:
    fisheye: {position: [500002, 4000002, 0.2], direction: up, pixels: 12, rings: 3}
    spp: 2
  cam:
    perspective: {position: [500002, 3999998, 3], look: [0, 1, -0.5], up: [0, 0, 1], fov: 50, pixels: [8, 6]}
    spp: 2
  dirs:
    brf: {cells: 4, directions: [[0, 0], [40, 90]]}
    spp: 2
output: out
"#;

fn experiment(dir: &Path) -> Experiment {
    let file = dir.join("exp.yaml");
    std::fs::write(&file, EXP).expect("write");
    sylva_exp::load(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn cpu_result(exp: &Experiment, scene: &sylva_scene::Scene) -> RunResult {
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(2));
    execute(exp, scene, &mut cpu, &ExecuteOptions::new(&NoProgress))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The channels of an EXR file by name, as bits.
fn exr_channels(path: &Path) -> BTreeMap<String, Vec<u32>> {
    let img = exr::prelude::read_all_flat_layers_from_file(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    img.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| {
            let bits = c.sample_data.values_as_f32().map(f32::to_bits).collect();
            (c.name.to_string(), bits)
        })
        .collect()
}

/// `run.json` without what depends on the clock.
fn without_timings(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().expect("an object");
    for k in ["timings", "stages_seconds", "wall_seconds"] {
        assert!(o.remove(k).is_some(), "no `{k}`");
    }
    v
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn the_in_memory_result_is_what_the_files_hold() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let scene = exp.build_scene().expect("scene");
    let result = cpu_result(&exp, &scene);
    let out = dir.path().join("out");
    let report = result.write(&out).unwrap_or_else(|e| panic!("{e}"));

    // Images: every EXR channel is the result's, bit for bit, and nothing else.
    let mut exrs = 0;
    for s in &result.sensors {
        for v in &s.views {
            let Some(file) = &v.exr_file else {
                assert!(v.bands.is_empty(), "a brf direction has no images");
                continue;
            };
            exrs += 1;
            let read = exr_channels(&out.join(file));
            let mine: BTreeMap<String, Vec<u32>> = v
                .channels()
                .map(|(_, c)| {
                    (
                        c.name.clone(),
                        c.values.iter().map(|x| x.to_bits()).collect(),
                    )
                })
                .collect();
            assert_eq!(
                read.keys().collect::<Vec<_>>(),
                mine.keys().collect::<Vec<_>>(),
                "{file}"
            );
            for (name, bits) in &mine {
                assert_eq!(bits.len(), (v.width * v.height) as usize, "{file} {name}");
                assert!(read[name] == *bits, "{file}: channel {name} differs");
            }
            // The value and its error are the band's first two channels.
            for b in &v.bands {
                assert_eq!(b.value().len(), b.stderr().len());
            }
        }
    }
    assert_eq!(exrs, 1 + 3 + 1 + 1, "nadir, three pp views, hemi, cam");
    let hemi = &result.sensors[2].views[0];
    assert_eq!(
        hemi.gap.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
        ["gap", "gap.stderr"]
    );
    let tir = &result.sensors[0].views[0].bands[2];
    assert_eq!(
        tir.channels
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>(),
        [
            "tir.bt",
            "tir.stderr",
            "tir.radiance",
            "tir.radiance.stderr",
            "tir.bt_band_centre"
        ]
    );

    // summary.csv is the rows, under the one column list.
    let csv = std::fs::read_to_string(out.join("summary.csv")).expect("summary.csv");
    assert_eq!(csv, sylva_exp::summary::summary_csv(&result.summary));
    assert_eq!(report.summary, result.summary);
    assert!(csv.starts_with(&sylva_exp::SUMMARY_COLUMNS.join(",")));
    let quantities: Vec<&str> = result.summary.iter().map(|r| r.quantity.as_str()).collect();
    assert!(quantities.contains(&"da") && quantities.contains(&"bt_band_centre"));

    // The tables.
    let Some(SensorTable::Gap(rings)) = &result.sensors[2].table else {
        panic!("the fisheye has its gap table");
    };
    let gap_csv = std::fs::read_to_string(out.join("hemi.gap.csv")).expect("gap.csv");
    let lines: Vec<&str> = gap_csv.lines().skip(1).collect();
    assert_eq!(lines.len(), rings.len());
    for (line, r) in lines.iter().zip(rings) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(num(f[3]) as u64, r.pixels);
        assert!((num(f[4]) - r.gap_fraction).abs() <= 5e-9, "{line}");
    }
    let Some(SensorTable::Brf(rows)) = &result.sensors[4].table else {
        panic!("the brf sensor has its table");
    };
    let brf_csv = std::fs::read_to_string(out.join("dirs.brf.csv")).expect("brf.csv");
    assert_eq!(brf_csv.lines().count(), 1 + rows.len());
    assert_eq!(rows.len(), 2 * 3, "two directions, three bands");
    for (line, r) in brf_csv.lines().skip(1).zip(rows) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!((f[4], f[5]), (r.band.as_str(), r.quantity.as_str()));
        assert!(
            (num(f[6]) - r.value).abs() <= 5e-9 * r.value.abs().max(1.0),
            "{line}"
        );
    }

    // run.json is the metadata, but for the clock.
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("run.json")).expect("run.json"))
            .expect("JSON");
    let stages: Vec<&str> = json["timings"]
        .as_array()
        .expect("timings")
        .iter()
        .map(|t| t["stage"].as_str().expect("stage"))
        .collect();
    assert_eq!(stages.first(), Some(&"check_render"));
    assert_eq!(stages.last(), Some(&"write_outputs"));
    let meta = serde_json::to_value(&result.metadata).expect("serialises");
    assert_eq!(without_timings(json), without_timings(meta));
    assert_eq!(report.files.last(), Some(&out.join("run.json")));
}

#[test]
fn render_scene_writes_what_execute_then_write_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let scene = exp.build_scene().expect("scene");
    let a = dir.path().join("a");
    cpu_result(&exp, &scene).write(&a).expect("write");
    let b = dir.path().join("b");
    let mut cpu = sylva_cpu::CpuRenderer::new(Some(1));
    let opts = RunOptions {
        output: Some(b.clone()),
        execute: ExecuteOptions::new(&NoProgress),
    };
    let report = sylva_exp::render_scene(&exp, &scene, &mut cpu, &opts).expect("render_scene");
    let names: Vec<String> = report
        .outputs
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().any(|n| n == "nadir.tif") && names.iter().any(|n| n == "cam.png"));
    for name in &names {
        if name == "run.json" {
            continue;
        }
        let x = std::fs::read(a.join(name)).expect("a");
        let y = std::fs::read(b.join(name)).expect("b");
        assert!(x == y, "{name} differs");
    }
    let mut listed_a: Vec<_> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let mut listed_b: Vec<_> = std::fs::read_dir(&b)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    listed_a.sort();
    listed_b.sort();
    assert_eq!(listed_a, listed_b);
    assert_eq!(listed_b.len(), names.len(), "every file is reported once");
}

#[test]
fn a_scene_reused_for_new_optics_equals_a_fresh_build() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path());
    let file = dir.path().join("bright.yaml");
    std::fs::write(&file, EXP.replace("reflectance: 0.45", "reflectance: 0.5")).expect("write");
    let bright = sylva_exp::load(&file).expect("valid");
    let file = dir.path().join("dense.yaml");
    std::fs::write(&file, EXP.replace("lai: 2", "lai: 3")).expect("write");
    let dense = sylva_exp::load(&file).expect("valid");
    assert_eq!(
        exp.geometry_key(),
        bright.geometry_key(),
        "optics change no geometry"
    );
    assert_ne!(exp.geometry_key(), dense.geometry_key(), "LAI does");
    let mut scene = exp.build_scene().expect("scene");
    let fresh = bright.build_scene().expect("scene");
    assert_ne!(scene.content_hash(), fresh.content_hash());
    bright.set_materials(&mut scene).expect("materials");
    assert_eq!(scene.content_hash(), fresh.content_hash());
    assert_eq!(scene.geometry_hash(), fresh.geometry_hash());
}
