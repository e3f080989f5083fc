//! Tree lists of other simulators: LESS `instances.txt` and DART object fields.

use super::Placed;
use crate::{Error, Result};
use std::path::Path;

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Numbered, trimmed content lines (blank lines and `#` comments dropped).
fn content(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

fn number(path: &Path, line: usize, field: &str, what: &str) -> Result<f64> {
    field
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Error::Parse {
            path: path.to_path_buf(),
            line,
            message: format!("{what}: `{field}` is not a finite number"),
        })
}

/// Reads a LESS `instances.txt`: `name x y z [rotation]` per line (whitespace separated), with
/// x and y measured from the scene corner `corner` (world x = corner\[0\] + x, world y =
/// corner\[1\] + y, axes aligned with Sylva's). `name` becomes the species, `z` the object's base height,
/// `rotation` (degrees about z) the rotation.
///
/// # Errors
/// A missing file, or a line without 4 or 5 fields or with a bad number (names file and line).
pub fn from_less_instances(path: &Path, corner: [f64; 2]) -> Result<Vec<Placed>> {
    let text = read(path)?;
    let mut out = Vec::new();
    for (line, l) in content(&text) {
        let f: Vec<&str> = l.split_whitespace().collect();
        if !(4..=5).contains(&f.len()) {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                line,
                message: format!("expected `name x y z [rotation]`, found {} fields", f.len()),
            });
        }
        let mut p = Placed::at(
            corner[0] + number(path, line, f[1], "x")?,
            corner[1] + number(path, line, f[2], "y")?,
        );
        p.z = Some(number(path, line, f[3], "z")?);
        if let Some(r) = f.get(4) {
            p.rotation_deg = number(path, line, r, "rotation")?;
        }
        p.species = Some(f[0].to_string());
        out.push(p);
    }
    Ok(out)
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
    let text = read(path)?;
    let mut out = Vec::new();
    for (k, (line, l)) in content(&text).enumerate() {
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
            corner[0] + number(path, line, f[1], "x")?,
            corner[1] + number(path, line, f[2], "y")?,
        );
        p.species = Some(f[0].to_string());
        if f.len() >= 7 {
            p.z = Some(number(path, line, f[3], "z")?);
            let s = [
                number(path, line, f[4], "sx")?,
                number(path, line, f[5], "sy")?,
                number(path, line, f[6], "sz")?,
            ];
            if s[0] != s[1] || s[1] != s[2] || s[0] <= 0.0 {
                return Err(bad(format!(
                    "scale {s:?}: only a uniform positive scale is supported"
                )));
            }
            p.scale = s[0];
            if let Some(r) = f.get(7..).and_then(|r| r.last()) {
                p.rotation_deg = number(path, line, r, "rotation")?;
            }
        }
        out.push(p);
    }
    Ok(out)
}
