//! Output files of a run (EXPERIMENTS.md, "Outputs"), serialised from a [`RunResult`]:
//! `SENSOR.exr`, `summary.csv`, `run.json` and `SENSOR.png`, plus `SENSOR.tif` for
//! orthographic views (maps, see [`crate::geotiff`]), `SENSOR.gap.csv` for fisheyes and
//! `SENSOR.brf.csv` for directional-BRF sensors, all written atomically ([`crate::atomic`]).
//!
//! Order: images first (encoded in parallel, each written as soon as it is encoded), then
//! `summary.csv`, then `run.json` last, so a folder with `run.json` is a complete run. Every file but `run.json` (which holds timings) is a pure function of the
//! experiment and the render, byte for byte.

use crate::atomic::{write_atomic, RunFolder};
use crate::error::{Error, Result};
use crate::exr_file::encode_exr;
use crate::georef::CameraPose;
use crate::geotiff::{encode_geotiff, EncodedGeoTiff, GeoBand};
use crate::metadata::{MapMeta, TimingMeta};
use crate::quicklook;
use crate::results::{Look, RunResult, SensorResult, ViewResult};
use crate::summary::{summary_csv, SummaryRow};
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

/// The EXR header attribute holding a view's georeferencing and channel units as JSON.
pub const GEOREF_ATTRIBUTE: &str = "sylva.georef";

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

/// One output file encoded in memory: its path and its bytes.
type Encoded = (PathBuf, Vec<u8>);

/// A file (or files with the same bytes) of the run that is encoded on its own.
#[derive(Clone, Copy)]
enum Job<'a> {
    /// A view's EXR.
    Exr(&'a SensorResult, &'a ViewResult),
    /// An orthographic view's GeoTIFF and its sidecar.
    Tif(&'a ViewResult),
    /// A quick look of a view, to every file that shows it.
    Look(&'a ViewResult, Look),
    /// A sensor's table.
    Table(&'a SensorResult),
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
    let channels: Vec<(&str, &[f32])> = v
        .channels()
        .map(|(_, c)| (c.name.as_str(), c.values.as_slice()))
        .collect();
    encode_exr(
        v.width,
        v.height,
        &channels,
        &[(GEOREF_ATTRIBUTE, attribute.as_str())],
        result.metadata.output.exr_compression,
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

/// Every file of the run but `summary.csv` and `run.json`, as jobs in writing order: per
/// sensor, per view its EXR, GeoTIFF and quick looks (each look once, even where two files
/// show it), then the sensor's table.
fn jobs(result: &RunResult) -> Vec<Job<'_>> {
    let mut jobs = Vec::new();
    for sensor in &result.sensors {
        for v in &sensor.views {
            if v.exr_file.is_some() {
                jobs.push(Job::Exr(sensor, v));
            }
            if v.map.is_some() && v.tif_file.is_some() {
                jobs.push(Job::Tif(v));
            }
            let mut looks: Vec<Look> = Vec::new();
            for q in &v.quicklooks {
                if !looks.contains(&q.look) {
                    looks.push(q.look);
                    jobs.push(Job::Look(v, q.look));
                }
            }
        }
        if sensor.table.is_some() && sensor.table_file.is_some() {
            jobs.push(Job::Table(sensor));
        }
    }
    jobs
}

/// The files of `job` in `out_dir`, encoded, in writing order (a GeoTIFF's sidecar before
/// it, so that a complete `.tif` is never read without its CRS).
fn encode_job(result: &RunResult, job: Job, out_dir: &Path) -> Result<Vec<Encoded>> {
    Ok(match job {
        Job::Exr(sensor, v) => {
            let path = out_dir.join(v.exr_file.as_deref().unwrap_or_default());
            let bytes = encode_view_exr(result, sensor, v, &path)?;
            vec![(path, bytes)]
        }
        Job::Tif(v) => {
            let path = out_dir.join(v.tif_file.as_deref().unwrap_or_default());
            let aux = PathBuf::from(format!("{}.aux.xml", path.display()));
            let Some(tif) = encode_view_tif(result, v, &path)? else {
                return Ok(Vec::new());
            };
            let mut files = Vec::new();
            match tif.aux_xml {
                Some(xml) => files.push((aux, xml)),
                // A sidecar an earlier run left would override the new file's CRS.
                None => remove_stale(&aux)?,
            }
            files.push((path, tif.tif));
            files
        }
        Job::Look(v, look) => {
            let mut files: Vec<PathBuf> = v
                .quicklooks
                .iter()
                .filter(|q| q.look == look)
                .map(|q| out_dir.join(&q.file))
                .collect();
            let bytes = encode_look(v, look, &files[0])?;
            let last = files.pop().expect("a look has a file");
            let mut out: Vec<Encoded> = files.into_iter().map(|p| (p, bytes.clone())).collect();
            out.push((last, bytes));
            out
        }
        Job::Table(sensor) => match (&sensor.table, &sensor.table_file) {
            (Some(table), Some(file)) => {
                vec![(out_dir.join(file), table.csv().into_bytes())]
            }
            _ => Vec::new(),
        },
    })
}

/// Encodes every file of the run but `summary.csv` and `run.json`, one after another in
/// writing order ([`jobs`]: a view's EXR, its largest file, first), each on rayon's whole pool
/// (its blocks, strips or rows in parallel), while one thread writes each file atomically as
/// soon as it is encoded, so that waiting for the disk overlaps encoding and only the last,
/// small file's write is left at the end; returns their paths in writing order. (Encoding the
/// files themselves in parallel was slower on 2 cores: docs/BENCHMARKS.md, issue 17.)
fn write_files(result: &RunResult, out_dir: &Path) -> Result<Vec<PathBuf>> {
    let jobs = jobs(result);
    std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::channel::<Encoded>();
        let writer = scope.spawn(move || -> Result<()> {
            for (path, bytes) in rx {
                write_atomic(&path, &bytes)?;
            }
            Ok(())
        });
        let encoded: Result<Vec<Vec<PathBuf>>> = jobs
            .iter()
            .map(|&job| {
                let files = encode_job(result, job, out_dir)?;
                let paths = files.iter().map(|(p, _)| p.clone()).collect();
                for file in files {
                    // A failed send means the writer stopped at an error, which it returns.
                    let _ = tx.send(file);
                }
                Ok(paths)
            })
            .collect();
        drop(tx);
        let written = crate::run::joined(writer);
        let paths = encoded?;
        written?;
        Ok(paths.into_iter().flatten().collect())
    })
}

/// Writes `run.json` from the result's metadata, with the `write_outputs` stage (computing the
/// result and writing its files, `started` being when writing began) added last.
fn write_run_json(result: &RunResult, started: std::time::Instant, path: &Path) -> Result<()> {
    let mut meta = result.metadata.clone();
    let mut timings = std::mem::take(&mut meta.timings);
    timings.push(TimingMeta {
        stage: "write_outputs".into(),
        seconds: result.compute_seconds + started.elapsed().as_secs_f64(),
        during: None,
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
    let mut files = write_files(result, out_dir)?;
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
