//! Sylva's Vulkan ray-tracing renderer: the radiometric contract of `docs/PHYSICS.md` traced with
//! `VK_KHR_ray_tracing_pipeline` on any GPU that has it (NVIDIA in production, Mesa's lavapipe in
//! CI), behind the same [`sylva_render::Renderer`] contract as the CPU reference.
//!
//! Key design decision: the scene stays instanced on the device. Each unique mesh becomes one
//! compacted BLAS, the traced instances (periodic ghosts included) one TLAS, and a triangle's
//! material and normal come from a per-mesh table through the instance's custom index, so device
//! memory grows with unique meshes plus 64 bytes per instance and never with the flattened
//! triangle count. The ray-generation shader runs the whole path loop (no recursion) with every
//! band of the pass in registers; the physics lives in `shaders/include/optics.glsl`, a function
//! for function mirror of `sylva_optics` that a test ties to the Rust side. The crate embeds the
//! committed SPIR-V and needs no shader compiler to build. It deliberately knows nothing of
//! output files, YAML or the CPU renderer; its one file is the pipeline cache.
//!
//! Compiled pipelines persist in an on-disk `VkPipelineCache` ([`CacheDir`]: `$SYLVA_CACHE_DIR`,
//! else the platform cache folder), keyed by device, driver and SPIR-V; no problem of that file
//! can fail a render ([`PipelineCacheReport`] carries its notes).
//!
//! Environment: `SYLVA_VK_VALIDATION=1` enables the Khronos validation layer (Debian
//! `vulkan-validationlayers`). `SYLVA_VK_FAULT=no_loader|no_device|oom|device_lost` is test-only
//! fault injection: loading the loader, enumerating devices, the render's first allocation or its
//! first launch then fails with the error the real fault gives ([`Error::NoLoader`],
//! [`Error::NoDevice`], [`Error::OutOfMemory`], [`Error::DeviceLost`]).
#![warn(missing_docs)]

mod accel;
mod buffer;
mod device;
mod error;
pub mod mirror;
mod pipeline;
mod pipeline_cache;
mod render;
mod shaders;

pub use device::{list_devices, DeviceInfo, DeviceSelector, DeviceType};
pub use error::{Error, Result};
pub use pipeline_cache::{CacheDir, PipelineCacheReport};
pub use render::{RenderStats, VulkanOptions, VulkanRenderer};
