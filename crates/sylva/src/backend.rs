//! The backend the user asked for: `auto` (a hardware ray-tracing GPU, else the CPU), `vulkan`
//! (any ray-tracing device, `--device` to choose one, lavapipe included) or `cpu`.

use sylva_render::Renderer;
use sylva_vk::DeviceSelector;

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

/// A renderer and the notes to record about how it was chosen.
pub struct Chosen {
    /// The renderer.
    pub renderer: Box<dyn Renderer>,
    /// E.g. why `auto` fell back to the CPU.
    pub notes: Vec<String>,
}

/// Builds the renderer for `backend`.
///
/// # Errors
/// `vulkan` without a usable device (the message names what is missing).
pub fn choose(
    backend: Backend,
    device: Option<&str>,
    threads: Option<usize>,
) -> anyhow::Result<Chosen> {
    let cpu = || Box::new(sylva_cpu::CpuRenderer::new(threads)) as Box<dyn Renderer>;
    match backend {
        Backend::Cpu => Ok(Chosen {
            renderer: cpu(),
            notes: Vec::new(),
        }),
        Backend::Vulkan => {
            let r = vulkan(device)?;
            Ok(Chosen {
                renderer: Box::new(r),
                notes: Vec::new(),
            })
        }
        Backend::Auto => {
            let selector = device
                .map(DeviceSelector::parse)
                .unwrap_or(DeviceSelector::Auto);
            match sylva_vk::VulkanRenderer::new(selector) {
                Ok(r) => Ok(Chosen {
                    renderer: Box::new(r),
                    notes: Vec::new(),
                }),
                Err(e) => {
                    let note = format!("vulkan unavailable ({e}): rendered on cpu");
                    eprintln!("note: {note}");
                    Ok(Chosen {
                        renderer: cpu(),
                        notes: vec![note],
                    })
                }
            }
        }
    }
}

/// A Vulkan renderer on the named device, else a hardware GPU, else any ray-tracing device.
pub fn vulkan(device: Option<&str>) -> anyhow::Result<sylva_vk::VulkanRenderer> {
    use sylva_vk::VulkanRenderer;
    let made = match device {
        Some(d) => VulkanRenderer::new(DeviceSelector::parse(d)),
        None => {
            VulkanRenderer::new(DeviceSelector::Auto).or_else(|e| {
                match sylva_vk::list_devices()
                    .ok()
                    .and_then(|d| d.into_iter().find(|d| d.is_usable()))
                {
                    Some(d) => VulkanRenderer::new(DeviceSelector::Index(d.index)),
                    None => Err(e),
                }
            })
        }
    };
    made.map_err(|e| anyhow::anyhow!("the vulkan backend is unavailable: {e}"))
}
