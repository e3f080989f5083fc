//! Every YAML example of docs/EXPERIMENTS.md and every experiment under scenes/ loads, and the
//! bundled scenes that the README and the benchmark run build the scene they describe.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn yaml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("listable folder").flatten() {
        let p = entry.path();
        if p.is_dir() {
            yaml_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "yaml" || e == "yml") {
            out.push(p);
        }
    }
}

#[test]
fn every_scene_file_loads() {
    let mut files = Vec::new();
    yaml_files(&root().join("scenes"), &mut files);
    files.sort();
    assert!(files.len() >= 10, "found only {files:?}");
    let mut failures = Vec::new();
    for f in &files {
        match sylva_exp::load(f) {
            Ok(_) => {}
            // Sweep files (a `sweep:` block, read by `sylva sweep`) must be valid experiments
            // apart from that block, which a plain run refuses.
            Err(sylva_exp::Error::Invalid(d))
                if d.0.len() == 1
                    && d.0[0].path == "sweep"
                    && d.0[0].message.contains("sylva sweep") => {}
            Err(e) => failures.push(format!("{e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    for needed in [
        "scenes/default.yaml",
        "scenes/bench/forest385-cpu.yaml",
        "scenes/validation/lambertian-plane.yaml",
        "scenes/validation/bi-lambertian-sheet.yaml",
        "scenes/validation/beer-law-lai1.yaml",
        "scenes/validation/rami-het01.yaml",
        "scenes/validation/periodic-tile.yaml",
        "scenes/validation/open-3x3.yaml",
        "scenes/validation/thermal-flat-ground.yaml",
        "scenes/validation/isothermal-enclosure.yaml",
    ] {
        assert!(root().join(needed).is_file(), "{needed} is missing");
    }
}

/// The ```yaml blocks of a Markdown file.
fn yaml_blocks(text: &str) -> Vec<(usize, String)> {
    let mut blocks = Vec::new();
    let mut current: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match &mut current {
            None if line.trim_start().starts_with("```yaml") => {
                current = Some((i + 2, String::new()))
            }
            Some(_) if line.trim_start().starts_with("```") => {
                blocks.push(current.take().expect("open block"))
            }
            Some((_, body)) => {
                body.push_str(line);
                body.push('\n');
            }
            None => {}
        }
    }
    blocks
}

#[test]
fn every_yaml_example_of_the_docs_loads() {
    let doc = root().join("docs/EXPERIMENTS.md");
    let text = std::fs::read_to_string(&doc).expect("docs/EXPERIMENTS.md");
    let blocks = yaml_blocks(&text);
    assert!(blocks.len() >= 2, "expected the complete examples");
    for (line, body) in &blocks {
        // Relative paths in the examples are relative to docs/.
        let as_file = root()
            .join("docs")
            .join(format!("example-at-line-{line}.yaml"));
        if let Err(e) = sylva_exp::from_str(body, &as_file) {
            panic!("docs/EXPERIMENTS.md block at line {line} does not load:\n{e}");
        }
    }
}

#[test]
fn the_contract_example_is_documented_verbatim() {
    // The first example of the user contract must be in the project's reference unchanged.
    let text = std::fs::read_to_string(root().join("docs/EXPERIMENTS.md")).expect("docs");
    let blocks = yaml_blocks(&text);
    let contract = &blocks[0].1;
    for key in [
        "random: {count: 385, min_distance: 3.0}",
        "principal_plane: {zeniths: [-75, 75, 5]}",
        "output: out/forest385",
    ] {
        assert!(contract.contains(key), "{key}");
    }
    let exp = sylva_exp::from_str(contract, &root().join("docs/x.yaml")).expect("loads");
    assert_eq!(exp.sensors[1].views.len(), 31);
    assert_eq!(exp.sensors[1].views[0].label, "vz-75");
}

#[test]
fn the_default_experiment_builds_its_forest() {
    let exp = sylva_exp::load(&root().join("scenes/default.yaml")).expect("loads");
    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["red", "nir", "tir"]);
    let scene = exp.build_scene().expect("default scene builds");
    let stats = scene.stats();
    assert_eq!(stats.meshes, 2, "ground and one crown mesh");
    assert_eq!(stats.instances, 1 + 12);
    // Leaf area index: 12 crowns of LAI 3 over the crown cross-section π 1.5², on 400 m².
    let leaf = stats
        .materials
        .iter()
        .find(|m| m.material == "leaf")
        .expect("leaf stats");
    let expected = 12.0 * 3.0 * std::f64::consts::PI * 1.5 * 1.5 / 400.0;
    assert!(
        (leaf.area_index / expected - 1.0).abs() < 0.01,
        "{} vs {expected}",
        leaf.area_index
    );
}

#[test]
fn the_benchmark_scene_is_one_crown_instanced_385_times() {
    let exp = sylva_exp::load(&root().join("scenes/bench/forest385-cpu.yaml")).expect("loads");
    let scene = exp.build_scene().expect("benchmark scene builds");
    let stats = scene.stats();
    assert_eq!(stats.instances, 1 + 385);
    assert_eq!(stats.unique_triangles, 2 + 3769 * 2);
    let spec = exp.render_spec(None);
    assert_eq!(spec.sensors[0].spp, 64);
    assert_eq!(scene.tile.boundary, sylva_scene::Boundary::Periodic);
}
