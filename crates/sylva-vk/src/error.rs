//! Errors of the Vulkan backend.

use ash::vk;

/// An error of the Vulkan backend.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Vulkan loader (`libvulkan.so.1`) could not be loaded or has no usable instance.
    #[error("no Vulkan loader: {0}")]
    NoLoader(String),
    /// No device matches the selector, or no hardware ray-tracing GPU exists for `auto`.
    #[error("no Vulkan ray-tracing device: {0}")]
    NoDevice(String),
    /// The selected device lacks extensions or features the renderer needs; `missing` names each.
    #[error("Vulkan device `{device}` cannot be used for ray tracing: it lacks {}", missing.join(", "))]
    Unsupported {
        /// The device's name.
        device: String,
        /// Missing extensions (`VK_KHR_ray_tracing_pipeline`), features
        /// (`rayTracingPipeline`) or API version (`Vulkan 1.2`).
        missing: Vec<String>,
    },
    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Vk {
        /// The Vulkan function.
        call: &'static str,
        /// Its result code.
        result: vk::Result,
    },
    /// The device ran out of memory.
    #[error("out of device memory allocating {what} ({bytes} bytes)")]
    OutOfMemory {
        /// What was being allocated.
        what: String,
        /// Its size in bytes.
        bytes: u64,
    },
    /// The device was lost (driver reset, timeout, hardware fault).
    #[error("Vulkan device lost during {0}")]
    DeviceLost(&'static str),
    /// Allocating memory failed for another reason than exhaustion.
    #[error("allocating {what}: {message}")]
    Allocation {
        /// What was being allocated.
        what: String,
        /// The allocator's message.
        message: String,
    },
    /// The scene exceeds a limit of the device or of the GPU data layout.
    #[error("scene exceeds a GPU limit: {0}")]
    Limit(String),
    /// The spec does not fit the scene (from `sylva_render::Pass::new`).
    #[error(transparent)]
    Render(#[from] sylva_render::Error),
}

/// Result of the Vulkan backend.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The error for Vulkan call `call` returning `result`: device loss and memory exhaustion get
    /// their own variants.
    pub(crate) fn vk(call: &'static str, result: vk::Result) -> Error {
        match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost(call),
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY | vk::Result::ERROR_OUT_OF_HOST_MEMORY => {
                Error::OutOfMemory {
                    what: call.to_string(),
                    bytes: 0,
                }
            }
            _ => Error::Vk { call, result },
        }
    }
}

/// Maps a failed Vulkan call to an [`Error`] naming it.
pub(crate) fn vkr(call: &'static str) -> impl Fn(vk::Result) -> Error {
    move |r| Error::vk(call, r)
}

impl From<Error> for sylva_render::Error {
    fn from(e: Error) -> Self {
        match e {
            Error::Render(inner) => inner,
            other => sylva_render::Error::Backend {
                backend: "vulkan",
                message: other.to_string(),
            },
        }
    }
}
