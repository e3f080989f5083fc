//! The run API: [`execute`] renders an experiment's scene with the renderer it is given and
//! returns the [`RunResult`] in memory (no files); [`render_scene`] and [`run`] (generate
//! first) also write it ([`crate::write_outputs`]), into an output folder locked for the run
//! and swapped in whole ([`RunFolder`]). The CLI, `sylva sweep` and the Python
//! package all go through it. It never chooses a backend: the caller passes one in.

use crate::atomic::{lock_output, RunFolder};
use crate::error::Result;
use crate::experiment::Experiment;
use crate::georef::SceneFrame;
use crate::metadata::{Concurrent, RunInfo};
use crate::output::{write_outputs_to, OutputReport};
use crate::results::RunResult;
use std::path::PathBuf;
use std::time::Instant;
use sylva_render::{Progress, Renderer, Timing};
use sylva_scene::{Scene, SceneStats};

/// Options of [`execute`] (and, in [`RunOptions`], of the runs that write files).
#[derive(Clone)]
pub struct ExecuteOptions<'a> {
    /// Samples per pixel for every sensor instead of each sensor's `spp`.
    pub spp: Option<u32>,
    /// Receives render progress.
    pub progress: &'a dyn Progress,
    /// Timings, notes and options the caller adds to the metadata (`run.json`).
    pub info: RunInfo,
}

impl<'a> ExecuteOptions<'a> {
    /// Each sensor's `spp`, progress to `progress`, nothing added to the metadata.
    pub fn new(progress: &'a dyn Progress) -> ExecuteOptions<'a> {
        ExecuteOptions {
            spp: None,
            progress,
            info: RunInfo::default(),
        }
    }
}

/// Options of [`render_scene`] and [`run`]: the output folder and how to render.
#[derive(Clone)]
pub struct RunOptions<'a> {
    /// Output folder; `None` means the experiment's `output`.
    pub output: Option<PathBuf>,
    /// The render's options, as [`execute`] takes them.
    pub execute: ExecuteOptions<'a>,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Statistics of the rendered scene.
    pub scene_stats: SceneStats,
    /// Its content hash.
    pub scene_hash: String,
    /// The files written.
    pub outputs: OutputReport,
}

fn seconds_since(t: Instant, stage: &str) -> Timing {
    Timing {
        stage: stage.into(),
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// Renders `scene` (built for `exp`) with `renderer` and returns the result in memory: the
/// spec is resolved against the scene once ([`Experiment::check_render`]) and that pass is
/// what the renderer is handed. The metadata's timings are `opts.info`'s, then
/// `check_render`, `render` (with `scene_hash`, computed alongside it), then the renderer's
/// own.
///
/// # Errors
/// [`crate::Error::Invalid`] for an `--spp` override over the budget or a spec that does not
/// fit the scene in a way the file's sensors show (a camera below the ground, at its line);
/// [`crate::Error::Render`] when the renderer fails or refuses the spec;
/// [`crate::Error::Output`] when the render does not match the experiment.
pub fn execute(
    exp: &Experiment,
    scene: &Scene,
    renderer: &mut dyn Renderer,
    opts: &ExecuteOptions<'_>,
) -> Result<RunResult> {
    let t = Instant::now();
    exp.check_spp_override(opts.spp)?;
    let passes = exp.check_render(scene, opts.spp)?;
    let mut info = opts.info.clone();
    info.timings.push(seconds_since(t, "check_render"));
    // The scene's hash is computed on its own thread while the scene renders (the render
    // waits on the GPU, or leaves a core's worth of slack for a moment), so that it costs the
    // run nothing; run.json lists it `during` the render.
    let t = Instant::now();
    let (render, (scene_hash, hash_timing)) = std::thread::scope(|s| {
        let hash = s.spawn(|| {
            let t = Instant::now();
            (scene.content_hash(), seconds_since(t, "scene_hash"))
        });
        // More bands than one pass carries: passes over the same scene, put back together.
        let render = sylva_render::render_bands(renderer, scene, &passes, opts.progress);
        (render, joined(hash))
    });
    let render = render?;
    info.timings.push(seconds_since(t, "render"));
    info.concurrent.push(Concurrent {
        during: "render".into(),
        timings: vec![hash_timing],
    });
    if info.spp_override.is_none() {
        info.spp_override = opts.spp;
    }
    info.origin = Some(scene.origin);
    RunResult::new(exp, &scene_hash, &SceneFrame::of(scene), &render, &info)
}

/// Renders `scene` for `exp` with `renderer` ([`execute`]) and writes the outputs into
/// `opts.output` (or the experiment's `output`), which is locked before the render.
///
/// # Errors
/// As [`crate::atomic::lock_output`], [`execute`] and [`write_outputs`].
pub fn render_scene(
    exp: &Experiment,
    scene: &Scene,
    renderer: &mut dyn Renderer,
    opts: &RunOptions<'_>,
) -> Result<RunReport> {
    let folder = lock_output(&output_dir(exp, opts))?;
    render_scene_into(exp, scene, renderer, opts, folder)
}

/// The output folder of a run: `opts.output`, or the experiment's `output`.
pub fn output_dir(exp: &Experiment, opts: &RunOptions<'_>) -> PathBuf {
    opts.output.clone().unwrap_or_else(|| exp.output.clone())
}

/// As [`render_scene`] into `folder`, an output folder the caller locked earlier
/// ([`crate::atomic::lock_output`], e.g. before building the scene).
///
/// # Errors
/// As [`execute`] and [`write_outputs_to`].
pub fn render_scene_into(
    exp: &Experiment,
    scene: &Scene,
    renderer: &mut dyn Renderer,
    opts: &RunOptions<'_>,
    folder: RunFolder,
) -> Result<RunReport> {
    let result = execute(exp, scene, renderer, &opts.execute)?;
    let outputs = write_outputs_to(&result, folder)?;
    Ok(RunReport {
        scene_stats: scene.stats(),
        scene_hash: result.metadata.scene_hash,
        outputs,
    })
}

/// Generates the experiment's scene, renders it with `renderer` and writes the outputs. The
/// output folder is checked and locked first, before any work.
///
/// # Errors
/// As [`crate::atomic::lock_output`], [`Experiment::build_scene`] and [`render_scene`].
pub fn run(
    exp: &Experiment,
    renderer: &mut dyn Renderer,
    opts: &RunOptions<'_>,
) -> Result<RunReport> {
    exp.check_spp_override(opts.execute.spp)?;
    let folder = lock_output(&output_dir(exp, opts))?;
    let t = Instant::now();
    let scene = exp.build_scene()?;
    let mut opts = opts.clone();
    opts.execute.info.timings.push(seconds_since(t, "generate"));
    render_scene_into(exp, &scene, renderer, &opts, folder)
}

/// What the thread of `handle` returned; its panic goes on in the caller.
pub fn joined<T>(handle: std::thread::ScopedJoinHandle<'_, T>) -> T {
    handle
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}
