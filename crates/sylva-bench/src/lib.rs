//! Benchmark scenes generated in code and the measurements `sylva bench` reports.
//!
//! Key design decision: a benchmark is a scene built here from a few numbers (no files), rendered
//! by each requested backend with every stage timed apart, so one call on the GPU machine builds
//! nothing and measures everything. Timings are benchmarks, never tests: the tests of this crate
//! only check that the scenes have the promised size.
#![warn(missing_docs)]

mod forest;

pub use forest::{forest_scene, forest_spec, ForestParams};

/// What one backend measured on one scene.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Measurement {
    /// `cpu` or `vulkan`.
    pub backend: String,
    /// Device description.
    pub device: String,
    /// Instances in the scene.
    pub instances: usize,
    /// Triangles in the world (instances counted).
    pub instanced_triangles: u64,
    /// Image size (pixels).
    pub pixels: u64,
    /// Samples per pixel.
    pub spp: u32,
    /// Stage timings of the renderer (seconds), as it reported them.
    pub stages: Vec<(String, f64)>,
    /// Wall time of the whole `render` call (s).
    pub total_s: f64,
    /// Samples per second of the trace stage.
    pub samples_per_s: f64,
    /// Rays per second of the trace stage (0 when the backend does not count rays).
    pub rays_per_s: f64,
    /// Image-mean BRF per band (a sanity check that the backends agree).
    pub image_brf: Vec<f64>,
    /// Scene generation time (s), filled in by the caller.
    pub generate_s: f64,
    /// Peak device memory of the render (bytes), where the backend reports it.
    pub device_memory_peak_bytes: Option<u64>,
    /// Acceleration-structure memory (compacted BLASes + TLAS, bytes), where reported.
    pub accel_bytes: Option<u64>,
    /// Paths (pixels × samples) per launch, where the backend launches (Vulkan).
    pub paths_per_launch: Option<u64>,
}

/// Renders `spec` on `renderer` and collects a [`Measurement`].
///
/// # Errors
/// Whatever the renderer returns.
pub fn measure(
    renderer: &mut dyn sylva_render::Renderer,
    scene: &sylva_scene::Scene,
    spec: &sylva_render::RenderSpec,
    progress: &dyn sylva_render::Progress,
) -> sylva_render::Result<Measurement> {
    let t0 = std::time::Instant::now();
    // Resolving the spec is part of the measured render, as it was inside the renderers.
    let pass = sylva_render::Pass::new(scene, spec)?;
    let render = renderer.render(scene, &pass, progress)?;
    let total_s = t0.elapsed().as_secs_f64();
    let stats = scene.stats();
    let view = &render.views[0];
    let pixels = view.width as u64 * view.height as u64;
    let trace_s = render
        .timings
        .iter()
        .find(|t| t.stage == "trace")
        .map(|t| t.seconds)
        .unwrap_or(total_s);
    let samples = pixels as f64 * view.spp as f64;
    Ok(Measurement {
        backend: render.backend.clone(),
        device: render.device.clone(),
        instances: stats.instances,
        instanced_triangles: stats.instanced_triangles,
        pixels,
        spp: view.spp,
        stages: render
            .timings
            .iter()
            .map(|t| (t.stage.clone(), t.seconds))
            .collect(),
        total_s,
        samples_per_s: samples / trace_s,
        rays_per_s: render.rays as f64 / trace_s,
        image_brf: view
            .bands
            .iter()
            .map(|b| sylva_optics::illumination::brf_from_radiance(b.image_mean().0))
            .collect(),
        generate_s: 0.0,
        device_memory_peak_bytes: None,
        accel_bytes: None,
        paths_per_launch: None,
    })
}
