//! The tables of a run's sensors ([`SensorTable`]: `SENSOR.brf.csv`, `SENSOR.gap.csv`) as
//! named, typed columns ([`SensorTable::columns`]): the one place their columns are listed,
//! which the CSV writer ([`SensorTable::csv`]) and the Python package's DataFrames both read.

use crate::results::SensorTable;
use crate::summary::{csv_number, SummaryRow};
use sylva_render::rounds::GapRing;

/// The cells of one column, top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub enum Cells {
    /// Text: labels, band names, quantities.
    Text(Vec<String>),
    /// Numbers, written as [`csv_number`] writes them (`NaN` when not finite).
    Number(Vec<f64>),
    /// Numbers where given, an empty cell elsewhere.
    OptionalNumber(Vec<Option<f64>>),
    /// Whole numbers: indices and counts.
    Count(Vec<u64>),
}

impl Cells {
    /// How many cells.
    pub fn len(&self) -> usize {
        match self {
            Cells::Text(v) => v.len(),
            Cells::Number(v) => v.len(),
            Cells::OptionalNumber(v) => v.len(),
            Cells::Count(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell `i` as the CSV file writes it.
    pub fn csv_cell(&self, i: usize) -> String {
        match self {
            Cells::Text(v) => v[i].clone(),
            Cells::Number(v) => csv_number(v[i]),
            Cells::OptionalNumber(v) => v[i].map(csv_number).unwrap_or_default(),
            Cells::Count(v) => v[i].to_string(),
        }
    }
}

/// One named column of a table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its name: the CSV file's header cell.
    pub name: &'static str,
    /// Its cells.
    pub cells: Cells,
}

fn column(name: &'static str, cells: Cells) -> Column {
    Column { name, cells }
}

impl SensorTable {
    /// The table's columns, in the CSV file's order. A `brf` sensor's: `label`, `zenith`,
    /// `azimuth`, `signed_zenith` (empty outside a principal plane), `band`, `quantity`,
    /// `value`, `stderr`, one row per direction and band. A fisheye's: `ring`,
    /// `zenith_lo_deg`, `zenith_hi_deg`, `pixels`, `gap_fraction`, `stderr`, one row per
    /// zenith ring.
    pub fn columns(&self) -> Vec<Column> {
        match self {
            SensorTable::Brf(rows) => {
                let text = |f: fn(&SummaryRow) -> String| Cells::Text(rows.iter().map(f).collect());
                let number =
                    |f: fn(&SummaryRow) -> f64| Cells::Number(rows.iter().map(f).collect());
                vec![
                    column("label", text(|r| r.label.clone())),
                    column("zenith", number(|r| r.view_zenith)),
                    column("azimuth", number(|r| r.view_azimuth)),
                    column(
                        "signed_zenith",
                        Cells::OptionalNumber(rows.iter().map(|r| r.signed_zenith).collect()),
                    ),
                    column("band", text(|r| r.band.clone())),
                    column("quantity", text(|r| r.quantity.as_str().to_string())),
                    column("value", number(|r| r.value)),
                    column("stderr", number(|r| r.stderr)),
                ]
            }
            SensorTable::Gap(rings) => {
                let number = |f: fn(&GapRing) -> f64| Cells::Number(rings.iter().map(f).collect());
                vec![
                    column("ring", Cells::Count((0..rings.len() as u64).collect())),
                    column("zenith_lo_deg", number(|r| r.zenith_lo_deg)),
                    column("zenith_hi_deg", number(|r| r.zenith_hi_deg)),
                    column(
                        "pixels",
                        Cells::Count(rings.iter().map(|r| r.pixels).collect()),
                    ),
                    column("gap_fraction", number(|r| r.gap_fraction)),
                    column("stderr", number(|r| r.stderr)),
                ]
            }
        }
    }

    /// The table file's text: the header of [`SensorTable::columns`]' names, then one line
    /// per row.
    pub fn csv(&self) -> String {
        let columns = self.columns();
        let names: Vec<&str> = columns.iter().map(|c| c.name).collect();
        let mut csv = names.join(",");
        csv.push('\n');
        let rows = columns.first().map_or(0, |c| c.cells.len());
        for i in 0..rows {
            let cells: Vec<String> = columns.iter().map(|c| c.cells.csv_cell(i)).collect();
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
        csv
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::Quantity;

    fn row(label: &str, signed: Option<f64>, band: &str, value: f64) -> SummaryRow {
        SummaryRow {
            sensor: "dirs".into(),
            label: label.into(),
            signed_zenith: signed,
            view_zenith: 30.0,
            view_azimuth: 302.8,
            band: band.into(),
            quantity: Quantity::Brf,
            value,
            stderr: f64::NAN,
        }
    }

    #[test]
    fn brf_csv_is_the_columns_written_out() {
        let t = SensorTable::Brf(vec![
            row("vz-30", Some(-30.0), "red", 0.123456789),
            row("vz30_va302.8", None, "nir", 0.5),
        ]);
        assert_eq!(
            t.csv(),
            "label,zenith,azimuth,signed_zenith,band,quantity,value,stderr\n\
             vz-30,30,302.8,-30,red,brf,0.12345679,NaN\n\
             vz30_va302.8,30,302.8,,nir,brf,0.5,NaN\n"
        );
        let columns = t.columns();
        assert!(columns.iter().all(|c| c.cells.len() == 2));
    }

    #[test]
    fn gap_csv_numbers_its_rings() {
        let ring = |lo: f64, pixels: u64| GapRing {
            zenith_lo_deg: lo,
            zenith_hi_deg: lo + 30.0,
            pixels,
            gap_fraction: 0.25,
            stderr: 0.01,
        };
        let t = SensorTable::Gap(vec![ring(0.0, 12), ring(30.0, 0)]);
        assert_eq!(
            t.csv(),
            "ring,zenith_lo_deg,zenith_hi_deg,pixels,gap_fraction,stderr\n\
             0,0,30,12,0.25,0.01\n\
             1,30,60,0,0.25,0.01\n"
        );
    }
}
