//! The flattened export (`sylva generate --flatten`, `glb::to_bytes_flattened`) shows every
//! instance to a reader that ignores `EXT_mesh_gpu_instancing`: the `gltf` crate (which does not
//! know the extension) walking the default scene's nodes sees every instance's triangles at the
//! instance's transform, while in the instanced scene file it sees one copy of each mesh.
//! `SYLVA_KEEP_FLAT_GLB=DIR` keeps both files of the sample, to open them in other readers.

mod common;

use glam::{Affine3A, Mat4, Vec3};
use sylva_scene::{glb, Instance, Mesh, Scene};

/// World-space triangles a plain glTF reader draws: every node of the default scene (and its
/// children) with its transform applied to each triangle primitive of its mesh.
fn drawn_triangles(bytes: &[u8]) -> Vec<[Vec3; 3]> {
    let (doc, buffers, _) = gltf::import_slice(bytes).expect("the gltf crate reads the file");
    let mut out = Vec::new();
    fn walk(
        node: gltf::Node,
        parent: Mat4,
        buffers: &[gltf::buffer::Data],
        out: &mut Vec<[Vec3; 3]>,
    ) {
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
                let r = prim.reader(|b| Some(&buffers[b.index()]));
                let pos: Vec<Vec3> = r.read_positions().unwrap().map(Vec3::from).collect();
                let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
                for t in idx.chunks(3) {
                    out.push(
                        t.iter()
                            .map(|&i| m.transform_point3(pos[i as usize]))
                            .collect::<Vec<_>>()
                            .try_into()
                            .unwrap(),
                    );
                }
            }
        }
        for child in node.children() {
            walk(child, m, buffers, out);
        }
    }
    let scene = doc.default_scene().expect("a default scene");
    for node in scene.nodes() {
        walk(node, Mat4::IDENTITY, &buffers, &mut out);
    }
    out
}

/// The scene's triangles in the world, instance by instance, in its own transforms.
fn world_triangles(s: &Scene) -> Vec<[Vec3; 3]> {
    s.instances
        .iter()
        .flat_map(|inst| {
            let mesh = &s.meshes[inst.mesh as usize];
            (0..mesh.triangles.len())
                .map(move |i| mesh.triangle(i).map(|p| inst.transform.transform_point3(p)))
        })
        .collect()
}

/// Sorted by their first vertex, so two lists compare without regard to order.
fn sorted(mut t: Vec<[Vec3; 3]>) -> Vec<[Vec3; 3]> {
    t.sort_by(|a, b| {
        a.iter()
            .flat_map(|p| p.to_array())
            .zip(b.iter().flat_map(|p| p.to_array()))
            .map(|(x, y)| x.total_cmp(&y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    t
}

fn assert_same_triangles(a: Vec<[Vec3; 3]>, b: Vec<[Vec3; 3]>) {
    assert_eq!(a.len(), b.len());
    for (x, y) in sorted(a).iter().zip(&sorted(b)) {
        for (p, q) in x.iter().zip(y) {
            assert!(p.abs_diff_eq(*q, 1e-5), "{p} vs {q}");
        }
    }
}

/// The sample scene plus a mirrored, rotated instance and a mesh without triangles.
fn scene() -> Scene {
    let mut s = common::sample_scene();
    s.instances.push(Instance {
        mesh: 0,
        transform: Affine3A::from_scale_rotation_translation(
            Vec3::new(-0.8, 0.8, 1.1),
            glam::Quat::from_rotation_y(0.3),
            Vec3::new(-2.0, 2.5, 0.0),
        ),
    });
    let empty = s.add_mesh(Mesh {
        name: "nothing".into(),
        positions: vec![],
        triangles: vec![],
        materials: vec![],
    });
    s.instances.push(Instance {
        mesh: empty,
        transform: Affine3A::IDENTITY,
    });
    s
}

#[test]
fn a_reader_without_instancing_sees_every_instance_of_the_flattened_file() {
    let s = scene();
    let stats = s.stats();
    let flat = glb::to_bytes_flattened(&s).unwrap();
    let drawn = drawn_triangles(&flat);
    assert_eq!(drawn.len() as u64, stats.instanced_triangles);
    assert!(stats.instanced_triangles > stats.unique_triangles);
    assert_same_triangles(drawn, world_triangles(&s));

    // No extension is used, and the triangles are not copied: the BIN chunk is the instanced
    // file's meshes without its instancing accessors.
    let (json, bin) = common::split(&flat);
    assert!(json.get("extensionsUsed").is_none(), "{json}");
    let (_, inst_bin) = common::split(&glb::to_bytes(&s).unwrap());
    assert!(
        bin.len() < inst_bin.len(),
        "{} vs {}",
        bin.len(),
        inst_bin.len()
    );
    // Deterministic, like the scene file.
    assert_eq!(flat, glb::to_bytes_flattened(&s).unwrap());
    if let Ok(dir) = std::env::var("SYLVA_KEEP_FLAT_GLB") {
        // For checking with other readers by hand (docs/EXPERIMENTS.md, "--flatten").
        let dir = std::path::Path::new(&dir);
        std::fs::write(dir.join("sample.flat.glb"), &flat).unwrap();
        std::fs::write(dir.join("sample.glb"), glb::to_bytes(&s).unwrap()).unwrap();
        std::fs::write(
            dir.join("sample.triangles"),
            format!("{}\n", stats.instanced_triangles),
        )
        .unwrap();
    }
}

#[test]
fn the_same_reader_sees_one_copy_per_mesh_of_the_instanced_file() {
    // What `--flatten` is for: without the extension, the scene file shows each mesh once.
    let s = scene();
    let drawn = drawn_triangles(&glb::to_bytes(&s).unwrap());
    let used: u64 = s
        .meshes
        .iter()
        .enumerate()
        .filter(|(i, _)| s.instances.iter().any(|inst| inst.mesh as usize == *i))
        .map(|(_, m)| m.triangles.len() as u64)
        .sum();
    assert_eq!(drawn.len() as u64, used);
    assert!(used < s.stats().instanced_triangles);
}

#[test]
fn sylva_refuses_to_read_a_flattened_export_back() {
    let flat = glb::to_bytes_flattened(&scene()).unwrap();
    let e = glb::from_bytes(&flat).unwrap_err().to_string();
    assert!(e.contains("a flattened export for viewers"), "{e}");
}
