//! Scene generators: leaf clouds, L-systems and corn, trees from files, DEM terrain, placement.
//!
//! Key design decision: generators take plain, already validated values (no YAML, no spans) and
//! an explicit seed, and return `sylva_scene` meshes and positions; every random stream comes from
//! the seed in the arguments, so the same inputs give the same scene bit for bit.
#![warn(missing_docs)]

pub mod corn;
mod error;
mod flat_leaf;
pub mod leaf_cloud;
pub mod lsystem;
pub mod model;
pub mod placement;
pub mod seed;
pub mod terrain;
pub mod tree;

pub use error::{Error, Result};
