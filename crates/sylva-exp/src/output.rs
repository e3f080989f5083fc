//! Output files of a run (EXPERIMENTS.md, "Outputs"), serialised from a [`RunResult`]:
//! `SENSOR.exr`, `summary.csv`, `run.json` and `SENSOR.png`, plus `SENSOR.tif` for
//! orthographic views (maps, see [`crate::geotiff`]), `SENSOR.gap.csv` for fisheyes and
//! `SENSOR.brf.csv` for directional-BRF sensors, all written atomically ([`crate::atomic`]).
//!
//! Order: images first, then `summary.csv`, then `run.json` last, so a folder with `run.json` is
//! a complete run. Every file but `run.json` (which holds timings) is a pure function of the
//! experiment and the render, byte for byte.

use crate::atomic::{write_atomic, RunFolder};
use crate::error::{Error, Result};
use crate::georef::CameraPose;
use crate::geotiff::{encode_geotiff, EncodedGeoTiff, GeoBand};
use crate::metadata::{MapMeta, TimingMeta};
use crate::quicklook;
use crate::results::{Look, RunResult, SensorResult, ViewResult};
use crate::summary::{summary_csv, SummaryRow};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub use crate::results::view_stem;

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

/// The georeferencing of a view as the EXR header (`sylva.georef`) holds it.
#[derive(Clone, Debug, Serialize)]
struct GeorefJson {
    /// The experiment's CRS (`EPSG:N` or WKT).
    crs: Option<String>,
    /// World coordinates of the scene's local origin (m).
    scene_origin: [f64; 3],
    /// Orthographic views: the map.
    #[serde(skip_serializing_if = "Option::is_none")]
    map: Option<MapMeta>,
    /// Cameras: the pose (world).
    #[serde(skip_serializing_if = "Option::is_none")]
    pose: Option<CameraPose>,
    /// The EXR's channels.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    channels: Vec<ChannelJson>,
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

/// One view's files, encoded (path and bytes, in writing order): the EXR, the GeoTIFF's
/// sidecar and the GeoTIFF, the quick looks.
struct EncodedView {
    exr: Option<(PathBuf, Vec<u8>)>,
    /// The GeoTIFF of an orthographic view (and its sidecar), unless switched off.
    tif: Option<(PathBuf, EncodedGeoTiff)>,
    /// The quick looks.
    pngs: Vec<(PathBuf, Vec<u8>)>,
}

/// The EXR of view `v` of `sensor`: its channels, and its georeferencing as the header's
/// one attribute.
fn encode_view_exr(
    result: &RunResult,
    sensor: &SensorResult,
    v: &ViewResult,
    path: &Path,
) -> Result<Vec<u8>> {
    let out_err = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    let georef = GeorefJson {
        crs: result.crs.as_ref().map(|c| c.to_string()),
        scene_origin: result.origin,
        map: v.map.as_ref().map(|g| MapMeta::of(g, None, None)),
        pose: sensor.pose.clone(),
        channels: v
            .channels()
            .map(|(b, c)| ChannelJson {
                name: c.name.clone(),
                unit: c.unit,
                band: b.map(|b| b.band.clone()),
                wavelength_um: b.and_then(|b| b.wavelength_um),
            })
            .collect(),
    };
    let attribute = serde_json::to_string(&georef).map_err(|e| out_err(e.to_string()))?;
    let channels: Vec<(String, Vec<f32>)> = v
        .channels()
        .map(|(_, c)| (c.name.clone(), c.values.clone()))
        .collect();
    encode_exr(
        v.width,
        v.height,
        &channels,
        &[(GEOREF_ATTRIBUTE, attribute.as_str())],
    )
    .map_err(out_err)
}

/// The GeoTIFF of an orthographic view: each band's value and standard error.
fn encode_view_tif(
    result: &RunResult,
    v: &ViewResult,
    path: &Path,
) -> Result<Option<EncodedGeoTiff>> {
    let (Some(grid), Some(_)) = (&v.map, &v.tif_file) else {
        return Ok(None);
    };
    let bands: Vec<GeoBand> = v
        .bands
        .iter()
        .flat_map(|b| {
            b.channels[..2].iter().map(move |c| GeoBand {
                name: &c.name,
                unit: c.unit,
                wavelength_um: b.wavelength_um,
                values: &c.values,
            })
        })
        .collect();
    encode_geotiff(grid, result.crs.as_ref(), &bands)
        .map(Some)
        .map_err(|message| Error::Output {
            path: path.to_path_buf(),
            message,
        })
}

/// The quick look `look` of view `v`.
fn encode_look(v: &ViewResult, look: Look, path: &Path) -> Result<Vec<u8>> {
    let bytes = match look {
        Look::Reflective { rgb } => {
            let c = |i: usize| v.bands[rgb[i]].value();
            quicklook::reflective_png(v.width, v.height, [c(0), c(1), c(2)])
        }
        Look::Thermal { band, range_k } => {
            quicklook::thermal_png(v.width, v.height, v.bands[band].value(), range_k)
        }
    };
    bytes.map_err(|message| Error::Output {
        path: path.to_path_buf(),
        message,
    })
}

/// Encodes view `v` of `sensor` into its files in `out_dir`: the EXR, the GeoTIFF and the
/// quick looks side by side (each look once, even where two files show it).
fn encode_view(
    result: &RunResult,
    sensor: &SensorResult,
    v: &ViewResult,
    out_dir: &Path,
) -> Result<EncodedView> {
    let exr_path = v.exr_file.as_ref().map(|f| out_dir.join(f));
    let tif_path = v.tif_file.as_ref().map(|f| out_dir.join(f));
    let mut looks: Vec<Look> = Vec::new();
    for q in &v.quicklooks {
        if !looks.contains(&q.look) {
            looks.push(q.look);
        }
    }
    let ((exr, tif), encoded) = rayon::join(
        || {
            rayon::join(
                || {
                    exr_path
                        .as_ref()
                        .map(|p| encode_view_exr(result, sensor, v, p).map(|b| (p.clone(), b)))
                        .transpose()
                },
                || match &tif_path {
                    Some(p) => encode_view_tif(result, v, p).map(|t| t.map(|t| (p.clone(), t))),
                    None => Ok(None),
                },
            )
        },
        || {
            looks
                .par_iter()
                .map(|&look| {
                    let file = &v
                        .quicklooks
                        .iter()
                        .find(|q| q.look == look)
                        .expect("listed")
                        .file;
                    encode_look(v, look, &out_dir.join(file))
                })
                .collect::<Result<Vec<Vec<u8>>>>()
        },
    );
    let encoded = encoded?;
    let pngs = v
        .quicklooks
        .iter()
        .map(|q| {
            let i = looks.iter().position(|l| *l == q.look).expect("encoded");
            (out_dir.join(&q.file), encoded[i].clone())
        })
        .collect();
    Ok(EncodedView {
        exr: exr?,
        tif: tif?,
        pngs,
    })
}

/// Writes the image files of every view of image sensor `sensor` (EXR, GeoTIFF with its
/// sidecar, quick looks), encoded in parallel and written one by one; returns their paths.
fn write_view_files(
    result: &RunResult,
    sensor: &SensorResult,
    out_dir: &Path,
) -> Result<Vec<PathBuf>> {
    let encoded: Vec<EncodedView> = sensor
        .views
        .par_iter()
        .map(|v| encode_view(result, sensor, v, out_dir))
        .collect::<Result<_>>()?;
    let mut files = Vec::new();
    for enc in encoded {
        if let Some((path, bytes)) = enc.exr {
            write_atomic(&path, &bytes)?;
            files.push(path);
        }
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
            files.push(path);
        }
        for (path, bytes) in enc.pngs {
            write_atomic(&path, &bytes)?;
            files.push(path);
        }
    }
    Ok(files)
}

/// Writes `run.json` from the result's metadata, with the `write_outputs` stage (computing the
/// result and writing its files, `started` being when writing began) added last.
fn write_run_json(result: &RunResult, started: std::time::Instant, path: &Path) -> Result<()> {
    let mut meta = result.metadata.clone();
    let mut timings = std::mem::take(&mut meta.timings);
    timings.push(TimingMeta {
        stage: "write_outputs".into(),
        seconds: result.compute_seconds + started.elapsed().as_secs_f64(),
    });
    meta.set_timings(timings, result.process_started);
    let mut json = serde_json::to_string_pretty(&meta).map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    json.push('\n');
    write_atomic(path, json.as_bytes())
}

/// Writes every output of `result` as the run in folder `out_dir` (created if needed; an
/// earlier run there is replaced as a whole): per view `STEM.exr` and `STEM.png` (plus
/// `STEM.BAND.png` per thermal band; `STEM.tif` for orthographic views unless the
/// experiment's `geotiff` is off), per sensor its table, `summary.csv`, and `run.json` last.
/// Locks the folder first ([`crate::atomic::lock_output`]), then as [`write_outputs_to`].
///
/// # Errors
/// [`Error::Folder`] when the folder cannot hold the run; as [`write_outputs_to`].
pub fn write_outputs(result: &RunResult, out_dir: &Path) -> Result<OutputReport> {
    write_outputs_to(result, crate::atomic::lock_output(out_dir)?)
}

/// Writes every output of `result` into the staging folder of `folder` and swaps it into
/// place ([`RunFolder::commit`]): the destination holds the old run until the new one is
/// complete, then the new one, whole; files of the old run that this one does not write
/// (sensors it no longer has) go with it.
///
/// # Errors
/// [`Error::Output`] when an image cannot be encoded; [`Error::Io`] when a file cannot be
/// written; [`Error::Folder`] when the swap fails (the old run then stays).
pub fn write_outputs_to(result: &RunResult, mut folder: RunFolder) -> Result<OutputReport> {
    let started = std::time::Instant::now();
    let dest = folder.dest().to_path_buf();
    // The old run's temporaries (an interrupted write) leave with it.
    let removed_temporaries = count_temporaries(&dest);
    let out_dir = folder.staging()?.to_path_buf();
    let out_dir = out_dir.as_path();
    let mut files = Vec::new();
    for sensor in &result.sensors {
        files.extend(write_view_files(result, sensor, out_dir)?);
        if let (Some(table), Some(file)) = (&sensor.table, &sensor.table_file) {
            let path = out_dir.join(file);
            write_atomic(&path, table.csv().as_bytes())?;
            files.push(path);
        }
    }
    let csv_path = out_dir.join("summary.csv");
    write_atomic(&csv_path, summary_csv(&result.summary).as_bytes())?;
    files.push(csv_path);
    let json_path = out_dir.join(sylva_atomic::RUN_MARKER);
    write_run_json(result, started, &json_path)?;
    files.push(json_path);
    folder.commit()?;
    let files = files
        .iter()
        .map(|f| dest.join(f.strip_prefix(out_dir).unwrap_or(f)))
        .collect();
    Ok(OutputReport {
        out_dir: dest,
        files,
        summary: result.summary.clone(),
        nodata: result.metadata.nodata_pixels,
        removed_temporaries,
    })
}

/// Temporary files of an interrupted write in `dir` (none if it does not exist).
fn count_temporaries(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |entries| {
        entries
            .flatten()
            .filter(|e| sylva_atomic::is_temporary(&e.file_name().to_string_lossy()))
            .count()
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
}
