//! Tree lists as CSV files with a header row naming the columns.

use super::Placed;
use crate::{Error, Result};
use std::path::Path;
use sylva_scene::range::{self, Range};

/// The columns a tree-list CSV may name (case-insensitive; others are ignored).
pub const CSV_COLUMNS: [&str; 8] = [
    "x",
    "y",
    "z",
    "rotation",
    "scale",
    "height",
    "crown_diameter",
    "species",
];

/// The range rule of each column ([`CSV_COLUMNS`] order; `species` is text).
const RANGES: [Option<Range>; 8] = [
    Some(range::WORLD_XY),
    Some(range::WORLD_XY),
    Some(range::WORLD_Z),
    Some(range::ANGLE_DEG),
    Some(range::SCALE),
    Some(range::SIZE),
    Some(range::SIZE),
    None,
];

/// The columns that must be positive (`scale`, `height`, `crown_diameter`).
const POSITIVE: [usize; 3] = [4, 5, 6];

pub(super) fn from_csv(path: &Path, max_rows: u64) -> Result<Vec<Placed>> {
    let text = sylva_scene::input::read_text_capped(path, sylva_scene::input::MAX_TREE_LIST_BYTES)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    parse_csv(&text, path, max_rows)
}

/// Parses CSV text (see [`super::from_csv`]), refusing more than `max_rows` rows as it reads
/// them and a header without rows; `path` only names the source in errors.
pub(crate) fn parse_csv(text: &str, path: &Path, max_rows: u64) -> Result<Vec<Placed>> {
    let err = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(err(
            1,
            "empty tree list: expected a header row such as `x,y`".into(),
        ));
    };
    let names: Vec<String> = split(header).map(|s| s.to_ascii_lowercase()).collect();
    let mut col = [None::<usize>; 8];
    for (k, name) in names.iter().enumerate() {
        if let Some(c) = CSV_COLUMNS.iter().position(|n| n == name) {
            if col[c].is_some() {
                return Err(err(header_line, format!("column `{name}` appears twice")));
            }
            col[c] = Some(k);
        }
    }
    for (c, need) in [(0usize, "x"), (1, "y")] {
        if col[c].is_none() {
            return Err(err(
                header_line,
                format!(
                    "the header has no `{need}` column (found: {})",
                    names.join(", ")
                ),
            ));
        }
    }
    let mut out = Vec::new();
    for (line, text) in lines {
        if out.len() as u64 >= max_rows {
            return Err(err(line, super::too_many_rows(max_rows)));
        }
        let fields: Vec<&str> = split(text).collect();
        if fields.len() != names.len() {
            return Err(err(
                line,
                format!(
                    "{} fields, but the header has {} columns",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        let num = |c: usize| -> Result<Option<f64>> {
            let Some(k) = col[c] else { return Ok(None) };
            let f = fields[k];
            if f.is_empty() {
                return Ok(None);
            }
            let v = f
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(
                        line,
                        format!(
                            "column {} (`{}`): `{f}` is not a finite number",
                            k + 1,
                            CSV_COLUMNS[c]
                        ),
                    )
                })?;
            if POSITIVE.contains(&c) && v <= 0.0 {
                return Err(err(
                    line,
                    format!(
                        "column {} (`{}`) must be positive, got {v}",
                        k + 1,
                        CSV_COLUMNS[c]
                    ),
                ));
            }
            if let Some(r) = RANGES[c] {
                r.check(v).map_err(|m| {
                    err(
                        line,
                        format!("column {} (`{}`): {m}", k + 1, CSV_COLUMNS[c]),
                    )
                })?;
            }
            Ok(Some(v))
        };
        let required = |c: usize| -> Result<f64> {
            num(c)?.ok_or_else(|| {
                err(
                    line,
                    format!(
                        "column {} (`{}`) is empty",
                        col[c].unwrap_or(0) + 1,
                        CSV_COLUMNS[c]
                    ),
                )
            })
        };
        out.push(Placed {
            xy: [required(0)?, required(1)?],
            z: num(2)?,
            rotation_deg: num(3)?.unwrap_or(0.0),
            scale: num(4)?.unwrap_or(1.0),
            height: num(5)?,
            crown_diameter: num(6)?,
            species: col[7]
                .map(|k| fields[k].to_string())
                .filter(|s| !s.is_empty()),
        });
    }
    if out.is_empty() {
        return Err(err(
            header_line,
            "the tree list has a header but no rows: it places nothing".into(),
        ));
    }
    Ok(out)
}

/// Splits a CSV row at commas, trimming spaces and one pair of surrounding double quotes.
fn split(row: &str) -> impl Iterator<Item = &str> {
    row.split(',').map(|f| {
        let f = f.trim();
        f.strip_prefix('"')
            .and_then(|g| g.strip_suffix('"'))
            .unwrap_or(f)
    })
}
