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
        "scenes/forest385.yaml",
        "scenes/oasis.yaml",
        "scenes/oasis-airborne.yaml",
        "scenes/forest385-brf.yaml",
        "scenes/validation/fisheye-beer.yaml",
        "scenes/perf/trees-50k.yaml",
        "scenes/perf/trees-100k.yaml",
        "scenes/perf/trees-200k.yaml",
        "scenes/perf/trees-300k.yaml",
        "scenes/bench/generate-300k.yaml",
        "scenes/data/oasis-dem.asc",
        "scenes/data/oasis-trees.csv",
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

#[test]
fn forest385_generates_385_trees_and_its_sensors() {
    let exp = sylva_exp::load(&root().join("scenes/forest385.yaml")).expect("loads");
    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["red", "nir", "tir"]);
    assert_eq!(exp.bands[2].range_um, Some([7.5, 14.0]));
    let pixels = |i: usize| {
        let sylva_render::SensorKind::Orthographic { resolution_m, .. } = exp.sensors[i].kind
        else {
            panic!("sensor {i} is orthographic");
        };
        (100.0 / resolution_m).round()
    };
    assert_eq!((pixels(0), pixels(1)), (500.0, 100.0));
    assert_eq!(exp.sensors[2].views.len(), 31);
    let (scene, report) = exp.build_scene_with_report().expect("builds");
    let trees = &report.objects[0];
    assert_eq!((trees.instances, trees.meshes), (385, 4));
    assert_eq!(scene.instances.len(), 1 + 385);
    let lai = trees.lai.expect("crown LAI");
    assert!((lai / 3.0 - 1.0).abs() < 0.01, "{lai}");
}

#[test]
fn oasis_generates_corn_and_tree_belts_at_the_paper_lai() {
    let exp = sylva_exp::load(&root().join("scenes/oasis.yaml")).expect("loads");
    assert_eq!((exp.sun.zenith_deg, exp.sun.azimuth_deg), (34.4, 122.8));
    let views = &exp.sensors[0].views;
    assert_eq!(views.len(), 11);
    assert!(views.iter().all(|v| v.azimuth_deg == 120.0));
    assert_eq!(views[10].zenith_deg, 50.0);
    let (scene, report) = exp.build_scene_with_report().expect("builds");
    let corn = &report.objects[0];
    let lai = corn.lai.expect("corn LAI");
    assert!((lai / 2.6 - 1.0).abs() < 0.01, "corn LAI {lai}");
    let incl = corn.mean_inclination_deg.expect("corn inclination");
    assert!((incl - 57.3).abs() < 2.0, "corn inclination {incl}");
    // 100 rows across 50 m, 144 plants along 36 m.
    assert_eq!(corn.instances, 100 * 144);
    let trees = &report.objects[1];
    let lai = trees.lai.expect("tree LAI");
    assert!((lai / 5.7 - 1.0).abs() < 0.01, "tree LAI {lai}");
    let incl = trees.mean_inclination_deg.expect("tree inclination");
    assert!((incl - 26.76).abs() < 1.0, "tree inclination {incl}");
    assert_eq!(trees.instances, 66);
    // Every tree stands on the terrain and is scaled to the listed 8.4 m.
    let g = scene.ground_mesh.expect("terrain");
    assert_eq!(scene.origin, [0.0, 0.0, -1.0]);
    assert!(scene.meshes[g as usize].triangles.len() > 4000);
    for i in scene
        .instances
        .iter()
        .filter(|i| scene.meshes[i.mesh as usize].name.starts_with("tree_belts"))
    {
        let b = scene.meshes[i.mesh as usize]
            .bounds()
            .transformed(&i.transform);
        let top = b.max.z - i.transform.translation.z;
        assert!((top - 8.4).abs() < 1e-3, "tree top {top}");
        // World height = local + origin (the floor of the DEM's lowest point, −1 m here).
        let z = i.transform.translation.z as f64 + scene.origin[2];
        assert!(z > -0.05 && z < 0.6, "tree base at {z} m");
    }
    assert!(
        report.notes[0].starts_with("terrain: 2601 points"),
        "{:?}",
        report.notes
    );
}

#[test]
fn the_50k_performance_forest_generates() {
    let exp = sylva_exp::load(&root().join("scenes/perf/trees-50k.yaml")).expect("loads");
    let (scene, report) = exp.build_scene_with_report().expect("builds");
    assert_eq!(scene.instances.len(), 1 + 50_000);
    assert_eq!(scene.meshes.len(), 1 + 4);
    // A fixed density of 0.05 trees per m².
    assert!((50_000.0 / scene.tile.area() - 0.05).abs() < 1e-9);
    assert_eq!(report.objects[0].triangles, 4 * (2 * 942 + 16));
    let sylva_render::SensorKind::Orthographic { resolution_m, .. } = exp.sensors[0].kind else {
        panic!("the perf sensor is orthographic");
    };
    assert_eq!(resolution_m * 1000.0, scene.tile.width());
    assert_eq!(exp.sensors[0].spp, 16);
}

#[test]
fn the_airborne_oasis_frame_camera_sees_a_periodic_flat_oasis() {
    let exp = sylva_exp::load(&root().join("scenes/oasis-airborne.yaml")).expect("loads");
    assert_eq!(exp.tile.boundary, sylva_scene::Boundary::Periodic);
    let sylva_render::SensorKind::Perspective {
        position,
        look,
        fov_deg,
        width,
        height,
        ..
    } = exp.sensors[0].kind
    else {
        panic!("a perspective camera: {:?}", exp.sensors[0].kind);
    };
    assert_eq!((fov_deg, width, height), (60.0, 480, 320));
    // 1000 m from the target, 20 degrees off nadir toward the sun.
    let d = (0..3)
        .map(|i| (position[i] - [25.0, 25.0, 0.0][i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((d - 1000.0).abs() < 1e-6, "{d}");
    let v = &exp.sensors[0].views[0];
    assert!((v.zenith_deg - 20.0).abs() < 1e-9 && (v.azimuth_deg - 122.8).abs() < 1e-9);
    assert!(look[2] < 0.0);
    // The scene builds and the camera resolves against it (above the ground, valid geometry).
    let scene = exp.build_scene().expect("builds");
    exp.check_render(&scene, None)
        .expect("the spec fits the scene");
}

#[test]
fn the_fisheye_beer_scene_builds_and_its_camera_is_under_the_layer() {
    let exp = sylva_exp::load(&root().join("scenes/validation/fisheye-beer.yaml")).expect("loads");
    assert_eq!(
        exp.sensors[0].kind,
        sylva_render::SensorKind::Fisheye {
            position: [5.0, 5.0, 0.1],
            looking_up: true,
            fov_deg: 180.0,
            size: 180,
            rings: 9,
        }
    );
    let scene = exp.build_scene().expect("builds");
    let b = scene.bounds();
    assert!(
        b.max.z > 1.4 && b.max.z < 1.6,
        "the layer tops out at 1.5 m: {b:?}"
    );
    exp.check_render(&scene, None)
        .expect("the spec fits the scene");
}

#[test]
fn forest385_brf_is_the_31_view_principal_plane_in_one_sensor() {
    let exp = sylva_exp::load(&root().join("scenes/forest385-brf.yaml")).expect("loads");
    assert_eq!(exp.sensors.len(), 1);
    let s = &exp.sensors[0];
    assert_eq!(s.kind, sylva_render::SensorKind::Brf { cells: 320 });
    assert_eq!(s.views.len(), 31);
    // The same directions as forest385.yaml's orthographic sweep.
    let ortho = sylva_exp::load(&root().join("scenes/forest385.yaml")).expect("loads");
    let pp = ortho
        .sensors
        .iter()
        .find(|s| s.name == "principal_plane")
        .expect("sweep");
    assert_eq!(s.views, pp.views);
    assert_eq!(s.stderr_target.map(|t| t.max_spp), Some(64));
    // The same scene and bands, thermal included (the brf sensor estimates BT too).
    assert_eq!(exp.bands, ortho.bands);
    assert_eq!(exp.materials, ortho.materials);
    assert_eq!(exp.objects.len(), ortho.objects.len());
}
