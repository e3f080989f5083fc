//! The Vulkan ray-tracing renderer (in progress).
