//! The persistent pipeline cache: a warm cache is read and gives the same images; a corrupt
//! file, a file of another device and a folder that cannot be written each still render the
//! same images, with exactly one note and no error.

mod common;

use common::*;
use glam::{Affine3A, Quat, Vec3};
use std::path::Path;
use sylva_render::{NoProgress, Render, RenderSpec, Renderer};
use sylva_scene::{Boundary, Instance, Mesh, Scene};
use sylva_vk::{CacheDir, VulkanOptions, VulkanRenderer};

/// Bytes before the driver's data in a cache file: the magic number and the BLAKE3 hash.
const PREFIX: usize = 40;

fn scene() -> Scene {
    let mut scene = Scene::new(tile(Boundary::Periodic));
    let soil = scene.add_material(material(
        "soil",
        &[("red", 0.12, 0.0), ("nir", 0.25, 0.0)],
        None,
    ));
    let leaf = scene.add_material(material(
        "leaf",
        &[("red", 0.06, 0.03), ("nir", 0.45, 0.45)],
        None,
    ));
    scene.add_flat_ground(0.0, soil);
    let id = scene.add_mesh(Mesh {
        name: "leaf".into(),
        positions: vec![
            Vec3::new(-2.0, -2.0, 0.0),
            Vec3::new(2.0, -2.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(-2.0, 2.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        materials: vec![leaf, leaf],
    });
    scene.instances.push(Instance {
        mesh: id,
        transform: Affine3A::from_rotation_translation(
            Quat::from_rotation_x(0.4),
            Vec3::new(5.0, 5.0, 1.5),
        ),
    });
    scene
}

fn the_spec() -> RenderSpec {
    spec(
        vec![reflective("red", 0.85), reflective("nir", 0.9)],
        (30.0, 120.0),
        ortho_sensor(1.0, 0.0, 0.0, 2),
        3,
    )
}

fn open(dir: CacheDir) -> Option<VulkanRenderer> {
    let options = VulkanOptions {
        shape: sylva_render::PassShape::new(2, false),
        pipeline_cache: dir,
    };
    device_or_skip(|s| VulkanRenderer::with_options(s.clone(), &options))
}

fn render(r: &mut VulkanRenderer) -> Render {
    r.resolve_and_render(&scene(), &the_spec(), &NoProgress)
        .expect("render")
}

fn assert_same_images(a: &Render, b: &Render) {
    assert_eq!(a.rays, b.rays);
    for (band, (x, y)) in a.views[0].bands.iter().zip(&b.views[0].bands).enumerate() {
        assert_eq!(x.mean, y.mean, "band {band} means");
        assert_eq!(x.stderr, y.stderr, "band {band} standard errors");
    }
}

fn pipeline_seconds(r: &VulkanRenderer) -> f64 {
    let t = r.setup_timings();
    assert_eq!(t[0].stage, "vulkan_instance_device");
    assert_eq!(t[1].stage, "pipeline");
    t[1].seconds
}

/// A cold renderer on an empty cache folder: its images and the cache file it wrote.
fn cold(dir: &Path) -> Option<(Render, std::path::PathBuf)> {
    let mut r = open(CacheDir::At(dir.to_path_buf()))?;
    let report = r.pipeline_cache_report().clone();
    assert_eq!(report.loaded_bytes, 0, "{report:?}");
    assert!(report.written, "{report:?}");
    assert!(report.notes.is_empty(), "{report:?}");
    let file = report.file.expect("a cache file");
    assert!(file.starts_with(dir) && file.is_file(), "{file:?}");
    eprintln!("cold pipeline creation: {:.3} s", pipeline_seconds(&r));
    Some((render(&mut r), file))
}

#[test]
fn a_warm_cache_is_read_and_gives_the_same_images() {
    let dir = tempfile::tempdir().unwrap();
    let Some((first, file)) = cold(dir.path()) else {
        return;
    };
    let before = std::fs::read(&file).unwrap();
    let mut r = open(CacheDir::At(dir.path().to_path_buf())).unwrap();
    let report = r.pipeline_cache_report().clone();
    assert_eq!(report.file.as_ref(), Some(&file));
    assert_eq!(
        report.loaded_bytes,
        (before.len() - PREFIX) as u64,
        "{report:?}"
    );
    assert!(report.notes.is_empty(), "{report:?}");
    eprintln!(
        "warm pipeline creation: {:.3} s ({} bytes of cache data)",
        pipeline_seconds(&r),
        report.loaded_bytes
    );
    assert_same_images(&first, &render(&mut r));
    // A renderer without a cache renders the same images too.
    let mut off = open(CacheDir::Off).unwrap();
    assert_eq!(off.pipeline_cache_report().file, None);
    assert_same_images(&first, &render(&mut off));
}

#[test]
fn a_corrupt_or_truncated_cache_file_is_ignored_with_one_note() {
    let dir = tempfile::tempdir().unwrap();
    let Some((first, file)) = cold(dir.path()) else {
        return;
    };
    let good = std::fs::read(&file).unwrap();
    let mut flipped = good.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0x5a;
    for (bytes, why) in [
        (flipped, "corrupt"),
        (good[..good.len() - 1].to_vec(), "corrupt"),
        (good[..20].to_vec(), "corrupt"),
        (b"not a cache at all".to_vec(), "not a Sylva pipeline cache"),
    ] {
        std::fs::write(&file, &bytes).unwrap();
        let mut r = open(CacheDir::At(dir.path().to_path_buf())).unwrap();
        let report = r.pipeline_cache_report().clone();
        assert_eq!(report.loaded_bytes, 0, "{report:?}");
        assert_eq!(report.notes.len(), 1, "{report:?}");
        assert!(
            report.notes[0].contains("ignored") && report.notes[0].contains(why),
            "{report:?}"
        );
        // The bad file is replaced by a good one.
        assert!(report.written, "{report:?}");
        assert_same_images(&first, &render(&mut r));
    }
}

#[test]
fn a_cache_of_another_device_is_never_handed_to_the_driver() {
    let dir = tempfile::tempdir().unwrap();
    let Some((first, file)) = cold(dir.path()) else {
        return;
    };
    let good = std::fs::read(&file).unwrap();
    // Another vendor (word 2 of VkPipelineCacheHeaderVersionOne), then another cache UUID,
    // each with a valid checksum: only the header check can refuse them.
    for (at, what) in [(PREFIX + 8, "vendor"), (PREFIX + 16, "uuid")] {
        let mut data = good[PREFIX..].to_vec();
        data[at - PREFIX] ^= 0xff;
        let mut bytes = good[..8].to_vec();
        bytes.extend_from_slice(blake3::hash(&data).as_bytes());
        bytes.extend_from_slice(&data);
        std::fs::write(&file, &bytes).unwrap();
        let mut r = open(CacheDir::At(dir.path().to_path_buf())).unwrap();
        let report = r.pipeline_cache_report().clone();
        assert_eq!(report.loaded_bytes, 0, "{what}: {report:?}");
        assert_eq!(report.notes.len(), 1, "{what}: {report:?}");
        assert!(
            report.notes[0].contains("another device or driver"),
            "{what}: {report:?}"
        );
        assert_same_images(&first, &render(&mut r));
    }
}

#[test]
fn an_unwritable_cache_folder_gives_one_note_and_the_same_images() {
    let dir = tempfile::tempdir().unwrap();
    // A folder under a plain file can be neither created nor written, even by root.
    let blocker = dir.path().join("a-file");
    std::fs::write(&blocker, b"x").unwrap();
    let Some(mut r) = open(CacheDir::At(blocker.join("cache"))) else {
        return;
    };
    let report = r.pipeline_cache_report().clone();
    assert!(!report.written, "{report:?}");
    assert_eq!(report.notes.len(), 1, "{report:?}");
    assert!(report.notes[0].contains("not saved"), "{report:?}");
    let a = render(&mut r);
    // Another band count compiles (and fails to save) again: still one note.
    let red = spec(
        vec![reflective("red", 0.85)],
        (30.0, 120.0),
        ortho_sensor(1.0, 0.0, 0.0, 2),
        3,
    );
    r.resolve_and_render(&scene(), &red, &NoProgress)
        .expect("one-band render");
    assert_eq!(r.pipeline_cache_report().notes.len(), 1);
    let mut off = open(CacheDir::Off).unwrap();
    assert_same_images(&a, &render(&mut off));
}
