//! The experiment runner the CLI calls: generate → render with the renderer it is given →
//! outputs. It never chooses a backend: the caller passes one in.

use crate::error::Result;
use crate::experiment::Experiment;
use crate::georef::SceneFrame;
use crate::output::{write_outputs, OutputReport, RunInfo};
use std::path::PathBuf;
use std::time::Instant;
use sylva_render::{Progress, Renderer, Timing};
use sylva_scene::{Scene, SceneStats};

/// Options of a run.
pub struct RunOptions<'a> {
    /// Output folder; `None` means the experiment's `output`.
    pub output: Option<PathBuf>,
    /// Samples per pixel for every sensor instead of each sensor's `spp`.
    pub spp: Option<u32>,
    /// Receives render progress.
    pub progress: &'a dyn Progress,
    /// Timings, notes and options the caller adds to `run.json`.
    pub info: RunInfo,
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

/// Renders `scene` for `exp` with `renderer` and writes the outputs.
///
/// # Errors
/// [`crate::Error::Invalid`] when the spec does not fit the scene in a way the file's sensors
/// show (see [`Experiment::check_render`]); [`crate::Error::Render`] when the renderer fails or
/// refuses the spec; output errors as [`write_outputs`].
pub fn render_scene(
    exp: &Experiment,
    scene: &Scene,
    renderer: &mut dyn Renderer,
    opts: &RunOptions<'_>,
) -> Result<RunReport> {
    let t = Instant::now();
    exp.check_spp_override(opts.spp)?;
    // Spec problems that only the scene shows (a camera below a DEM ground) at their line.
    exp.check_render(scene, opts.spp)?;
    let spec = exp.render_spec(opts.spp);
    let mut info = opts.info.clone();
    info.timings.push(seconds_since(t, "check_render"));
    let t = Instant::now();
    // More bands than one pass carries: passes over the same scene, put back together.
    let render = sylva_render::render_bands(renderer, scene, &spec, opts.progress)?;
    info.timings.push(seconds_since(t, "render"));
    if info.spp_override.is_none() {
        info.spp_override = opts.spp;
    }
    info.origin = Some(scene.origin);
    let out_dir = opts.output.clone().unwrap_or_else(|| exp.output.clone());
    let t = Instant::now();
    let scene_hash = scene.content_hash();
    info.timings.push(seconds_since(t, "scene_hash"));
    let frame = SceneFrame::of(scene);
    let outputs = write_outputs(exp, &scene_hash, &frame, &render, &out_dir, &info)?;
    Ok(RunReport {
        scene_stats: scene.stats(),
        scene_hash,
        outputs,
    })
}

/// Generates the experiment's scene, renders it with `renderer` and writes the outputs.
///
/// # Errors
/// As [`Experiment::build_scene`] and [`render_scene`].
pub fn run(
    exp: &Experiment,
    renderer: &mut dyn Renderer,
    opts: &RunOptions<'_>,
) -> Result<RunReport> {
    exp.check_spp_override(opts.spp)?;
    let t = Instant::now();
    let scene = exp.build_scene()?;
    let mut info = opts.info.clone();
    info.timings.push(seconds_since(t, "generate"));
    let opts = RunOptions {
        output: opts.output.clone(),
        spp: opts.spp,
        progress: opts.progress,
        info,
    };
    render_scene(exp, &scene, renderer, &opts)
}
