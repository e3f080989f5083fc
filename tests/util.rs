//! The harness of the workspace tests: run the `sylva` binary, load the experiments in
//! `scenes/`, shrink them to test size and render them on every backend present.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use sylva_exp::Experiment;
use sylva_render::{NoProgress, Render, Renderer, SensorKind};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("repository root")
}

/// Runs the `sylva` binary with `args` from the repository root.
pub fn sylva(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the sylva binary runs")
}

/// The standard output of a `sylva` run that must succeed; fails the test with both streams
/// otherwise.
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "sylva failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The backends a test runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The CPU reference renderer.
    Cpu,
    /// The Vulkan renderer on whatever ray-tracing device is present (lavapipe in CI).
    Vulkan,
}

/// A Vulkan renderer on any ray-tracing device, or `None` with a message saying the test
/// skips; with `SYLVA_REQUIRE_VULKAN=1` a missing device fails the test instead.
pub fn vulkan() -> Option<sylva_vk::VulkanRenderer> {
    let usable = sylva_vk::list_devices()
        .ok()
        .and_then(|d| d.into_iter().find(|d| d.is_usable()));
    let made =
        usable.map(|d| sylva_vk::VulkanRenderer::new(sylva_vk::DeviceSelector::Index(d.index)));
    match made {
        Some(Ok(r)) => Some(r),
        other => {
            let why = match other {
                Some(Err(e)) => e.to_string(),
                _ => "no Vulkan ray-tracing device".to_string(),
            };
            if std::env::var("SYLVA_REQUIRE_VULKAN").as_deref() == Ok("1") {
                panic!("SYLVA_REQUIRE_VULKAN=1 but the Vulkan backend is unavailable: {why}");
            }
            eprintln!("skipped on vulkan: {why} (set SYLVA_REQUIRE_VULKAN=1 to fail instead)");
            None
        }
    }
}

/// Renderers for every backend in `which` that is present.
pub fn renderers(which: &[Backend]) -> Vec<(Backend, Box<dyn Renderer>)> {
    let mut out: Vec<(Backend, Box<dyn Renderer>)> = Vec::new();
    for &b in which {
        match b {
            Backend::Cpu => out.push((b, Box::new(sylva_cpu::CpuRenderer::new(None)))),
            Backend::Vulkan => {
                if let Some(r) = vulkan() {
                    out.push((b, Box::new(r)));
                }
            }
        }
    }
    out
}

/// Both backends.
pub const BOTH: &[Backend] = &[Backend::Cpu, Backend::Vulkan];

/// Loads `scenes/REL` (relative to the repository root).
pub fn experiment(rel: &str) -> Experiment {
    let path = root().join("scenes").join(rel);
    sylva_exp::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Parses an inline experiment as if it were the file `scenes/test/NAME.yaml`.
pub fn inline(name: &str, yaml: &str) -> Experiment {
    let path = root().join("scenes/test").join(format!("{name}.yaml"));
    sylva_exp::from_str(yaml, &path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Sets every orthographic sensor's resolution, and every sensor's spp (test size).
pub fn shrink(exp: &mut Experiment, resolution_m: f64, spp: u32) {
    for s in &mut exp.sensors {
        if let SensorKind::Orthographic {
            resolution_m: r, ..
        } = &mut s.kind
        {
            *r = resolution_m;
        }
        s.spp = spp;
    }
}

/// Keeps only the sensors named.
pub fn only_sensors(exp: &mut Experiment, names: &[&str]) {
    exp.sensors.retain(|s| names.contains(&s.name.as_str()));
}

/// Generates and renders `exp` on `renderer`.
pub fn render(exp: &Experiment, renderer: &mut dyn Renderer) -> Render {
    let scene = exp
        .build_scene()
        .unwrap_or_else(|e| panic!("{}: {e}", exp.name));
    renderer
        .resolve_and_render(&scene, &exp.render_spec(None), &NoProgress)
        .unwrap_or_else(|e| panic!("{}: {e}", exp.name))
}

/// Image-mean BRF and its standard error of view `v`, band `b`.
pub fn brf(render: &Render, v: usize, b: usize) -> (f64, f64) {
    let (m, se) = render.views[v].bands[b].image_mean();
    (std::f64::consts::PI * m, std::f64::consts::PI * se)
}

/// Asserts |value − expected| ≤ k·se + abs_tol, with a message naming the case.
pub fn assert_close(what: &str, value: f64, se: f64, expected: f64, k: f64, abs_tol: f64) {
    let dev = (value - expected).abs();
    assert!(
        dev <= k * se + abs_tol,
        "{what}: {value:.6} ± {se:.6} vs expected {expected:.6} (|dev| {dev:.2e} > {k}·se + {abs_tol:.1e})"
    );
}
