//! Model tests: OBJ material and group mapping, glTF node transforms, instance transforms.

use super::*;

const OBJ: &str = "mtllib tree.mtl
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 2
o trunk
usemtl bark
f 1 2 3
o crown
usemtl leaf
f 1 2 4
f 2 3 4
";

fn obj_dir() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("tree.mtl"),
        "newmtl bark\nKd 0.3 0.2 0.1\nnewmtl leaf\nKd 0.1 0.5 0.1\n",
    )
    .unwrap();
    let p = dir.path().join("tree.obj");
    std::fs::write(&p, OBJ).unwrap();
    (dir, p)
}

#[test]
fn obj_materials_and_groups_map_by_name() {
    let (_d, p) = obj_dir();
    let map: MaterialMap = [("bark".to_string(), 0), ("leaf".to_string(), 1)].into();
    let m = load_obj(&p, &map, NameSource::Material).unwrap();
    assert_eq!(m.triangles.len(), 3);
    let mut mats = m.materials.clone();
    mats.sort();
    assert_eq!(mats, vec![0, 1, 1]);
    let groups: MaterialMap = [("trunk".to_string(), 7), ("crown".to_string(), 8)].into();
    let g = load_obj(&p, &groups, NameSource::Group).unwrap();
    let mut mats = g.materials.clone();
    mats.sort();
    assert_eq!(mats, vec![7, 8, 8]);
    let only_bark: MaterialMap = [("bark".to_string(), 0)].into();
    let e = load_obj(&p, &only_bark, NameSource::Material)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`leaf`") && e.contains("tree.obj"), "{e}");
    assert!(load_obj(&p.with_file_name("none.obj"), &map, NameSource::Material).is_err());
}

/// Standard base64 of `bytes`.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn gltf_file(dir: &Path) -> std::path::PathBuf {
    let pos: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bytes: Vec<u8> = pos.iter().flat_map(|v| v.to_le_bytes()).collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"translation":[10,0,0],"children":[1]}},{{"scale":[2,2,2],"mesh":0}}],
"meshes":[{{"name":"blade","primitives":[{{"attributes":{{"POSITION":0}},"material":0}}]}}],
"materials":[{{"name":"leafy"}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        base64(&bytes)
    );
    let p = dir.join("blade.gltf");
    std::fs::write(&p, json).unwrap();
    p
}

#[test]
fn gltf_applies_node_transforms_and_maps_names() {
    let dir = tempfile::tempdir().unwrap();
    let p = gltf_file(dir.path());
    let map: MaterialMap = [("leafy".to_string(), 3)].into();
    let m = load_gltf(&p, &map, NameSource::Material, false).unwrap();
    assert_eq!(
        m.positions,
        vec![
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(12.0, 0.0, 0.0),
            Vec3::new(10.0, 2.0, 0.0)
        ]
    );
    assert_eq!(
        (m.triangles.clone(), m.materials.clone()),
        (vec![[0, 1, 2]], vec![3])
    );
    let z = load_gltf(&p, &map, NameSource::Material, true).unwrap();
    assert!(
        (z.positions[2] - Vec3::new(10.0, 0.0, 2.0)).length() < 1e-6,
        "{:?}",
        z.positions[2]
    );
    let by_mesh: MaterialMap = [("blade".to_string(), 9)].into();
    assert_eq!(
        load_gltf(&p, &by_mesh, NameSource::Group, false)
            .unwrap()
            .materials,
        vec![9]
    );
    let e = load_gltf(&p, &by_mesh, NameSource::Material, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`leafy`"), "{e}");
}

#[test]
fn instances_rotate_scale_and_stand_on_the_ground() {
    let b = Aabb {
        min: Vec3::new(-1.0, -1.0, 0.0),
        max: Vec3::new(1.0, 0.5, 4.0),
    };
    let mut p = Placed::at(5.0, 6.0);
    p.height = Some(8.0);
    p.rotation_deg = 90.0;
    let t = instance_transform(&b, &p, 1.5).unwrap();
    // Scale 2, then +x turns clockwise to −y, then the base goes to (5, 6, 1.5).
    let q = t.transform_point3(Vec3::new(1.0, 0.0, 0.0));
    assert!((q - Vec3::new(5.0, 4.0, 1.5)).length() < 1e-5, "{q}");
    assert!((t.transform_point3(Vec3::new(0.0, 0.0, 4.0)).z - 9.5).abs() < 1e-5);
    let mut c = Placed::at(0.0, 0.0);
    c.crown_diameter = Some(1.0);
    c.scale = 3.0;
    c.z = Some(-2.0);
    let t = instance_transform(&b, &c, 0.0).unwrap();
    // Larger horizontal extent 2 → 1 m, times the scale 3.
    assert!((t.transform_point3(Vec3::new(0.0, 0.0, 1.0)).z - (-2.0 + 1.5)).abs() < 1e-5);
    let flat = Aabb {
        min: Vec3::ZERO,
        max: Vec3::new(1.0, 1.0, 0.0),
    };
    assert!(instance_transform(&flat, &p, 0.0).is_err());
}

/// The error of loading OBJ `text` (grouped by names `o`), as text.
fn obj_err(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.obj");
    std::fs::write(&p, text).unwrap();
    let map: MaterialMap = [("g".to_string(), 0)].into();
    load_obj(&p, &map, NameSource::Group)
        .unwrap_err()
        .to_string()
}

#[test]
fn obj_errors_name_the_file_and_line() {
    let verts = "o g\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
    let e = obj_err(&format!("{verts}f 1 2 3\nf 1 3"));
    assert!(
        e.contains("bad.obj:7: a face needs at least 3 vertices, this one has 2"),
        "{e}"
    );
    let e = obj_err(&format!("{verts}f 1 2 99\n"));
    assert!(
        e.contains("bad.obj:6: face vertex index 99 is out of range") && e.contains("1..=4"),
        "{e}"
    );
    let e = obj_err(&format!("{verts}f 0 1 2\n"));
    assert!(e.contains("bad.obj:6: face vertex index 0"), "{e}");
    let e = obj_err("o g\nv 0 0 0\nf -1 -2 -3\nv 1 0 0\nv 0 1 0\n");
    assert!(
        e.contains("bad.obj:3: face vertex index -2") && e.contains("1 vertices read"),
        "{e}"
    );
    let e = obj_err("o g\nv 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
    assert!(
        e.contains("bad.obj:3: vertex 2: y = `nan` is not a finite number"),
        "{e}"
    );
    let e = obj_err("o g\nv 0 0 1e39\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert!(e.contains("bad.obj:2: vertex 1: z = `1e39`"), "{e}");
    let e = obj_err(&format!("{verts}f 1/1 x/2 3\n"));
    assert!(e.contains("bad.obj:6: face vertex `x/2`"), "{e}");
    // Texture and normal indices, comments and relative indices are fine.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ok.obj");
    std::fs::write(
        &p,
        format!("{verts}vt 0 0\n# tri\nf 1/1 2/1 3/1\nf -1 -2 -3\n"),
    )
    .unwrap();
    let map: MaterialMap = [("g".to_string(), 0)].into();
    assert_eq!(
        load_obj(&p, &map, NameSource::Group)
            .unwrap()
            .triangles
            .len(),
        2
    );
}

#[test]
fn gltf_bad_indices_and_missing_buffers_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(gltf_file(dir.path())).unwrap();
    let map: MaterialMap = [("leafy".to_string(), 3)].into();
    let load = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        load_gltf(&p, &map, NameSource::Material, false)
            .unwrap_err()
            .to_string()
    };
    // The fuzz crash: POSITION names accessor 1 of 1 (gltf-json indexes it unchecked).
    let e = load(
        "a.gltf",
        &good.replace(r#""POSITION":0"#, r#""POSITION":1"#),
    );
    assert!(
        e.contains("a.gltf: mesh 0 primitive 0 attribute POSITION refers to accessor 1, but the file has 1 accessors"),
        "{e}"
    );
    let e = load(
        "b.gltf",
        &good.replace(r#""bufferView":0"#, r#""bufferView":5"#),
    );
    assert!(
        e.contains("b.gltf: accessor 0 refers to buffer view 5"),
        "{e}"
    );
    let e = load("c.gltf", &good.replace(r#""mesh":0"#, r#""mesh":2"#));
    assert!(e.contains("c.gltf: node 1 refers to mesh 2"), "{e}");
    let e = load(
        "d.gltf",
        &good.replace(r#""children":[1]"#, r#""children":[0]"#),
    );
    assert!(e.contains("d.gltf: the node hierarchy has a cycle"), "{e}");
    let uri = good
        .split(r#""uri":""#)
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .to_string();
    let e = load("e.gltf", &good.replace(&uri, "missing.bin"));
    assert!(
        e.contains("e.gltf: buffer 0 is the file `missing.bin`, which does not exist"),
        "{e}"
    );
    // An external buffer that exists but is short names the buffer.
    std::fs::write(dir.path().join("short.bin"), [0u8; 8]).unwrap();
    let e = load("f.gltf", &good.replace(&uri, "short.bin"));
    assert!(e.contains("f.gltf: buffer 0 (`short.bin`)"), "{e}");
}
