//! The `.glb` scene file: exact round trips, size proportional to unique meshes plus instances,
//! the EXT_mesh_gpu_instancing layout a viewer sees, and malformed input.

mod common;

use common::{assemble, assemble_raw, edge_case_scene, optics, read_floats, sample_scene, split};
use glam::{Affine3A, Quat, Vec3};
use std::collections::BTreeMap;
use sylva_scene::{glb, Boundary, Error, Instance, Material, Mesh, Scene, Tile};

fn assert_format_error(bytes: &[u8], expect: &str) {
    match glb::from_bytes(bytes) {
        Err(Error::Format { reason, .. }) => {
            assert!(
                reason.contains(expect),
                "expected a reason containing {expect:?}, got {reason:?}"
            )
        }
        Err(e) => panic!("expected Error::Format ({expect}), got {e}"),
        Ok(_) => panic!("expected Error::Format ({expect}), got a scene"),
    }
}

#[test]
fn sample_scene_round_trips_exactly_through_a_file() {
    let scene = sample_scene();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.glb");
    glb::write(&scene, &path).unwrap();
    let back = glb::read(&path).unwrap();
    // Bit-exact, transforms included: the exact linear parts travel in _SYLVA_LINEAR.
    assert_eq!(back, scene);
    assert_eq!(back.content_hash(), scene.content_hash());
    assert_eq!(back.traced_instances(), scene.traced_instances());
    // The write left no temporary file behind and is deterministic.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("scene.glb")]);
    assert_eq!(
        std::fs::read(&path).unwrap(),
        glb::to_bytes(&scene).unwrap()
    );
    // Overwriting an existing file works.
    glb::write(&back, &path).unwrap();
    assert_eq!(glb::read(&path).unwrap(), scene);
}

#[test]
fn provenance_round_trips_and_is_absent_unless_written() {
    let scene = sample_scene();
    let prov = glb::Provenance {
        experiment: "oasis".into(),
        experiment_hash: "ab12".into(),
        objects: vec!["poplars".into(), "corn".into()],
    };
    let bytes = glb::to_bytes_with_provenance(&scene, Some(&prov)).unwrap();
    let (back, got) = glb::from_bytes_with_provenance(&bytes).unwrap();
    assert_eq!(back, scene);
    assert_eq!(got, Some(prov));
    let (json, _) = split(&bytes);
    assert_eq!(
        json["asset"]["extras"]["sylva"]["provenance"]["objects"][1],
        "corn"
    );
    // Without it the file is the one `to_bytes` writes, and reads back with none.
    let plain = glb::to_bytes_with_provenance(&scene, None).unwrap();
    assert_eq!(plain, glb::to_bytes(&scene).unwrap());
    assert_eq!(glb::from_bytes_with_provenance(&plain).unwrap().1, None);
}

#[test]
fn sample_scene_uses_the_order_accessors() {
    // The fixture interleaves materials within the crown and meshes among the instances, so
    // both order accessors are exercised; check that they are really there.
    let (json, _) = split(&glb::to_bytes(&sample_scene()).unwrap());
    let sylva = &json["asset"]["extras"]["sylva"];
    assert_eq!(sylva["version"], glb::FORMAT_VERSION);
    assert!(sylva["instance_order"].is_u64());
    assert!(sylva["meshes"][0]["triangle_order"].is_u64());
    assert!(sylva["meshes"][1].get("triangle_order").is_none());
    assert_eq!(sylva["tile"]["boundary"], "periodic");
    assert_eq!(
        sylva["origin"],
        serde_json::json!([412_000.0, 4_312_000.0, 1500.1])
    );
    // A file written before the origin existed reads back with the origin at 0.
    let bytes = glb::to_bytes(&sample_scene()).unwrap();
    let (mut j, bin) = split(&bytes);
    j["asset"]["extras"]["sylva"]
        .as_object_mut()
        .unwrap()
        .remove("origin")
        .unwrap();
    assert_eq!(
        glb::from_bytes(&assemble(&j, &bin)).unwrap().origin,
        [0.0; 3]
    );
    assert_eq!(sylva["materials"][0]["optics"]["red"]["reflectance"], 0.06);
    assert_eq!(sylva["materials"][2]["temperature"]["sunlit_k"], 318.15);
}

#[test]
fn grouped_scenes_and_edge_cases_round_trip() {
    // No materials, meshes or instances.
    let empty = Scene::new(Tile {
        x: [0.0, 1.0],
        y: [0.0, 2.0],
        boundary: Boundary::Open,
    });
    assert_eq!(
        glb::from_bytes(&glb::to_bytes(&empty).unwrap()).unwrap(),
        empty
    );
    let s = edge_case_scene();
    let bytes = glb::to_bytes(&s).unwrap();
    assert_eq!(glb::from_bytes(&bytes).unwrap(), s);
    let (json, _) = split(&bytes);
    let node = &json["nodes"][1]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
    assert!(node.get("_SYLVA_LINEAR").is_none(), "{node}");
    assert!(json["nodes"][0]["extras"]["sylva_instancing"].is_object());
    // A hand-made file may leave out attributes that take glTF's defaults (here the identity
    // rotations).
    let mut j = json.clone();
    let attrs = j["nodes"][1]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]
        .as_object_mut()
        .unwrap();
    attrs.remove("ROTATION").unwrap();
    let (_, bin) = split(&bytes);
    assert_eq!(glb::from_bytes(&assemble(&j, &bin)).unwrap(), s);
    assert!(json["asset"]["extras"]["sylva"]
        .get("instance_order")
        .is_none());
}

#[test]
fn a_sheared_instance_is_refused_on_write() {
    let mut s = sample_scene();
    s.instances[2].transform =
        Affine3A::from_scale(Vec3::new(1.0, 3.0, 1.0)) * Affine3A::from_rotation_z(0.5);
    match glb::to_bytes(&s) {
        Err(Error::Invalid(m)) => assert!(m.contains("instance 2") && m.contains("shear"), "{m}"),
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
    // An invalid scene is refused too (here a material index past the list).
    let mut s = sample_scene();
    s.meshes[0].materials[0] = 9;
    assert!(matches!(glb::to_bytes(&s), Err(Error::Invalid(_))));
}

/// A deterministic 1,000-triangle mesh (leaf-like triangles scattered in a box).
fn thousand_triangles() -> Mesh {
    let mut x = 0x9E37_79B9u32;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x >> 8) as f32 / (1 << 24) as f32
    };
    let mut mesh = Mesh {
        name: "crown".into(),
        ..Mesh::default()
    };
    for t in 0..1000u32 {
        let c = Vec3::new(next() * 4.0 - 2.0, next() * 4.0 - 2.0, 3.0 + next() * 5.0);
        for _ in 0..3 {
            mesh.positions
                .push(c + Vec3::new(next(), next(), next()) * 0.1);
        }
        mesh.triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
        mesh.materials.push(0);
    }
    mesh
}

#[test]
fn file_size_grows_with_instances_not_flattened_triangles() {
    let scene_with = |n: usize| {
        let mut s = Scene::new(Tile {
            x: [0.0, 100.0],
            y: [0.0, 100.0],
            boundary: Boundary::Periodic,
        });
        s.add_material(Material {
            name: "leaf".into(),
            optics: BTreeMap::from([("nir".into(), optics(0.45, 0.45))]),
            temperature: None,
        });
        let mesh = s.add_mesh(thousand_triangles());
        for i in 0..n {
            let (x, y) = ((i % 100) as f32, (i / 100) as f32);
            s.instances.push(Instance {
                mesh,
                transform: Affine3A::from_scale_rotation_translation(
                    Vec3::splat(0.8 + 0.4 * (i % 7) as f32 / 7.0),
                    Quat::from_rotation_z(i as f32 * 0.61),
                    Vec3::new(x, y, 0.0),
                ),
            });
        }
        s
    };
    let one = glb::to_bytes(&scene_with(1)).unwrap().len();
    let big_scene = scene_with(10_001);
    let big = glb::to_bytes(&big_scene).unwrap();
    let per_instance = (big.len() - one) as f64 / 10_000.0;
    // TRS (40 bytes) + the exact linear part (36 bytes) per instance, nothing per triangle.
    assert!(
        (76.0..77.0).contains(&per_instance),
        "{per_instance} bytes per instance"
    );
    let flattened = 10_001 * 1000 * (3 * 12 + 3 * 4);
    eprintln!(
        "1 instance: {one} B; 10,001 instances: {} B ({per_instance:.1} B per extra instance); \
         flattened triangles alone would take {flattened} B",
        big.len()
    );
    assert!(big.len() - one < 800_000 && big.len() * 500 < flattened);
    assert_eq!(glb::from_bytes(&big).unwrap(), big_scene);
}

#[test]
fn instancing_extension_is_laid_out_as_a_viewer_expects() {
    let scene = sample_scene();
    let bytes = glb::to_bytes(&scene).unwrap();
    let (json, bin) = split(&bytes);
    let used: Vec<_> = json["extensionsUsed"].as_array().unwrap().iter().collect();
    assert_eq!(used, vec!["EXT_mesh_gpu_instancing"]);
    assert!(json.get("extensionsRequired").is_none());
    // Materials: named after Sylva's, doubleSided exactly for the thin one, colour from RGB
    // bands where they exist.
    let mats = json["materials"].as_array().unwrap();
    let names: Vec<_> = mats.iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["leaf", "bark", "soil"]);
    let sided: Vec<_> = mats
        .iter()
        .map(|m| m["doubleSided"].as_bool().unwrap())
        .collect();
    assert_eq!(sided, [true, false, false]);
    assert_eq!(
        mats[1]["pbrMetallicRoughness"]["baseColorFactor"],
        serde_json::json!([0.3, 0.2, 0.1, 1.0])
    );
    // One primitive per material used by the crown, in order of first use.
    let prims = json["meshes"][0]["primitives"].as_array().unwrap();
    let pm: Vec<_> = prims
        .iter()
        .map(|p| p["material"].as_u64().unwrap())
        .collect();
    assert_eq!(pm, [0, 1]);

    // Every instance as a viewer composes it from TRS matches the Sylva transform.
    let mut seen = 0;
    for (ni, node) in json["nodes"].as_array().unwrap().iter().enumerate() {
        let attrs = &node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
        assert!(node["mesh"].is_u64(), "node {ni} needs a mesh");
        let acc = |name: &str| attrs[name].as_u64().unwrap();
        for (name, ty) in [
            ("TRANSLATION", "VEC3"),
            ("ROTATION", "VEC4"),
            ("SCALE", "VEC3"),
        ] {
            let a = &json["accessors"][acc(name) as usize];
            assert_eq!(
                (a["type"].as_str().unwrap(), a["componentType"].as_u64()),
                (ty, Some(5126))
            );
        }
        let t = read_floats(&json, &bin, acc("TRANSLATION"));
        let r = read_floats(&json, &bin, acc("ROTATION"));
        let s = read_floats(&json, &bin, acc("SCALE"));
        let n = t.len() / 3;
        assert_eq!((r.len(), s.len()), (4 * n, 3 * n));
        let mesh_index = json["asset"]["extras"]["sylva"]["meshes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|m| m["node"] == ni)
            .unwrap() as u32;
        let originals: Vec<_> = scene
            .instances
            .iter()
            .filter(|i| i.mesh == mesh_index)
            .collect();
        assert_eq!(originals.len(), n);
        for (i, orig) in originals.iter().enumerate() {
            let q = Quat::from_slice(&r[4 * i..]);
            assert!((q.length() - 1.0).abs() < 1e-6, "non-unit rotation {q}");
            let viewer = Affine3A::from_scale_rotation_translation(
                Vec3::from_slice(&s[3 * i..]),
                q,
                Vec3::from_slice(&t[3 * i..]),
            );
            assert!(
                viewer.abs_diff_eq(orig.transform, 2e-6),
                "{viewer} vs {}",
                orig.transform
            );
            seen += 1;
        }
    }
    assert_eq!(seen, scene.instances.len());
}

#[test]
fn the_gltf_crate_reads_the_geometry() {
    // An independent glTF reader sees the same vertices and, per material, the same triangles.
    let scene = sample_scene();
    let bytes = glb::to_bytes(&scene).unwrap();
    let g = gltf::Gltf::from_slice(&bytes).expect("the gltf crate accepts the file");
    let blob = g.blob.as_deref().unwrap();
    let meshes: Vec<_> = g.meshes().collect();
    assert_eq!(meshes.len(), 2);
    for (gm, sm) in meshes.iter().zip(&scene.meshes) {
        assert_eq!(gm.name(), Some(sm.name.as_str()));
        for p in gm.primitives() {
            let reader = p.reader(|_| Some(blob));
            let pos: Vec<Vec3> = reader.read_positions().unwrap().map(Vec3::from).collect();
            assert_eq!(pos, sm.positions);
            let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            let m = p.material().index().unwrap() as u32;
            let expect: Vec<u32> = sm
                .triangles
                .iter()
                .zip(&sm.materials)
                .filter(|(_, &tm)| tm == m)
                .flat_map(|(t, _)| *t)
                .collect();
            assert_eq!(idx, expect);
        }
    }
}

#[test]
fn malformed_inputs_are_format_errors() {
    let good = glb::to_bytes(&sample_scene()).unwrap();
    let (json, bin) = split(&good);

    // Truncation anywhere.
    for cut in [0, 3, 11, 12, 19, 40, good.len() / 2, good.len() - 1] {
        assert_format_error(&good[..cut], "truncated");
    }
    let mut b = good.clone();
    b[0..4].copy_from_slice(b"GLTF");
    assert_format_error(&b, "wrong magic");
    let mut b = good.clone();
    b[4] = 1;
    assert_format_error(&b, "version 1");
    assert_format_error(&assemble_raw(b"{\"asset\": [1, 2", &bin), "JSON chunk");
    assert_format_error(&assemble_raw(b"not json at all", &bin), "JSON chunk");

    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut j = json.clone();
        f(&mut j);
        assemble(&j, &bin)
    };
    assert_format_error(
        &edit(&|j| j["asset"]["extras"] = serde_json::json!({})),
        "missing Sylva extras",
    );
    assert_format_error(
        &edit(&|j| j["asset"]["extras"]["sylva"]["version"] = 99.into()),
        "newer",
    );
    assert_format_error(
        &edit(&|j| j["asset"]["extras"]["sylva"]["tile"] = "x".into()),
        "asset.extras.sylva",
    );
    assert_format_error(
        &edit(&|j| j["asset"]["version"] = "1.0".into()),
        "glTF version",
    );
    assert_format_error(
        &edit(&|j| j["meshes"][0]["primitives"][0]["indices"] = 999.into()),
        "no such accessor",
    );
    assert_format_error(
        &edit(&|j| j["accessors"][0]["count"] = 1_000_000_000_000u64.into()),
        "accessor out of range",
    );
    assert_format_error(
        &edit(&|j| j["accessors"][0]["byteOffset"] = u64::MAX.into()),
        "accessor out of range",
    );
    assert_format_error(
        &edit(&|j| j["bufferViews"][0]["byteLength"] = 1_000_000.into()),
        "outside",
    );
    assert_format_error(
        &edit(&|j| j["accessors"][0]["type"] = "VEC2".into()),
        "expected VEC3",
    );
    assert_format_error(
        &edit(&|j| j["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"])),
        "unsupported glTF extension",
    );
    assert_format_error(
        &edit(&|j| j["nodes"][0]["translation"] = serde_json::json!([1, 0, 0])),
        "own transform",
    );
    // Many meshes claiming the same positions would read more than the BIN chunk holds (the
    // guard against small files that decode into huge scenes).
    assert_format_error(
        &edit(&|j| {
            let extra =
                serde_json::json!({"name": "x", "positions": 0, "mesh": null, "node": null});
            let meshes = j["asset"]["extras"]["sylva"]["meshes"]
                .as_array_mut()
                .unwrap();
            meshes.extend(std::iter::repeat_n(extra, 20));
        }),
        "overlapping or reused accessors",
    );
    // An index past the vertices: the scene check names the mesh.
    let idx = json["meshes"][0]["primitives"][0]["indices"]
        .as_u64()
        .unwrap();
    let off = json["bufferViews"][json["accessors"][idx as usize]["bufferView"]
        .as_u64()
        .unwrap() as usize]["byteOffset"]
        .as_u64()
        .unwrap_or(0) as usize;
    let mut bad_bin = bin.clone();
    bad_bin[off..off + 2].copy_from_slice(&200u16.to_le_bytes());
    assert_format_error(&assemble(&json, &bad_bin), "mesh 0 `crown`");
    // A TRS that disagrees with the exact linear part.
    let s_acc = json["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["SCALE"]
        .as_u64()
        .unwrap() as usize;
    let off = json["bufferViews"][json["accessors"][s_acc]["bufferView"].as_u64().unwrap() as usize]
        ["byteOffset"]
        .as_u64()
        .unwrap() as usize;
    let mut bad_bin = bin.clone();
    bad_bin[off..off + 4].copy_from_slice(&7.0f32.to_le_bytes());
    assert_format_error(&assemble(&json, &bad_bin), "disagrees with its TRS");
    // A missing BIN chunk.
    assert_format_error(&assemble(&json, &[]), "BIN chunk");
    // Reading a missing file is an I/O error naming it.
    let missing = std::path::Path::new("/nonexistent/dir/scene.glb");
    match glb::read(missing) {
        Err(Error::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("expected Error::Io, got {other:?}"),
    }
}

#[test]
fn corrupted_bytes_never_panic() {
    // Flip each byte of the file in turn (and a few bit patterns): every result is a scene or
    // an error, never a panic.
    let good = glb::to_bytes(&sample_scene()).unwrap();
    let mut errors = 0;
    for i in 0..good.len() {
        for pattern in [0xFFu8, 0x01, 0x80] {
            let mut b = good.clone();
            b[i] ^= pattern;
            if glb::from_bytes(&b).is_err() {
                errors += 1;
            }
        }
    }
    assert!(
        errors > good.len(),
        "{errors} errors from {} bytes",
        good.len()
    );
}
