//! XYZ point files (LiDAR ground points): `x y z` per line, comma, semicolon or whitespace.

use crate::{Error, Result};
use std::path::Path;

/// Reads points `x y z` (extra columns ignored), separated by commas, semicolons, tabs or
/// spaces; blank lines and `#` comments are skipped, and so is a first line that is not
/// numeric (a header).
///
/// # Errors
/// A missing file, or a line with fewer than 3 numbers (names file and line).
pub fn read_xyz(path: &Path) -> Result<Vec<[f64; 3]>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut points = Vec::new();
    let mut first = true;
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = l
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let nums: Vec<Option<f64>> = fields.iter().take(3).map(|f| f.parse().ok()).collect();
        let is_first = std::mem::replace(&mut first, false);
        match nums[..] {
            [Some(x), Some(y), Some(z)] => points.push([x, y, z]),
            _ if is_first && fields.iter().any(|f| f.parse::<f64>().is_err()) => {} // a header
            _ => {
                return Err(Error::Parse {
                    path: path.to_path_buf(),
                    line: i + 1,
                    message: format!("expected `x y z`, found `{l}`"),
                })
            }
        }
    }
    Ok(points)
}
