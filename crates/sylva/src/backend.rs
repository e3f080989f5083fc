//! The backend the user asked for: `auto` (a hardware ray-tracing GPU, else the CPU), `vulkan`
//! (any ray-tracing device, `--device` to choose one, lavapipe included) or `cpu`.

use std::time::Instant;
use sylva_render::{Renderer, Timing};
use sylva_vk::{DeviceSelector, VulkanOptions, VulkanRenderer};

/// `--backend`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// A hardware Vulkan ray-tracing GPU when present, else the CPU renderer.
    Auto,
    /// The Vulkan renderer (fails when no device has ray tracing).
    Vulkan,
    /// The CPU reference renderer.
    Cpu,
}

impl Backend {
    /// The name written in `run.json`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Vulkan => "vulkan",
            Backend::Cpu => "cpu",
        }
    }
}

/// A renderer and what to record about how it was chosen.
pub struct Chosen {
    /// The renderer.
    pub renderer: Box<dyn Renderer>,
    /// E.g. why `auto` fell back to the CPU, or a pipeline-cache problem.
    pub notes: Vec<String>,
    /// Setting the renderer up: `vulkan_instance_device` and `pipeline` for Vulkan, and
    /// `backend_setup` for the rest of the time it took (a failed Vulkan attempt of `auto`,
    /// the CPU renderer's thread pool).
    pub timings: Vec<Timing>,
}

/// Builds the renderer for `backend`, with a Vulkan pipeline for `bands` bands (the run's
/// band count, so that the render compiles no pipeline).
///
/// # Errors
/// `vulkan` without a usable device (the message names what is missing).
pub fn choose(
    backend: Backend,
    device: Option<&str>,
    threads: Option<usize>,
    bands: usize,
) -> anyhow::Result<Chosen> {
    let t0 = Instant::now();
    let cpu = || Box::new(sylva_cpu::CpuRenderer::new(threads)) as Box<dyn Renderer>;
    let gpu = |r: VulkanRenderer| {
        let mut timings = r.setup_timings().to_vec();
        let notes = r.pipeline_cache_report().notes.clone();
        for n in &notes {
            eprintln!("note: {n}");
        }
        timings.push(remainder(t0, &timings));
        Chosen {
            renderer: Box::new(r),
            notes,
            timings,
        }
    };
    let on_cpu = |notes: Vec<String>| Chosen {
        renderer: cpu(),
        notes,
        timings: vec![remainder(t0, &[])],
    };
    match backend {
        Backend::Cpu => Ok(on_cpu(Vec::new())),
        Backend::Vulkan => Ok(gpu(vulkan(device, bands)?)),
        Backend::Auto => {
            let selector = device
                .map(DeviceSelector::parse)
                .unwrap_or(DeviceSelector::Auto);
            match VulkanRenderer::with_options(selector, &options(bands)) {
                Ok(r) => Ok(gpu(r)),
                Err(e) => {
                    let note = format!("vulkan unavailable ({e}): rendered on cpu");
                    eprintln!("note: {note}");
                    Ok(on_cpu(vec![note]))
                }
            }
        }
    }
}

/// `backend_setup`: the time since `t0` not in `timed`.
fn remainder(t0: Instant, timed: &[Timing]) -> Timing {
    let inner: f64 = timed.iter().map(|t| t.seconds).sum();
    Timing {
        stage: "backend_setup".into(),
        seconds: (t0.elapsed().as_secs_f64() - inner).max(0.0),
    }
}

fn options(bands: usize) -> VulkanOptions {
    VulkanOptions {
        bands,
        ..VulkanOptions::default()
    }
}

/// A Vulkan renderer on the named device, else a hardware GPU, else any ray-tracing device,
/// with the pipeline for `bands` bands.
pub fn vulkan(device: Option<&str>, bands: usize) -> anyhow::Result<VulkanRenderer> {
    let open = |s: DeviceSelector| VulkanRenderer::with_options(s, &options(bands));
    let made = match device {
        Some(d) => open(DeviceSelector::parse(d)),
        None => open(DeviceSelector::Auto).or_else(|e| {
            match sylva_vk::list_devices()
                .ok()
                .and_then(|d| d.into_iter().find(|d| d.is_usable()))
            {
                Some(d) => open(DeviceSelector::Index(d.index)),
                None => Err(e),
            }
        }),
    };
    made.map_err(|e| anyhow::anyhow!("the vulkan backend is unavailable: {e}"))
}
