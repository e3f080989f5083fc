//! The CLI's side of the backend choice, which lives in [`sylva_backend`] (shared with the
//! Python package): printing its notes, and the workers of a sweep on several devices.

use sylva_render::{PassShape, Renderer};
use sylva_vk::{DeviceSelector, VulkanRenderer};

pub use sylva_backend::{sweep_devices, vulkan, Backend, Chosen};

/// [`sylva_backend::choose`], with its notes (a fallback to the CPU, a pipeline-cache problem)
/// printed to stderr.
///
/// # Errors
/// `vulkan` without a usable device (the message names what is missing).
pub fn choose(
    backend: Backend,
    device: Option<&str>,
    threads: Option<usize>,
    shape: PassShape,
) -> anyhow::Result<Chosen> {
    let chosen = sylva_backend::choose(backend, device, threads, shape)?;
    print_notes(&chosen);
    Ok(chosen)
}

/// Prints the notes of a backend choice (a fallback to the CPU, a pipeline-cache problem) to
/// stderr.
pub fn print_notes(chosen: &Chosen) {
    for n in &chosen.notes {
        eprintln!("note: {n}");
    }
}

/// One sweep worker per selector, each making its Vulkan renderer (with the pipeline for
/// passes of `shape`) on its own thread.
pub fn sweep_workers(devices: &[DeviceSelector], shape: PassShape) -> Vec<sylva_sweep::Worker> {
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
                    VulkanRenderer::with_options(sel, &sylva_backend::options(shape))
                        .map(|r| Box::new(r) as Box<dyn Renderer>)
                        .map_err(|e| e.to_string())
                }),
            }
        })
        .collect()
}
