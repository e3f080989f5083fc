//! Generated objects from YAML (`model`, `tree`, `corn`, `lsystem`), the `rows` and tree-list
//! placements (CSV, LESS, DART, species), per-placement scaling, and the build report.

use glam::Vec3;
use std::path::{Path, PathBuf};
use sylva_exp::{Error, SceneReport};
use sylva_scene::Scene;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The head of every fixture: a 20 m open tile, a flat ground, one band, one sensor. `OBJECTS`
/// is replaced by the objects block.
const HEAD: &str = r#"
seed: 3
scene:
  extent: [[0, 20], [0, 20]]
  boundary: open
  ground: {material: soil}
  objects:
OBJECTS
materials:
  soil: {optics: {red: {reflectance: 0.1}}}
  leaf: {optics: {red: {reflectance: 0.1, transmittance: 0.1}}}
  bark: {optics: {red: {reflectance: 0.2}}}
bands: {red: {direct_fraction: 1}}
illumination: {sun: {zenith: 0}}
sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}
"#;

/// Writes `files` and the experiment with `objects` into a fresh folder and loads it.
fn load(
    objects: &str,
    files: &[(&str, &str)],
) -> (tempfile::TempDir, sylva_exp::Result<sylva_exp::Experiment>) {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write fixture");
    }
    let file = dir.path().join("exp.yaml");
    std::fs::write(&file, HEAD.replace("OBJECTS", objects)).expect("write");
    let exp = sylva_exp::load(&file);
    (dir, exp)
}

fn build(objects: &str, files: &[(&str, &str)]) -> sylva_exp::Result<(Scene, SceneReport)> {
    let (_dir, exp) = load(objects, files);
    exp?.build_scene_with_report()
}

/// The instances of mesh names starting with `prefix`.
fn instances_of<'a>(scene: &'a Scene, prefix: &str) -> Vec<&'a sylva_scene::Instance> {
    scene
        .instances
        .iter()
        .filter(|i| scene.meshes[i.mesh as usize].name.starts_with(prefix))
        .collect()
}

fn generate_error(r: sylva_exp::Result<(Scene, SceneReport)>) -> sylva_exp::Diagnostic {
    match r {
        Err(Error::Generate { diagnostic, .. }) => diagnostic,
        Err(e) => panic!("expected a generator error, got {e}"),
        Ok(_) => panic!("expected a generator error, but the scene built"),
    }
}

fn invalid(r: sylva_exp::Result<sylva_exp::Experiment>) -> Vec<String> {
    match r {
        Err(Error::Invalid(d)) => {
            d.0.iter()
                .map(|d| format!("{}: {}: {}", d.line, d.path, d.message))
                .collect()
        }
        Err(e) => panic!("expected diagnostics, got {e}"),
        Ok(_) => panic!("expected diagnostics, but the file loaded"),
    }
}

const OBJ: &str = "mtllib m.mtl\no trunk\nv 0 0 0\nv 1 0 0\nv 0 0 2\nusemtl bark\nf 1 2 3\n\
                   o crown\nv 0 0 2\nv 1 0 2\nv 0 1 4\nusemtl leaves\nf 4 5 6\n";
const MTL: &str = "newmtl bark\nKd 0.5 0.5 0.5\nnewmtl leaves\nKd 0 1 0\n";

#[test]
fn obj_models_map_materials_by_name_and_scale_to_the_tree_list() {
    let objects = r#"
    - name: birch
      model: {obj: birch.obj, materials: {leaves: leaf, bark: bark}}
      placement: {file: trees.csv}"#;
    let csv = "x,y,height,crown_diameter,rotation\n5,5,8,,90\n10,10,,3,0\n15,15,,,\n";
    let files = [("birch.obj", OBJ), ("m.mtl", MTL), ("trees.csv", csv)];
    let (scene, report) = build(objects, &files).expect("builds");
    let mesh = &scene.meshes[1];
    assert_eq!(mesh.triangles.len(), 2);
    let names: Vec<&str> = mesh
        .materials
        .iter()
        .map(|&m| scene.materials[m as usize].name.as_str())
        .collect();
    assert_eq!(names, ["bark", "leaf"]);
    let inst = instances_of(&scene, "birch");
    assert_eq!(inst.len(), 3);
    // The model is 4 m tall: the first is scaled ×2 to 8 m and turned 90° clockwise (+x goes
    // south, −y); the second ×3 to a 3 m crown (its widest extent is 1 m); the third as is.
    let top = inst[0].transform.transform_point3(Vec3::new(0.0, 1.0, 4.0));
    assert!((top - Vec3::new(7.0, 5.0, 8.0)).length() < 1e-5, "{top}");
    let x = inst[0].transform.transform_vector3(Vec3::X);
    assert!((x - Vec3::new(0.0, -2.0, 0.0)).length() < 1e-5, "{x}");
    let s2 = inst[1].transform.transform_vector3(Vec3::X).length();
    assert!((s2 - 3.0).abs() < 1e-5, "{s2}");
    assert_eq!(inst[2].transform.transform_vector3(Vec3::Z), Vec3::Z);
    assert_eq!(report.objects[0].kind, "model");
    assert!(
        report.lines()[1].contains("1.000 × 1.000 × 4.000"),
        "{:?}",
        report.lines()
    );

    // By group names instead, and a name the map lacks is an error naming it.
    let by_group = objects.replace(
        "{leaves: leaf, bark: bark}}",
        "{crown: leaf, trunk: bark}, by: group}",
    );
    let (scene, _) = build(&by_group, &files).expect("builds by group");
    assert_eq!(scene.meshes[1].materials, [2, 1]);
    let missing = objects.replace(", bark: bark", "");
    let d = generate_error(build(&missing, &files));
    assert_eq!(d.path, "scene.objects[0].model");
    assert!(
        d.message.contains("no Sylva material for `bark`"),
        "{}",
        d.message
    );
}

#[test]
fn obj_models_may_be_y_up() {
    let objects = r#"
    - name: m
      model: {obj: birch.obj, materials: {leaves: leaf, bark: bark}, y_up: true}
      placement: {at: [[5, 5]]}"#;
    let (scene, _) = build(objects, &[("birch.obj", OBJ), ("m.mtl", MTL)]).expect("builds");
    // (x, y, z) ← (x, −z, y): the file's height 4 along z becomes −4 along y, its y 1 the top.
    let b = scene.meshes[1].bounds();
    assert_eq!((b.min.y, b.max.y, b.max.z), (-4.0, 0.0, 1.0));
}

/// A glTF file with one node (translated by +1 in x) holding one triangle of material `leafy`
/// in glTF's y-up frame: (0,0,0), (1,0,0), (0,2,0).
fn gltf_triangle() -> String {
    let mut bytes = Vec::new();
    for v in [0f32, 0., 0., 1., 0., 0., 0., 2., 0.] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let b64 = base64_encode(&bytes);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0,"translation":[1,0,0]}}],
"meshes":[{{"name":"blade","primitives":[{{"attributes":{{"POSITION":0}},"material":0}}]}}],
"materials":[{{"name":"leafy"}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,2,0]}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#
    )
}

fn base64_encode(data: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in data.chunks(3) {
        let n = ((c[0] as u32) << 16)
            | ((*c.get(1).unwrap_or(&0) as u32) << 8)
            | (*c.get(2).unwrap_or(&0) as u32);
        for k in 0..4 {
            if k <= c.len() {
                out.push(T[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn gltf_models_apply_node_transforms_and_turn_y_up_to_z_up() {
    let objects = r#"
    - name: g
      model: {gltf: blade.gltf, materials: {leafy: leaf}}
      placement: {at: [[5, 5]]}"#;
    let files = [("blade.gltf", gltf_triangle())];
    let files: Vec<(&str, &str)> = files.iter().map(|(n, t)| (*n, t.as_str())).collect();
    let (scene, _) = build(objects, &files).expect("builds");
    let mesh = &scene.meshes[1];
    // Translated by +1 in x, then y up → z up: (0, 2, 0) becomes (1, 0, 2).
    assert!(
        mesh.positions.contains(&Vec3::new(1.0, 0.0, 2.0)),
        "{:?}",
        mesh.positions
    );
    assert_eq!(scene.materials[mesh.materials[0] as usize].name, "leaf");
    let z_up = objects.replace("{leafy: leaf}}", "{leafy: leaf}, y_up: false}");
    let (scene, _) = build(&z_up, &files).expect("builds");
    assert!(scene.meshes[1]
        .positions
        .contains(&Vec3::new(1.0, 2.0, 0.0)));
    let by_mesh = objects.replace("{leafy: leaf}}", "{blade: bark}, by: group}");
    let (scene, _) = build(&by_mesh, &files).expect("builds");
    assert_eq!(
        scene.materials[scene.meshes[1].materials[0] as usize].name,
        "bark"
    );
}

const TREE: &str = r#"
    - name: oak
      tree:
        height: 8.4
        crown_base: 3
        crown_diameter: 4
        crown: ellipsoid
        lai: 5.7
        leaf: {shape: disc, radius: 0.05, lad: {mean_inclination: 26.76}}
        trunk_diameter: 0.2
        variants: 3
        materials: {leaf: leaf, trunk: bark}
      placement: {at: [[2, 2], [6, 6], [10, 10], [14, 14]]}"#;

#[test]
fn procedural_trees_meet_their_lai_and_are_instanced_round_robin() {
    let (scene, report) = build(TREE, &[]).expect("builds");
    assert_eq!(scene.meshes.len(), 1 + 3, "ground and 3 variants");
    let inst = instances_of(&scene, "oak");
    let meshes: Vec<u32> = inst.iter().map(|i| i.mesh).collect();
    assert_eq!(meshes, [1, 2, 3, 1]);
    assert_ne!(scene.meshes[1].positions, scene.meshes[2].positions);
    let o = &report.objects[0];
    assert_eq!((o.kind, o.instances, o.meshes), ("tree", 4, 3));
    // 5.7 × π 2² / (π 0.05²) leaves; their area over the crown's cross-section is the LAI
    // (the 12-gons have the discs' area exactly).
    assert_eq!(o.leaves, Some(9120.0));
    let lai = o.lai.expect("tree LAI");
    assert!((lai / 5.7 - 1.0).abs() < 1e-3, "{lai}");
    assert_eq!((o.target_lai, o.lai_basis), (Some(5.7), Some("crown")));
    // Mean of 3 × 9,120 Campbell inclinations: standard error ≈ 0.1°.
    let incl = o.mean_inclination_deg.expect("inclination");
    assert!((incl - 26.76).abs() < 0.6, "{incl}");
    let tile = o.tile_lai.expect("tile LAI");
    assert!(
        (tile - 4.0 * 5.7 * std::f64::consts::PI * 4.0 / 400.0).abs() < 0.01,
        "{tile}"
    );
    let lines = report.lines().join("\n");
    assert!(
        lines.contains("object oak (tree): 4 instances of 3 meshes"),
        "{lines}"
    );
    assert!(lines.contains("per plant 9120 leaves"), "{lines}");
    assert!(lines.contains("(target 5.7,"), "{lines}");
    // Round robin is the default; `random` assigns by a seeded stream.
    let random = TREE.replace("variants: 3", "variants: 3\n        assign: random");
    let (a, _) = build(&random, &[]).expect("builds");
    let (b, _) = build(&random, &[]).expect("builds");
    assert_eq!(a.content_hash(), b.content_hash());
}

#[test]
fn tree_parameters_are_checked_when_loading() {
    let bad = TREE
        .replace("crown_base: 3", "crown_base: 9")
        .replace("trunk: bark}", "}")
        .replace("variants: 3", "variants: 0");
    let got = invalid(load(&bad, &[]).1);
    assert_eq!(got.len(), 3, "{got:#?}");
    assert!(
        got[0].contains("tree.crown_base: the crown base 9 m must be below"),
        "{got:#?}"
    );
    assert!(
        got[1].contains("tree.variants: must be 1 to 1000, not 0"),
        "{got:#?}"
    );
    assert!(
        got[2].contains("tree.materials: missing field `trunk`"),
        "{got:#?}"
    );
    let huge = TREE.replace("lai: 5.7", "lai: 5e6");
    let got = invalid(load(&huge, &[]).1);
    assert!(got[0].contains("tree.lai: leaf cloud needs"), "{got:#?}");
}

#[test]
fn scaling_a_tree_to_a_listed_height_keeps_its_crown_lai() {
    let objects = TREE.replace(
        "placement: {at: [[2, 2], [6, 6], [10, 10], [14, 14]]}",
        "placement: {file: t.csv}",
    );
    let (scene, report) = build(&objects, &[("t.csv", "x,y,height\n5,5,12\n")]).expect("builds");
    let inst = instances_of(&scene, "oak")[0];
    let top = scene.meshes[inst.mesh as usize]
        .bounds()
        .transformed(&inst.transform)
        .max
        .z;
    assert!((top - 12.0).abs() < 1e-4, "{top}");
    // Crown LAI is unchanged by a uniform scale; the tile's leaf area grows as its square.
    let o = &report.objects[0];
    assert!((o.lai.expect("lai") / 5.7 - 1.0).abs() < 1e-3);
    let unscaled = 5.7 * std::f64::consts::PI * 4.0;
    let s = 12.0 / scene.meshes[inst.mesh as usize].bounds().max.z as f64;
    let tile = o.tile_lai.expect("tile") * 400.0;
    assert!((tile / (unscaled * s * s) - 1.0).abs() < 2e-3, "{tile}");
}

const CORN: &str = r#"
    - name: maize
      corn:
        height: 1.6
        mean_inclination: 57.3
        target_lai: 2.6
        variants: 3
        assign: random
        materials: {stem: bark, leaf: leaf}
      placement:
        rows:
          row_width: 0.5
          plant_spacing: 0.25
          region: {extent: [[2, 7], [3, 5]]}"#;

#[test]
fn corn_rows_meet_the_target_lai_and_inclination() {
    let (scene, report) = build(CORN, &[]).expect("builds");
    let inst = instances_of(&scene, "maize");
    // 10 rows across 5 m, 8 plants along 2 m: 80 plants, none outside the region.
    assert_eq!(inst.len(), 80);
    for i in &inst {
        let p = Vec3::from(i.transform.translation);
        assert!(
            (2.0..7.0).contains(&p.x) && (3.0..5.0).contains(&p.y),
            "{p}"
        );
    }
    let o = &report.objects[0];
    assert_eq!((o.kind, o.meshes, o.leaves), ("corn", 3, Some(12.0)));
    let lai = o.lai.expect("lai");
    assert!((lai / 2.6 - 1.0).abs() < 0.01, "{lai}");
    assert_eq!(o.lai_basis, Some("row cell"));
    let incl = o.mean_inclination_deg.expect("inclination");
    assert!((incl - 57.3).abs() < 2.0, "{incl}");
    // The region holds exactly 80 cells of 0.125 m², so its LAI is the cell LAI.
    assert!(
        o.notes[0].contains("80 plants in the rows region of 10.00 m²"),
        "{:?}",
        o.notes
    );
    let tile = o.tile_lai.expect("tile") * 400.0 / 10.0;
    assert!((tile / 2.6 - 1.0).abs() < 0.01, "{tile}");
    // Every plant's top is at 1.6 m.
    for m in 1..=3 {
        assert!((scene.meshes[m].bounds().max.z - 1.6).abs() < 1e-3);
    }
}

#[test]
fn corn_leaf_area_needs_a_ground_area_per_plant() {
    let at = CORN.replace(
        "rows:\n          row_width: 0.5\n          plant_spacing: 0.25\n          region: {extent: [[2, 7], [3, 5]]}",
        "at: [[5, 5]]",
    );
    let got = invalid(load(&at, &[]).1);
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains("corn.target_lai: give `row_width` and `plant_spacing`"),
        "{got:#?}"
    );
    let explicit = at.replace(
        "target_lai: 2.6",
        "target_lai: {value: 2.6, row_width: 0.5, plant_spacing: 0.25}",
    );
    let (_, report) = build(&explicit, &[]).expect("builds");
    assert!((report.objects[0].lai.expect("lai") / 2.6 - 1.0).abs() < 0.01);
    let area = at.replace("target_lai: 2.6", "leaf_area: 0.2");
    let (_, report) = build(&area, &[]).expect("builds");
    let a = report.objects[0].leaf_area_m2.expect("area");
    assert!((a / 0.2 - 1.0).abs() < 0.01, "{a}");
    assert_eq!(report.objects[0].lai, None);
}

#[test]
fn rows_in_a_polygon_with_jitter_stay_inside_and_repeat_per_seed() {
    let objects = r#"
    - name: rows
      leaf_cloud: {shape: {sphere: {radius: 0.1}}, leaf: {shape: disc, radius: 0.02}, count: 3, material: leaf}
      placement:
        rows:
          row_width: 1
          plant_spacing: 0.5
          azimuth: 30
          region: {polygon: [[2, 2], [18, 2], [10, 18]]}
          jitter: 0.2
          random_rotation: true"#;
    let (a, _) = build(objects, &[]).expect("builds");
    let (b, _) = build(objects, &[]).expect("builds");
    assert_eq!(a.content_hash(), b.content_hash());
    let inst = instances_of(&a, "rows");
    // About area / cell = 128 / 0.5 plants.
    assert!((230..=282).contains(&inst.len()), "{}", inst.len());
    let region = sylva_gen::placement::Region::Polygon(vec![[2.0, 2.0], [18.0, 2.0], [10.0, 18.0]]);
    for i in &inst {
        let p = i.transform.translation;
        assert!(region.contains([p.x as f64, p.y as f64]), "{p}");
    }
}

#[test]
fn lsystem_objects_use_their_grammar_parameters() {
    let grammar = root().join("lsystems/bush.lsys");
    let objects = format!(
        r#"
    - name: bush
      lsystem:
        grammar: {}
        params: {{depth: 3, angle: 35}}
        variants: 2
        materials: {{stem: bark, leaf: leaf}}
      placement: {{at: [[5, 5], [10, 10]]}}"#,
        grammar.display()
    );
    let (scene, report) = build(&objects, &[]).expect("builds");
    assert_eq!(scene.meshes.len(), 3);
    let o = &report.objects[0];
    assert_eq!(o.kind, "lsystem");
    // Each X(d < 3) splits into 3 or 2 branches at random, and each of the 2^3 to 3^3 twig ends
    // carries 2 leaves.
    let blades = o.leaves.expect("blades");
    assert!((16.0..=54.0).contains(&blades), "{blades}");
    assert_ne!(scene.meshes[1].triangles.len(), 0);
    assert!(o.leaf_area_m2.expect("area") > 0.0);
    let got = invalid(load(&objects.replace("depth: 3", "dpth: 3"), &[]).1);
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains("lsystem.params.dpth: unknown grammar parameter `dpth`"),
        "{got:#?}"
    );
    assert!(got[0].contains("depth"), "{got:#?}");
    let broken = objects.replace(&grammar.display().to_string(), "bad.lsys");
    let got = invalid(load(&broken, &[("bad.lsys", "axiom: F(\n")]).1);
    assert!(
        got[0].contains("lsystem.grammar: ") && got[0].contains("bad.lsys:1:"),
        "{got:#?}"
    );
}

const TWO_SPECIES: &str = r#"
    - name: pines
      leaf_cloud: {shape: {sphere: {radius: 1}}, offset: [0, 0, 2], leaf: {shape: disc, radius: 0.05}, count: 5, material: leaf}
      placement: {file: trees.csv, species: pine}
    - name: birches
      leaf_cloud: {shape: {sphere: {radius: 1}}, offset: [0, 0, 2], leaf: {shape: disc, radius: 0.05}, count: 5, material: leaf}
      placement: {file: trees.csv, species: [birch]}"#;

const LIST: &str = "x,y,species\n1,1,pine\n2,2,birch\n# a comment\n3,3,pine\n4,4,elm\n";

#[test]
fn species_columns_choose_the_object() {
    let list = LIST.replace("4,4,elm\n", "");
    let (scene, report) = build(TWO_SPECIES, &[("trees.csv", &list)]).expect("builds");
    let x = |name: &str| -> Vec<f32> {
        instances_of(&scene, name)
            .iter()
            .map(|i| i.transform.translation.x)
            .collect()
    };
    assert_eq!(x("pines"), [1.0, 3.0]);
    assert_eq!(x("birches"), [2.0]);
    assert!(
        report.objects[0].notes[0].contains("2 of 3 rows"),
        "{:?}",
        report.objects[0].notes
    );
}

#[test]
fn an_unclaimed_species_is_an_error_naming_it_and_its_line() {
    let d = generate_error(build(TWO_SPECIES, &[("trees.csv", LIST)]));
    assert_eq!(d.path, "scene.objects[0].placement.file");
    assert!(
        d.message
            .contains("trees.csv:6: species `elm` is claimed by no object"),
        "{}",
        d.message
    );
    assert!(
        d.message.contains("species_required: false"),
        "{}",
        d.message
    );
    // Allowed to skip: the elm is left out and the report says so.
    let (_dir, exp) = load(TWO_SPECIES, &[("trees.csv", LIST)]);
    let path = exp.expect("loads").file;
    let text = std::fs::read_to_string(&path).expect("read").replace(
        "  boundary: open\n",
        "  boundary: open\n  species_required: false\n",
    );
    std::fs::write(&path, text).expect("write");
    let (scene, report) = sylva_exp::load(&path)
        .expect("loads")
        .build_scene_with_report()
        .expect("builds");
    assert_eq!(scene.instances.len(), 1 + 3);
    assert!(
        report.lines().join("\n").contains("1 rows of"),
        "{:?}",
        report.lines()
    );
    // A filter naming a species the file lacks is an error, with the closest name suggested.
    let typo = TWO_SPECIES.replace("species: [birch]", "species: [brich]");
    let d = generate_error(build(&typo, &[("trees.csv", LIST)]));
    assert_eq!(d.path, "scene.objects[1].placement.species");
    assert!(
        d.message.contains("no row of") && d.message.contains("did you mean `birch`?"),
        "{}",
        d.message
    );
}

#[test]
fn less_and_dart_lists_give_the_csv_positions() {
    let csv = "x,y,z,rotation\n11,12,0.5,30\n13.5,14,0,0\n";
    let less = "pine 1 2 0.5 30\npine 3.5 4 0 0\n";
    let dart = "index x y z sx sy sz rx ry rz\n0 1 2 0.5 1 1 1 0 0 30\n0 3.5 4 0 1 1 1 0 0 0\n";
    let object = |placement: &str| {
        format!(
            r#"
    - name: t
      leaf_cloud: {{shape: {{sphere: {{radius: 1}}}}, offset: [0, 0, 2], leaf: {{shape: disc, radius: 0.05}}, count: 5, material: leaf}}
      placement: {placement}"#
        )
    };
    let files = [
        ("t.csv", csv),
        ("instances.txt", less),
        ("objects.txt", dart),
    ];
    let transforms = |p: &str| -> Vec<glam::Affine3A> {
        let (scene, _) = build(&object(p), &files).expect("builds");
        instances_of(&scene, "t")
            .iter()
            .map(|i| i.transform)
            .collect()
    };
    let reference = transforms("{file: t.csv}");
    assert_eq!(reference.len(), 2);
    for p in [
        "{file: instances.txt, format: less, corner: [10, 10]}",
        "{file: objects.txt, format: dart, corner: [10, 10]}",
    ] {
        let t = transforms(p);
        for (a, b) in t.iter().zip(&reference) {
            assert!(a.abs_diff_eq(*b, 1e-5), "{p}: {a:?} vs {b:?}");
        }
    }
    // The corner defaults to the tile's lower-left corner (0, 0 here).
    let t = transforms("{file: instances.txt, format: less}");
    assert_eq!(t[0].translation.x, 1.0);
    // `corner` with a CSV, and `format` without a file, are errors at their keys.
    let got = invalid(load(&object("{file: t.csv, corner: [1, 1]}"), &files).1);
    assert!(
        got[0].contains("placement.corner: `corner` is for"),
        "{got:#?}"
    );
    let got = invalid(load(&object("{at: [[1, 1]], format: less}"), &files).1);
    assert!(
        got[0].contains("placement.format: `format` goes only with a `file`"),
        "{got:#?}"
    );
}

#[test]
fn an_object_takes_exactly_one_geometry() {
    let objects = r#"
    - name: two
      leaf_cloud: {shape: {sphere: {radius: 1}}, leaf: {shape: disc, radius: 0.05}, count: 5, material: leaf}
      tree: {height: 5, crown_base: 1, crown_diameter: 2, lai: 1, leaf: {shape: disc, radius: 0.05}, materials: {leaf: leaf}}
      placement: {at: [[1, 1]]}
    - name: none
      placement: {at: [[1, 1]]}"#;
    let got = invalid(load(objects, &[]).1);
    assert_eq!(got.len(), 2, "{got:#?}");
    assert!(
        got[0].contains("scene.objects[0]: an object needs exactly one geometry"),
        "{got:#?}"
    );
    assert!(
        got[0].contains("(2 given)") && got[1].contains("(0 given)"),
        "{got:#?}"
    );
}

#[test]
fn unknown_materials_of_generated_objects_are_reported() {
    let objects = CORN.replace("stem: bark", "stem: bork");
    let got = invalid(load(&objects, &[]).1);
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains("corn.materials.stem: unknown material `bork`"),
        "{got:#?}"
    );
}

#[test]
fn zenith_sweeps_view_along_one_azimuth() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("exp.yaml");
    let yaml = HEAD.replace("OBJECTS\n", "").replace(
        "sensors: {nadir: {orthographic: {resolution: 1}, spp: 1}}",
        "sensors: {arc: {zenith_sweep: {zeniths: [0, 50, 5], azimuth: 120}, resolution: 1, spp: 1}}",
    );
    std::fs::write(&file, &yaml).expect("write");
    let exp = sylva_exp::load(&file).expect("loads");
    let views = &exp.sensors[0].views;
    assert_eq!(views.len(), 11);
    assert_eq!(
        (views[0].label.as_str(), views[10].label.as_str()),
        ("vz+00", "vz+50")
    );
    assert!(views.iter().all(|v| v.azimuth_deg == 120.0));
    assert_eq!(views[3].zenith_deg, 15.0);
    std::fs::write(&file, yaml.replace("[0, 50, 5]", "[-5, 50, 5]")).expect("write");
    let got = invalid(sylva_exp::load(&file));
    assert!(
        got[0].contains("zenith_sweep.zeniths: every view zenith must lie in [0, 90)"),
        "{got:#?}"
    );
}
