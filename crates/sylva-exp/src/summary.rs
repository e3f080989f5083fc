//! The summary of a render (`summary.csv`): one row per sensor, view and band, BRF or
//! brightness temperature of the image-mean radiance with its standard error, plus the
//! band-centre temperature and the directional anisotropy where asked for. The one place of
//! these rules: [`crate::RunResult`], `summary.csv` and `sylva sweep`'s tables all take their
//! rows from [`summary_rows`], and every reader of `summary.csv` its [`SUMMARY_COLUMNS`].

use crate::error::{Error, Result};
use crate::experiment::Experiment;
use sylva_optics::thermal::{planck_dt, PlanckTable};
use sylva_render::{Band, Render, SensorKind};

/// The columns of `summary.csv`, in order.
pub const SUMMARY_COLUMNS: [&str; 7] = [
    "sensor",
    "view_zenith",
    "view_azimuth",
    "band",
    "quantity",
    "value",
    "stderr",
];

/// The quantity of a `summary.csv` row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Bidirectional reflectance factor of a reflective band: π · image-mean radiance.
    Brf,
    /// Brightness temperature of a thermal band (K): the inverse band-mean Planck function of
    /// the image-mean radiance.
    Bt,
    /// The band-centre brightness temperature (K), with `thermal: {band_centre: true}`.
    BtBandCentre,
    /// Directional anisotropy of a thermal band in a principal-plane sweep (K): the view's BT
    /// minus the mean BT over the sweep's views.
    Da,
}

impl Quantity {
    /// The name written in `summary.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Brf => "brf",
            Quantity::Bt => "bt",
            Quantity::BtBandCentre => "bt_band_centre",
            Quantity::Da => "da",
        }
    }

    /// The unit of its values: `1` for BRF, `K` for the temperatures.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Brf => crate::results::UNIT_ONE,
            Quantity::Bt | Quantity::BtBandCentre | Quantity::Da => crate::results::UNIT_BT,
        }
    }
}

/// One row of `summary.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// Sensor name.
    pub sensor: String,
    /// View label (`vz+30`; empty for single-view sensors).
    pub label: String,
    /// Signed principal-plane zenith, for sweeps.
    pub signed_zenith: Option<f64>,
    /// View zenith 0–90 (degrees).
    pub view_zenith: f64,
    /// View azimuth (degrees clockwise from north).
    pub view_azimuth: f64,
    /// Band name.
    pub band: String,
    /// What `value` is.
    pub quantity: Quantity,
    /// The value (BRF, or K).
    pub value: f64,
    /// Its standard error.
    pub stderr: f64,
}

impl SummaryRow {
    /// The row of band `band` of `view` of sensor `sensor`.
    pub fn new(
        sensor: &str,
        view: &sylva_render::View,
        band: &str,
        (quantity, value, stderr): (Quantity, f64, f64),
    ) -> SummaryRow {
        SummaryRow {
            sensor: sensor.to_string(),
            label: view.label.clone(),
            signed_zenith: view.signed_zenith_deg,
            view_zenith: view.zenith_deg,
            view_azimuth: view.azimuth_deg,
            band: band.to_string(),
            quantity,
            value,
            stderr,
        }
    }
}

/// A number for the CSV files: up to 8 decimals, trailing zeros removed, `NaN` when not finite.
pub fn csv_number(x: f64) -> String {
    if !x.is_finite() {
        return "NaN".into();
    }
    let mut s = format!("{x:.8}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// `summary.csv`'s text: the [`SUMMARY_COLUMNS`] header, then one line per row.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut csv = SUMMARY_COLUMNS.join(",");
    csv.push('\n');
    for r in rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.sensor,
            csv_number(r.view_zenith),
            csv_number(r.view_azimuth),
            r.band,
            r.quantity.as_str(),
            csv_number(r.value),
            csv_number(r.stderr)
        ));
    }
    csv
}

/// The standard error of the brightness temperature of radiance `m` with standard error `e`
/// (the delta method through the inverse Planck function), NaN where `m` ≤ 0 (no
/// temperature) — for an image mean and for each pixel alike.
pub fn bt_stderr(table: &PlanckTable, m: f64, e: f64) -> f64 {
    bt_with_stderr(table, m, e).1
}

/// The brightness temperature of radiance `m` (NaN where `m` ≤ 0) and its standard error
/// ([`bt_stderr`]), inverting the Planck function once.
pub fn bt_with_stderr(table: &PlanckTable, m: f64, e: f64) -> (f64, f64) {
    if m > 0.0 {
        table.temperature_with_stderr(m, e)
    } else {
        (table.temperature(m), f64::NAN)
    }
}

/// A band's summary value from an image-mean radiance `m` and its standard error `e`: BRF
/// (π · m) without a Planck table, else the brightness temperature of `m` with its delta-method
/// error ([`bt_stderr`]).
pub fn band_mean_value(table: Option<&PlanckTable>, m: f64, e: f64) -> (Quantity, f64, f64) {
    let pi = std::f64::consts::PI;
    match table {
        None => (Quantity::Brf, pi * m, pi * e),
        Some(t) => {
            let (bt, se) = bt_with_stderr(t, m, e);
            (Quantity::Bt, bt, se)
        }
    }
}

/// The band-centre brightness temperature of image-mean radiance `m` (standard error `e`) and
/// its error, `e / (∂B/∂T)` at the band centre ([`PlanckTable::centre_um`]).
pub fn band_centre_value(table: &PlanckTable, m: f64, e: f64) -> (Quantity, f64, f64) {
    let tc = table.centre_temperature(m);
    (
        Quantity::BtBandCentre,
        tc,
        e / planck_dt(table.centre_um(), tc),
    )
}

/// The directional-anisotropy rows (`da`: BT minus the mean BT over the views) of band `band`
/// from a sensor's summary rows, one per `bt` row, in order. Var(BT_i − mean) = σ_i² (1 − 2/n)
/// + Σ σ_j² / n² for independent views; a NaN error (one sample per pixel) stays NaN.
pub fn anisotropy_rows(rows: &[SummaryRow], band: &str) -> Vec<SummaryRow> {
    let bt_rows: Vec<&SummaryRow> = rows
        .iter()
        .filter(|r| r.quantity == Quantity::Bt && r.band == band)
        .collect();
    let n = bt_rows.len() as f64;
    let mean = bt_rows.iter().map(|r| r.value).sum::<f64>() / n;
    let sum_var: f64 = bt_rows.iter().map(|r| r.stderr * r.stderr).sum();
    bt_rows
        .into_iter()
        .map(|r| {
            let var = r.stderr * r.stderr * (1.0 - 2.0 / n) + sum_var / (n * n);
            SummaryRow {
                quantity: Quantity::Da,
                value: r.value - mean,
                // Rounding can take the variance just below 0; NaN < 0 is false, so NaN stays.
                stderr: if var < 0.0 { 0.0 } else { var.sqrt() },
                ..r.clone()
            }
        })
        .collect()
}

/// The Planck table of each band: `Some` for a thermal band (weighted by its response,
/// [`Band::planck_table`]), `None` for a reflective one.
pub fn band_tables(bands: &[Band]) -> Vec<Option<PlanckTable>> {
    bands.iter().map(Band::planck_table).collect()
}

/// Checks that `render` is the experiment's: view for view (sensor and label), band for band,
/// every image its view's size, a gap image on fisheye views only, brf directions 1 × 1.
///
/// # Errors
/// [`Error::Output`] (at the experiment file) saying what does not match.
pub fn check_render_matches(exp: &Experiment, render: &Render) -> Result<()> {
    let mismatch = |message: String| Error::Output {
        path: exp.file.clone(),
        message,
    };
    let expected: Vec<(&str, &str)> = exp
        .sensors
        .iter()
        .flat_map(|s| {
            s.views
                .iter()
                .map(move |v| (s.name.as_str(), v.label.as_str()))
        })
        .collect();
    if render.views.len() != expected.len() {
        return Err(mismatch(format!(
            "the render has {} views but the experiment {}",
            render.views.len(),
            expected.len()
        )));
    }
    for (v, (s, l)) in render.views.iter().zip(&expected) {
        if v.sensor != *s || v.view.label != *l {
            return Err(mismatch(format!(
                "render view `{}` {} does not match the experiment's `{s}` {l}",
                v.sensor, v.view.label
            )));
        }
        if v.bands.len() != exp.bands.len() {
            return Err(mismatch(format!(
                "view `{}` has {} bands, the experiment {}",
                v.sensor,
                v.bands.len(),
                exp.bands.len()
            )));
        }
        let n = v.width as usize * v.height as usize;
        if v.bands
            .iter()
            .any(|b| b.mean.len() != n || b.stderr.len() != n)
        {
            return Err(mismatch(format!(
                "view `{}` {}: band images are not {} × {} pixels",
                v.sensor, v.view.label, v.width, v.height
            )));
        }
    }
    let mut vi = 0usize;
    for sensor in &exp.sensors {
        for v in &render.views[vi..vi + sensor.views.len()] {
            let n = v.width as usize * v.height as usize;
            let fisheye = matches!(sensor.kind, SensorKind::Fisheye { .. });
            let gap_ok = match &v.gap {
                Some(g) => fisheye && g.mean.len() == n && g.stderr.len() == n,
                None => !fisheye,
            };
            if !gap_ok {
                return Err(mismatch(format!(
                    "view `{}`: a fisheye view needs a {} × {} gap image, other views none",
                    v.sensor, v.width, v.height
                )));
            }
            if matches!(sensor.kind, SensorKind::Brf { .. }) && n != 1 {
                return Err(mismatch(format!(
                    "view `{}` {}: a brf direction is 1 × 1, not {} × {}",
                    v.sensor, v.view.label, v.width, v.height
                )));
            }
        }
        vi += sensor.views.len();
    }
    Ok(())
}

/// The rows of `summary.csv` for `render` of `exp`, in sensor, view and band order: per band
/// the BRF or brightness temperature ([`band_mean_value`]) and, for a thermal band with
/// `band_centre`, the band-centre temperature; after a sensor's views, the directional
/// anisotropy of each thermal band over a principal-plane sweep. A `brf` sensor's rows are
/// its directions' values only (they are its `SENSOR.brf.csv`). `tables` are
/// [`band_tables`]`(&exp.bands)`.
///
/// # Errors
/// As [`check_render_matches`].
pub fn summary_rows(
    exp: &Experiment,
    render: &Render,
    tables: &[Option<PlanckTable>],
) -> Result<Vec<SummaryRow>> {
    check_render_matches(exp, render)?;
    let mut summary = Vec::new();
    let mut vi = 0usize;
    for sensor in &exp.sensors {
        let views = &render.views[vi..vi + sensor.views.len()];
        vi += sensor.views.len();
        let brf = matches!(sensor.kind, SensorKind::Brf { .. });
        let first_row = summary.len();
        for v in views {
            for (b, img) in v.bands.iter().enumerate() {
                let (m, e) = img.image_mean();
                let band = exp.bands[b].name.as_str();
                let row = |value| SummaryRow::new(&sensor.name, &v.view, band, value);
                summary.push(row(band_mean_value(tables[b].as_ref(), m, e)));
                if let (Some(t), true, false) = (&tables[b], exp.band_centre[b], brf) {
                    summary.push(row(band_centre_value(t, m, e)));
                }
            }
        }
        // Directional anisotropy of thermal bands over a principal-plane sweep.
        let sweep = views.len() > 1 && views.iter().all(|v| v.view.signed_zenith_deg.is_some());
        if sweep && !brf {
            for (b, t) in tables.iter().enumerate() {
                if t.is_some() {
                    let da = anisotropy_rows(&summary[first_row..], &exp.bands[b].name);
                    summary.extend(da);
                }
            }
        }
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_are_short_and_exact_enough() {
        assert_eq!(csv_number(30.0), "30");
        assert_eq!(csv_number(302.79999999999995), "302.8");
        assert_eq!(csv_number(0.123456789), "0.12345679");
        assert_eq!(csv_number(-0.0), "0");
        assert_eq!(csv_number(f64::NAN), "NaN");
    }

    #[test]
    fn the_csv_header_is_the_column_list() {
        assert_eq!(
            summary_csv(&[]),
            "sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n"
        );
    }
}
