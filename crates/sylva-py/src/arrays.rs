//! What Python reads of a run's [`RunResult`], laid out for numpy and xarray: per image
//! sensor every EXR channel as a (view, band, y, x) or (view, y, x) array ([`sensor_images`]),
//! per `brf` sensor its values by direction and band ([`brf_directions`]), and the sensors'
//! tables as their CSV files' columns ([`SensorTable::columns`], the one list).

use sylva_exp::georef::{CameraPose, MapGrid};
use sylva_exp::results::SensorResult;
use sylva_exp::tables::Column;
use sylva_exp::{ChannelKind, RunResult, SensorTable};
use sylva_render::{SensorKind, View};

/// One channel kind of a sensor over all its views (and bands).
pub struct Variable {
    /// Its name ([`ChannelKind::as_str`]): `value`, `stderr`, `radiance`, `gap`, ...
    pub name: &'static str,
    /// Whether it has a band dimension: (view, band, y, x); else (view, y, x).
    pub per_band: bool,
    /// Its unit: per band where it has a band dimension (empty for a band without the
    /// channel), else one.
    pub units: Vec<&'static str>,
    /// The pixels, view-major, then band, row and column; NaN where a band lacks the channel.
    pub data: Vec<f32>,
}

/// One image sensor's channels (an orthographic view, camera or fisheye).
pub struct SensorImages {
    /// Sensor name.
    pub name: String,
    /// `orthographic`, `perspective` or `fisheye`.
    pub kind: &'static str,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The views, in order.
    pub views: Vec<View>,
    /// Band names.
    pub bands: Vec<String>,
    /// Per band: what `value` is, `brf` (reflective) or `bt` (thermal).
    pub quantities: Vec<&'static str>,
    /// Per band: its wavelength range (µm), if known.
    pub ranges_um: Vec<Option<[f64; 2]>>,
    /// Every channel kind the sensor's EXR files hold, in their order ([`ChannelKind::ALL`]).
    pub variables: Vec<Variable>,
    /// Orthographic sensors: the map (world coordinates).
    pub map: Option<MapGrid>,
    /// Cameras: the pose (world coordinates).
    pub pose: Option<CameraPose>,
}

/// One `brf` sensor's values: per direction and band, as its `SENSOR.brf.csv` and summary
/// rows give them (f64, unrounded).
pub struct BrfDirections {
    /// Sensor name.
    pub name: String,
    /// The directions, in order.
    pub views: Vec<View>,
    /// Band names.
    pub bands: Vec<String>,
    /// Per band: `brf` or `bt`.
    pub quantities: Vec<&'static str>,
    /// Per band: the unit of its values (`1` or `K`).
    pub units: Vec<&'static str>,
    /// Values, direction-major.
    pub value: Vec<f64>,
    /// Standard errors, laid out as `value`.
    pub stderr: Vec<f64>,
}

/// The images of image sensor `s`: each channel kind that any of its views has.
fn images_of(s: &SensorResult) -> SensorImages {
    let first = s.views.first();
    let (width, height) = first.map_or((0, 0), |v| (v.width, v.height));
    let pixels = width as usize * height as usize;
    let bands = first.map_or(&[][..], |v| &v.bands[..]);
    let mut variables = Vec::new();
    for kind in ChannelKind::ALL {
        let mut data = Vec::new();
        let mut units = Vec::new();
        let mut found = false;
        if kind.per_band() {
            units = vec![""; bands.len()];
            for v in &s.views {
                for (b, band) in v.bands.iter().enumerate() {
                    match band.channels.iter().find(|c| c.kind == kind) {
                        Some(c) => {
                            found = true;
                            units[b] = c.unit;
                            data.extend_from_slice(&c.values);
                        }
                        None => data.extend(std::iter::repeat_n(f32::NAN, pixels)),
                    }
                }
            }
        } else {
            for v in &s.views {
                match v.gap.iter().find(|c| c.kind == kind) {
                    Some(c) => {
                        found = true;
                        units = vec![c.unit];
                        data.extend_from_slice(&c.values);
                    }
                    None => data.extend(std::iter::repeat_n(f32::NAN, pixels)),
                }
            }
        }
        if found {
            variables.push(Variable {
                name: kind.as_str(),
                per_band: kind.per_band(),
                units,
                data,
            });
        }
    }
    SensorImages {
        name: s.name.clone(),
        kind: s.kind.name(),
        width,
        height,
        views: s.views.iter().map(|v| v.view.clone()).collect(),
        bands: bands.iter().map(|b| b.band.clone()).collect(),
        quantities: bands.iter().map(|b| b.quantity.as_str()).collect(),
        ranges_um: bands.iter().map(|b| b.wavelength_um).collect(),
        variables,
        map: first.and_then(|v| v.map),
        pose: s.pose.clone(),
    }
}

/// Every image sensor's images (`brf` sensors have none: [`brf_directions`]).
pub fn sensor_images(result: &RunResult) -> Vec<SensorImages> {
    result
        .sensors
        .iter()
        .filter(|s| !matches!(s.kind, SensorKind::Brf { .. }))
        .map(images_of)
        .collect()
}

/// Every `brf` sensor's values by direction and band, from its table (one row per direction
/// and band, in that order).
pub fn brf_directions(result: &RunResult) -> Vec<BrfDirections> {
    result
        .sensors
        .iter()
        .filter_map(|s| {
            let Some(SensorTable::Brf(rows)) = &s.table else {
                return None;
            };
            let n = rows.len() / s.views.len().max(1);
            let first = &rows[..n.min(rows.len())];
            Some(BrfDirections {
                name: s.name.clone(),
                views: s.views.iter().map(|v| v.view.clone()).collect(),
                bands: first.iter().map(|r| r.band.clone()).collect(),
                quantities: first.iter().map(|r| r.quantity.as_str()).collect(),
                units: first.iter().map(|r| r.quantity.unit()).collect(),
                value: rows.iter().map(|r| r.value).collect(),
                stderr: rows.iter().map(|r| r.stderr).collect(),
            })
        })
        .collect()
}

/// Every sensor's table: the sensor, the table's file and its columns.
pub fn tables(result: &RunResult) -> Vec<(&str, &str, Vec<Column>)> {
    result
        .sensors
        .iter()
        .filter_map(|s| {
            let table = s.table.as_ref()?;
            let file = s.table_file.as_deref().unwrap_or_default();
            Some((s.name.as_str(), file, table.columns()))
        })
        .collect()
}
