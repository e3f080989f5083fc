//! Running a sweep (or one shard of it) with the renderer the caller passes in, and the files a
//! run writes: `STEM.csv`, `STEM.parquet` and, last, `STEM.done.json`, where STEM is `sweep` for
//! a whole sweep and `shard-I-of-N` for a shard.

use crate::error::{Error, Result};
use crate::progress::SweepProgress;
use crate::sweep::{Shard, Sweep};
use crate::table::{Row, Table, META_POINTS, META_SHARD, META_SWEEP_HASH};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;
use sylva_exp::summary::band_tables;
use sylva_exp::{write_atomic, RunInfo, RunResult, SummaryRow};
use sylva_render::{NoProgress, Progress, Renderer, Timing};

/// Timing stages by which a renderer reports building an acceleration structure. A render
/// counts as an acceleration build when it reports a non-zero time for any of them; renderers
/// that reuse their structures report 0 s (the CPU renderer's `bvh_build`).
pub const ACCEL_STAGES: [&str; 4] = ["bvh_build", "blas_build", "tlas_build", "accel_build"];

/// Options of [`run_sweep`].
pub struct SweepOptions<'a> {
    /// Output folder of the table (and per-point images); `None` means the experiment's
    /// `output`.
    pub output: Option<PathBuf>,
    /// Run only this shard; `None` runs every point.
    pub shard: Option<Shard>,
    /// Samples per pixel for every sensor of every point instead of each sensor's `spp`.
    pub spp: Option<u32>,
    /// Write every point's images and outputs (in `points/point-NNNNNN/`); `None` means the
    /// sweep's `images:` (default false).
    pub images: Option<bool>,
    /// Skip the run when its done file says it finished with the same sweep hash (default true).
    pub resume: bool,
    /// Receives points done.
    pub progress: &'a dyn SweepProgress,
    /// Receives each render's progress.
    pub render_progress: &'a dyn Progress,
    /// What per-point `run.json` files carry (with images on).
    pub info: RunInfo,
}

impl Default for SweepOptions<'static> {
    fn default() -> Self {
        SweepOptions {
            output: None,
            shard: None,
            spp: None,
            images: None,
            resume: true,
            progress: &crate::progress::NoSweepProgress,
            render_progress: &NoProgress,
            info: RunInfo::default(),
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepReport {
    /// The output folder.
    pub out_dir: PathBuf,
    /// The shard run, if any.
    pub shard: Option<Shard>,
    /// True when the run found its done file with the same sweep hash and skipped (resume);
    /// the table is then the one read back from its CSV.
    pub skipped: bool,
    /// The points of this run.
    pub points: Range<usize>,
    /// The table of those points.
    pub table: Table,
    /// The files written, in writing order (done file last); empty when skipped.
    pub files: Vec<PathBuf>,
    /// Scenes built (a point whose geometry equals the previous point's reuses the scene).
    pub scene_builds: usize,
    /// Renders that built an acceleration structure (see [`ACCEL_STAGES`]).
    pub accel_builds: usize,
    /// Renders done.
    pub renders: usize,
    /// Rays traced over all renders.
    pub rays: u64,
    /// Seconds per stage: `generate` (scene builds), `render`, `outputs` (summaries, images),
    /// `write_table`, then the renderer's own stages summed over points.
    pub timings: Vec<Timing>,
    /// The sweep hash the files carry: the sweep's content and the `--spp` override.
    pub sweep_hash: String,
    /// What went wrong on the way and was recovered from (a device lost mid-sweep, whose
    /// points other devices rendered).
    pub notes: Vec<String>,
}

/// The done file of a run, written last: its presence means the table files are complete.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DoneFile {
    /// Sylva's version.
    pub sylva_version: String,
    /// The sweep file.
    pub experiment: String,
    /// The sweep hash ([`SweepReport::sweep_hash`]).
    pub sweep_hash: String,
    /// The shard index (0-based), or `None` for a whole sweep or a merge.
    pub shard: Option<usize>,
    /// Number of shards (1 for a whole sweep or a merge).
    pub shards: usize,
    /// Points of the whole sweep.
    pub points_total: usize,
    /// The points of this file, as half-open ranges `[start, end)`.
    pub points: Vec<[usize; 2]>,
    /// Parameter names.
    pub parameters: Vec<String>,
    /// Rows of the table.
    pub rows: usize,
    /// The table files, relative to the done file's folder.
    pub files: Vec<String>,
    /// The `--spp` override, if any.
    pub spp_override: Option<u32>,
    /// Scenes built.
    pub scene_builds: usize,
    /// Renders that built an acceleration structure.
    pub accel_builds: usize,
    /// Backend used (`cpu`, `vulkan`), or `merge`.
    pub backend: String,
    /// Device.
    pub device: String,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
    /// What went wrong and was recovered from (a device lost mid-sweep); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// File stem of a run's outputs: `sweep`, or `shard-I-of-N`.
pub fn stem(shard: Option<Shard>) -> String {
    shard.map_or_else(|| "sweep".to_string(), |s| s.stem())
}

/// The sweep hash that a run's files carry: the sweep's [`Sweep::hash`] and the `--spp`
/// override (which changes the numbers).
pub fn sweep_hash(sweep: &Sweep, spp: Option<u32>) -> String {
    let mut h = blake3::Hasher::new();
    h.update(sweep.hash.as_bytes());
    match spp {
        Some(n) => h.update(&[1]).update(&n.to_le_bytes()),
        None => h.update(&[0]),
    };
    h.finalize().to_hex().to_string()
}

/// Reads a done file.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, [`Error::Table`] when it is not a done file.
pub fn read_done(path: &Path) -> Result<DoneFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Table {
        path: path.to_path_buf(),
        message: format!("not a sweep done file: {e}"),
    })
}

/// Writes the table as `STEM.csv` and `STEM.parquet` and then `STEM.done.json`, each
/// atomically; returns the three paths.
pub(crate) fn write_table_files(
    dir: &Path,
    stem: &str,
    table: &Table,
    done: &DoneFile,
) -> Result<Vec<PathBuf>> {
    let csv = dir.join(format!("{stem}.csv"));
    write_atomic(&csv, table.to_csv().as_bytes())?;
    let pq = dir.join(format!("{stem}.parquet"));
    let mut meta = vec![
        (META_SWEEP_HASH.to_string(), done.sweep_hash.clone()),
        (META_POINTS.to_string(), done.points_total.to_string()),
    ];
    if let Some(i) = done.shard {
        meta.push((META_SHARD.to_string(), format!("{i}/{}", done.shards)));
    }
    write_atomic(&pq, &table.to_parquet(&meta, &pq)?)?;
    let done_path = dir.join(format!("{stem}.done.json"));
    let mut json = serde_json::to_string_pretty(done).map_err(|e| Error::Table {
        path: done_path.clone(),
        message: e.to_string(),
    })?;
    json.push('\n');
    write_atomic(&done_path, json.as_bytes())?;
    Ok(vec![csv, pq, done_path])
}

/// The table rows of point `point` with parameter `values` from its summary rows.
pub fn table_rows(point: usize, values: &[f64], summary: &[SummaryRow]) -> Vec<Row> {
    summary
        .iter()
        .map(|r| Row {
            point: point as u64,
            values: values.to_vec(),
            sensor: r.sensor.clone(),
            view_zenith: r.view_zenith,
            view_azimuth: r.view_azimuth,
            band: r.band.clone(),
            quantity: r.quantity.as_str().to_string(),
            value: r.value,
            stderr: r.stderr,
        })
        .collect()
}

/// The folder of point `k`'s images and outputs (with images on): `points/point-NNNNNN`.
pub fn point_dir(out_dir: &Path, k: usize) -> PathBuf {
    out_dir.join("points").join(format!("point-{k:06}"))
}

/// Runs every point of `sweep` (or of `opts.shard`) with `renderer` and writes the table.
///
/// Points run in order; the scene is built only when a point's geometry (its `scene:` keys and
/// seed) differs from the previous point's, else the previous scene is reused with the point's
/// materials; the renderer may then reuse its acceleration structures too (the CPU renderer
/// does, keyed by [`Scene::geometry_hash`]). Each point renders with the experiment's seed, so
/// its rows are exactly those of a plain run of [`Sweep::point_yaml`].
///
/// With `opts.resume`, a run whose done file exists with the same sweep hash, shard and table
/// files is skipped (its table is read back). Otherwise any old done file is removed first, and
/// the new one is written after the CSV and Parquet tables, so that a killed run leaves no done
/// file and reruns in full.
///
/// [`crate::run_sweep_on`] runs the same points on several devices at once.
///
/// # Errors
/// [`Error::Point`] when a point fails to build or render (naming the point and its values);
/// [`Error::Io`] / [`Error::Table`] when a file cannot be written; output errors of
/// [`sylva_exp::write_outputs`] with images on.
pub fn run_sweep(
    sweep: &Sweep,
    renderer: &mut dyn Renderer,
    opts: &SweepOptions<'_>,
) -> Result<SweepReport> {
    let run = match Prepared::new(sweep, opts)? {
        Ok(run) => run,
        Err(skipped) => return Ok(skipped),
    };
    let n = run.points.len();
    opts.progress.start(n);
    let mut runner = PointRunner::default();
    let mut rows = Vec::new();
    for (done, k) in run.points.clone().enumerate() {
        let point_rows = runner
            .run_point(sweep, k, renderer, &run.settings, opts.render_progress)
            .map_err(PointFailure::into_error)?;
        rows.extend(point_rows);
        opts.progress.point_done(done + 1, n, run.started.elapsed());
    }
    opts.progress.finish();
    if runner.stats.backend.is_empty() {
        runner.stats.backend = renderer.backend().to_string();
    }
    run.finish(sweep, rows, runner.stats, Vec::new())
}

/// What every point of a run needs besides the renderer: shared by the threads of a
/// multi-device run.
#[derive(Clone, Debug)]
pub(crate) struct PointSettings {
    /// The run's output folder (points' images go below it).
    pub out_dir: PathBuf,
    /// The `--spp` override.
    pub spp: Option<u32>,
    /// Whether each point writes its images and outputs.
    pub images: bool,
    /// What per-point `run.json` files carry.
    pub info: RunInfo,
}

/// A run that is not skipped, after its output folder is made and its old done file removed.
pub(crate) struct Prepared {
    pub started: Instant,
    pub points: Range<usize>,
    pub settings: PointSettings,
    stem: String,
    shard: Option<Shard>,
    hash: String,
    parameters: Vec<String>,
}

impl Prepared {
    /// Prepares the run of `opts`, or returns the report of a finished run that resume skips.
    pub fn new(
        sweep: &Sweep,
        opts: &SweepOptions<'_>,
    ) -> Result<std::result::Result<Prepared, SweepReport>> {
        let started = Instant::now();
        let out_dir = opts
            .output
            .clone()
            .unwrap_or_else(|| sweep.base.output.clone());
        let stem = stem(opts.shard);
        let points = opts.shard.map_or(0..sweep.len(), |s| s.points(sweep.len()));
        let hash = sweep_hash(sweep, opts.spp);
        let done_path = out_dir.join(format!("{stem}.done.json"));
        let csv_path = out_dir.join(format!("{stem}.csv"));
        let pq_path = out_dir.join(format!("{stem}.parquet"));
        let parameters: Vec<String> = sweep
            .parameter_names()
            .iter()
            .map(|s| s.to_string())
            .collect();

        // Resume: a finished run of the same sweep is skipped.
        if opts.resume {
            if let Ok(done) = read_done(&done_path) {
                let same = done.sweep_hash == hash
                    && done.shard == opts.shard.map(|s| s.index)
                    && done.shards == opts.shard.map_or(1, |s| s.count);
                if same && pq_path.is_file() {
                    if let Ok(text) = std::fs::read_to_string(&csv_path) {
                        if let Ok(table) = Table::from_csv(&text, &csv_path) {
                            return Ok(Err(SweepReport {
                                out_dir,
                                shard: opts.shard,
                                skipped: true,
                                points,
                                table,
                                files: Vec::new(),
                                scene_builds: 0,
                                accel_builds: 0,
                                renders: 0,
                                rays: 0,
                                timings: Vec::new(),
                                sweep_hash: hash,
                                notes: Vec::new(),
                            }));
                        }
                    }
                }
            }
        }
        std::fs::create_dir_all(&out_dir).map_err(|source| Error::Io {
            path: out_dir.clone(),
            source,
        })?;
        match std::fs::remove_file(&done_path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(Error::Io {
                    path: done_path,
                    source,
                })
            }
        }
        let mut info = opts.info.clone();
        if info.spp_override.is_none() {
            info.spp_override = opts.spp;
        }
        Ok(Ok(Prepared {
            started,
            points,
            settings: PointSettings {
                out_dir,
                spp: opts.spp,
                images: opts.images.unwrap_or(sweep.images),
                info,
            },
            stem,
            shard: opts.shard,
            hash,
            parameters,
        }))
    }

    /// Writes the table of `rows` (in point order) and the done file, last.
    pub fn finish(
        self,
        sweep: &Sweep,
        rows: Vec<Row>,
        stats: RunStats,
        notes: Vec<String>,
    ) -> Result<SweepReport> {
        let t = Instant::now();
        let table = Table {
            parameters: self.parameters,
            rows,
        };
        let out_dir = self.settings.out_dir;
        let done = DoneFile {
            sylva_version: env!("CARGO_PKG_VERSION").to_string(),
            experiment: sweep.file.display().to_string(),
            sweep_hash: self.hash.clone(),
            shard: self.shard.map(|s| s.index),
            shards: self.shard.map_or(1, |s| s.count),
            points_total: sweep.len(),
            points: vec![[self.points.start, self.points.end]],
            parameters: table.parameters.clone(),
            rows: table.rows.len(),
            files: vec![
                format!("{}.csv", self.stem),
                format!("{}.parquet", self.stem),
            ],
            spp_override: self.settings.spp,
            scene_builds: stats.scene_builds,
            accel_builds: stats.accel_builds,
            backend: stats.backend.clone(),
            device: stats.device.clone(),
            seconds: self.started.elapsed().as_secs_f64(),
            notes: notes.clone(),
        };
        let files = write_table_files(&out_dir, &self.stem, &table, &done)?;
        let t_write = t.elapsed().as_secs_f64();
        let timing = |stage: &str, seconds| Timing {
            stage: stage.to_string(),
            seconds,
        };
        let mut timings = vec![
            timing("generate", stats.t_generate),
            timing("render", stats.t_render),
            timing("outputs", stats.t_outputs),
            timing("write_table", t_write),
        ];
        timings.extend(stats.stages.iter().map(|(s, secs)| timing(s, *secs)));
        Ok(SweepReport {
            out_dir,
            shard: self.shard,
            skipped: false,
            points: self.points,
            table,
            files,
            scene_builds: stats.scene_builds,
            accel_builds: stats.accel_builds,
            renders: stats.renders,
            rays: stats.rays,
            timings,
            sweep_hash: self.hash,
            notes,
        })
    }
}

/// What the points of a run did, summed over points (and over devices).
#[derive(Clone, Debug, Default)]
pub(crate) struct RunStats {
    pub scene_builds: usize,
    pub accel_builds: usize,
    pub renders: usize,
    pub rays: u64,
    pub t_generate: f64,
    pub t_render: f64,
    pub t_outputs: f64,
    /// The renderers' own stages, in the order first seen.
    pub stages: Vec<(String, f64)>,
    pub backend: String,
    pub device: String,
}

impl RunStats {
    fn add_stage(&mut self, stage: &str, seconds: f64) {
        match self.stages.iter_mut().find(|(s, _)| s == stage) {
            Some((_, t)) => *t += seconds,
            None => self.stages.push((stage.to_string(), seconds)),
        }
    }

    /// Adds `other`'s counts and seconds; devices are listed once each, joined by ` + `.
    pub fn merge(&mut self, other: &RunStats) {
        self.scene_builds += other.scene_builds;
        self.accel_builds += other.accel_builds;
        self.renders += other.renders;
        self.rays += other.rays;
        self.t_generate += other.t_generate;
        self.t_render += other.t_render;
        self.t_outputs += other.t_outputs;
        for (s, t) in &other.stages {
            self.add_stage(s, *t);
        }
        if self.backend.is_empty() {
            self.backend = other.backend.clone();
        }
        if !other.device.is_empty() && !self.device.split(" + ").any(|d| d == other.device) {
            if !self.device.is_empty() {
                self.device.push_str(" + ");
            }
            self.device.push_str(&other.device);
        }
    }
}

/// Why a point failed: its device failed (another device may render it), or the point itself
/// is bad (every device would fail).
pub(crate) enum PointFailure {
    /// The renderer reported a backend failure (device lost, out of memory, ...).
    Device(Error),
    /// Anything else: the point's experiment, scene, spec or outputs.
    Point(Error),
}

impl PointFailure {
    pub fn into_error(self) -> Error {
        match self {
            PointFailure::Device(e) | PointFailure::Point(e) => e,
        }
    }
}

/// Renders points one after another on one renderer, keeping the last point's scene for the
/// next point of the same geometry.
#[derive(Default)]
pub(crate) struct PointRunner {
    scenes: sylva_exp::SceneCache,
    pub stats: RunStats,
}

impl PointRunner {
    /// Builds (or reuses) point `k`'s scene, renders it and returns its table rows; with images
    /// on, writes its outputs too.
    pub fn run_point(
        &mut self,
        sweep: &Sweep,
        k: usize,
        renderer: &mut dyn Renderer,
        settings: &PointSettings,
        render_progress: &dyn Progress,
    ) -> std::result::Result<Vec<Row>, PointFailure> {
        let exp = sweep.experiment(k).map_err(PointFailure::Point)?;
        let t = Instant::now();
        let (s, built) = self
            .scenes
            .scene(&exp)
            .map_err(|e| PointFailure::Point(sweep.point_error(k, e)))?;
        self.stats.scene_builds += usize::from(built);
        self.stats.t_generate += t.elapsed().as_secs_f64();

        // The --spp override is budgeted per point, as `sylva run` does (limits.max_samples);
        // the spec is resolved once, as `sylva run` does, and that pass is rendered.
        let point = |e| PointFailure::Point(sweep.point_error(k, e));
        exp.check_spp_override(settings.spp).map_err(point)?;
        let passes = exp.check_render(s, settings.spp).map_err(point)?;
        let t = Instant::now();
        let render = match sylva_render::render_bands(renderer, s, &passes, render_progress) {
            Ok(r) => r,
            Err(e) => {
                let device = matches!(e, sylva_render::Error::Backend { .. });
                // Nothing of a failed render's device state is trusted: rebuild the scene too.
                self.scenes.clear();
                let err = sweep.point_error(k, sylva_exp::Error::Render(e));
                return Err(if device {
                    PointFailure::Device(err)
                } else {
                    PointFailure::Point(err)
                });
            }
        };
        self.stats.t_render += t.elapsed().as_secs_f64();
        self.stats.renders += 1;
        self.stats.rays += render.rays;
        if render
            .timings
            .iter()
            .any(|t| ACCEL_STAGES.contains(&t.stage.as_str()) && t.seconds > 0.0)
        {
            self.stats.accel_builds += 1;
        }
        for tm in &render.timings {
            self.stats.add_stage(&tm.stage, tm.seconds);
        }
        self.stats.backend = render.backend.clone();
        self.stats.device = render.device.clone();

        let t = Instant::now();
        let summary = if settings.images {
            let mut info = settings.info.clone();
            info.origin = Some(s.origin);
            info.notes.push(format!(
                "sweep point {k} of {}: {}",
                sweep.len(),
                sweep.describe(k)
            ));
            let frame = sylva_exp::georef::SceneFrame::of(s);
            let result =
                RunResult::new(&exp, &s.content_hash(), &frame, &render, &info).map_err(point)?;
            result
                .write(&point_dir(&settings.out_dir, k))
                .map_err(point)?;
            result.summary
        } else {
            sylva_exp::summary_rows(&exp, &render, &band_tables(&exp.bands)).map_err(point)?
        };
        self.stats.t_outputs += t.elapsed().as_secs_f64();
        Ok(table_rows(k, &sweep.points[k].values, &summary))
    }
}
