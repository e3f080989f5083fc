//! End-to-end tests of the `sylva` command line: the README's experiment, outputs, determinism,
//! scene files, backend fallback and bad input.

mod util;

use std::path::Path;
use util::*;

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn help_lists_every_subcommand_with_examples() {
    let text = ok(&sylva(&["--help"]));
    for cmd in [
        "generate",
        "render",
        "run",
        "validate",
        "schema",
        "devices",
        "bench",
        "Examples:",
    ] {
        assert!(text.contains(cmd), "--help lacks {cmd}:\n{text}");
    }
}

#[test]
fn the_default_experiment_runs_end_to_end_and_writes_every_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let text = ok(&sylva(&[
        "run",
        "scenes/default.yaml",
        "--backend",
        "cpu",
        "--spp",
        "2",
        "-q",
        "--output",
        out.to_str().expect("utf-8"),
    ]));
    assert!(text.contains("rendered"), "{text}");
    let names: Vec<String> = std::fs::read_dir(&out)
        .expect("output folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    for want in ["summary.csv", "run.json"] {
        assert!(names.iter().any(|n| n == want), "no {want} in {names:?}");
    }
    assert!(
        names.iter().any(|n| n.ends_with(".exr")),
        "no EXR in {names:?}"
    );
    assert!(
        names.iter().any(|n| n.ends_with(".png")),
        "no PNG in {names:?}"
    );
    assert!(
        !names.iter().any(|n| n.contains(".tmp")),
        "temporary files left: {names:?}"
    );
    let run: serde_json::Value =
        serde_json::from_slice(&read(&out.join("run.json"))).expect("run.json is JSON");
    assert_eq!(run["backend"], "cpu", "{run}");
    // Every top-level stage is recorded once, in order, and their sum is run.json's
    // `stages_seconds`, which cannot exceed the process's wall time up to run.json (the process
    // start is read to 10 ms). The backend was set up (and the Planck tables built) while the
    // scene was generated, and the scene hashed while it rendered: those stages are marked so
    // and left out of the sum, which counts the wait for the setup instead.
    let timings = run["timings"].as_array().expect("timings");
    let during: Vec<(&str, &str)> = timings
        .iter()
        .filter_map(|t| Some((t["stage"].as_str()?, t["during"].as_str()?)))
        .collect();
    assert_eq!(
        during,
        [
            ("backend_setup", "generate"),
            ("planck_tables", "generate"),
            ("scene_hash", "render")
        ],
        "{run}"
    );
    let top: Vec<(&str, f64)> = timings
        .iter()
        .filter(|t| {
            sylva_render::counts_in_total(t["stage"].as_str().unwrap(), t["during"].as_str())
        })
        .map(|t| (t["stage"].as_str().unwrap(), t["seconds"].as_f64().unwrap()))
        .collect();
    let names: Vec<&str> = top.iter().map(|(s, _)| *s).collect();
    assert_eq!(
        names,
        [
            "process_start",
            "load",
            "generate",
            "backend_wait",
            "check_render",
            "render",
            "write_outputs"
        ],
        "{run}"
    );
    let sum: f64 = top.iter().map(|(_, t)| t).sum();
    let stages = run["stages_seconds"].as_f64().expect("stages_seconds");
    let wall = run["wall_seconds"].as_f64().expect("wall_seconds");
    assert!((sum - stages).abs() < 1e-9, "{sum} vs {stages}");
    assert!(stages <= wall + 0.03, "stages {stages} s > wall {wall} s");
    let summary = String::from_utf8(read(&out.join("summary.csv"))).expect("utf-8");
    assert!(
        summary.starts_with("sensor,view_zenith,view_azimuth,band,quantity,value,stderr"),
        "{summary}"
    );
    assert!(
        summary.contains(",bt,") && summary.contains(",brf,"),
        "{summary}"
    );
}

#[test]
fn cpu_images_are_bit_identical_for_any_thread_count_and_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut outputs = Vec::new();
    for (i, threads) in ["1", "2", "2"].into_iter().enumerate() {
        let out = dir.path().join(format!("t{i}"));
        ok(&sylva(&[
            "run",
            "scenes/validation/periodic-tile.yaml",
            "--backend",
            "cpu",
            "--spp",
            "4",
            "-q",
            "--threads",
            threads,
            "--output",
            out.to_str().expect("utf-8"),
        ]));
        outputs.push(out);
    }
    for name in ["nadir.exr", "oblique.exr", "summary.csv", "nadir.png"] {
        let a = read(&outputs[0].join(name));
        for o in &outputs[1..] {
            assert!(a == read(&o.join(name)), "{name} differs between runs");
        }
    }
}

#[test]
fn a_generated_scene_file_renders_the_same_as_the_generated_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let glb = dir.path().join("scene.glb");
    let text = ok(&sylva(&[
        "generate",
        "scenes/validation/periodic-tile.yaml",
        "-o",
        glb.to_str().expect("utf-8"),
    ]));
    assert!(text.contains("instances"), "{text}");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let common = ["--backend", "cpu", "--spp", "2", "-q"];
    let mut render = vec![
        "render",
        "scenes/validation/periodic-tile.yaml",
        "--scene",
        glb.to_str().expect("utf-8"),
    ];
    render.extend(common);
    render.extend(["--output", a.to_str().expect("utf-8")]);
    ok(&sylva(&render));
    let mut run = vec!["run", "scenes/validation/periodic-tile.yaml"];
    run.extend(common);
    run.extend(["--output", b.to_str().expect("utf-8")]);
    ok(&sylva(&run));
    assert!(read(&a.join("nadir.exr")) == read(&b.join("nadir.exr")));
}

#[test]
fn schema_prints_the_json_schema_and_flatten_writes_a_viewer_copy() {
    let schema: serde_json::Value =
        serde_json::from_str(&ok(&sylva(&["schema"]))).expect("`sylva schema` prints JSON");
    assert_eq!(schema["title"], "Sylva experiment file");
    assert!(schema["properties"]["scene"].is_object(), "{schema}");

    let dir = tempfile::tempdir().expect("tempdir");
    let glb = dir.path().join("scene.glb");
    let text = ok(&sylva(&[
        "generate",
        "scenes/validation/periodic-tile.yaml",
        "-o",
        glb.to_str().expect("utf-8"),
        "--flatten",
    ]));
    let flat = dir.path().join("scene.flat.glb");
    assert!(text.contains("flattened copy for viewers"), "{text}");
    let scene = sylva_scene::glb::read(&glb).expect("the scene file reads back");
    let bytes = read(&flat);
    assert_eq!(bytes, sylva_scene::glb::to_bytes_flattened(&scene).unwrap());
    let nodes = scene.stats().instances;
    assert!(text.contains(&format!("{nodes} nodes")), "{text}");
    // Rendering the flattened copy is refused with a reason.
    let out = sylva(&[
        "render",
        "scenes/validation/periodic-tile.yaml",
        "--scene",
        flat.to_str().expect("utf-8"),
        "--backend",
        "cpu",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a flattened export for viewers"), "{err}");
}

#[test]
fn auto_falls_back_to_the_cpu_and_says_so() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("o");
    let res = std::process::Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args([
            "run",
            "scenes/validation/lambertian-plane.yaml",
            "--spp",
            "1",
            "-q",
            "--output",
        ])
        .arg(&out)
        .current_dir(root())
        .env("SYLVA_VK_FAULT", "no_device")
        .output()
        .expect("runs");
    ok(&res);
    let run: serde_json::Value =
        serde_json::from_slice(&read(&out.join("run.json"))).expect("JSON");
    assert_eq!(run["backend"], "cpu");
    assert!(run.to_string().contains("rendered on cpu"), "{run}");
}

/// Runs `sylva validate` on `yaml` (written into a temporary folder) and returns stderr,
/// asserting a non-zero exit without a panic.
fn rejected(yaml: &str) -> String {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("bad.yaml");
    std::fs::write(&file, yaml).expect("write");
    let out = sylva(&["validate", file.to_str().expect("utf-8")]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "accepted:\n{yaml}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("internal error"),
        "{stderr}"
    );
    assert!(
        stderr.contains("bad.yaml:"),
        "the error names no file: {stderr}"
    );
    stderr
}

const GOOD: &str = "\
seed: 1
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        offset: [0, 0, 2]
        leaf: {shape: square, size: 0.1, lad: spherical}
        lai: 2
        material: leaf
      placement: {at: [[5, 5]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.05}}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {zenith: 0, azimuth: 0, resolution: 1}
    spp: 4
output: out
";

#[test]
fn the_good_fixture_validates() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("good.yaml");
    std::fs::write(&file, GOOD).expect("write");
    ok(&sylva(&["validate", file.to_str().expect("utf-8")]));
}

#[test]
fn bad_input_names_the_file_line_and_field() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "rho + tau > 1",
            "transmittance: 0.05}",
            "transmittance: 0.95}",
            "materials.leaf.optics.red",
        ),
        (
            "unknown material",
            "material: leaf\n",
            "material: bark\n",
            "bark",
        ),
        ("zero spp", "spp: 4", "spp: 0", "spp"),
        (
            "missing file",
            "placement: {at: [[5, 5]]}",
            "placement: {file: nowhere.csv}",
            "nowhere.csv",
        ),
        ("negative LAI", "lai: 2", "lai: -2", "lai"),
        (
            "NaN",
            "reflectance: 0.1}}}\n  leaf",
            "reflectance: .nan}}}\n  leaf",
            "reflectance",
        ),
        ("unknown key", "spp: 4", "spp: 4\n    spf: 3", "spf"),
        ("malformed YAML", "bands:\n", "bands: [\n", ""),
    ];
    for (what, from, to, field) in cases {
        assert!(GOOD.contains(from), "{what}: fixture lacks {from:?}");
        let stderr = rejected(&GOOD.replacen(from, to, 1));
        assert!(
            stderr.contains(field),
            "{what}: error does not name {field:?}: {stderr}"
        );
        let has_line = stderr
            .split("bad.yaml:")
            .nth(1)
            .is_some_and(|r| r.chars().next().is_some_and(|c| c.is_ascii_digit()));
        assert!(has_line, "{what}: error names no line: {stderr}");
    }
}

#[test]
fn tree_writes_an_obj_with_leaf_and_trunk_materials() {
    let dir = tempfile::tempdir().expect("tempdir");
    let obj = dir.path().join("t.obj");
    let text = ok(&sylva(&[
        "tree",
        "-o",
        obj.to_str().expect("utf-8"),
        "--height",
        "3",
        "--crown-base",
        "1",
        "--crown-diameter",
        "1",
        "--lai",
        "1",
    ]));
    assert!(text.contains("triangles"), "{text}");
    let body = String::from_utf8(read(&obj)).expect("utf-8");
    assert!(
        body.contains("usemtl leaf") && body.contains("usemtl trunk"),
        "materials missing"
    );
    assert!(dir.path().join("t.mtl").exists());
}

#[test]
fn sweep_then_merge_of_one_shard_gives_the_table() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("lut");
    let o = out.to_str().expect("utf-8");
    let text = ok(&sylva(&[
        "sweep",
        "scenes/sweeps/lambertian-grid.yaml",
        "--backend",
        "cpu",
        "--spp",
        "1",
        "-q",
        "--shard",
        "0/1",
        "-o",
        o,
    ]));
    assert!(text.contains("swept points"), "{text}");
    ok(&sylva(&["sweep-merge", o]));
    let table = String::from_utf8(read(&out.join("sweep.csv"))).expect("utf-8");
    assert!(table.lines().count() > 10, "{table}");
}

#[test]
fn a_sweep_on_two_vulkan_workers_writes_the_one_device_table() {
    // Two workers on the same ray-tracing device (lavapipe in CI) stand in for two GPUs.
    let Some(r) = vulkan() else { return };
    let device = sylva_render::Renderer::device(&r);
    drop(r);
    let name = if device.to_lowercase().contains("llvmpipe") {
        "lavapipe".to_string()
    } else {
        "0".to_string()
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |devices: &str, out: &Path| {
        ok(&sylva(&[
            "sweep",
            "scenes/sweeps/lambertian-grid.yaml",
            "--backend",
            "vulkan",
            "--device",
            devices,
            "--spp",
            "2",
            "-q",
            "-o",
            out.to_str().expect("utf-8"),
        ]))
    };
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    run(&name, &one);
    let text = run(&format!("{name},{name}"), &two);
    assert!(text.contains("swept points 0..24 of 24"), "{text}");
    assert_eq!(read(&one.join("sweep.csv")), read(&two.join("sweep.csv")));

    // A list with an empty entry, and several devices on the cpu backend, are refused.
    for (backend, devices, why) in [
        ("vulkan", "0,", "entry 2"),
        ("cpu", "0,1", "needs --backend vulkan"),
    ] {
        let out = sylva(&[
            "sweep",
            "scenes/sweeps/lambertian-grid.yaml",
            "--backend",
            backend,
            "--device",
            devices,
            "-q",
            "-o",
            dir.path().join("bad").to_str().expect("utf-8"),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(why), "{err}");
    }
}

#[test]
fn bench_samples_per_launch_changes_the_launches_not_the_image() {
    let Some(vk) = vulkan() else { return };
    let device = vk.device_info().index.to_string();
    drop(vk);
    let dir = tempfile::tempdir().expect("tempdir");
    let row = |extra: &[&str], name: &str| -> serde_json::Value {
        let out = dir.path().join(name);
        let mut args = vec![
            "bench",
            "--trees",
            "40",
            "--backend",
            "vulkan",
            "--device",
            &device,
            "--pixels",
            "16",
            "--spp",
            "3",
            "--progress",
            "none",
            "--output",
        ];
        args.push(out.to_str().expect("utf-8"));
        args.extend_from_slice(extra);
        ok(&sylva(&args));
        let rows: serde_json::Value = serde_json::from_slice(&read(&out)).expect("bench JSON");
        rows[0].clone()
    };
    let whole = row(&[], "whole.json");
    let single = row(&["--samples-per-launch", "1"], "single.json");
    // 16 × 16 pixels, one sample a launch.
    assert_eq!(single["paths_per_launch"], 256, "{single}");
    assert_ne!(whole["paths_per_launch"], single["paths_per_launch"]);
    // Each sample keeps its random stream, so the image means are the same to the bit.
    assert_eq!(whole["image_brf"], single["image_brf"]);
    assert_eq!(whole["spp"], 3);
}
