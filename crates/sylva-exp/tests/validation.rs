//! Loading and validating experiment files: every problem is reported with its line and key path,
//! and no input panics.

use std::path::{Path, PathBuf};
use sylva_exp::{load, Error};
use sylva_render::{BandKind, SensorKind};

/// Writes `yaml` as `exp.yaml` into a fresh folder (beside a leaf file `leaves.def` and a tree
/// list `trees.csv`) and loads it. `expected` lists the diagnostics as `LINE: PATH: TEXT`, where
/// TEXT must occur in the message; an empty list means the file must load.
fn check(yaml: &str, expected: &[&str]) -> Option<sylva_exp::Experiment> {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("leaves.def"), "0.1 0 0 0 0 0 1\n").expect("write");
    std::fs::write(dir.path().join("trees.csv"), "x,y\n1,2\n").expect("write");
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, yaml).expect("write");
    let result = load(&file);
    match (result, expected.is_empty()) {
        (Ok(exp), true) => Some(exp),
        (Ok(_), false) => panic!("expected {expected:?}, but the file loaded"),
        (Err(Error::Invalid(d)), _) => {
            let got: Vec<String> =
                d.0.iter()
                    .map(|d| format!("{}: {}: {}", d.line, d.path, d.message))
                    .collect();
            assert_eq!(
                got.len(),
                expected.len(),
                "expected {expected:#?}\ngot {got:#?}"
            );
            for (g, e) in got.iter().zip(expected) {
                let mut parts = e.splitn(3, ": ");
                let (line, path, text) = (
                    parts.next().expect("line"),
                    parts.next().expect("path"),
                    parts.next().expect("text"),
                );
                let prefix = format!("{line}: {path}: ");
                assert!(
                    g.starts_with(&prefix) && g[prefix.len()..].contains(text),
                    "expected `{e}`, got `{g}`"
                );
            }
            for diag in &d.0 {
                assert_eq!(diag.file, file);
                assert!(diag.column >= 1, "{diag}");
            }
            None
        }
        (Err(e), _) => panic!("expected diagnostics, got {e}"),
    }
}

#[test]
fn a_minimal_experiment_loads_with_defaults() {
    let exp = check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
materials:
  soil:
    optics: {red: {reflectance: 0.3}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.5}
illumination:
  sun: {zenith: 30, azimuth: 0}
sensors:
  nadir:
    orthographic: {resolution: 1}
    spp: 4
"#,
        &[],
    )
    .expect("loads");
    assert_eq!(exp.name, "exp");
    assert_eq!(exp.seed, 0);
    assert_eq!((exp.min_depth, exp.max_depth), (3, 256));
    assert_eq!(exp.tile.boundary, sylva_scene::Boundary::Periodic);
    assert!(exp.output.ends_with("out/exp"));
    assert_eq!(exp.materials.len(), 1);
    assert_eq!(exp.ground, Some(0));
    let spec = exp.render_spec(Some(7));
    assert_eq!(spec.sensors[0].spp, 7);
    assert_eq!(exp.render_spec(None).sensors[0].spp, 4);
    let scene = exp.build_scene().expect("ground-only scene");
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.ground_mesh, Some(0));
    assert_eq!(scene.stats().materials[0].area_index, 1.0);
}

#[test]
fn every_key_of_a_full_experiment_is_resolved() {
    let exp = check(
        r#"
name: full
seed: 9
scene:
  extent: [[-5, 5], [0, 10]]
  boundary: open
  ground: {material: soil}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {cone: {radius: 1, height: 2}}
        offset: [0, 0, 2]
        leaf: {shape: square, size: 0.1, lad: {mean_inclination: 57}}
        count: 100
        material: leaf
      placement: {at: [[0, 5], [2, 2, 1]]}
    - name: explicit
      leaf_cloud: {file: leaves.def, material: leaf}
      placement: {file: trees.csv}
    - name: random
      leaf_cloud:
        shape: {box: {size: [1, 1, 1]}}
        leaf: {shape: disc, radius: 0.05}
        lai: 2
        material: leaf
      placement: {random: {count: 3, min_distance: 1}}
materials:
  unused:
    optics: {red: {reflectance: 0.1}}
  soil:
    optics: {red: {reflectance: 0.12}, tir: {emissivity: 0.95}}
    temperature: 300
  leaf:
    optics: {red: {reflectance: 0.06, transmittance: 0.03}, tir: {reflectance: 0.02, transmittance: 0.01}}
    temperature: {sunlit: 305, shaded: 298}
bands:
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250, band_centre: true}}
  red: {range_um: [0.6, 0.7], direct_fraction: 0.8}
illumination:
  sun: {zenith: 20, azimuth: -90}
sensors:
  pp:
    principal_plane: {zeniths: [-10, 10, 10]}
    resolution: 0.5
    spp: 2
  oblique:
    orthographic: {zenith: 45, azimuth: 400, resolution: 2, footprint: [[-4, 4], [2, 8]], z_ref: 1}
    spp: 1
render: {min_depth: 2, max_depth: 10}
output: results
"#,
        &[],
    )
    .expect("loads");
    assert_eq!(exp.name, "full");
    assert!(exp.output.ends_with("results"));
    // Only used materials, in file order.
    let names: Vec<&str> = exp.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["soil", "leaf"]);
    let soil_tir = exp.materials[0].optics["tir"];
    assert!((soil_tir.reflectance - 0.05).abs() < 1e-6 && soil_tir.transmittance == 0.0);
    let t = exp.materials[0].temperature.expect("temperature");
    assert_eq!((t.sunlit_k, t.shaded_k), (300.0, 300.0));
    let t = exp.materials[1].temperature.expect("temperature");
    assert_eq!((t.sunlit_k, t.shaded_k), (305.0, 298.0));
    // Bands in file order.
    assert_eq!(exp.bands[0].name, "tir");
    assert_eq!(
        exp.bands[0].kind,
        BandKind::Thermal {
            sky_temperature_k: 250.0
        }
    );
    assert_eq!(exp.band_centre, [true, false]);
    assert_eq!(exp.sun.azimuth_deg, 270.0);
    // The sweep: one view per signed zenith, negative ones at the anti-solar azimuth.
    let spec = exp.render_spec(None);
    let pp = &spec.sensors[0];
    let labels: Vec<&str> = pp.views.iter().map(|v| v.label.as_str()).collect();
    assert_eq!(labels, ["vz-10", "vz+00", "vz+10"]);
    assert_eq!(
        (pp.views[0].zenith_deg, pp.views[0].azimuth_deg),
        (10.0, 90.0)
    );
    assert_eq!(
        (pp.views[2].zenith_deg, pp.views[2].azimuth_deg),
        (10.0, 270.0)
    );
    assert_eq!(pp.views[0].signed_zenith_deg, Some(-10.0));
    let ob = &spec.sensors[1];
    assert_eq!(ob.views[0].azimuth_deg, 40.0);
    assert_eq!(
        ob.kind,
        SensorKind::Orthographic {
            resolution_m: 2.0,
            footprint: Some([[-4.0, 4.0], [2.0, 8.0]]),
            z_ref: Some(1.0)
        }
    );
    assert_eq!((spec.min_depth, spec.max_depth, spec.seed), (2, 10, 9));
    assert_eq!(exp.objects.len(), 3);
    match &exp.objects[0].placement {
        sylva_exp::Placement::At(p) => {
            assert_eq!(p.len(), 2);
            assert_eq!((p[0].z, p[1].z), (None, Some(1.0)));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        exp.objects[1].geometry,
        sylva_exp::Geometry::LeafFile { material: 1, .. }
    ));
}

#[test]
fn reflectance_plus_transmittance_above_one() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: leaf}
materials:
  leaf:
    optics:
      nir: {reflectance: 0.6, transmittance: 0.5}
bands:
  nir: {direct_fraction: 1}
illumination:
  sun: {zenith: 0}
sensors:
  nadir: {orthographic: {resolution: 1}, spp: 1}
"#,
        &["8: materials.leaf.optics.nir.reflectance: reflectance 0.6 + transmittance 0.5 = 1.1 exceeds 1"],
    );
}

#[test]
fn unknown_material_is_named_with_a_suggestion() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
  objects:
    - name: tree
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        leaf: {shape: disc, radius: 0.05}
        lai: 1
        material: lef
      placement: {at: [[5, 5, 2]]}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.1}}}
bands:
  red: {direct_fraction: 1}
illumination: {sun: {zenith: 0}}
sensors:
  nadir: {orthographic: {resolution: 1}, spp: 1}
"#,
        &["11: scene.objects[0].leaf_cloud.material: unknown material `lef`; did you mean `leaf`? (known: `soil`, `leaf`)"],
    );
}

#[test]
fn zero_spp() {
    check(
        r#"
scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}
materials: {soil: {optics: {red: {reflectance: 0.1}}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors:
  nadir:
    orthographic: {resolution: 1}
    spp: 0
"#,
        &["9: sensors.nadir.spp: must be at least 1"],
    );
}

#[test]
fn missing_files_are_reported_with_their_full_path() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud: {file: no_such_leaves.def.gz, material: leaf}
      placement: {file: trees.csv}
    - name: b
      leaf_cloud: {file: leaves.def, material: leaf}
      placement: {file: missing.csv}
materials: {leaf: {optics: {red: {reflectance: 0.1}}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#,
        &[
            "6: scene.objects[0].leaf_cloud.file: no_such_leaves.def.gz",
            "10: scene.objects[1].placement.file: file not found",
        ],
    );
}

#[test]
fn malformed_yaml_names_line_and_column() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]
materials: {}
"#,
        &["4: : did not find expected ',' or ']'"],
    );
}

#[test]
fn negative_lai() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        leaf: {shape: disc, radius: 0.05}
        lai: -1.5
        material: leaf
      placement: {at: [[5, 5, 2]]}
materials: {leaf: {optics: {red: {reflectance: 0.1}}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#,
        &["9: scene.objects[0].leaf_cloud.lai: must be positive, not -1.5"],
    );
}

#[test]
fn nan_and_infinity_are_rejected_where_they_stand() {
    check(
        r#"
scene: {extent: [[0, .inf], [0, 10]], ground: {material: soil}}
materials:
  soil:
    optics:
      red: {reflectance: .nan}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#,
        &[
            "2: scene.extent[0][1]: must be a finite number, not inf",
            "6: materials.soil.optics.red.reflectance: must be a finite number, not NaN",
        ],
    );
}

#[test]
fn unknown_keys_name_the_key_and_suggest_the_closest() {
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        leaf: {shape: disc, radius: 0.05}
        lia: 1
        material: leaf
      placement: {at: [[5, 5, 2]]}
"#,
        &["9: scene.objects[0].leaf_cloud: unknown field `lia`, expected one of `shape`, `offset`, `leaf`, `lai`, `count`, `file`, `material`; did you mean `lai`?"],
    );
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
materials:
  soil:
    optics: {red: {reflectence: 0.1}}
"#,
        &["7: materials.soil.optics.red: unknown field `reflectence`, expected one of `reflectance`, `transmittance`, `emissivity`; did you mean `reflectance`?"],
    );
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud:
        shape: {elipsoid: {radii: [1, 1, 2]}}
"#,
        &["7: scene.objects[0].leaf_cloud.shape: unknown field `elipsoid`, expected one of `box`, `sphere`, `ellipsoid`, `cylinder`, `cone`; did you mean `ellipsoid`?"],
    );
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        leaf: {shape: disc, radius: 0.05, lad: spherica}
"#,
        &["8: scene.objects[0].leaf_cloud.leaf.lad: unknown variant `spherica`, expected one of `spherical`, `planophile`, `erectophile`, `uniform`, `horizontal`, `vertical`, `mean_inclination`; did you mean `spherical`?"],
    );
    check(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  objects:
    - name: a
      leaf_cloud: {file: leaves.def, material: leaf}
      placement: {file: trees.csv, at: [[1, 2]]}
"#,
        &["7: scene.objects[0].placement: give exactly one of `random`, `at`, `file` or `rows` (2 given)"],
    );
}

#[test]
fn type_errors_name_the_key() {
    check(
        r#"
scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}
materials: {soil: {optics: {red: {reflectance: 0.1}}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors:
  nadir:
    orthographic: {resolution: 1}
    spp: many
"#,
        &["9: sensors.nadir.spp: invalid type: string \"many\", expected u32"],
    );
}

#[test]
fn every_semantic_problem_is_reported_at_once() {
    check(
        r#"
scene:
  extent: [[10, 0], [0, 10]]
  ground: {material: dirt, dem: dem.asc}
materials:
  leaf:
    optics:
      redd: {reflectance: 0.5}
      red: {reflectance: 0.5, emissivity: 0.5}
bands:
  red: {direct_fraction: 1.5}
  tir: {range_um: [8, 14], thermal: {}}
  bad.name: {direct_fraction: 1}
illumination: {sun: {zenith: 95}}
sensors:
  nadir:
    orthographic: {resolution: 3}
    spp: 1
  sweep:
    principal_plane: {zeniths: [10, -10, 0]}
    resolution: 1
    spp: 1
render: {min_depth: 5, max_depth: 2}
"#,
        &[
            "3: scene.extent[0]: x range [10, 0] is empty",
            "4: scene.ground.material: unknown material `dirt`",
            "4: scene.ground.dem: file not found",
            "8: materials.leaf.optics.redd: unknown band `redd`; did you mean `red`?",
            "9: materials.leaf.optics.red.emissivity: give reflectance or emissivity, not both",
            "11: bands.red.direct_fraction: must be in [0, 1], not 1.5",
            "12: bands.tir.thermal: missing field `sky_temperature`",
            "13: bands.bad.name: band name `bad.name` may use only",
            "14: illumination.sun.zenith: must be in [0, 90), not 95",
            "20: sensors.sweep.principal_plane.zeniths: start 10 is greater than stop -10",
            "20: sensors.sweep.principal_plane.zeniths[2]: step must be positive, not 0",
            "23: render.max_depth: must be at least min_depth (5), not 2",
        ],
    );
}

#[test]
fn thermal_materials_need_temperatures_and_optics_for_every_band() {
    check(
        r#"
scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}
materials:
  soil:
    optics: {red: {reflectance: 0.1}}
bands:
  red: {direct_fraction: 1}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 260}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#,
        &[
            "4: materials.soil: missing `temperature`",
            "5: materials.soil.optics: no optics for band `tir`",
        ],
    );
}

#[test]
fn footprints_must_be_whole_pixels_and_sensors_need_a_kind() {
    check(
        r#"
scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}
materials: {soil: {optics: {red: {reflectance: 0.1}}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors:
  a: {orthographic: {resolution: 3}, spp: 1}
  b: {orthographic: {resolution: 1, footprint: [[0, 2.5], [0, 2]]}, spp: 1}
  c: {spp: 1, resolution: 1}
  d: {perspective: {position: [5, 5, 10], look: [0, 0, -1], fov: 180, pixels: [4, 4]}, spp: 1}
  e: {orthographic: {resolution: 0.0001}, spp: 1}
"#,
        &[
            "7: sensors.a.orthographic.resolution: x range 0..10 is not a whole number of 3 m pixels",
            "7: sensors.a.orthographic.resolution: y range 0..10",
            "8: sensors.b.orthographic.footprint: x range 0..2.5",
            "9: sensors.c: missing `orthographic`, `principal_plane`, `zenith_sweep`",
            "10: sensors.d.perspective.fov: must be in (0, 180) degrees, not 180",
            "11: sensors.e.orthographic.resolution: 10000000000 pixels per image exceeds the limit of 100000000",
        ],
    );
}

#[test]
fn duplicate_names_are_errors() {
    check(
        r#"
scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  soil: {optics: {red: {reflectance: 0.2}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#,
        &["5: materials: duplicate key `soil` (first given on line 4)"],
    );
}

#[test]
fn diagnostics_display_as_file_line_column_path_message() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("e.yaml");
    std::fs::write(
        &file,
        "scene: {extent: [[0, 10], [0, 10]], ground: {material: soil}}\n\
         materials: {soil: {optics: {red: {reflectance: 0.1}}}}\n\
         bands: {red: {direct_fraction: 1}}\n\
         illumination: {sun: {zenith: 0}}\n\
         sensors: {n: {orthographic: {resolution: 1}, spp: 0}}\n",
    )
    .expect("write");
    let e = load(&file).expect_err("zero spp");
    assert_eq!(
        e.to_string(),
        format!("{}:5:46: sensors.n.spp: must be at least 1", file.display())
    );
    assert_eq!(e.diagnostics().len(), 1);
}

#[test]
fn a_missing_experiment_file_is_an_io_error() {
    let p = PathBuf::from("/no/such/experiment.yaml");
    match load(&p) {
        Err(Error::Io { path, .. }) => assert_eq!(path, p),
        other => panic!("expected an Io error, got {other:?}"),
    }
}

const FULL: &str = r#"
name: t
seed: 1
scene:
  extent: [[0, 4], [0, 4]]
  ground: {material: soil}
  objects:
    - name: a
      leaf_cloud:
        shape: {ellipsoid: {radii: [1, 1, 2]}}
        offset: [0, 0, 3]
        leaf: {shape: disc, radius: 0.05, lad: planophile}
        lai: 2
        material: leaf
      placement: {random: {count: 2, min_distance: 1}}
materials:
  soil: {optics: {red: {reflectance: 0.1}, tir: {emissivity: 0.9}}, temperature: 300}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.1}, tir: {reflectance: 0.02}}, temperature: {sunlit: 301, shaded: 299}}
bands:
  red: {range_um: [0.6, 0.7], direct_fraction: 0.9}
  tir: {range_um: [8, 14], thermal: {sky_temperature: 250}}
illumination: {sun: {zenith: 30, azimuth: 10}}
sensors:
  n: {orthographic: {zenith: 0, azimuth: 0, resolution: 1}, spp: 2}
  pp: {principal_plane: {zeniths: [-30, 30, 30]}, resolution: 2, spp: 1}
output: out
"#;

#[test]
fn no_prefix_of_a_valid_file_panics() {
    // Every truncation of a valid file is either valid or a clean error with a line.
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("cut.yaml");
    let mut loaded = 0;
    for end in (0..=FULL.len()).filter(|&i| FULL.is_char_boundary(i)) {
        match sylva_exp::from_str(&FULL[..end], &file) {
            Ok(_) => loaded += 1,
            Err(Error::Invalid(d)) => assert!(!d.0.is_empty()),
            Err(e) => panic!("unexpected error kind for prefix {end}: {e}"),
        }
    }
    assert!(loaded >= 1, "the whole file must load");
}

#[test]
fn sky_radiance_is_converted_to_a_temperature() {
    let l = sylva_optics::thermal::band_radiance([8.0, 14.0], 255.0);
    let yaml = format!(
        "scene: {{extent: [[0, 1], [0, 1]], ground: {{material: g}}}}\n\
         materials: {{g: {{optics: {{tir: {{emissivity: 1}}}}, temperature: 300}}}}\n\
         bands: {{tir: {{range_um: [8, 14], thermal: {{sky_radiance: {l}}}}}}}\n\
         illumination: {{sun: {{zenith: 0}}}}\n\
         sensors: {{n: {{orthographic: {{resolution: 1}}, spp: 1}}}}\n"
    );
    let exp = sylva_exp::from_str(&yaml, Path::new("x.yaml")).expect("loads");
    match exp.bands[0].kind {
        BandKind::Thermal { sky_temperature_k } => {
            assert!(
                (sky_temperature_k - 255.0).abs() < 1e-4,
                "{sky_temperature_k}"
            )
        }
        ref k => panic!("{k:?}"),
    }
}
