//! Sylva's scene: unique meshes, instances of them, materials and the tile.
//!
//! Key design decision: the scene is instanced all the way down. Memory, the `.glb` file and the
//! acceleration structures grow with unique meshes plus one transform per instance, never with
//! the flattened triangle count, which is what lets a forest of 300,000 trees fit in a few hundred
//! megabytes. Per-triangle materials index the scene's material list; per-band optics are keyed by
//! band name and resolved into arrays by `sylva-render` for each render pass. This crate knows
//! nothing of generators, renderers or YAML.
#![warn(missing_docs)]

mod crs;
mod error;
pub mod glb;
pub mod input;
pub mod local;
mod material;
mod mesh;
pub mod range;
mod scene;
mod stats;
mod tile;

pub use crs::Crs;
pub use error::{Error, Result};
pub use material::{Material, Temperature};
pub use mesh::{Aabb, Instance, Mesh};
pub use scene::Scene;
pub use stats::{MaterialStats, SceneStats};
pub use sylva_optics::surface::Optics;
pub use tile::{Boundary, Tile};
