//! The one place the Python package meets Sylva's run pipeline: a validated experiment in,
//! in-memory images, summary rows and run metadata out, on a renderer and a scene cache kept
//! across runs ([`Engine`]).
//!
//! Everything goes through the workspace's run API: the backend is chosen by
//! [`sylva_backend::choose`] as `sylva run` chooses it, scenes are reused through
//! [`sylva_exp::SceneCache`] as `sylva sweep` reuses them, and a run is
//! [`sylva_exp::execute`], whose [`RunResult`] holds the EXR's channels, the summary rows, the
//! tables and the content of `run.json`; [`Outcome::write`] writes exactly `sylva run`'s files from it.

use serde_json::{json, Value};
use std::path::Path;
use std::time::Instant;
use sylva_exp::summary::{band_tables, summary_rows};
use sylva_exp::{execute, ExecuteOptions, Experiment, RunInfo, RunResult, SceneCache, SummaryRow};
use sylva_render::{Progress, Renderer, Timing};
use sylva_sweep::ACCEL_STAGES;

/// The columns of `summary.csv`, in order (the Python `Result.summary` DataFrame's).
pub use sylva_exp::SUMMARY_COLUMNS;

/// Which renderer an [`Engine`] uses: `sylva run --backend`'s choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Backend(pub sylva_backend::Backend);

impl Backend {
    /// `auto`, `vulkan` or `cpu`.
    pub fn parse(s: &str) -> Option<Backend> {
        s.parse().ok().map(Backend)
    }

    /// The name `run.json` gives it.
    pub fn name(self) -> &'static str {
        self.0.name()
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
    renderer: Option<Box<dyn Renderer + Send>>,
    /// Notes on how the renderer was chosen (e.g. why `auto` fell back to the CPU).
    notes: Vec<String>,
    setup: Vec<Timing>,
    scenes: SceneCache,
    renders: usize,
    accel_builds: usize,
}

/// What a run gives, in memory: the run's result (Python reads it through
/// [`crate::arrays`]) and its metadata.
pub struct Outcome {
    /// The result: summary rows, every channel, the tables, CRS, origin and run.json's content.
    pub result: RunResult,
    /// The run's metadata: the content of `run.json` (its `write_outputs` stage only once
    /// written) and `cache`, what the session reused.
    pub metadata: Value,
}

impl Outcome {
    /// Writes the files `sylva run` writes (EXR, GeoTIFF, PNG, `summary.csv`, `run.json`)
    /// as the run in folder `dir`; returns them in writing order.
    ///
    /// # Errors
    /// As [`sylva_exp::write_outputs`].
    pub fn write(&self, dir: &Path) -> Result<Vec<std::path::PathBuf>, Error> {
        Ok(self.result.write(dir)?.files)
    }
}

fn seconds_since(t: Instant, stage: &str) -> Timing {
    Timing {
        stage: stage.into(),
        seconds: t.elapsed().as_secs_f64(),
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

    /// The renderer, made on first use for passes of `shape`, as `sylva run` makes it.
    fn renderer(&mut self, shape: sylva_render::PassShape) -> Result<(), Error> {
        if self.renderer.is_none() {
            let chosen = sylva_backend::choose(
                self.options.backend.0,
                self.options.device.as_deref(),
                self.options.threads,
                shape,
            )
            .map_err(|e| {
                Error::Render(sylva_render::Error::Backend {
                    backend: "vulkan",
                    message: e.to_string(),
                })
            })?;
            self.notes = chosen.notes;
            self.setup = chosen.timings;
            self.renderer = Some(chosen.renderer);
        }
        Ok(())
    }

    /// Counts a render and whether it built an acceleration structure.
    fn count_render<'a>(&mut self, timings: impl Iterator<Item = (&'a str, f64)>) {
        self.renders += 1;
        let mut built = false;
        for (stage, seconds) in timings {
            built |= ACCEL_STAGES.contains(&stage) && seconds > 0.0;
        }
        self.accel_builds += usize::from(built);
    }

    /// Runs `exp` (every sensor's `spp`, or `spp` for all): builds or reuses its scene and
    /// renders it through [`sylva_exp::execute`], all in memory. `progress` may cancel.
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
        exp.check_spp_override(spp)?;
        self.renderer(exp.pass_shape())?;
        let t = Instant::now();
        let (scene, built) = self.scenes.scene(exp)?;
        let mut info = RunInfo {
            timings: self.setup.clone(),
            notes: self.notes.clone(),
            backend_requested: Some(self.options.backend.name().to_string()),
            ..RunInfo::default()
        };
        info.timings.push(seconds_since(
            t,
            if built { "generate" } else { "reuse_scene" },
        ));
        let opts = ExecuteOptions {
            spp,
            progress,
            info,
        };
        let renderer = self.renderer.as_mut().expect("made above");
        let result = match execute(exp, scene, renderer.as_mut(), &opts) {
            Ok(r) => r,
            Err(e) => {
                if matches!(e, Error::Render(_)) {
                    // Nothing of a failed render's state is trusted: rebuild the scene next time.
                    self.scenes.clear();
                }
                return Err(e);
            }
        };
        self.count_render(
            result
                .metadata
                .timings
                .iter()
                .map(|t| (t.stage.as_str(), t.seconds)),
        );
        let mut metadata =
            serde_json::to_value(&result.metadata).map_err(|e| sylva_exp::Error::Output {
                path: exp.file.clone(),
                message: e.to_string(),
            })?;
        metadata["cache"] = json!({
            "scene_built": built,
            "scene_builds": self.scenes.builds(),
            "renders": self.renders,
            "accel_builds": self.accel_builds,
        });
        Ok(Outcome { result, metadata })
    }

    /// The summary rows of `exp` only, as `sylva sweep` computes a point's: no images and
    /// no metadata.
    ///
    /// # Errors
    /// As [`Engine::run`].
    pub fn run_summary(
        &mut self,
        exp: &Experiment,
        spp: Option<u32>,
        progress: &dyn Progress,
    ) -> Result<Vec<SummaryRow>, Error> {
        exp.check_spp_override(spp)?;
        self.renderer(exp.pass_shape())?;
        let (scene, _) = self.scenes.scene(exp)?;
        let passes = exp.check_render(scene, spp)?;
        let renderer = self.renderer.as_mut().expect("made above");
        let render = match sylva_render::render_bands(renderer.as_mut(), scene, &passes, progress) {
            Ok(r) => r,
            Err(e) => {
                self.scenes.clear();
                return Err(Error::Render(e));
            }
        };
        self.count_render(render.timings.iter().map(|t| (t.stage.as_str(), t.seconds)));
        summary_rows(exp, &render, &band_tables(&exp.bands))
    }
}
