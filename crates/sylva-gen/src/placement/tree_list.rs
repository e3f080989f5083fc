//! Tree lists of other simulators: LESS `instances.txt` and DART object fields.

use super::Placed;
use crate::{Error, Result};
use std::path::Path;
use sylva_scene::range::{self, Range};

fn read(path: &Path) -> Result<String> {
    sylva_scene::input::read_text_capped(path, sylva_scene::input::MAX_TREE_LIST_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )
}

/// Numbered, trimmed content lines (blank lines and `#` comments dropped).
fn content(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

/// The number `field` of the column `what`, within the range rule `range`.
fn number(path: &Path, line: usize, field: &str, what: &str, range: Range) -> Result<f64> {
    let bad = |message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message: format!("{what}: {message}"),
    };
    let v = field
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(format!("`{field}` is not a finite number")))?;
    range.check(v).map_err(bad)
}

/// Reads a LESS `instances.txt`: `name x y z [rotation]` per line (whitespace separated), with
/// x and y measured from the scene corner `corner` (world x = corner\[0\] + x, world y =
/// corner\[1\] + y, axes aligned with Sylva's). `name` becomes the species, `z` the object's base height,
/// `rotation` (degrees about z) the rotation.
///
/// # Errors
/// A missing file, or a line without 4 or 5 fields or with a bad number (names file and line).
pub fn from_less_instances(path: &Path, corner: [f64; 2]) -> Result<Vec<Placed>> {
    from_less_instances_limited(path, corner, u64::MAX)
}

/// [`from_less_instances`], refusing more than `max_rows` rows as it reads them.
///
/// # Errors
/// As [`from_less_instances`], and more than `max_rows` rows.
pub fn from_less_instances_limited(
    path: &Path,
    corner: [f64; 2],
    max_rows: u64,
) -> Result<Vec<Placed>> {
    let text = read(path)?;
    let mut out = Vec::new();
    for (line, l) in content(&text) {
        budget(path, line, &out, max_rows)?;
        let f: Vec<&str> = l.split_whitespace().collect();
        if !(4..=5).contains(&f.len()) {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                line,
                message: format!("expected `name x y z [rotation]`, found {} fields", f.len()),
            });
        }
        let mut p = Placed::at(
            corner[0] + number(path, line, f[1], "x", range::WORLD_XY)?,
            corner[1] + number(path, line, f[2], "y", range::WORLD_XY)?,
        );
        p.z = Some(number(path, line, f[3], "z", range::WORLD_Z)?);
        if let Some(r) = f.get(4) {
            p.rotation_deg = number(path, line, r, "rotation", range::ANGLE_DEG)?;
        }
        p.species = Some(f[0].to_string());
        out.push(p);
    }
    not_empty(path, out)
}

/// Reads a DART object-field file: `index x y [z sx sy sz rotations...]` per line, whitespace
/// or tab separated, x and y from `corner`. The index becomes the species (DART's object
/// index); a uniform scale sx = sy = sz becomes the scale; the last rotation value is the
/// rotation about z (degrees). A first non-numeric line (a header) is skipped.
///
/// # Errors
/// A missing file, a line with 2, 4 to 6 fields (an incomplete group), a bad number, or a
/// non-uniform scale (names file and line).
pub fn from_dart_objects(path: &Path, corner: [f64; 2]) -> Result<Vec<Placed>> {
    from_dart_objects_limited(path, corner, u64::MAX)
}

/// [`from_dart_objects`], refusing more than `max_rows` rows as it reads them.
///
/// # Errors
/// As [`from_dart_objects`], and more than `max_rows` rows.
pub fn from_dart_objects_limited(
    path: &Path,
    corner: [f64; 2],
    max_rows: u64,
) -> Result<Vec<Placed>> {
    let text = read(path)?;
    let mut out = Vec::new();
    for (k, (line, l)) in content(&text).enumerate() {
        budget(path, line, &out, max_rows)?;
        let f: Vec<&str> = l.split_whitespace().collect();
        if k == 0 && f.iter().any(|x| x.parse::<f64>().is_err()) {
            continue;
        }
        let bad = |message: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        if f.len() < 3 || (4..7).contains(&f.len()) {
            return Err(bad(format!(
                "expected `index x y [z sx sy sz rotations]`, found {} fields",
                f.len()
            )));
        }
        let mut p = Placed::at(
            corner[0] + number(path, line, f[1], "x", range::WORLD_XY)?,
            corner[1] + number(path, line, f[2], "y", range::WORLD_XY)?,
        );
        p.species = Some(f[0].to_string());
        if f.len() >= 7 {
            p.z = Some(number(path, line, f[3], "z", range::WORLD_Z)?);
            let s = [
                number(path, line, f[4], "sx", range::SCALE)?,
                number(path, line, f[5], "sy", range::SCALE)?,
                number(path, line, f[6], "sz", range::SCALE)?,
            ];
            if s[0] != s[1] || s[1] != s[2] || s[0] <= 0.0 {
                return Err(bad(format!(
                    "scale {s:?}: only a uniform positive scale is supported"
                )));
            }
            p.scale = s[0];
            if let Some(r) = f.get(7..).and_then(|r| r.last()) {
                p.rotation_deg = number(path, line, r, "rotation", range::ANGLE_DEG)?;
            }
        }
        out.push(p);
    }
    not_empty(path, out)
}

/// The row budget: an error at `line` when `out` already holds `max_rows` rows.
fn budget(path: &Path, line: usize, out: &[Placed], max_rows: u64) -> Result<()> {
    if out.len() as u64 >= max_rows {
        return Err(Error::Parse {
            path: path.to_path_buf(),
            line,
            message: super::too_many_rows(max_rows),
        });
    }
    Ok(())
}

/// `out`, unless the list has no rows (it would place nothing).
fn not_empty(path: &Path, out: Vec<Placed>) -> Result<Vec<Placed>> {
    if out.is_empty() {
        return Err(Error::Parse {
            path: path.to_path_buf(),
            line: 1,
            message: "the tree list has no rows: it places nothing".into(),
        });
    }
    Ok(out)
}
