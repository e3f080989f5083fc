//! The contract both renderers implement: [`Renderer`], the [`RenderSpec`] it takes and the
//! [`Render`] it returns.
//!
//! Key design decision: a spec is resolved once into a [`Pass`] (band arrays, sun and sky terms,
//! per-material optics and emission, one [`PassView`] per image), so both backends receive the
//! same numbers and own nothing but traversal and loops. Renderers return per-pixel mean
//! *radiance* and its standard error; BRF and brightness temperature are derived from it by the
//! caller (`sylva-exp`). This crate knows no backend and no file.
#![warn(missing_docs)]

pub mod brf_moments;
mod chunks;
mod error;
mod image;
mod pass;
mod planck;
pub mod rounds;
mod spec;

pub use chunks::render_bands;
pub use error::{Error, Result, SensorField};
pub use image::{counts_in_total, BandImage, Render, Timing, ViewImage, TOP_LEVEL_STAGES};
pub use pass::{Pass, PassCamera, PassMaterial, PassShape, PassView};
pub use planck::planck_table;
pub use spec::{Band, BandKind, RenderSpec, Sensor, SensorKind, StderrTarget, Sun, Surround, View};

/// Receives progress of a long render; implementations must be cheap and thread-safe.
pub trait Progress: Sync {
    /// A new stage of `total` units (samples) begins.
    fn start(&self, what: &str, total: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The stage is done.
    fn finish(&self);
    /// Whether the caller asks the render to stop (Ctrl-C in the Python package): renderers
    /// check it between units of work (tiles, launches) and then return
    /// [`Error::Cancelled`]. Never, by default.
    fn cancelled(&self) -> bool {
        false
    }
}

/// A [`Progress`] that reports nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

/// A backend that renders a scene for a resolved spec.
pub trait Renderer {
    /// Short backend name: `cpu` or `vulkan`.
    fn backend(&self) -> &'static str;
    /// Human-readable device (CPU model and thread count, or GPU name and driver).
    fn device(&self) -> String;
    /// Renders every view of every sensor of `pass`, which the caller resolved for `scene`
    /// ([`Pass::new`]`(scene, &spec)`, built once and shared with whatever checks it first).
    ///
    /// # Errors
    /// A backend failure.
    fn render(
        &mut self,
        scene: &sylva_scene::Scene,
        pass: &Pass,
        progress: &dyn Progress,
    ) -> Result<Render>;

    /// Resolves `spec` for `scene` and renders it: [`Pass::new`], then [`Renderer::render`].
    ///
    /// # Errors
    /// Invalid spec for the scene, or a backend failure.
    fn resolve_and_render(
        &mut self,
        scene: &sylva_scene::Scene,
        spec: &RenderSpec,
        progress: &dyn Progress,
    ) -> Result<Render> {
        let pass = Pass::new(scene, spec)?;
        self.render(scene, &pass, progress)
    }
}
