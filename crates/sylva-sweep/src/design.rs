//! A sweep design read from a CSV table (`sweep: {design: {file: design.csv}}`,
//! docs/SWEEPS.md): a header of parameter names, then one row per point, one finite number per
//! cell. Every problem is reported at once with the table's file, line and column.

use serde_yaml_ng::Value;
use std::path::Path;
use sylva_exp::Diagnostic;

/// The key path that CSV diagnostics name.
const KEY: &str = "sweep.design.file";

/// One column per name of `names` (in that order), read from the design `text` of `file`.
/// A cell is read as the YAML number it would be if written inline (`3` an integer, `3.0` and
/// `1e3` floats), so a design gives exactly the points of the same values under `values:`.
pub(crate) fn parse(
    text: &str,
    file: &Path,
    names: &[&str],
    max_rows: usize,
) -> Result<Vec<Vec<Value>>, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let err = |diags: &mut Vec<Diagnostic>, line: usize, column: usize, message: String| {
        diags.push(Diagnostic {
            file: file.to_path_buf(),
            line,
            column,
            path: KEY.to_string(),
            message,
        })
    };
    // Lines with their 1-based numbers; blank lines and `#` comments are skipped.
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            (
                i + 1,
                l.trim_start_matches('\u{feff}').trim_end_matches('\r'),
            )
        })
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        err(
            &mut diags,
            1,
            1,
            format!(
                "the design table is empty; its first line names the parameters ({})",
                names.join(",")
            ),
        );
        return Err(diags);
    };
    let header: Vec<(usize, &str)> = fields(header)
        .map(|(c, f)| (c, f.trim().trim_matches('"')))
        .collect();
    // Column index of each parameter.
    let mut column_of = vec![None; names.len()];
    for (k, &(col, h)) in header.iter().enumerate() {
        match names.iter().position(|n| *n == h) {
            Some(p) if column_of[p].is_some() => err(
                &mut diags,
                header_line,
                col,
                format!("column `{h}` appears twice in the header"),
            ),
            Some(p) => column_of[p] = Some(k),
            None => {
                let hint = sylva_exp::suggest::closest(h, names.iter().copied())
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default();
                err(
                    &mut diags,
                    header_line,
                    col,
                    format!(
                        "column `{h}` is not a parameter of `sweep.parameters` (declare it there \
                         with its `path`){hint}"
                    ),
                )
            }
        }
    }
    for (p, c) in column_of.iter().enumerate() {
        if c.is_none() {
            err(
                &mut diags,
                header_line,
                1,
                format!(
                    "no column `{}`: every parameter of a design sweep takes its values from \
                     the column of its name",
                    names[p]
                ),
            );
        }
    }
    let mut columns: Vec<Vec<Value>> = vec![Vec::new(); names.len()];
    let mut rows = 0usize;
    for (line, row) in lines {
        rows += 1;
        if rows > max_rows {
            err(
                &mut diags,
                line,
                1,
                format!("the design has more than {max_rows} points"),
            );
            break;
        }
        let cells: Vec<(usize, &str)> = fields(row).collect();
        if cells.len() != header.len() {
            err(
                &mut diags,
                line,
                1,
                format!(
                    "{} fields on this line, but the header has {}",
                    cells.len(),
                    header.len()
                ),
            );
            continue;
        }
        for (p, c) in column_of.iter().enumerate() {
            let Some(k) = *c else { continue };
            let (col, cell) = (cells[k].0, cells[k].1.trim());
            match number(cell) {
                Some(v) => columns[p].push(v),
                None => err(
                    &mut diags,
                    line,
                    col,
                    format!("column `{}`: `{cell}` is not a finite number", names[p]),
                ),
            }
        }
    }
    if rows == 0 && diags.is_empty() {
        err(
            &mut diags,
            header_line,
            1,
            "the design has a header but no points (one row per point below it)".into(),
        );
    }
    if diags.is_empty() {
        Ok(columns)
    } else {
        Err(diags)
    }
}

/// The comma-separated fields of `line` with their 1-based character columns.
fn fields(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut col = 1;
    line.split(',').map(move |f| {
        let at = col + f.chars().take_while(|c| c.is_whitespace()).count();
        col += f.chars().count() + 1;
        (at, f)
    })
}

/// The YAML number `cell` is, if it is a finite one.
fn number(cell: &str) -> Option<Value> {
    if cell.is_empty() {
        return None;
    }
    match serde_yaml_ng::from_str::<Value>(cell) {
        Ok(v @ Value::Number(_)) if v.as_f64().is_some_and(f64::is_finite) => Some(v),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Vec<Vec<Value>>, Vec<String>> {
        parse(text, Path::new("d.csv"), &["lai", "rho"], 100).map_err(|d| {
            d.iter()
                .map(|d| format!("{}:{}: {}", d.line, d.column, d.message))
                .collect()
        })
    }

    #[test]
    fn reads_columns_by_name_as_yaml_numbers() {
        let cols = read("# a design\nrho, lai\n0.45, 3\n\n0.5,1e1\r\n").unwrap();
        assert_eq!(cols[0], [Value::from(3u64), Value::from(10.0)]);
        assert_eq!(cols[1], [Value::from(0.45), Value::from(0.5)]);
        // The same numbers as the inline YAML list.
        let inline: Vec<Value> = serde_yaml_ng::from_str("[3, 1e1]").unwrap();
        assert_eq!(cols[0], inline);
    }

    #[test]
    fn every_problem_is_named_with_its_line_and_column() {
        let e = read("lai,rhoo,x\n1,2\n1,abc,3\n").unwrap_err();
        let want = [
            "1:5: column `rhoo` is not a parameter",
            "1:10: column `x` is not a parameter",
            "1:1: no column `rho`",
            "2:1: 2 fields on this line, but the header has 3",
        ];
        for w in want {
            assert!(e.iter().any(|l| l.starts_with(w)), "{w}\n{e:#?}");
        }
        assert!(e.iter().any(|l| l.contains("did you mean `rho`")), "{e:#?}");
        let e = read("lai,rho\n1, nan\n2,\n").unwrap_err();
        assert!(
            e[0].starts_with("2:4: column `rho`: `nan` is not a finite number"),
            "{e:#?}"
        );
        assert!(e[1].starts_with("3:3: column `rho`: `` is not"), "{e:#?}");
        let e = read("lai,rho,lai\n1,2,3\n").unwrap_err();
        assert!(
            e[0].starts_with("1:9: column `lai` appears twice"),
            "{e:#?}"
        );
        assert!(read("").unwrap_err()[0].contains("the design table is empty"));
        assert!(read("lai,rho\n").unwrap_err()[0].contains("a header but no points"));
    }
}
