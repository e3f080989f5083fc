//! The run's metadata: the content of `run.json` as a struct ([`RunMetadata`]), which
//! [`crate::RunResult`] carries and `run.json` serialises, and [`RunInfo`], what the caller
//! adds to it (its timings, notes and options).

use crate::georef::{CameraPose, MapGrid};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use sylva_render::Timing;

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
    /// written as `origin`; [`crate::run::execute`] sets it from the scene.
    pub origin: Option<[f64; 3]>,
    /// When the process started, if the caller knows it: `run.json` then has `wall_seconds`
    /// from it to writing `run.json`, to compare with `stages_seconds`.
    pub process_started: Option<std::time::Instant>,
    /// Stages timed on another thread while one of the run's own ran (the backend's setup
    /// while the scene was generated, the scene's hash while it was rendered).
    pub concurrent: Vec<Concurrent>,
}

/// Stages timed on another thread while the caller's stage `during` ran: `run.json` lists
/// them after that stage, each marked `"during": STAGE`, and leaves them out of
/// `stages_seconds` ([`sylva_render::counts_in_total`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Concurrent {
    /// The stage they ran alongside (`generate`, `read_scene`, `render`).
    pub during: String,
    /// Their timings.
    pub timings: Vec<Timing>,
}

impl RunInfo {
    /// Its timings as `run.json` lists them: in order, each followed by the stages that ran
    /// alongside it ([`RunInfo::concurrent`]).
    pub fn timings_meta(&self) -> Vec<TimingMeta> {
        let mut out = Vec::with_capacity(self.timings.len());
        for t in &self.timings {
            out.push(TimingMeta::from(t));
            for c in self.concurrent.iter().filter(|c| c.during == t.stage) {
                out.extend(c.timings.iter().map(|ct| TimingMeta {
                    during: Some(c.during.clone()),
                    ..TimingMeta::from(ct)
                }));
            }
        }
        out
    }
}

/// The content of `run.json` (docs/EXPERIMENTS.md, "Outputs"); it serialises, field for
/// field, to that file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunMetadata {
    /// Sylva's version.
    pub sylva_version: String,
    /// The experiment.
    pub experiment: ExperimentMeta,
    /// [`sylva_scene::Scene::content_hash`] of the rendered scene.
    pub scene_hash: String,
    /// The scene file rendered, when the scene was read rather than generated.
    pub scene_file: Option<String>,
    /// World coordinates (m) of the scene's local origin: world = local + origin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub origin: Option<[f64; 3]>,
    /// The experiment's `crs:` (`EPSG:N` or the WKT as written), if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crs: Option<String>,
    /// The backend that rendered (`cpu`, `vulkan`).
    pub backend: String,
    /// The backend asked for (`auto`, `vulkan`, `cpu`), if the caller said.
    pub backend_requested: Option<String>,
    /// The device that rendered.
    pub device: String,
    /// The experiment's seed.
    pub seed: u64,
    /// The `--spp` override, if any.
    pub spp_override: Option<u32>,
    /// Russian roulette begins after this depth.
    pub min_depth: u32,
    /// Hard maximum of path vertices.
    pub max_depth: u32,
    /// Per sensor, its views and files.
    pub sensors: Vec<SensorMeta>,
    /// No-data pixels over all views.
    pub nodata_pixels: u64,
    /// Rays traced.
    pub rays: u64,
    /// Stage timings: the caller's, the renderer's, then `write_outputs` (once written).
    pub timings: Vec<TimingMeta>,
    /// The sum of the top-level stages ([`sylva_render::TOP_LEVEL_STAGES`]).
    pub stages_seconds: f64,
    /// Process start to writing `run.json` (or to computing the result, before it is
    /// written), when the caller knows the start.
    pub wall_seconds: Option<f64>,
    /// How the files were written (`output:` of the experiment).
    pub output: OutputMeta,
    /// The quick-look PNGs.
    pub quicklooks: Vec<QuicklookMeta>,
    /// The caller's notes.
    pub notes: Vec<String>,
    /// Each band's spectral response and the materials given by spectra or PROSPECT-D
    /// ([`crate::spectral::Spectral::to_json`]).
    pub spectral: serde_json::Value,
}

impl RunMetadata {
    /// Sets the timings and the sums derived from them: `stages_seconds` over the top-level
    /// stages that ran on their own ([`sylva_render::counts_in_total`]), and `wall_seconds`
    /// from `process_started` to now.
    pub fn set_timings(
        &mut self,
        timings: Vec<TimingMeta>,
        process_started: Option<std::time::Instant>,
    ) {
        self.stages_seconds = stages_total(&timings);
        self.timings = timings;
        self.wall_seconds = process_started.map(|t| t.elapsed().as_secs_f64());
    }
}

/// The sum of the stages that count in a run's total ([`sylva_render::counts_in_total`]).
fn stages_total(timings: &[TimingMeta]) -> f64 {
    timings
        .iter()
        .filter(|t| sylva_render::counts_in_total(&t.stage, t.during.as_deref()))
        .map(|t| t.seconds)
        .sum()
}

/// How a run's files were written: the experiment's `output:` options.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OutputMeta {
    /// The EXR files' compression (`none`, `rle`, `zips`, `zip`, `piz`).
    pub exr_compression: crate::exr_file::ExrCompression,
    /// Whether orthographic views were also written as GeoTIFF.
    pub geotiff: bool,
    /// Whether the quick-look PNGs were written.
    pub quicklooks: bool,
}

/// The experiment of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentMeta {
    /// Its name.
    pub name: String,
    /// Its file.
    pub file: String,
    /// BLAKE3 (hex) of the file's bytes.
    pub hash: String,
}

/// One sensor of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensorMeta {
    /// Its name.
    pub name: String,
    /// `orthographic`, `perspective`, `fisheye` or `brf`.
    pub kind: &'static str,
    /// Samples per pixel of its first view (with a target: as used).
    pub spp: u32,
    /// Image width of its first view.
    pub width: u32,
    /// Image height of its first view.
    pub height: u32,
    /// `SENSOR.gap.csv` (fisheye) or `SENSOR.brf.csv` (brf).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table: Option<String>,
    /// Cameras: the pose in world coordinates.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pose: Option<CameraPose>,
    /// Its views.
    pub views: Vec<ViewMeta>,
}

/// One view of a sensor.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewMeta {
    /// Its label (`vz+30`; empty for single-view sensors).
    pub label: String,
    /// Signed principal-plane zenith, for sweeps.
    pub signed_zenith: Option<f64>,
    /// View zenith (degrees).
    pub zenith: f64,
    /// View azimuth (degrees).
    pub azimuth: f64,
    /// No-data pixels.
    pub nodata_pixels: u64,
    /// The view's EXR file; empty for a `brf` sensor, which writes no images.
    pub exr: String,
    /// Orthographic views: the map (world footprint, pixel size, the GeoTIFF).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapMeta>,
    /// Samples per pixel used.
    pub spp_used: u32,
    /// The sensor's `stderr_target`, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<TargetMeta>,
    /// Per band, the achieved standard error in the target's unit (BRF or K): the image mean's,
    /// or with `per_pixel` the largest pixel's. `null` where a band has no valid pixel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub achieved_error: Option<BTreeMap<String, f64>>,
    /// Whether the target was met.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_met: Option<bool>,
}

/// A sensor's `stderr_target`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetMeta {
    /// Target standard error of BRF bands.
    pub brf: Option<f64>,
    /// Target standard error of thermal bands (K).
    pub bt: Option<f64>,
    /// Per pixel rather than of the image mean.
    pub per_pixel: bool,
    /// The cap of samples per pixel.
    pub max_spp: u32,
}

/// A stage's wall-clock time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimingMeta {
    /// Stage name.
    pub stage: String,
    /// Seconds.
    pub seconds: f64,
    /// The stage it ran alongside, on another thread, if any (then it is not in
    /// `stages_seconds`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub during: Option<String>,
}

impl From<&Timing> for TimingMeta {
    fn from(t: &Timing) -> TimingMeta {
        TimingMeta {
            stage: t.stage.clone(),
            seconds: t.seconds,
            during: None,
        }
    }
}

/// A quick-look PNG.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuicklookMeta {
    /// Its file.
    pub file: String,
    /// `reflective` or `thermal`.
    pub kind: &'static str,
    /// The bands shown.
    pub bands: Vec<String>,
    /// Reflective: BRF shown as white.
    pub brf_white: Option<f64>,
    /// Reflective: the display gamma.
    pub gamma: Option<f64>,
    /// Thermal: the colour scale's range (K).
    pub range_k: Option<[f64; 2]>,
    /// Thermal: the colour map.
    pub colour_map: Option<&'static str>,
}

/// The map of an orthographic view (world coordinates, m).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapMeta {
    /// The GeoTIFF file, unless switched off (run.json only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geotiff: Option<String>,
    /// The experiment's CRS (`EPSG:N` or WKT), which the coordinates are in (run.json only;
    /// the EXR's attribute gives it once for the file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crs: Option<String>,
    /// `[[west, east], [south, north]]`.
    pub footprint: [[f64; 2]; 2],
    /// North-west, north-east, south-east and south-west corners `[x, y]`.
    pub corners: [[f64; 2]; 4],
    /// Pixel width and height.
    pub resolution: [f64; 2],
    /// GDAL's geotransform: `[west, pixel width, 0, north, 0, −pixel height]`; row 0 is north.
    pub geotransform: [f64; 6],
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Height of the reference plane.
    pub z_ref: f64,
}

impl MapMeta {
    /// The map of grid `g`, naming its GeoTIFF and CRS where given.
    pub fn of(g: &MapGrid, geotiff: Option<String>, crs: Option<String>) -> MapMeta {
        MapMeta {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(stage: &str, seconds: f64) -> Timing {
        Timing {
            stage: stage.into(),
            seconds,
        }
    }

    #[test]
    fn stages_run_alongside_another_are_listed_after_it_and_left_out_of_the_total() {
        let info = RunInfo {
            timings: vec![
                timing("load", 0.5),
                timing("generate", 2.0),
                timing("backend_wait", 0.25),
            ],
            concurrent: vec![Concurrent {
                during: "generate".into(),
                timings: vec![
                    timing("vulkan_instance_device", 1.0),
                    timing("pipeline", 1.25),
                ],
            }],
            ..RunInfo::default()
        };
        let meta = info.timings_meta();
        let listed: Vec<(&str, Option<&str>)> = meta
            .iter()
            .map(|t| (t.stage.as_str(), t.during.as_deref()))
            .collect();
        assert_eq!(
            listed,
            [
                ("load", None),
                ("generate", None),
                ("vulkan_instance_device", Some("generate")),
                ("pipeline", Some("generate")),
                ("backend_wait", None),
            ]
        );
        // The caller's timeline: load, generate, then the wait for what was left of the setup.
        assert_eq!(stages_total(&meta), 2.75);
        // Without the overlap the same stages all count.
        let serial = RunInfo {
            concurrent: Vec::new(),
            timings: vec![timing("generate", 2.0), timing("pipeline", 1.25)],
            ..RunInfo::default()
        };
        assert_eq!(stages_total(&serial.timings_meta()), 3.25);
    }
}
