//! Scene generators: leaf clouds, L-systems and corn, trees from files, DEM terrain, placement.
//!
//! Key design decision: generators take plain, already validated values (no YAML, no spans) and
//! an explicit seed, and return `sylva_scene` meshes and positions; every random stream comes from
//! the seed in the arguments, so the same inputs give the same scene bit for bit.
#![warn(missing_docs)]

mod error;
pub mod leaf_cloud;
pub mod placement;

pub use error::{Error, Result};
