//! Sylva's CPU reference renderer: the path loop of docs/PHYSICS_CHOICES.md over an instanced
//! two-level BVH, in parallel over 8 × 8 pixel tiles with rayon, bit-identical for any thread
//! count (each pixel's samples are summed in sample order in `f64` by one thread; tiles are
//! assembled in a fixed order; no shared accumulators).
//!
//! Key design decision: the BVH is Sylva's own (binned-SAH binary build collapsed to a 4-wide
//! BVH in one flat node array, SSE box tests of four children at once through glam's `Vec4`,
//! the watertight triangle test of Woop et al. 2013) rather than the `obvhs` crate. `obvhs` 0.4
//! builds fast CWBVHs, but it requires glam 0.33–0.34 while the workspace is on glam 0.30 (two
//! glam versions in the build and a conversion at every instance transform), it brings `rdst`,
//! `half` and `static_assertions` along, and its TLAS/BLAS walk leaves the instance transform to
//! the caller. The two-level walk with per-instance inverse transforms, the periodic prism's
//! `t_max` and an any-hit shadow query are the whole job here; owning them keeps the traversal
//! inspectable and the memory at one BLAS per unique mesh plus 128 bytes per instance (inverse
//! transform, normal matrix, BLAS index) and its share of the TLAS. The watertight test is the
//! one ray-tracing GPUs use, so no ray falls through the shared edge of a ground quad here or on
//! the Vulkan backend.
//!
//! Where the time goes (issue-2 forest, 1 thread, `perf`): about 55 % in closest-hit and 30 % in
//! any-hit (shadow) traversal, almost all of it in 4-wide box tests waiting on node loads
//! (≈ 24 node visits, 4 triangle tests and 2 instance entries per query); the path loop, RNG and
//! optics functions take under 10 %.
//!
//! Sensors (issue 9): orthographic, pinhole and fisheye images share one backward path loop
//! (`path.rs`; docs/PHYSICS_CHOICES.md, "Cameras"); the directional-BRF sensor starts each
//! sample from a cell of the tile's top along one direction, tests its hit against every other
//! direction and shares one radiance estimate (`path::radiance_from`) among those that see it
//! (`brf.rs`, "Directional BRF"), parallel over chunks of cells. Any sensor with a
//! `stderr_target` samples in rounds through `sylva_render::rounds::next_round`, adding to the
//! same per-pixel (per-cell) sums, so k rounds equal one render of their total spp bit for bit.
//!
//! This crate owns no physics: every quantity (sample starts, facing normals, the sun's BSDF,
//! lobe choice, cosine sampling, roulette, origin offsets, the prism and its wrap) is a call into
//! `sylva_optics`, and the pass's numbers come resolved from `sylva_render::Pass`.
#![warn(missing_docs)]

mod accel;
mod brf;
mod bvh;
mod error;
mod path;
mod renderer;
mod trace;

pub use accel::{Accel, AccelStats, Hit};
pub use error::{Error, Result};
pub use renderer::{CpuRenderer, MAX_THREADS, TILE};
