//! The one place the Python package meets Sylva's run pipeline: a validated experiment in,
//! in-memory images, summary rows and run metadata out, on a renderer and a scene cache kept
//! across runs ([`Engine`]).
//!
//! Built on today's pieces (`Experiment::build_scene` through [`SceneCache`],
//! `Experiment::render_spec`, `Renderer::render`, [`summary_rows_cached`], and
//! [`sylva_exp::band_products`] for the EXR channels' per-pixel values); the backend is chosen
//! here from `sylva_cpu` and `sylva_vk` directly. When the in-memory run API of the Rust
//! workspace lands, this module is what changes: the rest of the package only sees [`Engine`],
//! [`Outcome`] and [`SensorImages`].

use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;
use sylva_exp::georef::{CameraPose, MapGrid, SceneFrame};
use sylva_exp::{band_products, write_outputs, Experiment, RunInfo, SummaryRow};
use sylva_render::{BandKind, Progress, Render, Renderer, SensorKind, Timing, View};
use sylva_sweep::{summary_rows_cached, PlanckCache, SceneCache, ACCEL_STAGES};

/// The columns of `summary.csv`, in order (the Python `Result.summary` DataFrame's).
pub const SUMMARY_COLUMNS: [&str; 7] = [
    "sensor",
    "view_zenith",
    "view_azimuth",
    "band",
    "quantity",
    "value",
    "stderr",
];

/// Which renderer an [`Engine`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// A hardware Vulkan ray-tracing GPU when present, else the CPU renderer.
    Auto,
    /// The Vulkan renderer (any ray-tracing device, lavapipe included).
    Vulkan,
    /// The CPU reference renderer.
    Cpu,
}

impl Backend {
    /// `auto`, `vulkan` or `cpu`.
    pub fn parse(s: &str) -> Option<Backend> {
        match s {
            "auto" => Some(Backend::Auto),
            "vulkan" => Some(Backend::Vulkan),
            "cpu" => Some(Backend::Cpu),
            _ => None,
        }
    }

    /// The name `run.json` gives it.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Vulkan => "vulkan",
            Backend::Cpu => "cpu",
        }
    }
}

/// How an [`Engine`] renders.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EngineOptions {
    /// The backend asked for.
    pub backend: Backend,
    /// The Vulkan device (name, index or `auto`), if any.
    pub device: Option<String>,
    /// CPU render threads; `None` means one per core.
    pub threads: Option<usize>,
}

/// An error of a run: the experiment's (diagnostics with their lines) or the renderer's.
pub type Error = sylva_exp::Error;

/// A renderer and the scene cache, kept across runs: a loop of runs whose experiments change
/// no geometry builds the scene once, and the renderer keeps its acceleration structures.
pub struct Engine {
    options: EngineOptions,
    renderer: Option<Box<dyn Renderer>>,
    /// Notes on how the renderer was chosen (e.g. why `auto` fell back to the CPU).
    notes: Vec<String>,
    setup: Vec<Timing>,
    scenes: SceneCache,
    planck: PlanckCache,
    renders: usize,
    accel_builds: usize,
}

/// One sensor's images: `value` and `stderr` per view, band, row and column (row 0 north for
/// orthographic views), the EXR's first two channels of each band.
pub struct SensorImages {
    /// Sensor name.
    pub name: String,
    /// `orthographic`, `perspective`, `fisheye` or `brf`.
    pub kind: &'static str,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The views, in order.
    pub views: Vec<View>,
    /// Band names.
    pub bands: Vec<String>,
    /// Per band: `brf` (reflective) or `bt` (thermal).
    pub quantities: Vec<&'static str>,
    /// Per band: the unit of `value` (`1` or `K`).
    pub units: Vec<&'static str>,
    /// Per band: its wavelength range (µm), if known.
    pub ranges_um: Vec<Option<[f64; 2]>>,
    /// Values, view-major then band, row, column.
    pub value: Vec<f32>,
    /// Standard errors, laid out as `value`.
    pub stderr: Vec<f32>,
    /// Orthographic sensors: the map (world coordinates).
    pub map: Option<MapGrid>,
    /// Cameras: the pose (world coordinates).
    pub pose: Option<CameraPose>,
}

/// What a run gives, in memory.
pub struct Outcome {
    /// The rows of `summary.csv`.
    pub summary: Vec<SummaryRow>,
    /// Per sensor, its images.
    pub images: Vec<SensorImages>,
    /// The run's metadata (the `run.json` fields known without writing files, and `cache`).
    pub metadata: Value,
    /// The experiment's CRS (`EPSG:N` or WKT), if any.
    pub crs: Option<String>,
    /// World coordinates of the scene's local origin.
    pub origin: [f64; 3],
    exp: Experiment,
    render: Render,
    scene_hash: String,
    frame: SceneFrame,
    info: RunInfo,
}

impl Outcome {
    /// Writes the files `sylva run` writes (EXR, GeoTIFF, PNG, `summary.csv`, `run.json`)
    /// into `dir`; returns them in writing order.
    ///
    /// # Errors
    /// As [`write_outputs`].
    pub fn write(&self, dir: &Path) -> Result<Vec<std::path::PathBuf>, Error> {
        let report = write_outputs(
            &self.exp,
            &self.scene_hash,
            &self.frame,
            &self.render,
            dir,
            &self.info,
        )?;
        Ok(report.files)
    }
}

fn seconds_since(t: Instant, stage: &str) -> Timing {
    Timing {
        stage: stage.into(),
        seconds: t.elapsed().as_secs_f64(),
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

impl Engine {
    /// An engine with no renderer yet (it is made on the first run, on the calling thread).
    pub fn new(options: EngineOptions) -> Engine {
        Engine {
            options,
            renderer: None,
            notes: Vec::new(),
            setup: Vec::new(),
            scenes: SceneCache::default(),
            planck: PlanckCache::default(),
            renders: 0,
            accel_builds: 0,
        }
    }

    /// Its options.
    pub fn options(&self) -> &EngineOptions {
        &self.options
    }

    /// Scenes built, renders done and renders that built an acceleration structure, so far.
    pub fn counts(&self) -> (usize, usize, usize) {
        (self.scenes.builds(), self.renders, self.accel_builds)
    }

    /// The renderer, made on first use for `bands` bands.
    fn renderer(&mut self, bands: usize) -> Result<&mut Box<dyn Renderer>, Error> {
        if self.renderer.is_none() {
            let t0 = Instant::now();
            let backend_error = |message: String| {
                sylva_exp::Error::Render(sylva_render::Error::Backend {
                    backend: "vulkan",
                    message,
                })
            };
            let cpu = |threads| Box::new(sylva_cpu::CpuRenderer::new(threads)) as Box<dyn Renderer>;
            let open = |selector| {
                let options = sylva_vk::VulkanOptions {
                    bands,
                    ..sylva_vk::VulkanOptions::default()
                };
                sylva_vk::VulkanRenderer::with_options(selector, &options)
            };
            let selector = self.options.device.as_deref().map_or(
                sylva_vk::DeviceSelector::Auto,
                sylva_vk::DeviceSelector::parse,
            );
            let renderer = match self.options.backend {
                Backend::Cpu => cpu(self.options.threads),
                Backend::Auto => match open(selector) {
                    Ok(r) => Box::new(r) as Box<dyn Renderer>,
                    Err(e) => {
                        self.notes
                            .push(format!("vulkan unavailable ({e}): rendered on cpu"));
                        cpu(self.options.threads)
                    }
                },
                Backend::Vulkan => {
                    let made = match (&self.options.device, open(selector)) {
                        (_, Ok(r)) => Ok(r),
                        // No device named and no hardware GPU: any usable ray-tracing device.
                        (None, Err(e)) => match sylva_vk::list_devices()
                            .ok()
                            .and_then(|d| d.into_iter().find(|d| d.is_usable()))
                        {
                            Some(d) => open(sylva_vk::DeviceSelector::Index(d.index)),
                            None => Err(e),
                        },
                        (Some(_), Err(e)) => Err(e),
                    };
                    Box::new(made.map_err(|e| backend_error(e.to_string()))?)
                }
            };
            self.setup = vec![seconds_since(t0, "backend_setup")];
            self.renderer = Some(renderer);
        }
        Ok(self.renderer.as_mut().expect("made above"))
    }

    /// Runs `exp` (every sensor's `spp`, or `spp` for all): builds or reuses its scene, renders
    /// it and derives the summary rows and per-pixel products in memory. `progress` may cancel.
    ///
    /// # Errors
    /// The experiment's errors (`--spp` budget, a camera below the ground, a generator's
    /// failure), with their lines; [`sylva_render::Error::Cancelled`] when cancelled; other
    /// render errors.
    pub fn run(
        &mut self,
        exp: &Experiment,
        spp: Option<u32>,
        progress: &dyn Progress,
    ) -> Result<Outcome, Error> {
        let started = Instant::now();
        let (render, built, mut timings) = self.render(exp, spp, progress, true)?;
        let scene = self.scenes.current().expect("rendered above");
        let t = Instant::now();
        let summary = summary_rows_cached(exp, &render, &mut self.planck);
        let frame = SceneFrame::of(scene);
        let images = images(exp, &render, &frame, &mut self.planck);
        timings.push(seconds_since(t, "outputs"));
        let t = Instant::now();
        let scene_hash = scene.content_hash();
        timings.push(seconds_since(t, "scene_hash"));
        let origin = scene.origin;
        let mut info = RunInfo {
            timings: self.setup.clone(),
            notes: self.notes.clone(),
            spp_override: spp,
            backend_requested: Some(self.options.backend.name().to_string()),
            origin: Some(origin),
            ..RunInfo::default()
        };
        info.timings.extend(timings);
        let metadata = self.metadata(exp, &render, &scene_hash, &info, built, started);
        Ok(Outcome {
            summary,
            images,
            metadata,
            crs: exp.crs.as_ref().map(|c| c.to_string()),
            origin,
            exp: exp.clone(),
            render,
            scene_hash,
            frame,
            info,
        })
    }

    /// The summary rows of `exp` only, as `sylva sweep` computes a point's: no images, no
    /// metadata, and no scene check before the render (the renderer checks the spec).
    ///
    /// # Errors
    /// As [`Engine::run`].
    pub fn run_summary(
        &mut self,
        exp: &Experiment,
        spp: Option<u32>,
        progress: &dyn Progress,
    ) -> Result<Vec<SummaryRow>, Error> {
        let (render, _, _) = self.render(exp, spp, progress, false)?;
        Ok(summary_rows_cached(exp, &render, &mut self.planck))
    }

    /// Builds or reuses the scene of `exp` and renders it (after [`Experiment::check_render`]
    /// with `check`); returns the render, whether the scene was built, and the stages timed.
    fn render(
        &mut self,
        exp: &Experiment,
        spp: Option<u32>,
        progress: &dyn Progress,
        check: bool,
    ) -> Result<(Render, bool, Vec<Timing>), Error> {
        exp.check_spp_override(spp)?;
        let mut timings = Vec::new();
        self.renderer(exp.bands.len())?;
        let renderer = self.renderer.as_mut().expect("made above");
        let t = Instant::now();
        let (scene, built) = self.scenes.scene(exp)?;
        timings.push(seconds_since(
            t,
            if built { "generate" } else { "reuse_scene" },
        ));
        let t = Instant::now();
        if check {
            exp.check_render(scene, spp)?;
        }
        let spec = exp.render_spec(spp);
        timings.push(seconds_since(t, "check_render"));
        let t = Instant::now();
        let render = match renderer.render(scene, &spec, progress) {
            Ok(r) => r,
            Err(e) => {
                // Nothing of a failed render's state is trusted: rebuild the scene next time.
                self.scenes.clear();
                return Err(Error::Render(e));
            }
        };
        timings.push(seconds_since(t, "render"));
        self.renders += 1;
        let accel_built = render
            .timings
            .iter()
            .any(|t| ACCEL_STAGES.contains(&t.stage.as_str()) && t.seconds > 0.0);
        self.accel_builds += usize::from(accel_built);
        Ok((render, built, timings))
    }

    /// The `run.json` fields known in memory, and `cache`: what this engine reused.
    fn metadata(
        &self,
        exp: &Experiment,
        render: &Render,
        scene_hash: &str,
        info: &RunInfo,
        scene_built: bool,
        started: Instant,
    ) -> Value {
        let mut vi = 0usize;
        let sensors: Vec<Value> = exp
            .sensors
            .iter()
            .map(|s| {
                let views = &render.views[vi..vi + s.views.len()];
                vi += s.views.len();
                json!({
                    "name": s.name,
                    "kind": kind_name(&s.kind),
                    "spp": views.first().map_or(s.spp, |v| v.spp),
                    "width": views.first().map_or(0, |v| v.width),
                    "height": views.first().map_or(0, |v| v.height),
                    "pose": CameraPose::of(&s.kind),
                    "views": views.iter().map(|v| json!({
                        "label": v.view.label,
                        "signed_zenith": v.view.signed_zenith_deg,
                        "zenith": v.view.zenith_deg,
                        "azimuth": v.view.azimuth_deg,
                        "nodata_pixels": v.nodata,
                        "spp_used": v.spp,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        let timings: Vec<Value> = info
            .timings
            .iter()
            .chain(&render.timings)
            .map(|t| json!({"stage": t.stage, "seconds": t.seconds}))
            .collect();
        json!({
            "sylva_version": env!("CARGO_PKG_VERSION"),
            "experiment": {"name": exp.name, "file": exp.file.display().to_string(), "hash": exp.hash},
            "scene_hash": scene_hash,
            "origin": info.origin,
            "crs": exp.crs.as_ref().map(|c| c.to_string()),
            "backend": render.backend,
            "backend_requested": info.backend_requested,
            "device": render.device,
            "seed": exp.seed,
            "spp_override": info.spp_override,
            "min_depth": exp.min_depth,
            "max_depth": exp.max_depth,
            "sensors": sensors,
            "nodata_pixels": render.views.iter().map(|v| v.nodata).sum::<u64>(),
            "rays": render.rays,
            "timings": timings,
            "wall_seconds": started.elapsed().as_secs_f64(),
            "notes": info.notes,
            "cache": {
                "scene_built": scene_built,
                "scene_builds": self.scenes.builds(),
                "renders": self.renders,
                "accel_builds": self.accel_builds,
            },
        })
    }
}

/// Every sensor's images: per view and band, the EXR's value and standard-error channels.
fn images(
    exp: &Experiment,
    render: &Render,
    frame: &SceneFrame,
    planck: &mut PlanckCache,
) -> Vec<SensorImages> {
    let tables: Vec<_> = exp
        .bands
        .iter()
        .map(|b| match (&b.kind, b.range_um) {
            (BandKind::Thermal { .. }, Some(r)) => Some(planck.get(r)),
            _ => None,
        })
        .collect();
    let mut out = Vec::new();
    let mut vi = 0usize;
    for sensor in &exp.sensors {
        let views = &render.views[vi..vi + sensor.views.len()];
        vi += sensor.views.len();
        let (width, height) = views.first().map_or((0, 0), |v| (v.width, v.height));
        let n = (width * height) as usize;
        let mut value = Vec::with_capacity(n * views.len() * exp.bands.len());
        let mut stderr = Vec::with_capacity(value.capacity());
        for v in views {
            for (b, img) in v.bands.iter().enumerate() {
                let p = band_products(
                    &exp.bands[b].name,
                    img,
                    tables[b].as_ref(),
                    exp.band_centre[b],
                );
                value.extend_from_slice(&p.channels[0].1);
                stderr.extend_from_slice(&p.channels[1].1);
            }
        }
        out.push(SensorImages {
            name: sensor.name.clone(),
            kind: kind_name(&sensor.kind),
            width,
            height,
            views: views.iter().map(|v| v.view.clone()).collect(),
            bands: exp.bands.iter().map(|b| b.name.clone()).collect(),
            quantities: tables
                .iter()
                .map(|t| if t.is_some() { "bt" } else { "brf" })
                .collect(),
            units: tables
                .iter()
                .map(|t| if t.is_some() { "K" } else { "1" })
                .collect(),
            ranges_um: exp.bands.iter().map(|b| b.range_um).collect(),
            value,
            stderr,
            map: MapGrid::of(&sensor.kind, frame, width, height),
            pose: CameraPose::of(&sensor.kind),
        });
    }
    out
}
