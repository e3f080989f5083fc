//! Where objects go: explicit positions, seeded random with a minimum distance, CSV files.

use crate::Result;
use std::path::Path;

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

/// `count` positions uniform in `extent` ([[x0, x1], [y0, y1]]) at least `min_distance` apart
/// (periodic distance when `periodic`), by seeded dart throwing.
///
/// # Errors
/// [`crate::Error::Invalid`] when the positions cannot be found (too dense), naming the counts.
pub fn random(extent: [[f64; 2]; 2], count: usize, min_distance: f64, periodic: bool, seed: u64) -> Result<Vec<Placed>> {
    let _ = (extent, count, min_distance, periodic, seed);
    Err(crate::Error::Invalid("random placement is not implemented yet".into()))
}

/// Reads a CSV tree list with a header naming columns `x,y[,z][,rotation][,scale][,height]
/// [,crown_diameter][,species]` (any order, extra columns ignored).
///
/// # Errors
/// Missing file, missing x or y column, or a malformed number (names file, line and column).
pub fn from_csv(path: &Path) -> Result<Vec<Placed>> {
    let _ = path;
    Err(crate::Error::Invalid("CSV placement is not implemented yet".into()))
}
