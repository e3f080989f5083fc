//! `sylva figures NAME`: the paper's figures and table from the output folders of earlier
//! `sylva run`s (and `sylva bench` JSON files).
//!
//! Key design decision: this module is the only place that knows both the output files of a run
//! (`summary.csv`, `run.json`, `SENSOR.exr`, written by `sylva_exp::output`) and which numbers
//! make which figure; `sylva-figures` receives plain series and draws them. A run folder is read
//! only through its files, never by re-running anything, so the figures can be drawn on another
//! machine than the one that rendered (the GPU machine's folders copied next to the CPU's).
//!
//! What each figure takes:
//! - fig4: the sweep sensor (several views, each with a signed zenith: `principal_plane`) of
//!   `--cpu` and `--vulkan`; image-mean BRF per reflective band and BT − BT(nadir) per thermal
//!   band from `summary.csv`, the signed zenith of each row from `run.json`'s views.
//! - fig5: every single-view sensor (`nadir_02m`, `nadir_1m`) of both folders, per pixel from
//!   the EXR channels `BAND` (BRF) and `BAND.bt` (BT, K).
//! - fig6: the sweep sensor of `--oasis` (`multi_angle`), as fig4 with one series.
//! - table1: `run.json` timings of the perf runs and `sylva bench` measurements.

use anyhow::{anyhow, bail, Context, Result};
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};
use sylva_figures::{Layout, PpPanel, RunTimeRow, ScatterPanel, Series};

/// Default CPU folder of forest385 (`sylva run scenes/forest385.yaml --backend cpu --output …`).
pub const DEFAULT_CPU: &str = "out/forest385-cpu";
/// Default Vulkan folder of forest385.
pub const DEFAULT_VULKAN: &str = "out/forest385-vulkan";
/// Default oasis folder (the experiment's own `output:`).
pub const DEFAULT_OASIS: &str = "out/oasis";
/// Default folder searched for perf runs (`OUT/perf/NAME/run.json`, one or two levels down).
pub const DEFAULT_PERF: &str = "out/perf";
/// Default output folder of the figures.
pub const DEFAULT_OUTPUT: &str = "out/figures";

/// Which figure or table.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FigureName {
    /// Figure 4: forest385 principal plane, CPU and Vulkan overlaid.
    Fig4,
    /// Figure 5: forest385 per-pixel scatter, Vulkan against CPU, at each nadir resolution.
    Fig5,
    /// Figure 6: oasis multi-angle series at view azimuth 120°.
    Fig6,
    /// Table 1: run times of the perf sweep.
    Table1,
    /// Every figure and the table whose inputs exist.
    All,
}

impl FigureName {
    fn as_str(self) -> &'static str {
        match self {
            FigureName::Fig4 => "fig4",
            FigureName::Fig5 => "fig5",
            FigureName::Fig6 => "fig6",
            FigureName::Table1 => "table1",
            FigureName::All => "all",
        }
    }
}

/// Arguments of `sylva figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {
    /// fig4, fig5, fig6, table1 or all.
    #[arg(value_enum)]
    pub name: FigureName,
    /// forest385 output folder of the CPU backend [default: out/forest385-cpu].
    #[arg(long)]
    pub cpu: Option<PathBuf>,
    /// forest385 output folder of the Vulkan backend [default: out/forest385-vulkan].
    #[arg(long)]
    pub vulkan: Option<PathBuf>,
    /// oasis output folder [default: out/oasis].
    #[arg(long)]
    pub oasis: Option<PathBuf>,
    /// Perf run folders (with run.json), or folders holding them one or two levels down
    /// [default: out/perf].
    #[arg(long, num_args = 1..)]
    pub perf: Vec<PathBuf>,
    /// `sylva bench --output` JSON files to add to Table 1.
    #[arg(long, num_args = 1..)]
    pub bench: Vec<PathBuf>,
    /// Folder to write the figures into.
    #[arg(short, long, default_value = DEFAULT_OUTPUT)]
    pub output: PathBuf,
    /// Most points drawn per scatter panel of fig5 (the statistics use every pixel).
    #[arg(long, default_value_t = 10_000)]
    pub max_points: usize,
}

/// An input that does not exist, as opposed to one that is malformed: `all` skips the figure.
#[derive(Debug)]
pub struct Missing(pub String);

impl fmt::Display for Missing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Missing {}

/// Runs `sylva figures`.
pub fn run(args: &FiguresArgs) -> Result<()> {
    let names: &[FigureName] = match args.name {
        FigureName::All => &[
            FigureName::Fig4,
            FigureName::Fig5,
            FigureName::Fig6,
            FigureName::Table1,
        ],
        _ => std::slice::from_ref(&args.name),
    };
    let mut made = 0;
    let mut skipped = Vec::new();
    for &name in names {
        let result = match name {
            FigureName::Fig4 => fig4(args),
            FigureName::Fig5 => fig5(args),
            FigureName::Fig6 => fig6(args),
            FigureName::Table1 => table1(args),
            FigureName::All => unreachable!("`all` is expanded above"),
        };
        match result {
            Ok(files) => {
                made += 1;
                for f in files {
                    println!("{}: wrote {}", name.as_str(), f.display());
                }
            }
            Err(e) if args.name == FigureName::All && e.downcast_ref::<Missing>().is_some() => {
                println!("{}: skipped ({e})", name.as_str());
                skipped.push(format!("{}: {e}", name.as_str()));
            }
            Err(e) => return Err(e.context(format!("sylva figures {}", name.as_str()))),
        }
    }
    if made == 0 {
        bail!("no figure made: {}", skipped.join("; "));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Reading run folders.

/// One view of a sensor as `run.json` lists it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ViewMeta {
    pub label: String,
    pub signed_zenith: Option<f64>,
    pub zenith: f64,
    pub azimuth: f64,
    pub exr: String,
}

/// One sensor of `run.json`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SensorMeta {
    pub name: String,
    pub spp: u32,
    pub width: u32,
    pub height: u32,
    pub views: Vec<ViewMeta>,
}

/// What the figures need of `run.json`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RunMeta {
    pub path: PathBuf,
    pub experiment: String,
    pub experiment_file: Option<String>,
    pub experiment_hash: Option<String>,
    pub backend: String,
    pub device: String,
    pub sensors: Vec<SensorMeta>,
    /// Stage and seconds, in order, without the stages run alongside another (`during`).
    pub timings: Vec<(String, f64)>,
}

/// One row of `summary.csv`, with its line number.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SummaryRow {
    pub line: usize,
    pub sensor: String,
    pub view_zenith: f64,
    pub view_azimuth: f64,
    pub band: String,
    pub quantity: String,
    pub value: f64,
    pub stderr: f64,
}

/// A complete run folder.
#[derive(Debug)]
pub(crate) struct RunFolder {
    pub dir: PathBuf,
    pub run: RunMeta,
    pub summary_path: PathBuf,
    pub summary: Vec<SummaryRow>,
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}

/// A JSON value with the path of the file and the key path that led to it, for messages.
struct J<'a> {
    v: &'a Value,
    at: String,
    file: &'a Path,
}

impl<'a> J<'a> {
    fn err(&self, what: &str) -> anyhow::Error {
        anyhow!("{}: `{}` {what}", self.file.display(), self.at)
    }
    fn key(&self, k: &str) -> String {
        if self.at.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.at)
        }
    }
    fn get(&self, k: &str) -> Result<J<'a>> {
        match self.v.get(k) {
            Some(v) => Ok(J {
                v,
                at: self.key(k),
                file: self.file,
            }),
            None => Err(anyhow!(
                "{}: `{}` is missing",
                self.file.display(),
                self.key(k)
            )),
        }
    }
    fn opt(&self, k: &str) -> Option<J<'a>> {
        self.get(k).ok().filter(|j| !j.v.is_null())
    }
    fn str(&self) -> Result<&'a str> {
        self.v.as_str().ok_or_else(|| self.err("is not a string"))
    }
    fn f64(&self) -> Result<f64> {
        self.v.as_f64().ok_or_else(|| self.err("is not a number"))
    }
    fn u32(&self) -> Result<u32> {
        self.v
            .as_u64()
            .and_then(|n| u32::try_from(n).ok())
            .ok_or_else(|| self.err("is not a whole number below 2^32"))
    }
    fn arr(&self) -> Result<Vec<J<'a>>> {
        let a = self.v.as_array().ok_or_else(|| self.err("is not a list"))?;
        Ok(a.iter()
            .enumerate()
            .map(|(i, v)| J {
                v,
                at: format!("{}[{i}]", self.at),
                file: self.file,
            })
            .collect())
    }
}

fn parse_json(path: &Path) -> Result<Value> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|e| {
        anyhow!(
            "{}:{}:{}: not valid JSON: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })
}

/// Reads the parts of `run.json` the figures use.
pub(crate) fn read_run_json(path: &Path) -> Result<RunMeta> {
    let value = parse_json(path)?;
    let root = J {
        v: &value,
        at: String::new(),
        file: path,
    };
    let exp = root.get("experiment")?;
    let mut sensors = Vec::new();
    for s in root.get("sensors")?.arr()? {
        let mut views = Vec::new();
        for v in s.get("views")?.arr()? {
            views.push(ViewMeta {
                label: v.get("label")?.str()?.to_string(),
                signed_zenith: v.opt("signed_zenith").map(|j| j.f64()).transpose()?,
                zenith: v.get("zenith")?.f64()?,
                azimuth: v.get("azimuth")?.f64()?,
                exr: v.get("exr")?.str()?.to_string(),
            });
        }
        sensors.push(SensorMeta {
            name: s.get("name")?.str()?.to_string(),
            spp: s.get("spp")?.u32()?,
            width: s.get("width")?.u32()?,
            height: s.get("height")?.u32()?,
            views,
        });
    }
    let mut timings = Vec::new();
    for t in root.get("timings")?.arr()? {
        // Only the run's own timeline: a stage run alongside another on another thread (`during`:
        // the backend's setup while the scene was generated) is in no figure and not in the
        // run's total (`sylva_render::counts_in_total`).
        if t.opt("during").is_none() {
            timings.push((t.get("stage")?.str()?.to_string(), t.get("seconds")?.f64()?));
        }
    }
    Ok(RunMeta {
        path: path.to_path_buf(),
        experiment: exp.get("name")?.str()?.to_string(),
        experiment_file: exp
            .opt("file")
            .map(|j| j.str().map(String::from))
            .transpose()?,
        experiment_hash: exp
            .opt("hash")
            .map(|j| j.str().map(String::from))
            .transpose()?,
        backend: root.get("backend")?.str()?.to_string(),
        device: root.get("device")?.str()?.to_string(),
        sensors,
        timings,
    })
}

/// The columns `summary.csv` must have (in any order; others are ignored).
const SUMMARY_COLUMNS: [&str; 7] = sylva_exp::SUMMARY_COLUMNS;

/// Parses `summary.csv` text; `path` is for messages (`FILE:LINE: …`).
pub(crate) fn parse_summary(text: &str, path: &Path) -> Result<Vec<SummaryRow>> {
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        bail!("{}:1: empty file (no header)", path.display());
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut idx = [0usize; 7];
    for (k, want) in SUMMARY_COLUMNS.iter().enumerate() {
        idx[k] = names.iter().position(|n| n == want).ok_or_else(|| {
            anyhow!(
                "{}:1: the header has no column `{want}` (it is `{header}`)",
                path.display()
            )
        })?;
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != names.len() {
            bail!(
                "{}:{line_no}: {} fields, but the header has {}",
                path.display(),
                fields.len(),
                names.len()
            );
        }
        let num = |k: usize| -> Result<f64> {
            let s = fields[idx[k]].trim();
            if s == "NaN" {
                return Ok(f64::NAN);
            }
            s.parse::<f64>().map_err(|_| {
                anyhow!(
                    "{}:{line_no}: column `{}`: `{s}` is not a number",
                    path.display(),
                    SUMMARY_COLUMNS[k]
                )
            })
        };
        rows.push(SummaryRow {
            line: line_no,
            sensor: fields[idx[0]].trim().to_string(),
            view_zenith: num(1)?,
            view_azimuth: num(2)?,
            band: fields[idx[3]].trim().to_string(),
            quantity: fields[idx[4]].trim().to_string(),
            value: num(5)?,
            stderr: num(6)?,
        });
    }
    Ok(rows)
}

/// Reads a run folder, `role` naming it in messages (`--cpu folder`). A folder that does not
/// exist is [`Missing`]; one without `run.json` is an incomplete run (an error).
pub(crate) fn read_folder(dir: &Path, role: &str) -> Result<RunFolder> {
    if !dir.exists() {
        return Err(Missing(format!("{role} {} does not exist", dir.display())).into());
    }
    let run_path = dir.join("run.json");
    if !run_path.is_file() {
        bail!(
            "{role} {}: no run.json (not the output folder of a finished `sylva run`)",
            dir.display()
        );
    }
    let run = read_run_json(&run_path)?;
    let summary_path = dir.join("summary.csv");
    let summary = parse_summary(&read_text(&summary_path)?, &summary_path)?;
    Ok(RunFolder {
        dir: dir.to_path_buf(),
        run,
        summary_path,
        summary,
    })
}

// ---------------------------------------------------------------------------------------------
// Angular series (fig4, fig6).

/// What a band's series holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BandKind {
    /// BRF of a reflective band.
    Brf,
    /// Brightness temperature (K) of a thermal band.
    Bt,
}

/// One band of a sweep sensor: a value per view, sorted by signed zenith.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BandSeries {
    pub band: String,
    pub kind: BandKind,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub se: Vec<f64>,
}

/// The angle difference in degrees, modulo 360.
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The sweep sensor of a run: the first with several views, each with a signed zenith.
fn sweep_sensor(run: &RunMeta) -> Result<&SensorMeta> {
    run.sensors
        .iter()
        .find(|s| s.views.len() > 1 && s.views.iter().all(|v| v.signed_zenith.is_some()))
        .ok_or_else(|| {
            anyhow!(
                "{}: no sensor with a view sweep (several views with signed zeniths; sensors: {})",
                run.path.display(),
                run.sensors
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
}

/// One view's (value, stderr) of a band, once its row is found.
type Cell = Option<(f64, f64)>;

/// Named image channels: (channel name, values in row-major pixel order).
type Channels = Vec<(String, Vec<f64>)>;

/// The image-mean series of every band of `sensor`, joined with the views of `run.json` by
/// view zenith and azimuth (summary.csv has no view label), x = signed zenith. Bands keep their
/// order in `summary.csv`; each must have exactly one row per view.
pub(crate) fn sweep_series(folder: &RunFolder, sensor: &SensorMeta) -> Result<Vec<BandSeries>> {
    const TOL: f64 = 1e-6;
    let file = folder.summary_path.display();
    // (band, kind, (value, stderr) per view of the sensor)
    let mut bands: Vec<(String, BandKind, Vec<Cell>)> = Vec::new();
    for r in folder.summary.iter().filter(|r| r.sensor == sensor.name) {
        let kind = match r.quantity.as_str() {
            "brf" => BandKind::Brf,
            "bt" => BandKind::Bt,
            _ => continue, // bt_band_centre, da: not plotted
        };
        let matches: Vec<usize> = sensor
            .views
            .iter()
            .enumerate()
            .filter(|(_, v)| {
                (v.zenith - r.view_zenith).abs() <= TOL
                    && (v.zenith.abs() <= TOL || angle_diff(v.azimuth, r.view_azimuth) <= TOL)
            })
            .map(|(i, _)| i)
            .collect();
        let vi = match matches[..] {
            [i] => i,
            [] => bail!(
                "{file}:{}: no view of sensor `{}` in {} at view zenith {} and azimuth {}",
                r.line,
                sensor.name,
                folder.run.path.display(),
                r.view_zenith,
                r.view_azimuth
            ),
            _ => bail!(
                "{file}:{}: several views of sensor `{}` in {} have view zenith {} and azimuth {}",
                r.line,
                sensor.name,
                folder.run.path.display(),
                r.view_zenith,
                r.view_azimuth
            ),
        };
        let slot = match bands
            .iter()
            .position(|(b, k, _)| *b == r.band && *k == kind)
        {
            Some(p) => p,
            None => {
                bands.push((r.band.clone(), kind, vec![None; sensor.views.len()]));
                bands.len() - 1
            }
        };
        let cell = &mut bands[slot].2[vi];
        if cell.is_some() {
            bail!(
                "{file}:{}: a second `{}` row for band `{}` of view `{}`",
                r.line,
                r.quantity,
                r.band,
                sensor.views[vi].label
            );
        }
        *cell = Some((r.value, r.stderr));
    }
    if bands.is_empty() {
        bail!("{file}: no brf or bt rows for sensor `{}`", sensor.name);
    }
    let mut out = Vec::new();
    for (band, kind, cells) in bands {
        let mut points = Vec::with_capacity(cells.len());
        for (v, c) in sensor.views.iter().zip(&cells) {
            let (y, se) = c.ok_or_else(|| {
                anyhow!(
                    "{file}: band `{band}` has no row for view `{}` of sensor `{}`",
                    v.label,
                    sensor.name
                )
            })?;
            let x = v.signed_zenith.unwrap_or(v.zenith);
            points.push((x, y, se));
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.push(BandSeries {
            band,
            kind,
            x: points.iter().map(|p| p.0).collect(),
            y: points.iter().map(|p| p.1).collect(),
            se: points.iter().map(|p| p.2).collect(),
        });
    }
    Ok(out)
}

/// BT anisotropy relative to nadir: `BT_i − BT_0` with `BT_0` the value at x = 0, and its
/// standard error `sqrt(σ_i² + σ_0²)` (views rendered with independent samples), 0 at nadir
/// itself. `None` when no x is 0 (within 1e-6°).
pub(crate) fn anisotropy(x: &[f64], bt: &[f64], se: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let i0 = x.iter().position(|v| v.abs() <= 1e-6)?;
    let (b0, s0) = (bt[i0], se[i0]);
    let y = bt.iter().map(|b| b - b0).collect();
    let e = se
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if i == i0 {
                0.0
            } else {
                (s * s + s0 * s0).sqrt()
            }
        })
        .collect();
    Some((y, e))
}

/// The display name of a band: `red` → `Red`, `nir` → `NIR`, `tir` → `TIR`, others as they are.
fn band_title(band: &str) -> String {
    match band {
        "red" => "Red".into(),
        "nir" => "NIR".into(),
        "tir" => "TIR".into(),
        "green" => "Green".into(),
        "blue" => "Blue".into(),
        other => other.to_string(),
    }
}

/// A principal-plane panel's title, y label and unit for a band.
fn pp_labels(s: &BandSeries) -> (String, String, String) {
    match s.kind {
        BandKind::Brf => (
            format!("{} BRF", band_title(&s.band)),
            "BRF".into(),
            String::new(),
        ),
        BandKind::Bt => (
            format!("{} BT anisotropy", band_title(&s.band)),
            "BT − BT(nadir) (K)".into(),
            "K".into(),
        ),
    }
}

/// The plotted series of one band: BRF as is, BT as anisotropy relative to nadir.
fn plotted(s: &BandSeries, label: &str, folder: &RunFolder, sensor: &str) -> Result<Series> {
    let (y, se) = match s.kind {
        BandKind::Brf => (s.y.clone(), s.se.clone()),
        BandKind::Bt => anisotropy(&s.x, &s.y, &s.se).ok_or_else(|| {
            anyhow!(
                "{}: sensor `{sensor}` has no nadir view (zenith 0) to take the BT anisotropy of band `{}` against",
                folder.run.path.display(),
                s.band
            )
        })?,
    };
    Ok(Series {
        label: label.to_string(),
        x: s.x.clone(),
        y,
        stderr: Some(se),
    })
}

/// The legend label of a folder given as `role` (`CPU`, `Vulkan`) for `expected` backend: the
/// role, plus what actually rendered when that differs (`Vulkan (cpu run)`).
fn role_label(role: &str, expected: &str, run: &RunMeta) -> String {
    if run.backend == expected {
        role.to_string()
    } else {
        format!("{role} ({} run)", run.backend)
    }
}

/// The forest385 folders: (CPU, Vulkan), each `None` when it was not given and its default does
/// not exist. With `need_both`, a missing folder is an error naming it.
fn forest_folders(
    args: &FiguresArgs,
    need_both: bool,
    what: &str,
) -> Result<(Option<RunFolder>, Option<RunFolder>)> {
    let get = |given: &Option<PathBuf>, default: &str, flag: &str| -> Result<Option<RunFolder>> {
        let dir = given.clone().unwrap_or_else(|| PathBuf::from(default));
        let role = format!("--{flag} folder");
        match read_folder(&dir, &role) {
            Ok(f) => Ok(Some(f)),
            Err(e) if e.downcast_ref::<Missing>().is_some() => {
                if need_both {
                    Err(Missing(format!(
                        "{what} needs both the CPU and the Vulkan output of forest385, and the {role} {} does not exist",
                        dir.display()
                    ))
                    .into())
                } else if given.is_some() {
                    Err(e)
                } else {
                    Ok(None)
                }
            }
            Err(e) => Err(e),
        }
    };
    let cpu = get(&args.cpu, DEFAULT_CPU, "cpu")?;
    let vk = get(&args.vulkan, DEFAULT_VULKAN, "vulkan")?;
    if cpu.is_none() && vk.is_none() {
        return Err(Missing(format!(
            "{what} needs the forest385 output of a CPU or Vulkan run: neither {} nor {} exists (give --cpu or --vulkan)",
            args.cpu.as_deref().unwrap_or(Path::new(DEFAULT_CPU)).display(),
            args.vulkan.as_deref().unwrap_or(Path::new(DEFAULT_VULKAN)).display()
        ))
        .into());
    }
    if let (Some(c), Some(v)) = (&cpu, &vk) {
        if c.run.experiment != v.run.experiment {
            eprintln!(
                "warning: {what}: the CPU folder holds experiment `{}` but the Vulkan folder `{}`",
                c.run.experiment, v.run.experiment
            );
        }
    }
    Ok((cpu, vk))
}

/// Principal-plane panels from one or more labelled folders (the first is the reference).
fn pp_panels(folders: &[(String, &RunFolder)], x_label: &str) -> Result<Vec<PpPanel>> {
    let mut per_folder = Vec::new();
    for (label, f) in folders {
        let sensor = sweep_sensor(&f.run)?;
        per_folder.push((label, *f, sensor, sweep_series(f, sensor)?));
    }
    let (_, ref_folder, _, ref_series) = &per_folder[0];
    let mut panels = Vec::new();
    for band in ref_series {
        let (title, y_label, unit) = pp_labels(band);
        let mut series = Vec::new();
        for (label, f, sensor, all) in &per_folder {
            let s = all
                .iter()
                .find(|s| s.band == band.band && s.kind == band.kind)
                .ok_or_else(|| {
                    anyhow!(
                        "{} has band `{}` but {} does not",
                        ref_folder.summary_path.display(),
                        band.band,
                        f.summary_path.display()
                    )
                })?;
            series.push(plotted(s, label, f, &sensor.name)?);
        }
        panels.push(PpPanel {
            title,
            x_label: x_label.to_string(),
            y_label,
            unit,
            series,
        });
    }
    Ok(panels)
}

fn fig4(args: &FiguresArgs) -> Result<Vec<PathBuf>> {
    let (cpu, vk) = forest_folders(args, false, "fig4")?;
    let mut folders = Vec::new();
    if let Some(c) = &cpu {
        folders.push((role_label("CPU", "cpu", &c.run), c));
    }
    if let Some(v) = &vk {
        folders.push((role_label("Vulkan", "vulkan", &v.run), v));
    }
    if folders.len() == 1 {
        let (missing, dir) = if cpu.is_none() {
            ("CPU", DEFAULT_CPU)
        } else {
            ("Vulkan", DEFAULT_VULKAN)
        };
        println!(
            "fig4: only the {} series is drawn ({missing} folder {dir} does not exist); no agreement statistics",
            folders[0].0
        );
    }
    let panels = pp_panels(&folders, sylva_figures::VIEW_ZENITH_LABEL)?;
    Ok(sylva_figures::principal_plane_figure(
        &panels,
        &args.output.join("fig4"),
    )?)
}

fn fig6(args: &FiguresArgs) -> Result<Vec<PathBuf>> {
    let dir = args
        .oasis
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_OASIS));
    let f = read_folder(&dir, "--oasis folder")?;
    let sensor = sweep_sensor(&f.run)?;
    let az: Vec<f64> = sensor.views.iter().map(|v| v.azimuth).collect();
    let x_label = if az.iter().all(|a| angle_diff(*a, az[0]) <= 1e-6) {
        format!("View zenith (°), view azimuth {}°", fmt_num(az[0]))
    } else {
        sylva_figures::VIEW_ZENITH_LABEL.to_string()
    };
    let label = format!("Sylva, {} (simulated)", f.run.backend);
    let panels = pp_panels(&[(label, &f)], &x_label)?;
    Ok(sylva_figures::principal_plane_figure(
        &panels,
        &args.output.join("fig6"),
    )?)
}

/// A number in its shortest form, at most 3 decimals (`120`, `0.2`, `1.5`).
fn fmt_num(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// Per-pixel images (fig5).

/// Reads the named channels of an EXR as f64, with its size.
pub(crate) fn read_exr(path: &Path) -> Result<(usize, usize, Channels)> {
    use exr::prelude::*;
    if !path.is_file() {
        bail!("{}: no such file", path.display());
    }
    let image = read_first_flat_layer_from_file(path)
        .map_err(|e| anyhow!("{}: not a readable EXR: {e}", path.display()))?;
    let layer = image.layer_data;
    let size = layer.size;
    let channels = layer
        .channel_data
        .list
        .into_iter()
        .map(|c| {
            let v: Vec<f64> = match c.sample_data {
                FlatSamples::F32(v) => v.into_iter().map(f64::from).collect(),
                FlatSamples::F16(v) => v.into_iter().map(|h| f64::from(h.to_f32())).collect(),
                FlatSamples::U32(v) => v.into_iter().map(f64::from).collect(),
            };
            (c.name.to_string(), v)
        })
        .collect();
    Ok((size.0, size.1, channels))
}

/// The ground resolution of an orthographic sensor from the experiment file named in run.json,
/// when that file still exists with the same hash; `None` otherwise.
fn sensor_resolution(run: &RunMeta, sensor: &str) -> Option<f64> {
    let file = run.experiment_file.as_deref()?;
    let exp = sylva_exp::load(Path::new(file)).ok()?;
    if run
        .experiment_hash
        .as_deref()
        .is_some_and(|h| h != exp.hash)
    {
        return None;
    }
    let s = exp.sensors.iter().find(|s| s.name == sensor)?;
    match &s.kind {
        sylva_render::SensorKind::Orthographic { resolution_m, .. } => Some(*resolution_m),
        _ => None,
    }
}

fn fig5(args: &FiguresArgs) -> Result<Vec<PathBuf>> {
    let (cpu, vk) = forest_folders(args, true, "fig5")?;
    let (cpu, vk) = (
        cpu.expect("need_both returns both"),
        vk.expect("need_both returns both"),
    );
    let (ref_name, test_name) = (
        role_label("CPU", "cpu", &cpu.run),
        role_label("Vulkan", "vulkan", &vk.run),
    );
    let single: Vec<&SensorMeta> = cpu
        .run
        .sensors
        .iter()
        .filter(|s| s.views.len() == 1 && s.views[0].signed_zenith.is_none())
        .collect();
    if single.is_empty() {
        bail!(
            "{}: no single-view (nadir image) sensor to compare pixel by pixel",
            cpu.run.path.display()
        );
    }
    let mut panels = Vec::new();
    let mut columns = 0;
    for s in single {
        let t = vk
            .run
            .sensors
            .iter()
            .find(|t| t.name == s.name)
            .ok_or_else(|| {
                anyhow!(
                    "{} has sensor `{}` but {} does not",
                    cpu.run.path.display(),
                    s.name,
                    vk.run.path.display()
                )
            })?;
        let (pa, pb) = (cpu.dir.join(&s.views[0].exr), vk.dir.join(&t.views[0].exr));
        let (wa, ha, ca) = read_exr(&pa)?;
        let (wb, hb, cb) = read_exr(&pb)?;
        if (wa, ha) != (wb, hb) {
            bail!(
                "{} is {wa} × {ha} pixels but {} is {wb} × {hb}",
                pa.display(),
                pb.display()
            );
        }
        let res = sensor_resolution(&cpu.run, &s.name)
            .map(|r| format!("{} m", fmt_res(r)))
            .unwrap_or_else(|| s.name.clone());
        // Bands in summary order, with the channel that holds their per-pixel value.
        let mut bands: Vec<(String, BandKind)> = Vec::new();
        for r in cpu.summary.iter().filter(|r| r.sensor == s.name) {
            let kind = match r.quantity.as_str() {
                "brf" => BandKind::Brf,
                "bt" => BandKind::Bt,
                _ => continue,
            };
            if !bands.iter().any(|(b, _)| *b == r.band) {
                bands.push((r.band.clone(), kind));
            }
        }
        columns = columns.max(bands.len());
        for (band, kind) in bands {
            let channel = match kind {
                BandKind::Brf => band.clone(),
                BandKind::Bt => format!("{band}.bt"),
            };
            let take = |path: &Path, ch: &[(String, Vec<f64>)]| -> Result<Vec<f64>> {
                ch.iter()
                    .find(|(n, _)| *n == channel)
                    .map(|(_, v)| v.clone())
                    .ok_or_else(|| {
                        anyhow!(
                            "{}: no channel `{channel}` (channels: {})",
                            path.display(),
                            ch.iter()
                                .map(|(n, _)| n.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    })
            };
            let (what, unit) = match kind {
                BandKind::Brf => ("BRF", ""),
                BandKind::Bt => ("BT (K)", "K"),
            };
            let title_what = match kind {
                BandKind::Brf => "BRF",
                BandKind::Bt => "BT",
            };
            panels.push(ScatterPanel {
                title: format!("{} {title_what}, {res}", band_title(&band)),
                x_label: format!("{ref_name} {what}"),
                y_label: format!("{test_name} {what}"),
                unit: unit.into(),
                names: (test_name.clone(), ref_name.clone()),
                reference: take(&pa, &ca)?,
                test: take(&pb, &cb)?,
            });
        }
    }
    let layout = Layout {
        columns,
        max_points: args.max_points,
        ..Layout::default()
    };
    Ok(sylva_figures::scatter_figure_with(
        &panels,
        &args.output.join("fig5"),
        &layout,
    )?)
}

/// A resolution with at least one decimal (`0.2`, `1.0`).
fn fmt_res(r: f64) -> String {
    let s = fmt_num(r);
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

// ---------------------------------------------------------------------------------------------
// Table 1.

/// Stages a renderer reports inside `render` that build the acceleration structure.
const ACCEL_STAGES: [&str; 3] = ["bvh_build", "blas_build", "tlas_build"];

fn stage_sum(timings: &[(String, f64)], names: &[&str]) -> Option<f64> {
    let v: Vec<f64> = timings
        .iter()
        .filter(|(s, _)| names.contains(&s.as_str()))
        .map(|(_, t)| *t)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum())
}

/// A Table 1 row from a run's `run.json`: generation = `generate`, AS build = `bvh_build` (CPU)
/// or `blas_build` + `tlas_build` (Vulkan), render = `render` − AS build (upload, trace and
/// readback), write = `write_outputs`, total = the sum of the top-level stages
/// ([`sylva_render::TOP_LEVEL_STAGES`]: process start, load, generation or reading, backend
/// setup, render, writing). Missing stages are NaN.
pub(crate) fn run_row(run: &RunMeta) -> RunTimeRow {
    let t = &run.timings;
    let nan = f64::NAN;
    let accel = stage_sum(t, &ACCEL_STAGES).unwrap_or(nan);
    let render = stage_sum(t, &["render"]).unwrap_or(nan);
    RunTimeRow {
        scene: run.experiment.clone(),
        backend: run.backend.clone(),
        device: run.device.clone(),
        spp: run.sensors.first().map_or(0, |s| s.spp),
        generate_s: stage_sum(t, &["generate"]).unwrap_or(nan),
        accel_build_s: accel,
        render_s: if accel.is_nan() {
            render
        } else {
            render - accel
        },
        write_s: stage_sum(t, &["write_outputs"]).unwrap_or(nan),
        total_s: stage_sum(t, &sylva_render::TOP_LEVEL_STAGES).unwrap_or(nan),
    }
}

/// Table 1 rows from a `sylva bench --output` file: generation = `generate_s`, AS build as for
/// [`run_row`] from `stages`, render = `total_s` − AS build, write not measured (NaN), total =
/// `generate_s` + `total_s`. The scene is `bench N instances (bands)` (its trees and the ground).
pub(crate) fn bench_rows(path: &Path) -> Result<Vec<RunTimeRow>> {
    let value = parse_json(path)?;
    let root = J {
        v: &value,
        at: String::new(),
        file: path,
    };
    let mut rows = Vec::new();
    for m in root.arr()? {
        let mut stages = Vec::new();
        for s in m.get("stages")?.arr()? {
            let pair = s.arr()?;
            if pair.len() != 2 {
                return Err(s.err("is not a [stage, seconds] pair"));
            }
            stages.push((pair[0].str()?.to_string(), pair[1].f64()?));
        }
        let total = m.get("total_s")?.f64()?;
        let generate = m.get("generate_s")?.f64()?;
        let accel = stage_sum(&stages, &ACCEL_STAGES).unwrap_or(f64::NAN);
        let bands = match m.get("image_brf")?.arr()?.len() {
            2 => " (red + NIR)".to_string(),
            3 => " (red + NIR + TIR)".to_string(),
            n => format!(" ({n} bands)"),
        };
        rows.push(RunTimeRow {
            scene: format!("bench {} instances{bands}", m.get("instances")?.u32()?),
            backend: m.get("backend")?.str()?.to_string(),
            device: m.get("device")?.str()?.to_string(),
            spp: m.get("spp")?.u32()?,
            generate_s: generate,
            accel_build_s: accel,
            render_s: if accel.is_nan() { total } else { total - accel },
            write_s: f64::NAN,
            total_s: generate + total,
        });
    }
    Ok(rows)
}

/// The run.json files of the perf inputs: a folder with run.json, or its sub-folders (one or
/// two levels down) that have one, sorted by path.
fn perf_runs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for dir in inputs {
        if !dir.exists() {
            return Err(Missing(format!("perf folder {} does not exist", dir.display())).into());
        }
        if dir.join("run.json").is_file() {
            out.push(dir.join("run.json"));
            continue;
        }
        let mut found = Vec::new();
        let list = |d: &Path| -> Result<Vec<PathBuf>> {
            let mut v = Vec::new();
            for e in std::fs::read_dir(d).with_context(|| format!("reading {}", d.display()))? {
                let p = e
                    .with_context(|| format!("reading {}", d.display()))?
                    .path();
                if p.is_dir() {
                    v.push(p);
                }
            }
            v.sort();
            Ok(v)
        };
        for sub in list(dir)? {
            if sub.join("run.json").is_file() {
                found.push(sub.join("run.json"));
            } else {
                for sub2 in list(&sub)? {
                    if sub2.join("run.json").is_file() {
                        found.push(sub2.join("run.json"));
                    }
                }
            }
        }
        if found.is_empty() {
            bail!(
                "perf folder {}: no run.json in it or in its sub-folders",
                dir.display()
            );
        }
        out.extend(found);
    }
    Ok(out)
}

/// Orders names naturally: digit runs by value, so `trees-50k` comes before `trees-100k`.
fn natural_key(s: &str) -> Vec<(u8, u64, String)> {
    let mut out = Vec::new();
    let mut chars = s.chars().peekable();
    while let Some(&c) = chars.peek() {
        let mut run = String::new();
        let digit = c.is_ascii_digit();
        while let Some(&c) = chars.peek() {
            if c.is_ascii_digit() != digit {
                break;
            }
            run.push(c);
            chars.next();
        }
        if digit {
            out.push((0, run.parse().unwrap_or(u64::MAX), run));
        } else {
            out.push((1, 0, run));
        }
    }
    out
}

fn table1(args: &FiguresArgs) -> Result<Vec<PathBuf>> {
    let perf_given = !args.perf.is_empty();
    let inputs = if perf_given {
        args.perf.clone()
    } else {
        vec![PathBuf::from(DEFAULT_PERF)]
    };
    let mut rows = Vec::new();
    match perf_runs(&inputs) {
        Ok(files) => {
            for f in files {
                rows.push(run_row(&read_run_json(&f)?));
            }
        }
        // The default perf folder may be absent when bench files are given.
        Err(e)
            if !perf_given && !args.bench.is_empty() && e.downcast_ref::<Missing>().is_some() => {}
        Err(e) => return Err(e),
    }
    for b in &args.bench {
        if !b.is_file() {
            bail!("--bench {}: no such file", b.display());
        }
        rows.extend(bench_rows(b)?);
    }
    rows.sort_by(|a, b| {
        natural_key(&a.scene)
            .cmp(&natural_key(&b.scene))
            .then_with(|| b.backend.cmp(&a.backend)) // vulkan before cpu
            .then_with(|| a.device.cmp(&b.device))
    });
    let (md, csv) = (
        args.output.join("table1.md"),
        args.output.join("table1.csv"),
    );
    sylva_figures::write_runtime_markdown(&rows, &md)?;
    sylva_figures::write_runtime_csv(&rows, &csv)?;
    Ok(vec![md, csv])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn anisotropy_is_relative_to_nadir_with_combined_stderr() {
        // BT 300, 302, 305 K at −30, 0, +30°, stderr 0.3, 0.4, 0.0:
        // anisotropy −2, 0, +3 K; stderr sqrt(0.09 + 0.16) = 0.5, 0 at nadir, 0.4.
        let (y, e) = anisotropy(
            &[-30.0, 0.0, 30.0],
            &[300.0, 302.0, 305.0],
            &[0.3, 0.4, 0.0],
        )
        .expect("has nadir");
        assert_eq!(y, vec![-2.0, 0.0, 3.0]);
        assert!(close(e[0], 0.5) && e[1] == 0.0 && close(e[2], 0.4), "{e:?}");
        assert!(anisotropy(&[-30.0, 30.0], &[1.0, 2.0], &[0.0, 0.0]).is_none());
    }

    fn run_meta(timings: &[(&str, f64)], backend: &str) -> RunMeta {
        RunMeta {
            path: "r/run.json".into(),
            experiment: "trees-50k".into(),
            experiment_file: None,
            experiment_hash: None,
            backend: backend.into(),
            device: "dev".into(),
            sensors: vec![SensorMeta {
                name: "nadir".into(),
                spp: 4,
                width: 2,
                height: 2,
                views: vec![],
            }],
            timings: timings.iter().map(|(s, t)| (s.to_string(), *t)).collect(),
        }
    }

    #[test]
    fn run_rows_split_the_stages() {
        // Vulkan: AS = 0.5 + 0.25 = 0.75; render 3.0 − 0.75 = 2.25; total 0.125 + 1 + 3 + 0.5.
        let r = run_row(&run_meta(
            &[
                ("load", 0.125),
                ("generate", 1.0),
                ("blas_build", 0.5),
                ("tlas_build", 0.25),
                ("upload", 0.1),
                ("trace", 2.0),
                ("readback", 0.15),
                ("render", 3.0),
                ("write_outputs", 0.5),
            ],
            "vulkan",
        ));
        assert_eq!(
            (r.scene.as_str(), r.backend.as_str(), r.spp),
            ("trees-50k", "vulkan", 4)
        );
        assert!(close(r.generate_s, 1.0) && close(r.accel_build_s, 0.75));
        assert!(close(r.render_s, 2.25) && close(r.write_s, 0.5));
        assert!(close(r.total_s, 4.625), "{}", r.total_s);
        // CPU, no load stage and no AS stage reported: render stays whole, AS is NaN.
        let r = run_row(&run_meta(&[("generate", 2.0), ("render", 7.0)], "cpu"));
        assert!(r.accel_build_s.is_nan() && close(r.render_s, 7.0) && r.write_s.is_nan());
        assert!(close(r.total_s, 9.0));
    }

    #[test]
    fn bench_rows_split_the_stages() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.json");
        std::fs::write(
            &p,
            r#"[{"backend":"cpu","device":"Xeon, 2 threads","instances":50000,
                "instanced_triangles":1,"pixels":100,"spp":16,
                "stages":[["bvh_build",0.5],["trace",9.0]],"total_s":9.75,
                "samples_per_s":1.0,"rays_per_s":1.0,"image_brf":[0.1,0.3],
                "generate_s":1.25,"device_memory_peak_bytes":null,"accel_bytes":null}]"#,
        )
        .unwrap();
        let rows = bench_rows(&p).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!(r.scene, "bench 50000 instances (red + NIR)");
        assert_eq!((r.device.as_str(), r.spp), ("Xeon, 2 threads", 16));
        assert!(close(r.accel_build_s, 0.5) && close(r.render_s, 9.25));
        assert!(close(r.total_s, 11.0) && r.write_s.is_nan());
        std::fs::write(&p, r#"[{"backend":"cpu"}]"#).unwrap();
        let e = bench_rows(&p).unwrap_err().to_string();
        assert!(
            e.contains("b.json") && e.contains("`[0].stages` is missing"),
            "{e}"
        );
        std::fs::write(&p, "[{").unwrap();
        let e = bench_rows(&p).unwrap_err().to_string();
        assert!(
            e.contains("b.json:1:") && e.contains("not valid JSON"),
            "{e}"
        );
    }

    #[test]
    fn summary_errors_name_file_and_line() {
        let p = Path::new("x/summary.csv");
        let good = "sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n\
                    pp,30,122.8,red,brf,0.05,0.001\npp,0,0,tir,bt,NaN,NaN\n";
        let rows = parse_summary(good, p).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0].line, rows[0].value), (2, 0.05));
        assert!(rows[1].value.is_nan());
        let e = parse_summary(&good.replace("0.05", "x"), p).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x/summary.csv:2: column `value`: `x` is not a number"
        );
        let e = parse_summary(&good.replace(",NaN,NaN", ",1"), p).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x/summary.csv:3: 6 fields, but the header has 7"
        );
        let e = parse_summary("sensor,band\n", p).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("x/summary.csv:1: the header has no column `view_zenith`"));
        assert!(parse_summary("", p).is_err());
    }

    fn folder(views: &[(f64, f64, f64)], csv: &str) -> RunFolder {
        RunFolder {
            dir: "f".into(),
            run: RunMeta {
                sensors: vec![SensorMeta {
                    name: "pp".into(),
                    spp: 1,
                    width: 1,
                    height: 1,
                    views: views
                        .iter()
                        .map(|&(s, z, a)| ViewMeta {
                            label: format!("vz{s:+}"),
                            signed_zenith: Some(s),
                            zenith: z,
                            azimuth: a,
                            exr: String::new(),
                        })
                        .collect(),
                }],
                ..run_meta(&[], "cpu")
            },
            summary_path: "f/summary.csv".into(),
            summary: parse_summary(
                &format!("sensor,view_zenith,view_azimuth,band,quantity,value,stderr\n{csv}"),
                Path::new("f/summary.csv"),
            )
            .unwrap(),
        }
    }

    #[test]
    fn sweep_rows_join_views_by_angle_and_sort_by_signed_zenith() {
        // Views +30 (azimuth 122.8), −30 (302.8) and nadir; rows in another order, a `da` row
        // that is ignored, nadir's azimuth irrelevant.
        let f = folder(
            &[(30.0, 30.0, 122.8), (-30.0, 30.0, 302.8), (0.0, 0.0, 122.8)],
            "pp,30,302.8,red,brf,0.02,0.001\npp,0,7,red,brf,0.03,0.001\n\
             pp,30,122.8,red,brf,0.05,0.002\npp,30,122.8,tir,da,1,0.1\n",
        );
        let s = sweep_series(&f, &f.run.sensors[0]).unwrap();
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].x, vec![-30.0, 0.0, 30.0]);
        assert_eq!(s[0].y, vec![0.02, 0.03, 0.05]);
        assert_eq!(s[0].se, vec![0.001, 0.001, 0.002]);
        // A row at an angle no view has, and a view without a row, are errors.
        let bad = folder(&[(30.0, 30.0, 122.8)], "pp,30,100,red,brf,0.02,0.001\n");
        let e = sweep_series(&bad, &bad.run.sensors[0])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f/summary.csv:2: no view of sensor `pp`"),
            "{e}"
        );
        let bad = folder(
            &[(30.0, 30.0, 122.8), (0.0, 0.0, 0.0)],
            "pp,30,122.8,red,brf,0.02,0.001\n",
        );
        let e = sweep_series(&bad, &bad.run.sensors[0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("band `red` has no row for view `vz+0`"), "{e}");
    }

    #[test]
    fn natural_order_of_scene_names() {
        let mut v = vec![
            "trees-300k",
            "trees-50k",
            "bench 100001 instances",
            "trees-100k",
        ];
        v.sort_by_key(|s| natural_key(s));
        assert_eq!(
            v,
            vec![
                "bench 100001 instances",
                "trees-50k",
                "trees-100k",
                "trees-300k"
            ]
        );
    }

    #[test]
    fn numbers_and_titles() {
        assert_eq!(fmt_num(120.0), "120");
        assert_eq!(fmt_res(1.0), "1.0");
        assert_eq!(fmt_res(0.2), "0.2");
        assert_eq!(band_title("nir"), "NIR");
        assert_eq!(band_title("swir1"), "swir1");
        assert!(angle_diff(359.9999999, 0.0) < 1e-6);
    }
}
