//! XYZ point files (LiDAR ground points): `x y z` per line, comma, semicolon or whitespace.

use crate::{Error, Result};
use std::path::Path;
use sylva_scene::range;

/// Reads points `x y z` (extra columns ignored), separated by commas, semicolons, tabs or
/// spaces; blank lines and `#` comments are skipped, and so is a first line that is not
/// numeric (a header).
///
/// # Errors
/// A missing file, a line with fewer than 3 numbers, a non-finite value, or two points at the
/// same (x, y) with different heights (names the file and both lines). As
/// [`read_xyz_limited`] with [`super::MAX_DEM_CELLS`].
pub fn read_xyz(path: &Path) -> Result<Vec<[f64; 3]>> {
    read_xyz_limited(path, super::MAX_DEM_CELLS)
}

/// Reads points as [`read_xyz`] does, refusing more than `max_points` points.
///
/// # Errors
/// As [`read_xyz`], and a file of more than `max_points` points (the message says how to
/// raise the limit).
pub fn read_xyz_limited(path: &Path, max_points: u64) -> Result<Vec<[f64; 3]>> {
    let text = sylva_scene::input::read_text_capped(path, sylva_scene::input::MAX_DEM_TEXT_BYTES)
        .map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut points = Vec::new();
    let mut lines = Vec::new();
    let mut first = true;
    let err = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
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
            [Some(x), Some(y), Some(z)] => {
                for (name, v, r) in [
                    ("x", x, range::WORLD_XY),
                    ("y", y, range::WORLD_XY),
                    ("height", z, range::WORLD_Z),
                ] {
                    if !v.is_finite() {
                        return Err(err(
                            i + 1,
                            format!(
                                "{name} {v} is not finite (a hole in the DEM? fill it before use; \
                                 Sylva does not invent ground)"
                            ),
                        ));
                    }
                    r.check(v).map_err(|m| err(i + 1, format!("{name}: {m}")))?;
                }
                if points.len() as u64 >= max_points {
                    return Err(err(
                        i + 1,
                        format!(
                            "more than {max_points} points exceeds the DEM cell limit (raise it \
                             with `limits: {{max_dem_cells: N}}` in the experiment)"
                        ),
                    ));
                }
                points.push([x, y, z]);
                lines.push(i + 1);
            }
            _ if is_first && fields.iter().any(|f| f.parse::<f64>().is_err()) => {} // a header
            _ => return Err(err(i + 1, format!("expected `x y z`, found `{l}`"))),
        }
    }
    // Two points at one (x, y) with different heights: a vertical cliff no TIN can hold.
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (points[a], points[b]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(a.cmp(&b))
    });
    for w in order.windows(2) {
        let (p, q) = (points[w[0]], points[w[1]]);
        if p[0] == q[0] && p[1] == q[1] && p[2] != q[2] {
            return Err(err(
                lines[w[1]],
                format!(
                    "two points at ({}, {}) have different heights {} (line {}) and {} (line {})",
                    p[0], p[1], p[2], lines[w[0]], q[2], lines[w[1]]
                ),
            ));
        }
    }
    Ok(points)
}
