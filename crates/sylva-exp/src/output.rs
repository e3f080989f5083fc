//! Output files of a render (EXPERIMENTS.md, "Outputs"): `SENSOR.exr`, `summary.csv`,
//! `run.json` and `SENSOR.png`, plus `SENSOR.tif` for orthographic views (maps, see
//! [`crate::geotiff`]), `SENSOR.gap.csv` for fisheyes and `SENSOR.brf.csv` for directional-BRF
//! sensors, all written atomically ([`crate::atomic`]).
//!
//! Order: images first, then `summary.csv`, then `run.json` last, so a folder with `run.json` is
//! a complete run. Every file but `run.json` (which holds timings) is a pure function of the
//! experiment and the render, byte for byte.

use crate::atomic::{remove_stale_temporaries, write_atomic};
use crate::error::{Error, Result};
use crate::experiment::Experiment;
use crate::georef::{CameraPose, MapGrid, SceneFrame};
use crate::geotiff::{encode_geotiff, EncodedGeoTiff, GeoBand};
use crate::quicklook;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use sylva_optics::sensor::Fisheye;
use sylva_optics::thermal::{band_centre_temperature, planck_dt, PlanckTable};
use sylva_render::{rounds, BandKind, Render, SensorKind, Timing, ViewImage};

/// What the caller adds to `run.json`: its own stage timings, notes and options.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunInfo {
    /// Stages the caller timed (loading, reading a scene file, ...), written before the render's.
    pub timings: Vec<Timing>,
    /// Free-form notes, e.g. `vulkan unavailable (no ray-tracing device): rendered on cpu`.
    pub notes: Vec<String>,
    /// The `--spp` override, if any.
    pub spp_override: Option<u32>,
    /// The scene file rendered, when the scene was read rather than generated.
    pub scene_file: Option<PathBuf>,
    /// The backend the user asked for (`auto`, `vulkan`, `cpu`), if the caller knows it.
    pub backend_requested: Option<String>,
    /// World coordinates of the rendered scene's local origin ([`sylva_scene::Scene::origin`]),
    /// written as `origin`; [`crate::render_scene`] sets it from the scene.
    pub origin: Option<[f64; 3]>,
    /// When the process started, if the caller knows it: `run.json` then has `wall_seconds`
    /// from it to writing `run.json`, to compare with `stages_seconds`.
    pub process_started: Option<std::time::Instant>,
}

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

/// What [`write_outputs`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputReport {
    /// The output folder.
    pub out_dir: PathBuf,
    /// Every file written, in writing order (`run.json` last).
    pub files: Vec<PathBuf>,
    /// The rows of `summary.csv`.
    pub summary: Vec<SummaryRow>,
    /// No-data pixels over all views.
    pub nodata: u64,
    /// Temporary files of an interrupted earlier run that were removed.
    pub removed_temporaries: usize,
}

/// The file stem of a view: `SENSOR` or `SENSOR_vz+30`.
pub fn view_stem(sensor: &str, label: &str) -> String {
    if label.is_empty() {
        sensor.to_string()
    } else {
        format!("{sensor}_{label}")
    }
}

/// A number for `summary.csv`: up to 8 decimals, trailing zeros removed, `NaN` when not finite.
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

/// Unit of dimensionless values (BRF, gap fraction).
const UNIT_ONE: &str = "1";
/// Unit of brightness temperature.
const UNIT_BT: &str = "K";
/// Unit of band-mean spectral radiance.
const UNIT_RADIANCE: &str = "W m-2 sr-1 um-1";

/// Per-pixel products of one band of one view: the EXR's channels of the band.
pub struct BandProducts {
    /// (channel name, values) in writing order: first the band's value (BRF, or BT in thermal
    /// bands) and its standard error, the two bands of the view's GeoTIFF.
    pub channels: Vec<(String, Vec<f32>)>,
    /// The unit of each channel.
    pub units: Vec<&'static str>,
    /// BT per pixel for thermal bands (for the quick look).
    pub bt: Option<Vec<f32>>,
    /// BRF per pixel for reflective bands.
    pub brf: Option<Vec<f32>>,
}

/// A band's summary value from an image-mean radiance `m` and its standard error `e`: BRF
/// (π · m) without a Planck table, else the brightness temperature of `m` with its delta-method
/// error (NaN where `m` ≤ 0).
pub fn band_mean_value(table: Option<&PlanckTable>, m: f64, e: f64) -> (Quantity, f64, f64) {
    let pi = std::f64::consts::PI;
    match table {
        None => (Quantity::Brf, pi * m, pi * e),
        Some(t) => {
            let se = if m > 0.0 {
                t.temperature_stderr(m, e)
            } else {
                f64::NAN
            };
            (Quantity::Bt, t.temperature(m), se)
        }
    }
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

/// The per-pixel products of band `name` of a view from its radiance image `img`: BRF
/// (π · radiance) without a Planck table, else the brightness temperature and its delta-method
/// error (NaN where the radiance is ≤ 0), the radiance, and with `band_centre` the band-centre
/// temperature.
pub fn band_products(
    name: &str,
    img: &sylva_render::BandImage,
    table: Option<&PlanckTable>,
    band_centre: bool,
) -> BandProducts {
    match table {
        None => {
            let pi = std::f32::consts::PI;
            let brf: Vec<f32> = img.mean.iter().map(|m| pi * m).collect();
            let se: Vec<f32> = img.stderr.iter().map(|e| pi * e).collect();
            BandProducts {
                channels: vec![
                    (name.to_string(), brf.clone()),
                    (format!("{name}.stderr"), se),
                ],
                units: vec![UNIT_ONE, UNIT_ONE],
                bt: None,
                brf: Some(brf),
            }
        }
        Some(t) => {
            let mut bt = Vec::with_capacity(img.mean.len());
            let mut bt_se = Vec::with_capacity(img.mean.len());
            for (&m, &e) in img.mean.iter().zip(&img.stderr) {
                let (m, e) = (m as f64, e as f64);
                bt.push(t.temperature(m) as f32);
                bt_se.push(if m > 0.0 {
                    t.temperature_stderr(m, e) as f32
                } else {
                    f32::NAN
                });
            }
            let mut channels = vec![
                (format!("{name}.bt"), bt.clone()),
                (format!("{name}.stderr"), bt_se),
                (format!("{name}.radiance"), img.mean.clone()),
                (format!("{name}.radiance.stderr"), img.stderr.clone()),
            ];
            let mut units = vec![UNIT_BT, UNIT_BT, UNIT_RADIANCE, UNIT_RADIANCE];
            if band_centre {
                units.push(UNIT_BT);
                let r = t.range_um();
                channels.push((
                    format!("{name}.bt_band_centre"),
                    img.mean
                        .iter()
                        .map(|&m| {
                            if m > 0.0 {
                                band_centre_temperature(r, m as f64) as f32
                            } else {
                                f32::NAN
                            }
                        })
                        .collect(),
                ));
            }
            BandProducts {
                channels,
                units,
                bt: Some(bt),
                brf: None,
            }
        }
    }
}

/// Pixels from which an EXR file's blocks are compressed on several threads.
const PARALLEL_EXR_PIXELS: u64 = 1 << 16;

/// The EXR header attribute holding a view's georeferencing and channel units as JSON.
pub const GEOREF_ATTRIBUTE: &str = "sylva.georef";

/// Encodes one view's channels as an EXR file in memory: one f32 channel per entry, ZIP
/// compressed line by line (OpenEXR's ZIPS; docs/BENCHMARKS.md: 2 to 3.5 times faster to
/// encode than blocks of 16 lines, ZIP, for 6 % more bytes), with at most one text attribute
/// `(name, value)` in the header (the exr crate keeps further attributes in a hash map, whose
/// order, and so the file's bytes, would vary from run to run). The blocks are stored in
/// increasing line order, so the bytes do not depend on how many threads compressed them
/// (large images use several).
pub fn encode_exr(
    width: u32,
    height: u32,
    channels: &[(String, Vec<f32>)],
    attributes: &[(&str, &str)],
) -> std::result::Result<Vec<u8>, String> {
    let parallel = width as u64 * height as u64 >= PARALLEL_EXR_PIXELS;
    encode_exr_with(width, height, channels, attributes, parallel)
}

fn encode_exr_with(
    width: u32,
    height: u32,
    channels: &[(String, Vec<f32>)],
    attributes: &[(&str, &str)],
    parallel: bool,
) -> std::result::Result<Vec<u8>, String> {
    if attributes.len() > 1 {
        return Err("an EXR gets at most one custom attribute (their order is not kept)".into());
    }
    use exr::prelude::*;
    let size = (width as usize, height as usize);
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .iter()
        .map(|(n, v)| AnyChannel::new(n.as_str(), FlatSamples::F32(v.clone())))
        .collect();
    let encoding = Encoding {
        compression: Compression::ZIP1,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let mut layer_attributes = LayerAttributes::default();
    for (name, value) in attributes {
        // EXR text is bytes; UTF-8 (a WKT's `°`) passes through unchanged.
        layer_attributes.other.insert(
            Text::from(*name),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    let layer = Layer::new(size, layer_attributes, encoding, AnyChannels::sort(list));
    let image = Image::from_layer(layer);
    let mut buf = std::io::Cursor::new(Vec::new());
    let written = if parallel {
        image.write().to_buffered(&mut buf)
    } else {
        image.write().non_parallel().to_buffered(&mut buf)
    };
    written.map_err(|e| e.to_string())?;
    Ok(buf.into_inner())
}

#[derive(Serialize)]
struct RunJson<'a> {
    sylva_version: &'a str,
    experiment: ExpJson<'a>,
    scene_hash: &'a str,
    scene_file: Option<String>,
    /// World coordinates (m) of the scene's local origin: world = local + origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    origin: Option<[f64; 3]>,
    /// The experiment's `crs:` (`EPSG:N` or the WKT as written), if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    crs: Option<String>,
    backend: &'a str,
    backend_requested: Option<&'a str>,
    device: &'a str,
    seed: u64,
    spp_override: Option<u32>,
    min_depth: u32,
    max_depth: u32,
    sensors: Vec<SensorJson>,
    nodata_pixels: u64,
    rays: u64,
    timings: Vec<TimingJson>,
    /// The sum of the top-level stages ([`sylva_render::TOP_LEVEL_STAGES`]).
    stages_seconds: f64,
    /// Process start to writing `run.json`, when the caller knows the start.
    wall_seconds: Option<f64>,
    quicklooks: Vec<QuicklookJson>,
    notes: &'a [String],
}

#[derive(Serialize)]
struct ExpJson<'a> {
    name: &'a str,
    file: String,
    hash: &'a str,
}

#[derive(Serialize)]
struct SensorJson {
    name: String,
    kind: &'static str,
    spp: u32,
    width: u32,
    height: u32,
    /// `SENSOR.gap.csv` (fisheye) or `SENSOR.brf.csv` (brf).
    #[serde(skip_serializing_if = "Option::is_none")]
    table: Option<String>,
    /// Cameras: the pose in world coordinates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<CameraPose>,
    views: Vec<ViewJson>,
}

#[derive(Serialize)]
struct ViewJson {
    label: String,
    signed_zenith: Option<f64>,
    zenith: f64,
    azimuth: f64,
    nodata_pixels: u64,
    /// The view's EXR file; empty for a `brf` sensor, which writes no images.
    exr: String,
    /// Orthographic views: the map (world footprint, pixel size, the GeoTIFF).
    #[serde(skip_serializing_if = "Option::is_none")]
    map: Option<MapJson>,
    spp_used: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<TargetJson>,
    /// Per band, the achieved standard error in the target's unit (BRF or K): the image mean's,
    /// or with `per_pixel` the largest pixel's. `null` where a band has no valid pixel.
    #[serde(skip_serializing_if = "Option::is_none")]
    achieved_error: Option<BTreeMap<String, f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    target_met: Option<bool>,
}

#[derive(Serialize)]
struct TargetJson {
    brf: Option<f64>,
    bt: Option<f64>,
    per_pixel: bool,
    max_spp: u32,
}

#[derive(Serialize)]
struct TimingJson {
    stage: String,
    seconds: f64,
}

#[derive(Serialize)]
struct QuicklookJson {
    file: String,
    kind: &'static str,
    bands: Vec<String>,
    /// Reflective: BRF shown as white; thermal: the colour scale's range (K).
    brf_white: Option<f64>,
    gamma: Option<f64>,
    range_k: Option<[f64; 2]>,
    colour_map: Option<&'static str>,
}

fn fisheye_of(kind: &SensorKind) -> Option<(Fisheye, u32)> {
    match *kind {
        SensorKind::Fisheye {
            position,
            looking_up,
            fov_deg,
            size,
            rings,
        } => Some((
            Fisheye {
                position: glam::Vec3::new(
                    position[0] as f32,
                    position[1] as f32,
                    position[2] as f32,
                ),
                looking_up,
                half_fov: (fov_deg as f32).to_radians() * 0.5,
                size,
            },
            rings,
        )),
        _ => None,
    }
}

fn kind_name(kind: &SensorKind) -> &'static str {
    match kind {
        SensorKind::Orthographic { .. } => "orthographic",
        SensorKind::Perspective { .. } => "perspective",
        SensorKind::Fisheye { .. } => "fisheye",
        SensorKind::Brf { .. } => "brf",
    }
}

/// Removes `path` if an earlier run left it (a sidecar this run does not write would else
/// override the new file's CRS).
fn remove_stale(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::Io {
            path: path.to_path_buf(),
            source: e,
        }),
        _ => Ok(()),
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// One view's files, encoded: the EXR, the GeoTIFF and the quick looks (path and bytes).
struct EncodedView {
    exr: (PathBuf, Vec<u8>),
    /// The GeoTIFF of an orthographic view (and its sidecar), unless switched off.
    tif: Option<(PathBuf, EncodedGeoTiff)>,
    /// The reflective quick look, when the bands give one.
    reflective: Option<Vec<u8>>,
    /// Each thermal band's quick look.
    thermal: Vec<ThermalLook>,
}

/// A thermal band's encoded quick look.
struct ThermalLook {
    band: usize,
    /// Brightness-temperature range of the colour map (K).
    range: (f64, f64),
    bytes: Vec<u8>,
    path: PathBuf,
}

/// What the views of one sensor share when they are encoded.
struct SensorContext<'a> {
    out_dir: &'a Path,
    sensor: &'a sylva_render::Sensor,
    /// Band names and wavelength ranges.
    names: &'a [&'a str],
    ranges_um: &'a [Option<[f64; 2]>],
    /// Thermal quick-look ranges per band.
    ranges: &'a [Option<(f64, f64)>],
    rgb: Option<[usize; 3]>,
    frame: &'a SceneFrame,
    crs: Option<&'a sylva_scene::Crs>,
    /// Write GeoTIFFs of orthographic views.
    geotiff: bool,
}

/// The georeferencing of a view, as run.json and the EXR header (`sylva.georef`) hold it.
#[derive(Clone, Debug, Serialize)]
struct GeorefJson {
    /// The experiment's CRS (`EPSG:N` or WKT).
    crs: Option<String>,
    /// World coordinates of the scene's local origin (m).
    scene_origin: [f64; 3],
    /// Orthographic views: the map.
    #[serde(skip_serializing_if = "Option::is_none")]
    map: Option<MapJson>,
    /// Cameras: the pose (world).
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<CameraPose>,
    /// The EXR's channels (EXR header only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    channels: Vec<ChannelJson>,
}

/// The map of an orthographic view (world coordinates, m).
#[derive(Clone, Debug, Serialize)]
struct MapJson {
    /// The GeoTIFF file, unless switched off (run.json only).
    #[serde(skip_serializing_if = "Option::is_none")]
    geotiff: Option<String>,
    /// The experiment's CRS (`EPSG:N` or WKT), which the coordinates are in (run.json only;
    /// the EXR's attribute gives it once for the file).
    #[serde(skip_serializing_if = "Option::is_none")]
    crs: Option<String>,
    /// `[[west, east], [south, north]]`.
    footprint: [[f64; 2]; 2],
    /// North-west, north-east, south-east and south-west corners `[x, y]`.
    corners: [[f64; 2]; 4],
    /// Pixel width and height.
    resolution: [f64; 2],
    /// GDAL's geotransform: `[west, pixel width, 0, north, 0, −pixel height]`; row 0 is north.
    geotransform: [f64; 6],
    width: u32,
    height: u32,
    /// Height of the reference plane.
    z_ref: f64,
}

impl MapJson {
    fn of(g: &MapGrid, geotiff: Option<String>, crs: Option<String>) -> MapJson {
        MapJson {
            geotiff,
            crs,
            footprint: [g.x, g.y],
            corners: g.corners(),
            resolution: g.pixel_size(),
            geotransform: g.geotransform(),
            width: g.width,
            height: g.height,
            z_ref: g.z_ref,
        }
    }
}

/// One EXR channel: its unit and the wavelength range of its band.
#[derive(Clone, Debug, Serialize)]
struct ChannelJson {
    name: String,
    unit: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    band: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    wavelength_um: Option<[f64; 2]>,
}

/// Encodes view `v` of `ctx.sensor` (per-band products `prods`).
fn encode_view(ctx: &SensorContext, v: &ViewImage, prods: &[BandProducts]) -> Result<EncodedView> {
    let (out_dir, names, ranges, rgb) = (ctx.out_dir, ctx.names, ctx.ranges, ctx.rgb);
    let stem = view_stem(&ctx.sensor.name, &v.view.label);
    let mut channels: Vec<(String, Vec<f32>)> = prods
        .iter()
        .flat_map(|p| p.channels.iter().cloned())
        .collect();
    let mut meta: Vec<ChannelJson> = prods
        .iter()
        .enumerate()
        .flat_map(|(b, p)| {
            p.channels
                .iter()
                .zip(&p.units)
                .map(move |((n, _), u)| ChannelJson {
                    name: n.clone(),
                    unit: u,
                    band: Some(names[b].to_string()),
                    wavelength_um: ctx.ranges_um[b],
                })
        })
        .collect();
    if let Some(g) = &v.gap {
        channels.push(("gap".into(), g.mean.clone()));
        channels.push(("gap.stderr".into(), g.stderr.clone()));
        for n in ["gap", "gap.stderr"] {
            meta.push(ChannelJson {
                name: n.into(),
                unit: UNIT_ONE,
                band: None,
                wavelength_um: None,
            });
        }
    }
    let map = MapGrid::of(&ctx.sensor.kind, ctx.frame, v.width, v.height);
    let georef = GeorefJson {
        crs: ctx.crs.map(|c| c.to_string()),
        scene_origin: ctx.frame.origin,
        map: map.as_ref().map(|g| MapJson::of(g, None, None)),
        pose: CameraPose::of(&ctx.sensor.kind),
        channels: meta,
    };
    let exr_path = out_dir.join(format!("{stem}.exr"));
    let exr_attribute = serde_json::to_string(&georef).map_err(|e| Error::Output {
        path: exr_path.clone(),
        message: e.to_string(),
    })?;
    let tif_path = out_dir.join(format!("{stem}.tif"));
    // An orthographic view's map bands: each band's value and standard error.
    let encode_tif = || -> Result<Option<(PathBuf, EncodedGeoTiff)>> {
        let Some(grid) = map.filter(|_| ctx.geotiff) else {
            return Ok(None);
        };
        let bands: Vec<GeoBand> = prods
            .iter()
            .enumerate()
            .flat_map(|(b, p)| {
                p.channels[..2]
                    .iter()
                    .zip(&p.units)
                    .map(move |((name, values), unit)| GeoBand {
                        name,
                        unit,
                        wavelength_um: ctx.ranges_um[b],
                        values,
                    })
            })
            .collect();
        let tif = encode_geotiff(&grid, ctx.crs, &bands).map_err(|message| Error::Output {
            path: tif_path.clone(),
            message,
        })?;
        Ok(Some((tif_path.clone(), tif)))
    };
    let png_err = |path: &Path| {
        let path = path.to_path_buf();
        move |message| Error::Output { path, message }
    };
    // The EXR, the thermal quick looks and the reflective one, side by side.
    let encode_thermal = || -> Result<Vec<ThermalLook>> {
        let mut thermal = Vec::new();
        for (b, p) in prods.iter().enumerate() {
            if let (Some(bt), Some(range)) = (&p.bt, ranges[b]) {
                let path = out_dir.join(format!("{stem}.{}.png", names[b]));
                let bytes =
                    quicklook::thermal_png(v.width, v.height, bt, range).map_err(png_err(&path))?;
                thermal.push(ThermalLook {
                    band: b,
                    range,
                    bytes,
                    path,
                });
            }
        }
        Ok(thermal)
    };
    let encode_reflective = || -> Result<Option<Vec<u8>>> {
        let Some(ch) = rgb else { return Ok(None) };
        let c = |i: usize| prods[ch[i]].brf.as_deref().expect("reflective band");
        let path = out_dir.join(format!("{stem}.png"));
        quicklook::reflective_png(v.width, v.height, [c(0), c(1), c(2)])
            .map(Some)
            .map_err(png_err(&path))
    };
    let ((exr, tif), (thermal, reflective)) = rayon::join(
        || {
            rayon::join(
                || {
                    let attributes = [(GEOREF_ATTRIBUTE, exr_attribute.as_str())];
                    encode_exr(v.width, v.height, &channels, &attributes).map_err(|message| {
                        Error::Output {
                            path: exr_path.clone(),
                            message,
                        }
                    })
                },
                encode_tif,
            )
        },
        || rayon::join(encode_thermal, encode_reflective),
    );
    let (exr, tif, thermal, reflective) = (exr?, tif?, thermal?, reflective?);
    Ok(EncodedView {
        exr: (exr_path, exr),
        tif,
        reflective,
        thermal,
    })
}

/// Writes every output of `render` for `exp` into `out_dir` (created if needed): per view
/// `STEM.exr` and `STEM.png` (plus `STEM.BAND.png` per thermal band; `STEM.tif` for
/// orthographic views unless `exp.geotiff` is off), `summary.csv`, and `run.json` last.
/// `scene_hash` is [`sylva_scene::Scene::content_hash`] of the rendered scene and `frame`
/// ([`SceneFrame::of`]) says where it lies in the world (`exp`'s sensors are in world
/// coordinates, as written).
///
/// # Errors
/// [`Error::Output`] when `render` does not match the experiment's sensors and bands or an image
/// cannot be encoded; [`Error::Io`] when a file cannot be written.
pub fn write_outputs(
    exp: &Experiment,
    scene_hash: &str,
    frame: &SceneFrame,
    render: &Render,
    out_dir: &Path,
    extra: &RunInfo,
) -> Result<OutputReport> {
    let started = std::time::Instant::now();
    let mismatch = |message: String| Error::Output {
        path: out_dir.to_path_buf(),
        message,
    };
    // The render must be the experiment's, view for view and band for band.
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

    std::fs::create_dir_all(out_dir).map_err(|source| Error::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let removed_temporaries = remove_stale_temporaries(out_dir)?;

    let tables: Vec<Option<PlanckTable>> = exp
        .bands
        .iter()
        .map(|b| match (&b.kind, b.range_um) {
            (BandKind::Thermal { .. }, Some(r)) => Some(PlanckTable::new(r)),
            _ => None,
        })
        .collect();
    let names: Vec<&str> = exp.bands.iter().map(|b| b.name.as_str()).collect();
    let ranges_um: Vec<Option<[f64; 2]>> = exp.bands.iter().map(|b| b.range_um).collect();
    let reflective: Vec<bool> = tables.iter().map(Option::is_none).collect();
    let rgb = quicklook::reflective_channels(&names, &reflective);

    let mut files = Vec::new();
    let mut summary = Vec::new();
    let mut quicklooks = Vec::new();
    let mut sensors_json = Vec::new();
    let mut nodata_total = 0u64;
    let mut vi = 0usize;
    // Per view: spp used, and with a target the target and the achieved error per band.
    let view_fields = |sensor: &sylva_render::Sensor, v: &ViewImage| {
        let (target, achieved, met) = match &sensor.stderr_target {
            Some(t) => {
                let err = rounds::achieved_error_in(&tables, &v.bands, t.per_pixel);
                // One sample gives no error estimate (NaN), so no target is known to be met.
                let met = v.spp > 1 && rounds::target_met_in(t, &tables, &err);
                let by_band: BTreeMap<String, f64> = names
                    .iter()
                    .zip(&err)
                    .map(|(n, e)| (n.to_string(), *e))
                    .collect();
                let tj = TargetJson {
                    brf: t.brf,
                    bt: t.bt_k,
                    per_pixel: t.per_pixel,
                    max_spp: t.max_spp,
                };
                (Some(tj), Some(by_band), Some(met))
            }
            None => (None, None, None),
        };
        (v.spp, target, achieved, met)
    };
    for sensor in &exp.sensors {
        let views: &[ViewImage] = &render.views[vi..vi + sensor.views.len()];
        vi += sensor.views.len();
        if matches!(sensor.kind, SensorKind::Brf { .. }) {
            // No images: one summary row and one `SENSOR.brf.csv` row per direction and band
            // (BRF in reflective bands, brightness temperature in thermal ones).
            let mut csv =
                String::from("label,zenith,azimuth,signed_zenith,band,quantity,value,stderr\n");
            let mut views_json = Vec::new();
            for v in views {
                for (b, img) in v.bands.iter().enumerate() {
                    let (m, e) = img.image_mean();
                    let (quantity, value, se) = band_mean_value(tables[b].as_ref(), m, e);
                    csv.push_str(&format!(
                        "{},{},{},{},{},{},{},{}\n",
                        v.view.label,
                        csv_number(v.view.zenith_deg),
                        csv_number(v.view.azimuth_deg),
                        v.view.signed_zenith_deg.map(csv_number).unwrap_or_default(),
                        names[b],
                        quantity.as_str(),
                        csv_number(value),
                        csv_number(se)
                    ));
                    summary.push(SummaryRow::new(
                        &sensor.name,
                        &v.view,
                        names[b],
                        (quantity, value, se),
                    ));
                }
                let (spp_used, target, achieved_error, target_met) = view_fields(sensor, v);
                nodata_total += v.nodata;
                views_json.push(ViewJson {
                    label: v.view.label.clone(),
                    signed_zenith: v.view.signed_zenith_deg,
                    zenith: v.view.zenith_deg,
                    azimuth: v.view.azimuth_deg,
                    nodata_pixels: v.nodata,
                    exr: String::new(),
                    map: None,
                    spp_used,
                    target,
                    achieved_error,
                    target_met,
                });
            }
            let path = out_dir.join(format!("{}.brf.csv", sensor.name));
            write_atomic(&path, csv.as_bytes())?;
            sensors_json.push(SensorJson {
                name: sensor.name.clone(),
                kind: kind_name(&sensor.kind),
                spp: views.first().map_or(sensor.spp, |v| v.spp),
                width: 1,
                height: 1,
                table: Some(file_name(&path)),
                pose: None,
                views: views_json,
            });
            files.push(path);
            continue;
        }
        let fisheye = fisheye_of(&sensor.kind);
        // Per-pixel products of every view, then one thermal range per band over the sensor.
        let products: Vec<Vec<BandProducts>> = views
            .par_iter()
            .map(|v| {
                v.bands
                    .iter()
                    .enumerate()
                    .map(|(b, img)| {
                        band_products(names[b], img, tables[b].as_ref(), exp.band_centre[b])
                    })
                    .collect()
            })
            .collect();
        let ranges: Vec<Option<(f64, f64)>> = (0..names.len())
            .map(|b| {
                tables[b].as_ref()?;
                quicklook::thermal_range(
                    products
                        .iter()
                        .flat_map(|p| p[b].bt.as_deref().unwrap_or(&[]).iter()),
                )
            })
            .collect();
        // Every view's files, encoded in parallel (each file's bytes depend on its view only),
        // then written one by one.
        let ctx = SensorContext {
            out_dir,
            sensor,
            names: &names,
            ranges_um: &ranges_um,
            ranges: &ranges,
            rgb,
            frame,
            crs: exp.crs.as_ref(),
            geotiff: exp.geotiff,
        };
        let encoded: Vec<EncodedView> = views
            .par_iter()
            .zip(&products)
            .map(|(v, prods)| encode_view(&ctx, v, prods))
            .collect::<Result<_>>()?;
        let mut views_json = Vec::new();
        let first_row = summary.len();
        for (v, enc) in views.iter().zip(encoded) {
            let exr_path = enc.exr.0;
            write_atomic(&exr_path, &enc.exr.1)?;
            files.push(exr_path.clone());
            let mut tif_name = None;
            if let Some((path, tif)) = enc.tif {
                // The sidecar first, so that a complete .tif is never read without its CRS.
                let aux = PathBuf::from(format!("{}.aux.xml", path.display()));
                match &tif.aux_xml {
                    Some(xml) => {
                        write_atomic(&aux, xml)?;
                        files.push(aux);
                    }
                    None => remove_stale(&aux)?,
                }
                write_atomic(&path, &tif.tif)?;
                tif_name = Some(file_name(&path));
                files.push(path);
            }

            // Quick looks: the reflective one, or else the first thermal band's, as the main
            // picture, and one per thermal band.
            let main_png = out_dir.join(format!("{}.png", view_stem(&sensor.name, &v.view.label)));
            match (rgb, enc.reflective) {
                (Some(ch), Some(bytes)) => {
                    write_atomic(&main_png, &bytes)?;
                    let mut bands: Vec<String> = ch.iter().map(|&i| names[i].to_string()).collect();
                    bands.dedup();
                    quicklooks.push(QuicklookJson {
                        file: file_name(&main_png),
                        kind: "reflective",
                        bands,
                        brf_white: Some(quicklook::REFLECTIVE_WHITE),
                        gamma: Some(quicklook::GAMMA),
                        range_k: None,
                        colour_map: None,
                    });
                }
                _ => {
                    if let Some(t) = enc.thermal.first() {
                        write_atomic(&main_png, &t.bytes)?;
                        quicklooks.push(QuicklookJson {
                            file: file_name(&main_png),
                            kind: "thermal",
                            bands: vec![names[t.band].to_string()],
                            brf_white: None,
                            gamma: None,
                            range_k: Some([t.range.0, t.range.1]),
                            colour_map: Some("viridis"),
                        });
                    }
                }
            }
            if main_png.exists() {
                files.push(main_png);
            }
            for t in enc.thermal {
                write_atomic(&t.path, &t.bytes)?;
                quicklooks.push(QuicklookJson {
                    file: file_name(&t.path),
                    kind: "thermal",
                    bands: vec![names[t.band].to_string()],
                    brf_white: None,
                    gamma: None,
                    range_k: Some([t.range.0, t.range.1]),
                    colour_map: Some("viridis"),
                });
                files.push(t.path);
            }

            // Summary rows.
            for (b, img) in v.bands.iter().enumerate() {
                let (m, e) = img.image_mean();
                let row = |quantity, value, stderr| {
                    SummaryRow::new(&sensor.name, &v.view, names[b], (quantity, value, stderr))
                };
                let (quantity, value, se) = band_mean_value(tables[b].as_ref(), m, e);
                summary.push(row(quantity, value, se));
                if let (Some(t), true) = (&tables[b], exp.band_centre[b]) {
                    let tc = band_centre_temperature(t.range_um(), m);
                    let lc = 0.5 * (t.range_um()[0] + t.range_um()[1]);
                    summary.push(row(Quantity::BtBandCentre, tc, e / planck_dt(lc, tc)));
                }
            }
            nodata_total += v.nodata;
            let (spp_used, target, achieved_error, target_met) = view_fields(sensor, v);
            views_json.push(ViewJson {
                label: v.view.label.clone(),
                signed_zenith: v.view.signed_zenith_deg,
                zenith: v.view.zenith_deg,
                azimuth: v.view.azimuth_deg,
                nodata_pixels: v.nodata,
                exr: file_name(&exr_path),
                map: MapGrid::of(&sensor.kind, frame, v.width, v.height)
                    .map(|g| MapJson::of(&g, tif_name, exp.crs.as_ref().map(|c| c.to_string()))),
                spp_used,
                target,
                achieved_error,
                target_met,
            });
        }
        // The gap fraction per zenith ring of a fisheye.
        let mut table = None;
        if let (Some((fish, rings)), Some(gap)) =
            (fisheye, views.first().and_then(|v| v.gap.as_ref()))
        {
            let mut csv =
                String::from("ring,zenith_lo_deg,zenith_hi_deg,pixels,gap_fraction,stderr\n");
            for (k, r) in sylva_render::rounds::gap_rings(&fish, rings, gap)
                .iter()
                .enumerate()
            {
                csv.push_str(&format!(
                    "{k},{},{},{},{},{}\n",
                    csv_number(r.zenith_lo_deg),
                    csv_number(r.zenith_hi_deg),
                    r.pixels,
                    csv_number(r.gap_fraction),
                    csv_number(r.stderr)
                ));
            }
            let path = out_dir.join(format!("{}.gap.csv", sensor.name));
            write_atomic(&path, csv.as_bytes())?;
            table = Some(file_name(&path));
            files.push(path);
        }
        // Directional anisotropy of thermal bands over a sweep.
        if views.len() > 1 && views.iter().all(|v| v.view.signed_zenith_deg.is_some()) {
            for b in 0..names.len() {
                if tables[b].is_none() {
                    continue;
                }
                let da = anisotropy_rows(&summary[first_row..], names[b]);
                summary.extend(da);
            }
        }
        sensors_json.push(SensorJson {
            name: sensor.name.clone(),
            kind: kind_name(&sensor.kind),
            spp: views.first().map_or(sensor.spp, |v| v.spp),
            width: views.first().map_or(0, |v| v.width),
            height: views.first().map_or(0, |v| v.height),
            table,
            pose: CameraPose::of(&sensor.kind),
            views: views_json,
        });
    }

    // summary.csv
    let mut csv = String::from("sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n");
    for r in &summary {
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
    let csv_path = out_dir.join("summary.csv");
    write_atomic(&csv_path, csv.as_bytes())?;
    files.push(csv_path);

    // run.json, last.
    let mut timings: Vec<TimingJson> = extra
        .timings
        .iter()
        .chain(&render.timings)
        .map(|t| TimingJson {
            stage: t.stage.clone(),
            seconds: t.seconds,
        })
        .collect();
    timings.push(TimingJson {
        stage: "write_outputs".into(),
        seconds: started.elapsed().as_secs_f64(),
    });
    let run = RunJson {
        sylva_version: env!("CARGO_PKG_VERSION"),
        experiment: ExpJson {
            name: &exp.name,
            file: exp.file.display().to_string(),
            hash: &exp.hash,
        },
        scene_hash,
        scene_file: extra.scene_file.as_ref().map(|p| p.display().to_string()),
        origin: extra.origin,
        crs: exp.crs.as_ref().map(|c| c.to_string()),
        backend: &render.backend,
        backend_requested: extra.backend_requested.as_deref(),
        device: &render.device,
        seed: exp.seed,
        spp_override: extra.spp_override,
        min_depth: exp.min_depth,
        max_depth: exp.max_depth,
        sensors: sensors_json,
        nodata_pixels: nodata_total,
        rays: render.rays,
        stages_seconds: timings
            .iter()
            .filter(|t| sylva_render::TOP_LEVEL_STAGES.contains(&t.stage.as_str()))
            .map(|t| t.seconds)
            .sum(),
        wall_seconds: extra.process_started.map(|t| t.elapsed().as_secs_f64()),
        timings,
        quicklooks,
        notes: &extra.notes,
    };
    let json_path = out_dir.join("run.json");
    let mut json = serde_json::to_string_pretty(&run).map_err(|e| Error::Output {
        path: json_path.clone(),
        message: e.to_string(),
    })?;
    json.push('\n');
    write_atomic(&json_path, json.as_bytes())?;
    files.push(json_path);

    Ok(OutputReport {
        out_dir: out_dir.to_path_buf(),
        files,
        summary,
        nodata: nodata_total,
        removed_temporaries,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn exr_bytes_do_not_depend_on_the_threads() {
        let (w, h) = (300u32, 257u32);
        let mut x = 12345u32;
        let mut noise = || {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (x >> 8) as f32 / (1 << 24) as f32
        };
        let channels: Vec<(String, Vec<f32>)> = ["red", "red.stderr", "nir"]
            .iter()
            .map(|n| (n.to_string(), (0..w * h).map(|_| noise()).collect()))
            .collect();
        assert!(w as u64 * h as u64 >= super::PARALLEL_EXR_PIXELS);
        let attr = [("sylva.georef", "{\"crs\": \"EPSG:32650\"}")];
        let one = super::encode_exr_with(w, h, &channels, &attr, false).unwrap();
        let many = super::encode_exr_with(w, h, &channels, &attr, true).unwrap();
        assert!(one.len() > 100_000, "{}", one.len());
        assert!(one == many, "parallel EXR bytes differ");
        assert!(super::encode_exr(w, h, &channels, &attr).unwrap() == one);
        assert!(super::encode_exr(w, h, &channels, &[attr[0], attr[0]]).is_err());
    }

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
    fn stems_carry_the_view_label() {
        assert_eq!(view_stem("nadir", ""), "nadir");
        assert_eq!(view_stem("pp", "vz-05"), "pp_vz-05");
    }
}
