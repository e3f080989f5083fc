//! The in-memory result of one run ([`RunResult`]): per sensor and view the per-band images
//! (BRF in reflective bands, brightness temperature in thermal ones) with their standard
//! errors and every other channel the EXR holds, the summary rows, the `brf` and `gap` tables,
//! the file names, and the run metadata. [`RunResult::new`] computes it from the experiment,
//! the scene and the render; the file writers ([`crate::output`]) only serialise it.

use crate::error::Result;
use crate::experiment::Experiment;
use crate::georef::{CameraPose, MapGrid, SceneFrame};
use crate::metadata::{
    ExperimentMeta, MapMeta, OutputMeta, QuicklookMeta, RunInfo, RunMetadata, SensorMeta,
    TargetMeta, TimingMeta, ViewMeta,
};
use crate::quicklook;
use crate::summary::{band_tables, bt_with_stderr, summary_rows, Quantity, SummaryRow};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::Instant;
use sylva_optics::sensor::Fisheye;
use sylva_optics::thermal::PlanckTable;
use sylva_render::rounds::{self, GapRing};
use sylva_render::{BandImage, Render, Sensor, SensorKind, View, ViewImage};
use sylva_scene::Crs;

/// Unit of dimensionless values (BRF, gap fraction).
pub const UNIT_ONE: &str = "1";
/// Unit of brightness temperature.
pub const UNIT_BT: &str = "K";
/// Unit of band-mean spectral radiance.
pub const UNIT_RADIANCE: &str = "W m-2 sr-1 um-1";

/// The file stem of a view: `SENSOR` or `SENSOR_vz+30`.
pub fn view_stem(sensor: &str, label: &str) -> String {
    if label.is_empty() {
        sensor.to_string()
    } else {
        format!("{sensor}_{label}")
    }
}

/// The result of one run, in memory.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Per sensor, in the experiment's order.
    pub sensors: Vec<SensorResult>,
    /// The rows of `summary.csv` ([`crate::summary::summary_rows`]).
    pub summary: Vec<SummaryRow>,
    /// The content of `run.json`.
    pub metadata: RunMetadata,
    /// The experiment's CRS, which the maps' coordinates are in.
    pub crs: Option<Crs>,
    /// World coordinates of the scene's local origin (m).
    pub origin: [f64; 3],
    /// Seconds spent computing this result; `write_outputs` counts them in its stage.
    pub compute_seconds: f64,
    /// When the process started, if the caller said ([`RunInfo::process_started`]).
    pub process_started: Option<Instant>,
}

/// The result of one sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorResult {
    /// Its name.
    pub name: String,
    /// Its geometry, as the experiment gives it (world coordinates).
    pub kind: SensorKind,
    /// Cameras: the pose in world coordinates.
    pub pose: Option<CameraPose>,
    /// Its views, in order.
    pub views: Vec<ViewResult>,
    /// Its table: per direction and band for a `brf` sensor, per zenith ring for a fisheye.
    pub table: Option<SensorTable>,
    /// The table's file (`SENSOR.brf.csv`, `SENSOR.gap.csv`).
    pub table_file: Option<String>,
}

/// A sensor's table; its columns are [`SensorTable::columns`] ([`crate::tables`]).
#[derive(Clone, Debug, PartialEq)]
pub enum SensorTable {
    /// A `brf` sensor: one row per direction and band (its summary rows).
    Brf(Vec<SummaryRow>),
    /// A fisheye: the gap fraction per zenith ring of its view.
    Gap(Vec<GapRing>),
}

/// The result of one view.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewResult {
    /// The view (label and angles).
    pub view: View,
    /// Image width (pixels; 1 for a brf direction).
    pub width: u32,
    /// Image height (pixels; row 0 is north for maps).
    pub height: u32,
    /// Samples per pixel used.
    pub spp: u32,
    /// No-data pixels.
    pub nodata: u64,
    /// Per band of the experiment, its images; empty for a `brf` sensor, which writes none.
    pub bands: Vec<BandResult>,
    /// A fisheye's gap fraction (`gap`) and its standard error (`gap.stderr`); else empty.
    pub gap: Vec<Channel>,
    /// Orthographic views: the world footprint.
    pub map: Option<MapGrid>,
    /// The view's EXR file; `None` for a brf direction.
    pub exr_file: Option<String>,
    /// The view's GeoTIFF (orthographic views, unless `output: {geotiff: false}`).
    pub tif_file: Option<String>,
    /// The view's quick looks, in writing order.
    pub quicklooks: Vec<QuickLook>,
}

impl ViewResult {
    /// Every channel of the view's EXR, in order: each band's, then the gap's.
    pub fn channels(&self) -> impl Iterator<Item = (Option<&BandResult>, &Channel)> {
        self.bands
            .iter()
            .flat_map(|b| b.channels.iter().map(move |c| (Some(b), c)))
            .chain(self.gap.iter().map(|c| (None, c)))
    }
}

/// The images of one band of one view.
#[derive(Clone, Debug, PartialEq)]
pub struct BandResult {
    /// Band name.
    pub band: String,
    /// Its wavelength range (µm), where given.
    pub wavelength_um: Option<[f64; 2]>,
    /// What [`BandResult::value`] is: [`Quantity::Brf`] or [`Quantity::Bt`].
    pub quantity: Quantity,
    /// The channels, in the EXR's order: the value (`BAND`, or `BAND.bt`) and its standard
    /// error (`BAND.stderr`); thermal bands then the radiance (`BAND.radiance`,
    /// `BAND.radiance.stderr`) and, with `band_centre`, `BAND.bt_band_centre`.
    pub channels: Vec<Channel>,
}

impl BandResult {
    /// Per pixel, the BRF or brightness temperature (K); NaN for no data.
    pub fn value(&self) -> &[f32] {
        &self.channels[0].values
    }

    /// Per pixel, the standard error of [`BandResult::value`].
    pub fn stderr(&self) -> &[f32] {
        &self.channels[1].values
    }
}

/// One image channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Its name in the EXR (`red`, `tir.bt`, `gap.stderr`, ...).
    pub name: String,
    /// What it holds.
    pub kind: ChannelKind,
    /// Its unit (`1`, `K`, `W m-2 sr-1 um-1`).
    pub unit: &'static str,
    /// The pixels, row by row.
    pub values: Vec<f32>,
}

/// What a [`Channel`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelKind {
    /// A band's value: BRF (reflective bands) or brightness temperature (thermal ones, K).
    Value,
    /// The value's standard error.
    Stderr,
    /// A thermal band's band-mean radiance.
    Radiance,
    /// The radiance's standard error.
    RadianceStderr,
    /// A thermal band's band-centre brightness temperature (`band_centre: true`).
    BtBandCentre,
    /// A fisheye's gap fraction (not a band's).
    Gap,
    /// The gap fraction's standard error.
    GapStderr,
}

impl ChannelKind {
    /// Every kind, in a view's channel order.
    pub const ALL: [ChannelKind; 7] = [
        ChannelKind::Value,
        ChannelKind::Stderr,
        ChannelKind::Radiance,
        ChannelKind::RadianceStderr,
        ChannelKind::BtBandCentre,
        ChannelKind::Gap,
        ChannelKind::GapStderr,
    ];

    /// Its name as a variable (`value`, `stderr`, `radiance`, `radiance_stderr`,
    /// `bt_band_centre`, `gap`, `gap_stderr`).
    pub fn as_str(self) -> &'static str {
        match self {
            ChannelKind::Value => "value",
            ChannelKind::Stderr => "stderr",
            ChannelKind::Radiance => "radiance",
            ChannelKind::RadianceStderr => "radiance_stderr",
            ChannelKind::BtBandCentre => "bt_band_centre",
            ChannelKind::Gap => "gap",
            ChannelKind::GapStderr => "gap_stderr",
        }
    }

    /// Whether a band has it ([`BandResult::channels`]); else the view (a fisheye's gap).
    pub fn per_band(self) -> bool {
        !matches!(self, ChannelKind::Gap | ChannelKind::GapStderr)
    }
}

/// A quick-look PNG of a view.
#[derive(Clone, Debug, PartialEq)]
pub struct QuickLook {
    /// Its file.
    pub file: String,
    /// What it shows.
    pub look: Look,
}

/// What a quick look shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Look {
    /// Three reflective bands (indices into the experiment's bands) as red, green and blue.
    Reflective {
        /// The bands.
        rgb: [usize; 3],
    },
    /// One thermal band's brightness temperature on a colour map.
    Thermal {
        /// The band.
        band: usize,
        /// The colour map's range (K), shared by the sensor's views.
        range_k: (f64, f64),
    },
}

/// The camera of a fisheye sensor and its ring count.
fn fisheye_of(kind: &SensorKind) -> Option<(Fisheye, u32)> {
    match *kind {
        SensorKind::Fisheye {
            position,
            looking_up,
            fov_deg,
            size,
            rings,
        } => Some((
            Fisheye::with_fov(
                glam::Vec3::new(position[0] as f32, position[1] as f32, position[2] as f32),
                looking_up,
                fov_deg,
                size,
            ),
            rings,
        )),
        _ => None,
    }
}

/// Pixels per rayon task of the per-pixel conversions.
const PIXELS_PER_TASK: usize = 4096;

/// The images of band `name` from its radiance image `img`: BRF (π L) without a Planck
/// table, else brightness temperature and radiance (and the band-centre temperature).
fn band_result(
    name: &str,
    wavelength_um: Option<[f64; 2]>,
    img: &BandImage,
    table: Option<&PlanckTable>,
    band_centre: bool,
) -> BandResult {
    let channel = |name: String, kind, unit, values| Channel {
        name,
        kind,
        unit,
        values,
    };
    match table {
        None => {
            let pi = std::f32::consts::PI;
            BandResult {
                band: name.to_string(),
                wavelength_um,
                quantity: Quantity::Brf,
                channels: vec![
                    channel(
                        name.into(),
                        ChannelKind::Value,
                        UNIT_ONE,
                        img.mean.iter().map(|m| pi * m).collect(),
                    ),
                    channel(
                        format!("{name}.stderr"),
                        ChannelKind::Stderr,
                        UNIT_ONE,
                        img.stderr.iter().map(|e| pi * e).collect(),
                    ),
                ],
            }
        }
        Some(t) => {
            // Per pixel, on rayon's pool (the order, and so the images, as sequentially).
            let (bt, bt_se): (Vec<f32>, Vec<f32>) = img
                .mean
                .par_iter()
                .zip(&img.stderr)
                .with_min_len(PIXELS_PER_TASK)
                .map(|(&m, &e)| {
                    let (bt, se) = bt_with_stderr(t, m as f64, e as f64);
                    (bt as f32, se as f32)
                })
                .unzip();
            let mut channels = vec![
                channel(format!("{name}.bt"), ChannelKind::Value, UNIT_BT, bt),
                channel(
                    format!("{name}.stderr"),
                    ChannelKind::Stderr,
                    UNIT_BT,
                    bt_se,
                ),
                channel(
                    format!("{name}.radiance"),
                    ChannelKind::Radiance,
                    UNIT_RADIANCE,
                    img.mean.clone(),
                ),
                channel(
                    format!("{name}.radiance.stderr"),
                    ChannelKind::RadianceStderr,
                    UNIT_RADIANCE,
                    img.stderr.clone(),
                ),
            ];
            if band_centre {
                let tc = img
                    .mean
                    .par_iter()
                    .with_min_len(PIXELS_PER_TASK)
                    .map(|&m| {
                        if m > 0.0 {
                            t.centre_temperature(m as f64) as f32
                        } else {
                            f32::NAN
                        }
                    })
                    .collect();
                channels.push(channel(
                    format!("{name}.bt_band_centre"),
                    ChannelKind::BtBandCentre,
                    UNIT_BT,
                    tc,
                ));
            }
            BandResult {
                band: name.to_string(),
                wavelength_um,
                quantity: Quantity::Bt,
                channels,
            }
        }
    }
}

/// What every sensor of a result shares while it is computed.
struct Context<'a> {
    exp: &'a Experiment,
    frame: &'a SceneFrame,
    tables: &'a [Option<PlanckTable>],
    /// The reflective quick look's bands, if the bands give one.
    rgb: Option<[usize; 3]>,
}

/// Spp used, and with a target the target and the achieved error per band, of view `v`.
fn view_target(
    ctx: &Context,
    sensor: &Sensor,
    v: &ViewImage,
) -> (
    Option<TargetMeta>,
    Option<BTreeMap<String, f64>>,
    Option<bool>,
) {
    let Some(t) = &sensor.stderr_target else {
        return (None, None, None);
    };
    let err = rounds::achieved_error_in(ctx.tables, &v.bands, t.per_pixel);
    // One sample gives no error estimate (NaN), so no target is known to be met.
    let met = v.spp > 1 && rounds::target_met_in(t, ctx.tables, &err);
    let by_band: BTreeMap<String, f64> = ctx
        .exp
        .bands
        .iter()
        .zip(&err)
        .map(|(b, e)| (b.name.clone(), *e))
        .collect();
    let tm = TargetMeta {
        brf: t.brf,
        bt: t.bt_k,
        per_pixel: t.per_pixel,
        max_spp: t.max_spp,
    };
    (Some(tm), Some(by_band), Some(met))
}

/// The metadata of view `v`.
fn view_meta(ctx: &Context, sensor: &Sensor, v: &ViewImage, r: &ViewResult) -> ViewMeta {
    let (target, achieved_error, target_met) = view_target(ctx, sensor, v);
    ViewMeta {
        label: v.view.label.clone(),
        signed_zenith: v.view.signed_zenith_deg,
        zenith: v.view.zenith_deg,
        azimuth: v.view.azimuth_deg,
        nodata_pixels: v.nodata,
        exr: r.exr_file.clone().unwrap_or_default(),
        map: r.map.as_ref().map(|g| {
            let crs = ctx.exp.crs.as_ref().map(|c| c.to_string());
            MapMeta::of(g, r.tif_file.clone(), crs)
        }),
        spp_used: v.spp,
        target,
        achieved_error,
        target_met,
    }
}

/// The result and metadata of a `brf` sensor (no images; its table is its summary rows).
fn brf_sensor(
    ctx: &Context,
    sensor: &Sensor,
    views: &[ViewImage],
    summary: &[SummaryRow],
) -> (SensorResult, SensorMeta) {
    let results: Vec<ViewResult> = views
        .iter()
        .map(|v| ViewResult {
            view: v.view.clone(),
            width: v.width,
            height: v.height,
            spp: v.spp,
            nodata: v.nodata,
            bands: Vec::new(),
            gap: Vec::new(),
            map: None,
            exr_file: None,
            tif_file: None,
            quicklooks: Vec::new(),
        })
        .collect();
    let views_meta = views
        .iter()
        .zip(&results)
        .map(|(v, r)| view_meta(ctx, sensor, v, r))
        .collect();
    let rows: Vec<SummaryRow> = summary
        .iter()
        .filter(|r| r.sensor == sensor.name)
        .cloned()
        .collect();
    let table_file = format!("{}.brf.csv", sensor.name);
    let meta = SensorMeta {
        name: sensor.name.clone(),
        kind: sensor.kind.name(),
        spp: views.first().map_or(sensor.spp, |v| v.spp),
        width: 1,
        height: 1,
        table: Some(table_file.clone()),
        pose: None,
        views: views_meta,
    };
    let result = SensorResult {
        name: sensor.name.clone(),
        kind: sensor.kind.clone(),
        pose: None,
        views: results,
        table: Some(SensorTable::Brf(rows)),
        table_file: Some(table_file),
    };
    (result, meta)
}

/// The result and metadata of an image sensor (orthographic, perspective, fisheye).
fn image_sensor(ctx: &Context, sensor: &Sensor, views: &[ViewImage]) -> (SensorResult, SensorMeta) {
    let exp = ctx.exp;
    // Per-pixel products of every view, then one thermal range per band over the sensor.
    let bands: Vec<Vec<BandResult>> = views
        .par_iter()
        .map(|v| {
            v.bands
                .iter()
                .enumerate()
                .map(|(b, img)| {
                    let band = &exp.bands[b];
                    let table = ctx.tables[b].as_ref();
                    band_result(&band.name, band.range_um, img, table, exp.band_centre[b])
                })
                .collect()
        })
        .collect();
    let ranges: Vec<Option<(f64, f64)>> = (0..exp.bands.len())
        .map(|b| {
            ctx.tables[b].as_ref().filter(|_| exp.quicklooks)?;
            quicklook::thermal_range(bands.iter().flat_map(|p| p[b].value().iter()))
        })
        .collect();
    let mut results = Vec::with_capacity(views.len());
    for (v, bands) in views.iter().zip(bands) {
        let stem = view_stem(&sensor.name, &v.view.label);
        let map = MapGrid::of(&sensor.kind, ctx.frame, v.width, v.height);
        // Quick looks (unless `output: {quicklooks: false}`): the reflective one, or else the
        // first thermal band's, as the main picture, and one per thermal band.
        let thermal: Vec<QuickLook> = (0..bands.len())
            .filter_map(|b| {
                let range_k = ranges[b]?;
                Some(QuickLook {
                    file: format!("{stem}.{}.png", exp.bands[b].name),
                    look: Look::Thermal { band: b, range_k },
                })
            })
            .collect();
        let main = match ctx.rgb.filter(|_| exp.quicklooks) {
            Some(rgb) => Some(Look::Reflective { rgb }),
            None => thermal.first().map(|t| t.look),
        };
        let quicklooks = main
            .map(|look| QuickLook {
                file: format!("{stem}.png"),
                look,
            })
            .into_iter()
            .chain(thermal)
            .collect();
        let gap = match &v.gap {
            Some(g) => vec![
                Channel {
                    name: "gap".into(),
                    kind: ChannelKind::Gap,
                    unit: UNIT_ONE,
                    values: g.mean.clone(),
                },
                Channel {
                    name: "gap.stderr".into(),
                    kind: ChannelKind::GapStderr,
                    unit: UNIT_ONE,
                    values: g.stderr.clone(),
                },
            ],
            None => Vec::new(),
        };
        results.push(ViewResult {
            view: v.view.clone(),
            width: v.width,
            height: v.height,
            spp: v.spp,
            nodata: v.nodata,
            bands,
            gap,
            tif_file: map.filter(|_| exp.geotiff).map(|_| format!("{stem}.tif")),
            map,
            exr_file: Some(format!("{stem}.exr")),
            quicklooks,
        });
    }
    // The gap fraction per zenith ring of a fisheye.
    let gap_rings = match (
        fisheye_of(&sensor.kind),
        views.first().and_then(|v| v.gap.as_ref()),
    ) {
        (Some((fish, rings)), Some(gap)) => Some(rounds::gap_rings(&fish, rings, gap)),
        _ => None,
    };
    let table_file = gap_rings
        .as_ref()
        .map(|_| format!("{}.gap.csv", sensor.name));
    let meta = SensorMeta {
        name: sensor.name.clone(),
        kind: sensor.kind.name(),
        spp: views.first().map_or(sensor.spp, |v| v.spp),
        width: views.first().map_or(0, |v| v.width),
        height: views.first().map_or(0, |v| v.height),
        table: table_file.clone(),
        pose: CameraPose::of(&sensor.kind),
        views: views
            .iter()
            .zip(&results)
            .map(|(v, r)| view_meta(ctx, sensor, v, r))
            .collect(),
    };
    let result = SensorResult {
        name: sensor.name.clone(),
        kind: sensor.kind.clone(),
        pose: CameraPose::of(&sensor.kind),
        views: results,
        table: gap_rings.map(SensorTable::Gap),
        table_file,
    };
    (result, meta)
}

/// The quick looks of `views` as `run.json` lists them.
fn quicklooks_meta(exp: &Experiment, views: &[ViewResult]) -> Vec<QuicklookMeta> {
    let name = |b: usize| exp.bands[b].name.clone();
    views
        .iter()
        .flat_map(|v| &v.quicklooks)
        .map(|q| match q.look {
            Look::Reflective { rgb } => {
                let mut bands: Vec<String> = rgb.iter().map(|&b| name(b)).collect();
                bands.dedup();
                QuicklookMeta {
                    file: q.file.clone(),
                    kind: "reflective",
                    bands,
                    brf_white: Some(quicklook::REFLECTIVE_WHITE),
                    gamma: Some(quicklook::GAMMA),
                    range_k: None,
                    colour_map: None,
                }
            }
            Look::Thermal { band, range_k } => QuicklookMeta {
                file: q.file.clone(),
                kind: "thermal",
                bands: vec![name(band)],
                brf_white: None,
                gamma: None,
                range_k: Some([range_k.0, range_k.1]),
                colour_map: Some("viridis"),
            },
        })
        .collect()
}

impl RunResult {
    /// The result of `render` of `exp`: `scene_hash` is [`sylva_scene::Scene::content_hash`]
    /// of the rendered scene and `frame` ([`SceneFrame::of`]) says where it lies in the world
    /// (`exp`'s sensors are in world coordinates, as written); `info` is what the caller adds
    /// to the metadata. The metadata's timings are `info`'s and the renderer's.
    ///
    /// # Errors
    /// [`crate::Error::Output`] when `render` does not match the experiment's sensors and
    /// bands ([`crate::summary::check_render_matches`]).
    pub fn new(
        exp: &Experiment,
        scene_hash: &str,
        frame: &SceneFrame,
        render: &Render,
        info: &RunInfo,
    ) -> Result<RunResult> {
        let started = Instant::now();
        let tables = band_tables(&exp.bands);
        let summary = summary_rows(exp, render, &tables)?;
        let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
        let reflective: Vec<bool> = tables.iter().map(Option::is_none).collect();
        let responses: Vec<_> = exp.bands.iter().map(sylva_render::Band::response).collect();
        let ctx = Context {
            exp,
            frame,
            tables: &tables,
            rgb: quicklook::reflective_channels(&names, &reflective, &responses),
        };
        let mut sensors = Vec::with_capacity(exp.sensors.len());
        let mut sensors_meta = Vec::with_capacity(exp.sensors.len());
        let mut quicklooks = Vec::new();
        let mut vi = 0usize;
        for sensor in &exp.sensors {
            let views = &render.views[vi..vi + sensor.views.len()];
            vi += sensor.views.len();
            let (result, meta) = if matches!(sensor.kind, SensorKind::Brf { .. }) {
                brf_sensor(&ctx, sensor, views, &summary)
            } else {
                image_sensor(&ctx, sensor, views)
            };
            quicklooks.extend(quicklooks_meta(exp, &result.views));
            sensors.push(result);
            sensors_meta.push(meta);
        }
        let mut metadata = RunMetadata {
            sylva_version: env!("CARGO_PKG_VERSION").to_string(),
            experiment: ExperimentMeta {
                name: exp.name.clone(),
                file: exp.file.display().to_string(),
                hash: exp.hash.clone(),
            },
            scene_hash: scene_hash.to_string(),
            scene_file: info.scene_file.as_ref().map(|p| p.display().to_string()),
            origin: info.origin,
            crs: exp.crs.as_ref().map(|c| c.to_string()),
            backend: render.backend.clone(),
            backend_requested: info.backend_requested.clone(),
            device: render.device.clone(),
            seed: exp.seed,
            spp_override: info.spp_override,
            min_depth: exp.min_depth,
            max_depth: exp.max_depth,
            sensors: sensors_meta,
            nodata_pixels: render.views.iter().map(|v| v.nodata).sum(),
            rays: render.rays,
            timings: Vec::new(),
            stages_seconds: 0.0,
            wall_seconds: None,
            output: OutputMeta {
                exr_compression: exp.exr_compression,
                geotiff: exp.geotiff,
                quicklooks: exp.quicklooks,
            },
            quicklooks,
            notes: info.notes.clone(),
            spectral: exp.spectral.to_json(&exp.materials),
        };
        let mut timings = info.timings_meta();
        timings.extend(render.timings.iter().map(TimingMeta::from));
        metadata.set_timings(timings, info.process_started);
        Ok(RunResult {
            sensors,
            summary,
            metadata,
            crs: exp.crs.clone(),
            origin: frame.origin,
            compute_seconds: started.elapsed().as_secs_f64(),
            process_started: info.process_started,
        })
    }

    /// Writes every output file into `dir` ([`crate::output::write_outputs`]).
    ///
    /// # Errors
    /// As [`crate::output::write_outputs`].
    pub fn write(&self, dir: &std::path::Path) -> Result<crate::output::OutputReport> {
        crate::output::write_outputs(self, dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_carry_the_view_label() {
        assert_eq!(view_stem("nadir", ""), "nadir");
        assert_eq!(view_stem("pp", "vz-05"), "pp_vz-05");
    }
}
