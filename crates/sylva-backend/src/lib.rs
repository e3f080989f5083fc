//! The backend choice that the CLI and the Python package share: `auto` (a hardware
//! ray-tracing GPU, else the CPU), `vulkan` (any ray-tracing device, a named one to choose,
//! lavapipe included) or `cpu`, with the notes of a fallback and the setup timings that
//! `run.json` records. It prints nothing: the caller shows [`Chosen::notes`].
#![warn(missing_docs)]

use std::time::Instant;
use sylva_render::{PassShape, Renderer, Timing};
use sylva_vk::{DeviceSelector, VulkanOptions, VulkanRenderer};

/// Why no renderer (or device list) could be made.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan backend was asked for and no usable device opened.
    #[error("the vulkan backend is unavailable: {0}")]
    Unavailable(String),
    /// A device list (for a sweep on several devices) that cannot be used.
    #[error("{0}")]
    Devices(String),
    /// A backend name that is none of `auto`, `vulkan`, `cpu`.
    #[error("unknown backend `{0}`: give auto, vulkan or cpu")]
    UnknownBackend(String),
}

/// Result of choosing a backend.
pub type Result<T> = std::result::Result<T, Error>;

/// The backend asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Backend {
    /// A hardware Vulkan ray-tracing GPU when present, else the CPU renderer.
    Auto,
    /// The Vulkan renderer (fails when no device has ray tracing).
    Vulkan,
    /// The CPU reference renderer.
    Cpu,
}

impl Backend {
    /// The name written in `run.json` (`backend_requested`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Vulkan => "vulkan",
            Backend::Cpu => "cpu",
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = Error;

    /// `auto`, `vulkan` or `cpu` (any case).
    fn from_str(s: &str) -> Result<Backend> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Backend::Auto),
            "vulkan" => Ok(Backend::Vulkan),
            "cpu" => Ok(Backend::Cpu),
            _ => Err(Error::UnknownBackend(s.to_string())),
        }
    }
}

/// A renderer and what to record about how it was chosen.
pub struct Chosen {
    /// The renderer.
    pub renderer: Box<dyn Renderer + Send>,
    /// E.g. why `auto` fell back to the CPU, or a pipeline-cache problem.
    pub notes: Vec<String>,
    /// Setting the renderer up: `vulkan_instance_device` and `pipeline` for Vulkan, and
    /// `backend_setup` for the rest of the time it took (a failed Vulkan attempt of `auto`,
    /// the CPU renderer's thread pool).
    pub timings: Vec<Timing>,
}

/// Builds the renderer for `backend` on `device` (a name or index from `sylva devices`;
/// `None`: the best one), with `threads` CPU threads (`None`: all) and a Vulkan pipeline for
/// passes of `shape` (the run's, so that the render compiles no pipeline).
///
/// # Errors
/// [`Error::Unavailable`] for `vulkan` without a usable device (the message names what is
/// missing).
pub fn choose(
    backend: Backend,
    device: Option<&str>,
    threads: Option<usize>,
    shape: PassShape,
) -> Result<Chosen> {
    let t0 = Instant::now();
    let gpu = |r: VulkanRenderer| {
        let mut timings = r.setup_timings().to_vec();
        let notes = r.pipeline_cache_report().notes.clone();
        timings.push(remainder(t0, &timings));
        Chosen {
            renderer: Box::new(r),
            notes,
            timings,
        }
    };
    let on_cpu = |notes: Vec<String>| Chosen {
        renderer: Box::new(sylva_cpu::CpuRenderer::new(threads)),
        notes,
        timings: vec![remainder(t0, &[])],
    };
    match backend {
        Backend::Cpu => Ok(on_cpu(Vec::new())),
        Backend::Vulkan => Ok(gpu(vulkan(device, shape)?)),
        Backend::Auto => {
            let selector = device
                .map(DeviceSelector::parse)
                .unwrap_or(DeviceSelector::Auto);
            match VulkanRenderer::with_options(selector, &options(shape)) {
                Ok(r) => Ok(gpu(r)),
                Err(e) => Ok(on_cpu(vec![format!(
                    "vulkan unavailable ({e}): rendered on cpu"
                )])),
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

/// The Vulkan renderer's options for passes of `shape`.
pub fn options(shape: PassShape) -> VulkanOptions {
    VulkanOptions {
        shape,
        ..VulkanOptions::default()
    }
}

/// A Vulkan renderer on the named device, else a hardware GPU, else any ray-tracing device,
/// with the pipeline for passes of `shape`.
///
/// # Errors
/// [`Error::Unavailable`] when none opens.
pub fn vulkan(device: Option<&str>, shape: PassShape) -> Result<VulkanRenderer> {
    let open = |s: DeviceSelector| VulkanRenderer::with_options(s, &options(shape));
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
    made.map_err(|e| Error::Unavailable(e.to_string()))
}

/// The devices of a sweep on several devices: `all` (every hardware ray-tracing GPU, or every
/// usable ray-tracing device when there is none) or a comma-separated list of names or
/// indices (`0,1,2,3`, `lavapipe,lavapipe`); `None` for a sweep on one device.
///
/// # Errors
/// [`Error::Devices`]: several devices with [`Backend::Cpu`], an empty list entry, or `all`
/// with no usable device.
pub fn sweep_devices(
    backend: Backend,
    device: Option<&str>,
) -> Result<Option<Vec<DeviceSelector>>> {
    let Some(d) = device.map(str::trim) else {
        return Ok(None);
    };
    let all = d.eq_ignore_ascii_case("all");
    if !all && !d.contains(',') {
        return Ok(None);
    }
    let fail = |m: String| Err(Error::Devices(m));
    if backend == Backend::Cpu {
        return fail(format!(
            "--device {d}: a sweep on several devices needs --backend vulkan (or auto); the cpu \
             renderer already uses every core"
        ));
    }
    if all {
        let usable: Vec<sylva_vk::DeviceInfo> = sylva_vk::list_devices()
            .map_err(|e| Error::Devices(format!("--device all: {e}")))?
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
            return fail(
                "--device all: no Vulkan ray-tracing device (see `sylva devices`)".to_string(),
            );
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
            return fail(format!(
                "--device {d}: entry {} is `{p}`; give device names or indices from `sylva \
                 devices`, e.g. `0,1` or `lavapipe,lavapipe`",
                i + 1
            ));
        }
        list.push(DeviceSelector::parse(p));
    }
    Ok(Some(list))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for b in [Backend::Auto, Backend::Vulkan, Backend::Cpu] {
            assert_eq!(b.name().parse::<Backend>().unwrap(), b);
        }
        assert_eq!(" CPU ".parse::<Backend>().unwrap(), Backend::Cpu);
        let e = "gpu".parse::<Backend>().unwrap_err().to_string();
        assert!(e.contains("unknown backend `gpu`"), "{e}");
    }

    #[test]
    fn cpu_is_chosen_without_a_device_and_times_its_setup() {
        let c = choose(Backend::Cpu, None, Some(1), PassShape::new(2, false)).unwrap();
        assert_eq!(c.renderer.backend(), "cpu");
        assert!(c.notes.is_empty());
        assert_eq!(c.timings.len(), 1);
        assert_eq!(c.timings[0].stage, "backend_setup");
    }

    #[test]
    fn device_lists_are_checked() {
        assert!(sweep_devices(Backend::Auto, None).unwrap().is_none());
        assert!(sweep_devices(Backend::Auto, Some("0")).unwrap().is_none());
        let two = sweep_devices(Backend::Vulkan, Some("0, lavapipe"))
            .unwrap()
            .unwrap();
        assert_eq!(two.len(), 2);
        let e = sweep_devices(Backend::Cpu, Some("0,1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs --backend vulkan"), "{e}");
        let e = sweep_devices(Backend::Vulkan, Some("0,,1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("entry 2 is ``"), "{e}");
    }
}
