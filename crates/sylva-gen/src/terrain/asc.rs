//! ESRI ASCII grids (`.asc`): a `key value` header, then rows of heights from north to south.

use crate::{Error, Result};
use std::path::Path;
use sylva_scene::range;

/// Reads an ESRI ASCII grid as points at the cell centres (x east, y north, z height).
///
/// Header keys (any case): `ncols`, `nrows`, `xllcorner` or `xllcenter`, `yllcorner` or
/// `yllcenter`, `cellsize` (or `dx` and `dy`), optional `nodata_value`.
///
/// # Errors
/// A missing file or header key, a malformed number, the wrong number of values, or a nodata
/// cell (named by row and column; no fill). As [`read_asc_limited`] with
/// [`super::MAX_DEM_CELLS`].
pub fn read_asc(path: &Path) -> Result<Vec<[f64; 3]>> {
    read_asc_limited(path, super::MAX_DEM_CELLS)
}

/// A whole number `v` of a header field: finite, at least 1, integral and at most `max`.
fn count_field(key: &str, v: f64, max: u64) -> std::result::Result<u64, String> {
    if !(v.is_finite() && v >= 1.0 && v.fract() == 0.0) {
        return Err(format!(
            "{key} must be a whole number of at least 1, not {}",
            short(v)
        ));
    }
    if v > max as f64 {
        return Err(format!(
            "{key} {} exceeds the DEM cell limit of {max} (raise it with \
             `limits: {{max_dem_cells: N}}` in the experiment)",
            short(v)
        ));
    }
    Ok(v as u64)
}

/// `v` as written by a person: plain up to 1e15, else in exponent form.
fn short(v: f64) -> String {
    if v.abs() < 1e15 {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Reads an ESRI ASCII grid as [`read_asc`] does, refusing a header of more than `max_cells`
/// cells before any memory is taken for them.
///
/// Header values must be finite; `ncols` and `nrows` whole numbers ≥ 1 whose product (checked
/// for overflow) is at most `max_cells` and equals the number of values in the file.
///
/// # Errors
/// As [`read_asc`], and a header of more than `max_cells` cells (the message says how to
/// raise the limit).
pub fn read_asc_limited(path: &Path, max_cells: u64) -> Result<Vec<[f64; 3]>> {
    let text = sylva_scene::input::read_text_capped(path, sylva_scene::input::MAX_DEM_TEXT_BYTES)
        .map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let err = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    // key → (value, 1-based line)
    let mut header = std::collections::BTreeMap::new();
    let mut lines = text.lines().enumerate().peekable();
    while let Some((i, l)) = lines.peek() {
        let mut it = l.split_whitespace();
        let Some(key) = it.next() else {
            lines.next();
            continue;
        };
        if key.parse::<f64>().is_ok() || key.eq_ignore_ascii_case("nan") {
            break;
        }
        let value = it
            .next()
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| err(i + 1, format!("header `{key}` needs a number")))?;
        let key = key.to_ascii_lowercase();
        if !value.is_finite() && key != "nodata_value" {
            return Err(err(
                i + 1,
                format!("header `{key}` must be a finite number, not {value}"),
            ));
        }
        if let Some((_, first)) = header.insert(key.clone(), (value, i + 1)) {
            return Err(err(
                i + 1,
                format!("header `{key}` appears twice (first on line {first})"),
            ));
        }
        lines.next();
    }
    let get = |k: &str| header.get(k).map(|&(v, _)| v);
    let line_of = |k: &str| header.get(k).map_or(1, |&(_, l)| l);
    let need = |k: &str| get(k).ok_or_else(|| err(1, format!("the header has no `{k}`")));
    let ncols =
        count_field("ncols", need("ncols")?, max_cells).map_err(|m| err(line_of("ncols"), m))?;
    let nrows =
        count_field("nrows", need("nrows")?, max_cells).map_err(|m| err(line_of("nrows"), m))?;
    let cells_line = line_of("ncols").max(line_of("nrows"));
    let cells = ncols.checked_mul(nrows).ok_or_else(|| {
        err(
            cells_line,
            format!("ncols × nrows = {ncols} × {nrows} overflows"),
        )
    })?;
    let (dx, dy) = match (get("cellsize"), get("dx"), get("dy")) {
        (Some(c), _, _) => (c, c),
        (None, Some(dx), Some(dy)) => (dx, dy),
        _ => {
            return Err(err(
                1,
                "the header has no `cellsize` (or `dx` and `dy`)".into(),
            ))
        }
    };
    if !(dx > 0.0 && dy > 0.0) {
        let key = if get("cellsize").is_some() {
            "cellsize"
        } else {
            "dx"
        };
        return Err(err(
            line_of(key),
            format!("cellsize (or dx and dy) must be positive, not {dx} × {dy}"),
        ));
    }
    let x0 = match (get("xllcenter"), get("xllcorner")) {
        (Some(c), _) => c,
        (None, Some(c)) => c + dx / 2.0,
        _ => {
            return Err(err(
                1,
                "the header has no `xllcorner` or `xllcenter`".into(),
            ))
        }
    };
    let y0 = match (get("yllcenter"), get("yllcorner")) {
        (Some(c), _) => c,
        (None, Some(c)) => c + dy / 2.0,
        _ => {
            return Err(err(
                1,
                "the header has no `yllcorner` or `yllcenter`".into(),
            ))
        }
    };
    // The representable world: the cells, and the grid's corners, within their ranges.
    let at = |a: &str, b: &str| {
        if header.contains_key(a) {
            line_of(a)
        } else {
            line_of(b)
        }
    };
    let cell_line = at("cellsize", "dx");
    for (what, v, r, line) in [
        (
            "header `cellsize` (or `dx`)",
            dx,
            range::DEM_CELL,
            cell_line,
        ),
        (
            "header `cellsize` (or `dy`)",
            dy,
            range::DEM_CELL,
            at("cellsize", "dy"),
        ),
        (
            "header `xllcorner`",
            x0,
            range::WORLD_XY,
            at("xllcorner", "xllcenter"),
        ),
        (
            "header `yllcorner`",
            y0,
            range::WORLD_XY,
            at("yllcorner", "yllcenter"),
        ),
        (
            "the grid's east edge",
            x0 + ncols as f64 * dx,
            range::WORLD_XY,
            cell_line,
        ),
        (
            "the grid's north edge",
            y0 + nrows as f64 * dy,
            range::WORLD_XY,
            cell_line,
        ),
    ] {
        r.check(v).map_err(|m| err(line, format!("{what}: {m}")))?;
    }
    let nodata = get("nodata_value");
    // Count the values before taking memory for them: a header that promises more than the
    // file holds is an error, not an allocation.
    let mut count = 0u64;
    let mut last = 1;
    for (i, l) in lines.clone() {
        let n = l.split_whitespace().count() as u64;
        if n > 0 {
            last = i + 1;
        }
        count += n;
    }
    if count < cells {
        return Err(err(
            last,
            format!("{count} values, expected ncols × nrows = {cells}"),
        ));
    }
    if cells > max_cells {
        return Err(err(
            cells_line,
            format!(
                "ncols × nrows = {cells} cells exceeds the DEM cell limit of {max_cells} \
                 (raise it with `limits: {{max_dem_cells: N}}` in the experiment)"
            ),
        ));
    }
    let (ncols, nrows) = (ncols as usize, nrows as usize);
    let cells = cells as usize;
    let mut points = Vec::with_capacity(cells);
    let mut last_line = 1;
    for (i, l) in lines {
        last_line = i + 1;
        for tok in l.split_whitespace() {
            let k = points.len();
            if k >= cells {
                return Err(err(
                    i + 1,
                    format!("more than ncols × nrows = {} values", cells),
                ));
            }
            let (r, c) = (k / ncols, k % ncols);
            let z: f64 = tok
                .parse()
                .map_err(|_| err(i + 1, format!("`{tok}` is not a number")))?;
            if nodata == Some(z) || z.is_nan() {
                return Err(err(
                    i + 1,
                    format!(
                        "nodata at row {} column {} (x {}, y {}): the DEM has a hole; fill it \
                         before use (Sylva does not invent ground)",
                        r + 1,
                        c + 1,
                        x0 + c as f64 * dx,
                        y0 + (nrows - 1 - r) as f64 * dy
                    ),
                ));
            }
            range::WORLD_Z.check(z).map_err(|m| {
                err(
                    i + 1,
                    format!("height at row {} column {}: {m}", r + 1, c + 1),
                )
            })?;
            points.push([x0 + c as f64 * dx, y0 + (nrows - 1 - r) as f64 * dy, z]);
        }
    }
    if points.len() != cells {
        return Err(err(
            last_line,
            format!(
                "{} values, expected ncols × nrows = {}",
                points.len(),
                cells
            ),
        ));
    }
    Ok(points)
}
