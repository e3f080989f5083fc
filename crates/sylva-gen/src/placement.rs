//! Where objects go: explicit positions, seeded random with a minimum distance, CSV files.

mod csv;
mod random;
mod rows;
mod tree_list;

use crate::Result;
use std::path::Path;

pub use csv::CSV_COLUMNS;
pub use random::MAX_CONSECUTIVE_FAILURES;
pub use rows::{Region, Rows};
pub use tree_list::{
    from_dart_objects, from_dart_objects_limited, from_less_instances, from_less_instances_limited,
};

/// One placed object: its origin and optional per-object attributes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Placed {
    /// x, y of the object origin (m).
    pub xy: [f64; 2],
    /// z of the origin; `None` means on the ground.
    pub z: Option<f64>,
    /// Rotation about z (degrees, clockwise from north like azimuths).
    pub rotation_deg: f64,
    /// Uniform scale factor (1 when absent).
    pub scale: f64,
    /// Target height (m), if the file gives one.
    pub height: Option<f64>,
    /// Target crown diameter (m), if the file gives one.
    pub crown_diameter: Option<f64>,
    /// Species or model name, if the file gives one.
    pub species: Option<String>,
}

impl Placed {
    /// An object at (x, y) on the ground, unrotated, scale 1, no other attributes.
    pub fn at(x: f64, y: f64) -> Self {
        Placed {
            xy: [x, y],
            scale: 1.0,
            ..Placed::default()
        }
    }
}

/// `count` positions uniform in `extent` ([[x0, x1], [y0, y1]]) at least `min_distance` apart
/// (periodic distance when `periodic`), by seeded dart throwing.
///
/// Points are drawn one after the other from `ChaCha8Rng::seed_from_u64(seed)`; a dart closer
/// than `min_distance` to an earlier point is rejected. Rotation is 0 and scale 1.
///
/// # Errors
/// [`crate::Error::Invalid`] when the positions cannot be found (too dense: more than the
/// hexagonal packing allows, or [`MAX_CONSECUTIVE_FAILURES`] darts in a row rejected), naming
/// the counts; also for an empty or non-finite extent or a negative distance.
pub fn random(
    extent: [[f64; 2]; 2],
    count: usize,
    min_distance: f64,
    periodic: bool,
    seed: u64,
) -> Result<Vec<Placed>> {
    random::random(extent, count, min_distance, periodic, seed)
}

/// Reads a CSV tree list with a header naming columns `x,y[,z][,rotation][,scale][,height]
/// [,crown_diameter][,species]` (any order, case-insensitive, extra columns ignored).
///
/// Blank lines and lines starting with `#` are skipped; an empty optional field means absent
/// (rotation 0, scale 1). Rotation is in degrees; scale, height and crown diameter must be
/// positive.
///
/// # Errors
/// Missing file, missing x or y column, or a malformed number (names file, line and column).
pub fn from_csv(path: &Path) -> Result<Vec<Placed>> {
    csv::from_csv(path, u64::MAX)
}

/// [`from_csv`], refusing more than `max_rows` rows as it reads them (the instance budget,
/// checked before the rows take memory).
///
/// # Errors
/// As [`from_csv`], and more than `max_rows` rows (names the first row over it).
pub fn from_csv_limited(path: &Path, max_rows: u64) -> Result<Vec<Placed>> {
    csv::from_csv(path, max_rows)
}

/// The message for a tree list with more than `max_rows` rows.
fn too_many_rows(max_rows: u64) -> String {
    format!(
        "more than {max_rows} rows exceeds the limit max_instances = {max_rows} (raise it with \
         `limits: {{max_instances: N}}` at the top of the experiment)"
    )
}

/// Plants in crop rows over a region (see [`Rows`]), seeded jitter and rotation; rows run
/// plant after plant, row after row.
///
/// # Errors
/// Non-positive spacings, a non-finite azimuth, a negative jitter, an empty extent or a
/// polygon with fewer than 3 vertices.
pub fn rows(r: &Rows, seed: u64) -> Result<Vec<Placed>> {
    rows::rows(r, seed)
}

#[cfg(test)]
mod tests;
