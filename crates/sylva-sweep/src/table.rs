//! The sweep table: one row per point, sensor view and band, in CSV and Parquet.
//!
//! Columns: `point, <every parameter>, sensor, view_zenith, view_azimuth, band, quantity, value,
//! stderr`. `quantity`, `value` and `stderr` are those of `summary.csv` (docs/EXPERIMENTS.md):
//! `brf`, `bt`, `bt_band_centre`, `da`. CSV numbers are written with Rust's shortest round-trip
//! formatting (so a table read back is bit-identical; `summary.csv` rounds to 8 decimals); NaN
//! (a view with no valid pixel) is `NaN`. Parquet stores `point` as INT64, parameters and numbers
//! as DOUBLE and names as UTF-8 strings, Snappy-compressed, in one row group, with the sweep's
//! hash and point count as key-value metadata.

use crate::error::{Error, Result};
use std::path::Path;
use std::sync::Arc;

/// Key-value metadata key of the sweep hash in Parquet files.
pub const META_SWEEP_HASH: &str = "sylva.sweep_hash";
/// Key-value metadata key of the sweep's total number of points.
pub const META_POINTS: &str = "sylva.points";
/// Key-value metadata key of the shard (`I/N`) of a shard's table.
pub const META_SHARD: &str = "sylva.shard";

/// The fixed columns after the parameters: `summary.csv`'s.
const TAIL: [&str; 7] = sylva_exp::SUMMARY_COLUMNS;

/// One row: a point's value of one quantity of one band of one sensor view.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The point's index.
    pub point: u64,
    /// The point's parameter values, in [`Table::parameters`] order.
    pub values: Vec<f64>,
    /// Sensor name.
    pub sensor: String,
    /// View zenith 0–90 (degrees).
    pub view_zenith: f64,
    /// View azimuth (degrees clockwise from north).
    pub view_azimuth: f64,
    /// Band name.
    pub band: String,
    /// `brf`, `bt`, `bt_band_centre` or `da`.
    pub quantity: String,
    /// The value (BRF, or K).
    pub value: f64,
    /// Its standard error.
    pub stderr: f64,
}

/// A tidy sweep table.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Table {
    /// Parameter column names.
    pub parameters: Vec<String>,
    /// Rows, by point, then in `summary.csv` order.
    pub rows: Vec<Row>,
}

/// Display of a number that parses back to the same bits (`NaN`, `inf` for non-finite).
fn number(x: f64) -> String {
    format!("{x}")
}

impl Table {
    /// The header line's column names.
    pub fn columns(&self) -> Vec<String> {
        std::iter::once("point".to_string())
            .chain(self.parameters.iter().cloned())
            .chain(TAIL.iter().map(|s| s.to_string()))
            .collect()
    }

    /// The distinct points of the table, in row order.
    pub fn points(&self) -> Vec<u64> {
        let mut out: Vec<u64> = Vec::new();
        for r in &self.rows {
            if out.last() != Some(&r.point) {
                out.push(r.point);
            }
        }
        out
    }

    /// The table as CSV text (header line, then one line per row).
    pub fn to_csv(&self) -> String {
        let mut s = self.columns().join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.point.to_string());
            for v in &r.values {
                s.push(',');
                s.push_str(&number(*v));
            }
            for f in [
                r.sensor.clone(),
                number(r.view_zenith),
                number(r.view_azimuth),
                r.band.clone(),
                r.quantity.clone(),
                number(r.value),
                number(r.stderr),
            ] {
                s.push(',');
                s.push_str(&f);
            }
            s.push('\n');
        }
        s
    }

    /// Parses CSV text written by [`Table::to_csv`]; `path` names the file in errors.
    ///
    /// # Errors
    /// [`Error::Table`] naming the file and line of a malformed header or row.
    pub fn from_csv(text: &str, path: &Path) -> Result<Table> {
        let bad = |line: usize, message: String| Error::Table {
            path: path.to_path_buf(),
            message: format!("line {line}: {message}"),
        };
        let mut lines = text.lines().enumerate();
        let (_, header) = lines
            .next()
            .ok_or_else(|| bad(1, "empty file: expected the header line".into()))?;
        let cols: Vec<&str> = header.split(',').collect();
        let np = cols.len().checked_sub(1 + TAIL.len()).ok_or_else(|| {
            bad(
                1,
                format!("header `{header}` lacks the sweep table's columns"),
            )
        })?;
        if cols[0] != "point" || cols[1 + np..] != TAIL {
            return Err(bad(
                1,
                format!(
                    "header `{header}` is not `point,<parameters>,{}`",
                    TAIL.join(",")
                ),
            ));
        }
        let parameters: Vec<String> = cols[1..1 + np].iter().map(|s| s.to_string()).collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            if line.is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            if f.len() != cols.len() {
                return Err(bad(
                    i + 1,
                    format!("{} fields, the header has {}", f.len(), cols.len()),
                ));
            }
            let num = |j: usize| -> Result<f64> {
                f[j].parse::<f64>().map_err(|_| {
                    bad(
                        i + 1,
                        format!("column `{}`: `{}` is not a number", cols[j], f[j]),
                    )
                })
            };
            let point = f[0]
                .parse::<u64>()
                .map_err(|_| bad(i + 1, format!("point `{}` is not a whole number", f[0])))?;
            let values = (1..1 + np).map(num).collect::<Result<Vec<_>>>()?;
            let t = 1 + np;
            rows.push(Row {
                point,
                values,
                sensor: f[t].to_string(),
                view_zenith: num(t + 1)?,
                view_azimuth: num(t + 2)?,
                band: f[t + 3].to_string(),
                quantity: f[t + 4].to_string(),
                value: num(t + 5)?,
                stderr: num(t + 6)?,
            });
        }
        Ok(Table { parameters, rows })
    }

    /// The table as a Parquet file in memory, with `metadata` as key-value metadata.
    ///
    /// # Errors
    /// [`Error::Table`] naming `path` when encoding fails.
    pub fn to_parquet(&self, metadata: &[(String, String)], path: &Path) -> Result<Vec<u8>> {
        self.encode_parquet(metadata).map_err(|e| Error::Table {
            path: path.to_path_buf(),
            message: format!("parquet: {e}"),
        })
    }

    fn encode_parquet(
        &self,
        metadata: &[(String, String)],
    ) -> std::result::Result<Vec<u8>, parquet::errors::ParquetError> {
        use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
        use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
        use parquet::file::metadata::KeyValue;
        use parquet::file::properties::WriterProperties;
        use parquet::file::writer::SerializedFileWriter;
        use parquet::schema::types::Type;

        let field = |name: &str, t: Physical| {
            let b = Type::primitive_type_builder(name, t).with_repetition(Repetition::REQUIRED);
            let b = if t == Physical::BYTE_ARRAY {
                b.with_logical_type(Some(LogicalType::String))
            } else {
                b
            };
            b.build().map(Arc::new)
        };
        let mut fields = vec![field("point", Physical::INT64)?];
        for p in &self.parameters {
            fields.push(field(p, Physical::DOUBLE)?);
        }
        let types = [
            Physical::BYTE_ARRAY,
            Physical::DOUBLE,
            Physical::DOUBLE,
            Physical::BYTE_ARRAY,
            Physical::BYTE_ARRAY,
            Physical::DOUBLE,
            Physical::DOUBLE,
        ];
        for (name, t) in TAIL.into_iter().zip(types) {
            fields.push(field(name, t)?);
        }
        let schema = Arc::new(
            Type::group_type_builder("sweep")
                .with_fields(fields)
                .build()?,
        );
        let props = Arc::new(
            WriterProperties::builder()
                .set_compression(Compression::SNAPPY)
                .set_key_value_metadata(Some(
                    metadata
                        .iter()
                        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                        .collect(),
                ))
                .build(),
        );
        let mut buf: Vec<u8> = Vec::new();
        let mut w = SerializedFileWriter::new(&mut buf, schema, props)?;
        let mut rg = w.next_row_group()?;
        let np = self.parameters.len();
        let doubles = |f: &dyn Fn(&Row) -> f64| self.rows.iter().map(f).collect::<Vec<f64>>();
        let strings = |f: &dyn Fn(&Row) -> &str| {
            self.rows
                .iter()
                .map(|r| ByteArray::from(f(r)))
                .collect::<Vec<ByteArray>>()
        };
        let mut col = 0usize;
        while let Some(mut c) = rg.next_column()? {
            let tail = col.checked_sub(1 + np);
            if col == 0 {
                let v: Vec<i64> = self.rows.iter().map(|r| r.point as i64).collect();
                c.typed::<Int64Type>().write_batch(&v, None, None)?;
            } else if col <= np {
                let v = doubles(&|r| r.values[col - 1]);
                c.typed::<DoubleType>().write_batch(&v, None, None)?;
            } else {
                match tail {
                    Some(0) => {
                        let v = strings(&|r| &r.sensor);
                        c.typed::<ByteArrayType>().write_batch(&v, None, None)?;
                    }
                    Some(1) => {
                        let v = doubles(&|r| r.view_zenith);
                        c.typed::<DoubleType>().write_batch(&v, None, None)?;
                    }
                    Some(2) => {
                        let v = doubles(&|r| r.view_azimuth);
                        c.typed::<DoubleType>().write_batch(&v, None, None)?;
                    }
                    Some(3) => {
                        let v = strings(&|r| &r.band);
                        c.typed::<ByteArrayType>().write_batch(&v, None, None)?;
                    }
                    Some(4) => {
                        let v = strings(&|r| &r.quantity);
                        c.typed::<ByteArrayType>().write_batch(&v, None, None)?;
                    }
                    Some(5) => {
                        let v = doubles(&|r| r.value);
                        c.typed::<DoubleType>().write_batch(&v, None, None)?;
                    }
                    _ => {
                        let v = doubles(&|r| r.stderr);
                        c.typed::<DoubleType>().write_batch(&v, None, None)?;
                    }
                }
            }
            c.close()?;
            col += 1;
        }
        rg.close()?;
        w.close()?;
        Ok(buf)
    }
}

/// Reads a Parquet sweep table written by [`Table::to_parquet`]: the table and its key-value
/// metadata.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened; [`Error::Table`] when it is not a sweep table.
pub fn read_parquet(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |message: String| Error::Table {
        path: path.to_path_buf(),
        message,
    };
    let pq = |e: parquet::errors::ParquetError| bad(format!("parquet: {e}"));
    let reader = SerializedFileReader::new(file).map_err(pq)?;
    let meta = reader.metadata().file_metadata();
    let kv: Vec<(String, String)> = meta
        .key_value_metadata()
        .map(|v| {
            v.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let names: Vec<String> = meta
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let np = names
        .len()
        .checked_sub(1 + TAIL.len())
        .ok_or_else(|| bad(format!("columns {names:?} are not a sweep table's")))?;
    if names[0] != "point" || names[1 + np..] != TAIL {
        return Err(bad(format!("columns {names:?} are not a sweep table's")));
    }
    let parameters = names[1..1 + np].to_vec();
    let mut rows = Vec::new();
    for row in reader.get_row_iter(None).map_err(pq)? {
        let row = row.map_err(pq)?;
        let t = 1 + np;
        rows.push(Row {
            point: row.get_long(0).map_err(pq)? as u64,
            values: (1..t)
                .map(|j| row.get_double(j))
                .collect::<std::result::Result<Vec<_>, _>>()
                .map_err(pq)?,
            sensor: row.get_string(t).map_err(pq)?.clone(),
            view_zenith: row.get_double(t + 1).map_err(pq)?,
            view_azimuth: row.get_double(t + 2).map_err(pq)?,
            band: row.get_string(t + 3).map_err(pq)?.clone(),
            quantity: row.get_string(t + 4).map_err(pq)?.clone(),
            value: row.get_double(t + 5).map_err(pq)?,
            stderr: row.get_double(t + 6).map_err(pq)?,
        });
    }
    Ok((Table { parameters, rows }, kv))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        let row = |point, lai: f64, q: &str, value: f64| Row {
            point,
            values: vec![0.1 + 0.2, lai],
            sensor: "nadir".into(),
            view_zenith: 0.0,
            view_azimuth: 302.8,
            band: "nir".into(),
            quantity: q.into(),
            value,
            stderr: 1.0e-7 / 3.0,
        };
        Table {
            parameters: vec!["leaf_r".into(), "lai".into()],
            rows: vec![
                row(0, 1.0, "brf", 0.123456789012345),
                row(0, 1.0, "bt", 301.25),
                row(1, 2.0, "brf", f64::NAN),
            ],
        }
    }

    fn same(a: &Table, b: &Table) -> bool {
        // NaN == NaN for the comparison.
        format!("{a:?}") == format!("{b:?}")
    }

    #[test]
    fn csv_round_trips_bit_for_bit() {
        let t = table();
        let csv = t.to_csv();
        assert!(csv.starts_with(
            "point,leaf_r,lai,sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n"
        ));
        assert!(csv.contains("0,0.30000000000000004,1,nadir,0,302.8,nir,brf,0.123456789012345,"));
        assert!(csv.contains(",NaN,"));
        let back = Table::from_csv(&csv, Path::new("t.csv")).expect("parses");
        assert!(same(&back, &t));
        assert_eq!(back.points(), [0, 1]);
    }

    #[test]
    fn malformed_csv_names_the_file_and_line() {
        let p = Path::new("shard-0-of-2.csv");
        let e = Table::from_csv("point,a,b\n", p).expect_err("bad header");
        assert!(
            e.to_string().starts_with("shard-0-of-2.csv: line 1:"),
            "{e}"
        );
        let mut csv = table().to_csv();
        csv.push_str("2,0.3,x,nadir,0,0,nir,brf,1,0\n");
        let e = Table::from_csv(&csv, p).expect_err("bad number");
        assert!(e.to_string().contains("line 5: column `lai`: `x`"), "{e}");
        let e = Table::from_csv(&(table().to_csv() + "3,1\n"), p).expect_err("short row");
        assert!(e.to_string().contains("line 5: 2 fields"), "{e}");
    }

    #[test]
    fn parquet_round_trips_with_its_metadata() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join("t.parquet");
        let t = table();
        let meta = vec![(META_SWEEP_HASH.to_string(), "abc".to_string())];
        let bytes = t.to_parquet(&meta, &p).expect("encodes");
        assert_eq!(&bytes[..4], b"PAR1");
        // Deterministic bytes.
        assert_eq!(bytes, t.to_parquet(&meta, &p).expect("encodes"));
        std::fs::write(&p, &bytes).expect("write");
        let (back, kv) = read_parquet(&p).expect("reads");
        assert!(same(&back, &t));
        assert_eq!(kv, meta);
        let empty = Table {
            parameters: vec!["x".into()],
            rows: vec![],
        };
        std::fs::write(&p, empty.to_parquet(&[], &p).expect("encodes")).expect("write");
        assert_eq!(read_parquet(&p).expect("reads").0, empty);
    }
}
