//! Helpers shared by the Vulkan crate tests: the skip rule and small scenes.
#![allow(dead_code)]

use std::collections::BTreeMap;
use sylva_render::{Band, BandKind, RenderSpec, Sensor, SensorKind, Sun, View};
use sylva_scene::{Boundary, Material, Optics, Scene, Temperature, Tile};
use sylva_vk::{DeviceSelector, Error, VulkanRenderer};

/// The device the tests use: `SYLVA_VK_TEST_DEVICE` (a name or index) if set, else a hardware
/// ray-tracing GPU, else lavapipe.
pub fn test_selectors() -> Vec<DeviceSelector> {
    match std::env::var("SYLVA_VK_TEST_DEVICE") {
        Ok(s) => vec![DeviceSelector::parse(&s)],
        Err(_) => vec![
            DeviceSelector::Auto,
            DeviceSelector::Name("lavapipe".into()),
        ],
    }
}

/// Whether an error means "this machine has no usable ray-tracing device" (a skip), rather
/// than a failure of the renderer.
fn is_absent(e: &Error) -> bool {
    matches!(
        e,
        Error::NoLoader(_) | Error::NoDevice(_) | Error::Unsupported { .. }
    )
}

/// Opens the test device, or returns None after printing the skip message when the machine has
/// no Vulkan ray-tracing device; with SYLVA_REQUIRE_VULKAN=1 that case fails instead.
pub fn device_or_skip<T>(open: impl Fn(&DeviceSelector) -> Result<T, Error>) -> Option<T> {
    let mut last = None;
    for sel in test_selectors() {
        match open(&sel) {
            Ok(v) => return Some(v),
            Err(e) if is_absent(&e) => last = Some(e),
            Err(e) => panic!("opening Vulkan device {sel:?}: {e}"),
        }
    }
    let e = last.expect("at least one selector was tried");
    if std::env::var("SYLVA_REQUIRE_VULKAN").is_ok_and(|v| v == "1") {
        panic!("SYLVA_REQUIRE_VULKAN=1 but no Vulkan ray-tracing device: {e}");
    }
    eprintln!("skipped: no Vulkan ray-tracing device (set SYLVA_REQUIRE_VULKAN=1 to fail instead)");
    None
}

/// The Vulkan renderer on the test device, or None (skipped).
pub fn renderer() -> Option<VulkanRenderer> {
    device_or_skip(|s| VulkanRenderer::new(s.clone()))
}

/// A material with `(band, ρ, τ)` optics.
pub fn material(
    name: &str,
    optics: &[(&str, f32, f32)],
    temperature: Option<(f64, f64)>,
) -> Material {
    let mut map = BTreeMap::new();
    for &(band, reflectance, transmittance) in optics {
        map.insert(
            band.to_string(),
            Optics {
                reflectance,
                transmittance,
            },
        );
    }
    Material {
        name: name.into(),
        optics: map,
        temperature: temperature.map(|(sunlit_k, shaded_k)| Temperature { sunlit_k, shaded_k }),
    }
}

/// A 10 m × 10 m tile.
pub fn tile(boundary: Boundary) -> Tile {
    Tile {
        x: [0.0, 10.0],
        y: [0.0, 10.0],
        boundary,
    }
}

/// A flat ground scene with one material.
pub fn ground_scene(boundary: Boundary, m: Material) -> Scene {
    let mut scene = Scene::new(tile(boundary));
    let mi = scene.add_material(m);
    scene.add_flat_ground(0.0, mi);
    scene
}

/// Adds a horizontal rectangle [x0, x1] × [y0, y1] at height `z` of one material, as two
/// triangles `triangles` of the corners (x0,y0), (x1,y0), (x1,y1), (x0,y1), instanced once.
pub fn add_rect(
    scene: &mut Scene,
    name: &str,
    x: [f32; 2],
    y: [f32; 2],
    z: f32,
    material: u32,
    triangles: [[u32; 3]; 2],
) {
    let mesh = sylva_scene::Mesh {
        name: name.into(),
        positions: vec![
            glam::Vec3::new(x[0], y[0], z),
            glam::Vec3::new(x[1], y[0], z),
            glam::Vec3::new(x[1], y[1], z),
            glam::Vec3::new(x[0], y[1], z),
        ],
        triangles: triangles.to_vec(),
        materials: vec![material, material],
    };
    let id = scene.add_mesh(mesh);
    scene.instances.push(sylva_scene::Instance {
        mesh: id,
        transform: glam::Affine3A::IDENTITY,
    });
}

/// A thermal band over `range_um`, weighted by `srf` when given, under a sky at `sky_k`.
pub fn thermal(
    name: &str,
    range_um: [f64; 2],
    srf: Option<sylva_optics::spectrum::Spectrum>,
    sky_k: f64,
) -> Band {
    Band {
        name: name.into(),
        range_um: Some(range_um),
        srf,
        kind: BandKind::Thermal {
            sky_temperature_k: sky_k,
        },
    }
}

/// A reflective band.
pub fn reflective(name: &str, direct_fraction: f64) -> Band {
    Band {
        name: name.into(),
        range_um: None,
        srf: None,
        kind: BandKind::Reflective { direct_fraction },
    }
}

/// An orthographic sensor over the whole tile.
pub fn ortho_sensor(resolution_m: f64, zenith_deg: f64, azimuth_deg: f64, spp: u32) -> Sensor {
    Sensor {
        name: "ortho".into(),
        kind: SensorKind::Orthographic {
            resolution_m,
            footprint: None,
            z_ref: None,
        },
        views: vec![View {
            label: String::new(),
            zenith_deg,
            azimuth_deg,
            signed_zenith_deg: None,
        }],
        spp,
        stderr_target: None,
    }
}

/// A spec of `bands`, the sun and one sensor.
pub fn spec(bands: Vec<Band>, sun: (f64, f64), sensor: Sensor, seed: u64) -> RenderSpec {
    RenderSpec {
        bands,
        sun: Sun {
            zenith_deg: sun.0,
            azimuth_deg: sun.1,
        },
        sensors: vec![sensor],
        min_depth: 3,
        max_depth: 64,
        seed,
        surround: sylva_render::Surround::NoData,
    }
}

/// `spec` of `scene` rendered by `r` and by the CPU renderer (2 threads), in that order.
pub fn render_on_both(
    r: &mut VulkanRenderer,
    scene: &Scene,
    spec: &RenderSpec,
) -> (sylva_render::Render, sylva_render::Render) {
    use sylva_render::{NoProgress, Renderer};
    let vk = r
        .resolve_and_render(scene, spec, &NoProgress)
        .expect("vulkan render");
    let cpu = sylva_cpu::CpuRenderer::new(Some(2))
        .resolve_and_render(scene, spec, &NoProgress)
        .expect("cpu render");
    (vk, cpu)
}
