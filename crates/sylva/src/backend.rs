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

/// The devices of a sweep on several devices: `--device all` (every hardware ray-tracing GPU,
/// or every usable ray-tracing device when there is none) or a comma-separated list of names
/// or indices (`0,1,2,3`, `lavapipe,lavapipe`); `None` for a sweep on one device.
///
/// # Errors
/// Several devices with `--backend cpu`, an empty list entry, or `all` with no usable device.
pub fn sweep_devices(
    backend: Backend,
    device: Option<&str>,
) -> anyhow::Result<Option<Vec<DeviceSelector>>> {
    let Some(d) = device.map(str::trim) else {
        return Ok(None);
    };
    let all = d.eq_ignore_ascii_case("all");
    if !all && !d.contains(',') {
        return Ok(None);
    }
    if backend == Backend::Cpu {
        anyhow::bail!(
            "--device {d}: a sweep on several devices needs --backend vulkan (or auto); the cpu \
             renderer already uses every core"
        );
    }
    if all {
        let usable: Vec<sylva_vk::DeviceInfo> = sylva_vk::list_devices()
            .map_err(|e| anyhow::anyhow!("--device all: {e}"))?
            .into_iter()
            .filter(|d| d.is_usable())
            .collect();
        let hardware: Vec<&sylva_vk::DeviceInfo> = usable
            .iter()
            .filter(|d| d.device_type != sylva_vk::DeviceType::Cpu)
            .collect();
        let chosen: Vec<&sylva_vk::DeviceInfo> = if hardware.is_empty() {
            usable.iter().collect()
        } else {
            hardware
        };
        if chosen.is_empty() {
            anyhow::bail!("--device all: no Vulkan ray-tracing device (see `sylva devices`)");
        }
        return Ok(Some(
            chosen
                .iter()
                .map(|d| DeviceSelector::Index(d.index))
                .collect(),
        ));
    }
    let mut list = Vec::new();
    for (i, part) in d.split(',').enumerate() {
        let p = part.trim();
        if p.is_empty() || p.eq_ignore_ascii_case("all") || p.eq_ignore_ascii_case("auto") {
            anyhow::bail!(
                "--device {d}: entry {} is `{p}`; give device names or indices from `sylva \
                 devices`, e.g. `0,1` or `lavapipe,lavapipe`",
                i + 1
            );
        }
        list.push(DeviceSelector::parse(p));
    }
    Ok(Some(list))
}

/// One sweep worker per selector, each making its Vulkan renderer (with the pipeline of `bands`
/// bands) on its own thread.
pub fn sweep_workers(devices: &[DeviceSelector], bands: usize) -> Vec<sylva_sweep::Worker> {
    devices
        .iter()
        .enumerate()
        .map(|(i, sel)| {
            let what = match sel {
                DeviceSelector::Index(k) => format!("device {k}"),
                DeviceSelector::Name(n) => format!("`{n}`"),
                DeviceSelector::Auto => "auto".to_string(),
            };
            let sel = sel.clone();
            sylva_sweep::Worker {
                label: format!("worker {i} ({what})"),
                make: Box::new(move || {
                    VulkanRenderer::with_options(sel, &options(bands))
                        .map(|r| Box::new(r) as Box<dyn Renderer>)
                        .map_err(|e| e.to_string())
                }),
            }
        })
        .collect()
}
