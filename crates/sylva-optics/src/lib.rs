//! The radiometric contract of `docs/PHYSICS.md` as pure functions, used by the CPU renderer and
//! mirrored function for function by `shaders/include/optics.glsl`.
//!
//! Key design decision: everything here is total on validated inputs, allocation-free and written
//! in `f32` with the same operation order as the GLSL mirror, so that both renderers compute the
//! same function and a test can tie the two sides together with shared test vectors. This crate
//! deliberately knows nothing of files, threads, scenes or Vulkan. The setup-time modules
//! `spectrum`, `srf` and `prospect` (spectra, band averages, PROSPECT-D) run once per experiment
//! in `f64` and allocate; their data tables are compiled in (data/spectra/), so they do no I/O
//! either.
#![warn(missing_docs)]

pub mod boundary;
pub mod estimator;
pub mod frame;
pub mod gpu;
pub mod illumination;
pub mod prospect;
pub mod rng;
pub mod sensor;
pub mod spectrum;
pub mod srf;
pub mod surface;
pub mod thermal;

/// The most bands one render pass carries in a path (the GLSL payload has the same size).
pub const MAX_BANDS: usize = 8;

/// Per-band values of one pass, matching `float x[MAX_BANDS]` in GLSL. Unused tail entries are 0.
pub type Bands<T> = [T; MAX_BANDS];

pub use glam::Vec3;
