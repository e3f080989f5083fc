//! Shared fixtures of the scene-file tests: a small scene exercising every part of the format,
//! and helpers to take a `.glb` apart and put it back together.
#![allow(dead_code)]

use glam::{Affine3A, Quat, Vec3};
use std::collections::BTreeMap;
use sylva_scene::{Boundary, Instance, Material, Mesh, Optics, Scene, Temperature, Tile};

pub fn optics(reflectance: f32, transmittance: f32) -> Optics {
    Optics {
        reflectance,
        transmittance,
    }
}

/// Two meshes (a crown whose triangles alternate between two materials, and the ground), three
/// materials (a thin leaf, bark with RGB bands, soil with temperatures), instances rotated about
/// z with uniform, non-uniform and mirroring scale, not grouped by mesh, on a periodic tile.
pub fn sample_scene() -> Scene {
    let mut s = Scene::new(Tile {
        x: [-5.0, 5.0],
        y: [0.0, 10.0],
        boundary: Boundary::Periodic,
    });
    // A UTM-like local origin (world = local + origin), with a fraction that f32 cannot hold.
    s.origin = [412_000.0, 4_312_000.0, 1500.1];
    let leaf = s.add_material(Material {
        name: "leaf".into(),
        optics: BTreeMap::from([
            ("red".into(), optics(0.06, 0.03)),
            ("nir".into(), optics(0.45, 0.45)),
        ]),
        temperature: None,
    });
    let bark = s.add_material(Material {
        name: "bark".into(),
        optics: BTreeMap::from([
            ("red".into(), optics(0.3, 0.0)),
            ("green".into(), optics(0.2, 0.0)),
            ("blue".into(), optics(0.1, 0.0)),
            ("nir".into(), optics(0.4, 0.0)),
        ]),
        temperature: None,
    });
    let soil = s.add_material(Material {
        name: "soil".into(),
        optics: BTreeMap::from([
            ("red".into(), optics(0.12, 0.0)),
            ("nir".into(), optics(0.25, 0.0)),
        ]),
        temperature: Some(Temperature {
            sunlit_k: 318.15,
            shaded_k: 301.4,
        }),
    });
    let crown = s.add_mesh(Mesh {
        name: "crown".into(),
        positions: vec![
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::new(0.7, 0.1, 3.2),
            Vec3::new(0.1, 0.6, 3.9),
            Vec3::new(-0.4, 0.3, 4.4),
            Vec3::new(-0.2, -0.5, 5.1),
            Vec3::new(0.3, -0.3, 6.0),
        ],
        triangles: vec![[0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 5], [0, 4, 5]],
        materials: vec![leaf, bark, leaf, leaf, bark],
    });
    let place = |s: &mut Scene, scale: Vec3, angle: f32, x: f32, y: f32| {
        s.instances.push(Instance {
            mesh: crown,
            transform: Affine3A::from_scale_rotation_translation(
                scale,
                Quat::from_rotation_z(angle),
                Vec3::new(x, y, 0.1),
            ),
        })
    };
    place(&mut s, Vec3::ONE, 0.0, 0.0, 5.0);
    place(&mut s, Vec3::splat(1.3), 0.7, 4.8, 9.9); // crosses the east and north edges
    s.add_flat_ground(0.0, soil);
    place(&mut s, Vec3::new(0.8, 1.2, 1.5), 2.1, -2.0, 3.0);
    place(&mut s, Vec3::new(-1.0, 1.0, 1.0), -1.2, 1.0, 1.0); // a mirror image
    s.validate().expect("the sample scene is valid");
    s
}

/// Meshes without triangles or vertices, a mesh never instanced, an unnamed one, and instances
/// grouped by mesh at axis-aligned transforms (so no order accessor and no _SYLVA_LINEAR).
pub fn edge_case_scene() -> Scene {
    let mut s = Scene::new(Tile {
        x: [0.0, 1.0],
        y: [0.0, 2.0],
        boundary: Boundary::Open,
    });
    let m = s.add_material(Material {
        name: "only".into(),
        ..Material::default()
    });
    let points = s.add_mesh(Mesh {
        name: "points".into(),
        positions: vec![Vec3::X, Vec3::Y],
        ..Mesh::default()
    });
    s.add_mesh(Mesh::default());
    let tri = Mesh {
        name: String::new(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2]],
        materials: vec![m],
    };
    s.add_mesh(tri.clone());
    let used = s.add_mesh(tri);
    for (mesh, t) in [
        (points, Affine3A::from_rotation_z(0.3)),
        (used, Affine3A::from_translation(Vec3::new(0.5, 0.5, 0.0))),
        (used, Affine3A::from_scale(Vec3::new(2.0, 0.5, 3.0))),
    ] {
        s.instances.push(Instance { mesh, transform: t });
    }
    s.ground_mesh = Some(used);
    s.validate().expect("the edge-case scene is valid");
    s
}

/// The JSON and BIN chunks of a `.glb`.
pub fn split(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let jl = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + jl]).unwrap();
    let bin = if glb.len() > 20 + jl {
        let bl = u32::from_le_bytes(glb[20 + jl..24 + jl].try_into().unwrap()) as usize;
        glb[28 + jl..28 + jl + bl].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

/// A `.glb` with the given JSON bytes and BIN chunk.
pub fn assemble_raw(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    j.resize(j.len().next_multiple_of(4), b' ');
    let mut b = bin.to_vec();
    b.resize(b.len().next_multiple_of(4), 0);
    let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    if !b.is_empty() {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
    }
    out
}

/// A `.glb` with the given JSON and BIN chunk.
pub fn assemble(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    assemble_raw(&serde_json::to_vec(json).unwrap(), bin)
}

/// The f32 components of accessor `index`, read with the test's own minimal reader (tightly
/// packed float accessors only, as Sylva writes them).
pub fn read_floats(json: &serde_json::Value, bin: &[u8], index: u64) -> Vec<f32> {
    let acc = &json["accessors"][index as usize];
    assert_eq!(acc["componentType"], 5126);
    let n = match acc["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT3" => 9,
        t => panic!("unexpected type {t}"),
    };
    let count = acc["count"].as_u64().unwrap() as usize;
    let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    assert!(view.get("byteStride").is_none());
    let off = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
    assert!(off + 4 * n * count <= bin.len());
    bin[off..off + 4 * n * count]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
