//! ESRI ASCII grids (`.asc`): a `key value` header, then rows of heights from north to south.

use crate::{Error, Result};
use std::path::Path;

/// Reads an ESRI ASCII grid as points at the cell centres (x east, y north, z height).
///
/// Header keys (any case): `ncols`, `nrows`, `xllcorner` or `xllcenter`, `yllcorner` or
/// `yllcenter`, `cellsize` (or `dx` and `dy`), optional `nodata_value`.
///
/// # Errors
/// A missing file or header key, a malformed number, the wrong number of values, or a nodata
/// cell (named by row and column; no fill).
pub fn read_asc(path: &Path) -> Result<Vec<[f64; 3]>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let err = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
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
        header.insert(key.to_ascii_lowercase(), value);
        lines.next();
    }
    let get = |k: &str| header.get(k).copied();
    let need = |k: &str| get(k).ok_or_else(|| err(1, format!("the header has no `{k}`")));
    let ncols = need("ncols")? as usize;
    let nrows = need("nrows")? as usize;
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
    if ncols == 0 || nrows == 0 || !(dx > 0.0 && dy > 0.0) {
        return Err(err(1, "ncols, nrows and cellsize must be positive".into()));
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
    let nodata = get("nodata_value");
    let mut points = Vec::with_capacity(ncols * nrows);
    let mut last_line = 1;
    for (i, l) in lines {
        last_line = i + 1;
        for tok in l.split_whitespace() {
            let k = points.len();
            if k >= ncols * nrows {
                return Err(err(
                    i + 1,
                    format!("more than ncols × nrows = {} values", ncols * nrows),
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
            points.push([x0 + c as f64 * dx, y0 + (nrows - 1 - r) as f64 * dy, z]);
        }
    }
    if points.len() != ncols * nrows {
        return Err(err(
            last_line,
            format!(
                "{} values, expected ncols × nrows = {}",
                points.len(),
                ncols * nrows
            ),
        ));
    }
    Ok(points)
}
