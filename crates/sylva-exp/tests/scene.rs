//! Building scenes from experiments: one mesh per leaf-cloud object, instanced at every
//! placement with its rotation, scale and height; the same seed gives the same scene.

use glam::Vec3;

fn build(yaml: &str) -> sylva_scene::Scene {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("trees.csv"),
        "x,y,rotation,scale\n1,1,90,2\n12,3,0,1\n",
    )
    .expect("write");
    std::fs::write(
        dir.path().join("leaves.def"),
        "0.1 0 0 0 0 0 1\n0.1 0 0 1 1 0 0\n",
    )
    .expect("write");
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, yaml).expect("write");
    let exp = sylva_exp::load(&file).expect("valid");
    exp.build_scene().expect("builds")
}

const BASE: &str = r#"
seed: 4
scene:
  extent: [[0, 10], [0, 10]]
  ground: {material: soil}
  objects:
    - name: crown
      leaf_cloud:
        shape: {sphere: {radius: 1}}
        offset: [0, 0, 2]
        leaf: {shape: disc, radius: 0.05}
        count: 50
        material: leaf
      placement: {at: [[2, 3], [12, 4, 1.5]]}
    - name: explicit
      leaf_cloud: {file: leaves.def, offset: [0, 0, 1], material: leaf}
      placement: {file: trees.csv}
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.1}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#;

#[test]
fn objects_are_one_mesh_instanced_at_each_placement() {
    let scene = build(BASE);
    assert_eq!(scene.meshes.len(), 3, "ground, crown, explicit");
    assert_eq!(scene.materials.len(), 2);
    assert_eq!(scene.meshes[1].name, "crown");
    assert_eq!(scene.meshes[1].triangles.len(), 50 * 10);
    let crown: Vec<_> = scene.instances.iter().filter(|i| i.mesh == 1).collect();
    assert_eq!(crown.len(), 2);
    // [x, y] sits on the ground; [x, y, z] at z; x = 12 wraps into the periodic tile.
    assert_eq!(
        Vec3::from(crown[0].transform.translation),
        Vec3::new(2.0, 3.0, 0.0)
    );
    assert_eq!(
        Vec3::from(crown[1].transform.translation),
        Vec3::new(2.0, 4.0, 1.5)
    );
    // The CSV tree: rotation 90° clockwise from north and scale 2: mesh +y (north) goes east.
    let t = scene
        .instances
        .iter()
        .find(|i| i.mesh == 2)
        .expect("file tree");
    let north = t.transform.transform_vector3(Vec3::Y);
    assert!(
        (north - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5,
        "{north}"
    );
    assert_eq!(scene.instances.iter().filter(|i| i.mesh == 2).count(), 2);
}

#[test]
fn the_same_seed_gives_the_same_scene_and_another_seed_another() {
    let a = build(BASE).content_hash();
    assert_eq!(a, build(BASE).content_hash());
    let other = BASE.replace("seed: 4", "seed: 5");
    assert_ne!(a, build(&other).content_hash());
}

#[test]
fn generator_failures_name_the_object_and_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("bad.def"), "0.1 0 0 0 0 0 1\nnot numbers\n").expect("write");
    let file = dir.path().join("exp.yaml");
    std::fs::write(
        &file,
        BASE.replace(
            "leaf_cloud: {file: leaves.def, offset: [0, 0, 1], material: leaf}\n      placement: {file: trees.csv}",
            "leaf_cloud: {file: bad.def, material: leaf}\n      placement: {at: [[1, 1]]}",
        ),
    )
    .expect("write");
    let exp = sylva_exp::load(&file).expect("valid");
    match exp.build_scene() {
        Err(sylva_exp::Error::Generate { object, diagnostic }) => {
            assert_eq!(object, "explicit");
            assert_eq!(diagnostic.path, "scene.objects[1].leaf_cloud.file");
            assert_eq!(diagnostic.line, 16);
            assert!(
                diagnostic.message.contains("bad.def:2"),
                "{}",
                diagnostic.message
            );
        }
        other => panic!("expected a generator error, got {other:?}"),
    }
}

/// A DEM of points on a 1 m grid over [0, 10]², height `h(x, y)`.
fn dem_scene(boundary: &str, h: impl Fn(f64, f64) -> f64) -> sylva_exp::Result<sylva_scene::Scene> {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut pts = String::from("x y z\n");
    for i in 0..=10 {
        for j in 0..=10 {
            let (x, y) = (i as f64, j as f64);
            pts.push_str(&format!("{x} {y} {}\n", h(x, y)));
        }
    }
    std::fs::write(dir.path().join("dem.xyz"), pts).expect("write");
    let yaml = format!(
        r#"
scene:
  extent: [[0, 10], [0, 10]]
  boundary: {boundary}
  ground: {{material: soil, dem: dem.xyz}}
  objects:
    - name: crown
      leaf_cloud:
        shape: {{sphere: {{radius: 1}}}}
        offset: [0, 0, 2]
        leaf: {{shape: disc, radius: 0.05}}
        count: 10
        material: soil
      placement: {{at: [[4, 5], [6, 5, 9]]}}
materials:
  soil: {{optics: {{red: {{reflectance: 0.1}}}}}}
bands: {{red: {{direct_fraction: 1}}}}
illumination: {{sun: {{zenith: 0}}}}
sensors: {{nadir: {{orthographic: {{resolution: 1}}, spp: 1}}}}
"#
    );
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, yaml).expect("write");
    sylva_exp::load(&file).expect("valid").build_scene()
}

#[test]
fn objects_stand_on_dem_terrain() {
    let scene = dem_scene("open", |x, _| 0.2 * x).expect("builds");
    let g = scene.ground_mesh.expect("terrain is the ground");
    assert_eq!(scene.meshes[g as usize].triangles.len(), 2 * 10 * 10);
    let crowns: Vec<_> = scene.instances.iter().filter(|i| i.mesh != g).collect();
    // Snapped to the ground height 0.2 x at x = 4; an explicit z is kept.
    assert!((crowns[0].transform.translation.z - 0.8).abs() < 1e-5);
    assert_eq!(crowns[1].transform.translation.z, 9.0);
    assert!((scene.ground_mean_height().expect("ground") - 1.0).abs() < 1e-5);
}

#[test]
fn a_periodic_terrain_with_mismatched_edges_is_refused() {
    match dem_scene("periodic", |x, _| 0.2 * x) {
        Err(sylva_exp::Error::Generate { diagnostic, .. }) => {
            assert_eq!(diagnostic.path, "scene.ground.dem");
            assert_eq!(diagnostic.line, 5);
            assert!(
                diagnostic
                    .message
                    .contains("differ in height by up to 2.000 m"),
                "{}",
                diagnostic.message
            );
        }
        other => panic!("expected a terrain error, got {other:?}"),
    }
    // Edges that match are fine.
    let bump = |x: f64, y: f64| {
        if (x - 5.0).abs() < 1.0 && (y - 5.0).abs() < 1.0 {
            1.0
        } else {
            0.0
        }
    };
    dem_scene("periodic", bump).expect("matching edges build");
}

/// The scene-file check of `sylva render --scene`: its own provenance passes silently, none is a
/// note, other objects are an error at `scene.objects` (a note with `force`), and an edited
/// material is a note naming it.
#[test]
fn a_scene_is_checked_against_the_experiment_it_came_from() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("exp.yaml");
    let yaml = BASE.replace("    - name: explicit\n      leaf_cloud: {file: leaves.def, offset: [0, 0, 1], material: leaf}\n      placement: {file: trees.csv}\n", "");
    assert!(!yaml.contains("explicit"));
    std::fs::write(&file, &yaml).expect("write");
    let exp = sylva_exp::load(&file).expect("valid");
    let scene = exp.build_scene().expect("builds");
    let glb = std::path::Path::new("s.glb");
    let own = exp.provenance();
    assert_eq!(own.objects, vec!["crown".to_string()]);
    assert_eq!(own.experiment_hash, exp.hash);
    let check = |p: Option<&sylva_scene::glb::Provenance>, force| {
        exp.check_scene_origin(&scene, p, glb, force)
    };
    assert_eq!(
        check(Some(&own), false).expect("own scene"),
        Vec::<String>::new()
    );
    let none = check(None, false).expect("unrecorded");
    assert_eq!(none.len(), 1);
    assert!(
        none[0].contains("does not record the experiment"),
        "{none:?}"
    );

    let other = sylva_scene::glb::Provenance {
        experiment: "forest".into(),
        experiment_hash: "00".into(),
        objects: vec!["trees".into()],
    };
    let err = check(Some(&other), false)
        .expect_err("foreign objects")
        .to_string();
    assert!(err.contains("exp.yaml:"), "{err}");
    assert!(
        err.contains(": scene.objects: the scene file s.glb"),
        "{err}"
    );
    assert!(
        err.contains("experiment `forest` (objects `trees`), not from this experiment"),
        "{err}"
    );
    assert!(err.contains("(objects `crown`)"), "{err}");
    let forced = check(Some(&other), true).expect("forced");
    assert!(
        forced[0].starts_with("--force: the scene file s.glb"),
        "{forced:?}"
    );

    let edited = sylva_scene::glb::Provenance {
        experiment_hash: "ff".repeat(32),
        ..own.clone()
    };
    let notes = check(Some(&edited), false).expect("edited");
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("another version of this experiment"),
        "{notes:?}"
    );
    let mut repainted = scene.clone();
    repainted.materials[1]
        .optics
        .get_mut("red")
        .expect("red optics")
        .reflectance = 0.2;
    let notes = exp
        .check_scene_origin(&repainted, Some(&own), glb, false)
        .expect("repainted");
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("other materials than the experiment (`leaf`)"),
        "{notes:?}"
    );
}

/// Builds an experiment over the GeoTIFF DEM of the bad-input corpus (11 × 11 cells of 1 m in
/// EPSG:32650, cell centres 0.5..10.5, written by gdal_translate) with the top-level lines
/// `crs_line`, returning the scene report or the error.
fn geotiff_scene(crs_line: &str) -> sylva_exp::Result<sylva_exp::SceneReport> {
    let dir = tempfile::tempdir().expect("temp dir");
    let tif = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/bad_inputs/dem-tiff-crs-mismatch/dem.tif");
    std::fs::copy(tif, dir.path().join("dem.tif")).expect("copy");
    let yaml = format!(
        r#"{crs_line}
scene:
  extent: [[1, 10], [1, 10]]
  boundary: open
  ground: {{material: soil, dem: dem.tif}}
materials:
  soil: {{optics: {{red: {{reflectance: 0.1}}}}}}
bands: {{red: {{direct_fraction: 1}}}}
illumination: {{sun: {{zenith: 0}}}}
sensors: {{nadir: {{orthographic: {{resolution: 1}}, spp: 1}}}}
"#
    );
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, yaml).expect("write");
    sylva_exp::load(&file)
        .expect("valid")
        .build_scene_with_report()
        .map(|(_, r)| r)
}

#[test]
fn a_geotiff_dem_crs_is_checked_against_the_experiment_crs() {
    let crs_notes = |r: &sylva_exp::SceneReport| {
        r.notes
            .iter()
            .filter(|n| n.contains("EPSG"))
            .cloned()
            .collect::<Vec<_>>()
    };
    // The same CRS, by code or by a WKT's top-level ID: no note.
    let same = geotiff_scene("crs: EPSG:32650").expect("builds");
    assert!(crs_notes(&same).is_empty(), "{:?}", same.notes);
    let wkt = r#"crs: 'PROJCRS["WGS 84 / UTM zone 50N", BASEGEOGCRS["WGS 84", ID["EPSG", 4326]], ID["EPSG", 32650]]'"#;
    assert!(crs_notes(&geotiff_scene(wkt).expect("builds")).is_empty());
    // No `crs:`: the DEM's CRS is not adopted, a note says how to record it.
    let none = geotiff_scene("").expect("builds");
    assert!(
        crs_notes(&none)
            .iter()
            .any(|n| n.contains("add `crs: EPSG:32650`")),
        "{:?}",
        none.notes
    );
    // A WKT without a top-level EPSG code cannot be compared: a note.
    let anonymous = r#"crs: 'PROJCRS["local", BASEGEOGCRS["WGS 84", ID["EPSG", 4326]]]'"#;
    let r = geotiff_scene(anonymous).expect("builds");
    assert!(
        crs_notes(&r)
            .iter()
            .any(|n| n.contains("names no EPSG code")),
        "{:?}",
        r.notes
    );
    // Another CRS, by code or WKT: an error at the DEM's key naming both.
    for other in ["crs: EPSG:32651".to_string(), wkt.replace("32650", "32651")] {
        match geotiff_scene(&other) {
            Err(sylva_exp::Error::Generate { diagnostic, .. }) => {
                assert_eq!(diagnostic.path, "scene.ground.dem");
                let m = &diagnostic.message;
                assert!(
                    m.contains("the DEM's CRS is EPSG:32650")
                        && m.contains("(line 1) is EPSG:32651"),
                    "{m}"
                );
            }
            other => panic!("expected a CRS error, got {other:?}"),
        }
    }
}

/// The scene is built local to the extent's south-west corner at the floor of the DEM's lowest
/// point; the ground and a tree keep their world positions as local + origin.
#[test]
fn the_scene_is_local_to_the_extent_corner_and_the_lowest_ground() {
    let yaml = BASE
        .replace(
            "[[0, 10], [0, 10]]",
            "[[412000, 412010], [4312000, 4312010]]",
        )
        .replace(
            "[[2, 3], [12, 4, 1.5]]",
            "[[412002, 4312003], [412012, 4312004, 1.5]]",
        );
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("trees.csv"),
        "x,y,rotation,scale\n412001,4312001,90,2\n412012,4312003,0,1\n",
    )
    .expect("write");
    std::fs::write(dir.path().join("leaves.def"), "0.1 0 0 0 0 0 1\n").expect("write");
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, yaml).expect("write");
    let (scene, report) = sylva_exp::load(&file)
        .expect("valid")
        .build_scene_with_report()
        .expect("builds");
    assert!(
        report
            .notes
            .iter()
            .any(|n| n.starts_with("local origin (412000, 4312000, 0)")),
        "{:?}",
        report.notes
    );
    let base = build(BASE);
    assert_eq!(scene.origin, [412000.0, 4312000.0, 0.0]);
    assert_eq!(base.origin, [0.0, 0.0, 0.0]);
    assert_eq!(scene.tile.x, [0.0, 10.0]);
    assert_eq!(scene.instances[..3], base.instances[..3]);
    // Under a DEM the origin's height is the floor of the lowest point (0.2 x + 1500.3 here).
    let s = dem_scene("open", |x, _| 0.2 * x + 1500.3).expect("builds");
    assert_eq!(s.origin, [0.0, 0.0, 1500.0]);
    let g = s.ground_mesh.expect("ground") as usize;
    let lowest = s.meshes[g]
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f32::MAX, f32::min);
    assert!((lowest - 0.3).abs() < 1e-4, "{lowest}");
}
