//! One function per subcommand.

use crate::backend;
use crate::cli::{Cli, Command, RenderArgs};
use crate::progress::{ProgressMode, Reporter};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;
use sylva_exp::{ExecuteOptions, Experiment, RunInfo, RunOptions, RunReport, SceneReport};
use sylva_render::{PassShape, Timing};
use sylva_scene::{Scene, SceneStats};

/// Runs the parsed command; `started` is when the process started (for `run.json`'s wall time).
pub fn dispatch(cli: Cli, started: Instant) -> anyhow::Result<()> {
    match cli.command {
        Command::Generate {
            experiment,
            output,
            flatten,
        } => generate(&experiment, output, flatten),
        Command::Render {
            experiment,
            scene,
            force,
            render,
        } => run(&experiment, scene.as_deref(), force, &render, started),
        Command::Run { experiment, render } => run(&experiment, None, false, &render, started),
        Command::Validate { experiment } => validate(&experiment),
        Command::Devices => devices(),
        Command::Schema => {
            let schema = serde_json::to_string_pretty(&sylva_exp::schema::json_schema())?;
            println!("{schema}");
            Ok(())
        }
        Command::Sweep {
            experiment,
            shard,
            images,
            no_resume,
            chunk,
            render,
        } => sweep(
            &experiment,
            shard.as_deref(),
            images,
            no_resume,
            chunk,
            &render,
        ),
        Command::SweepMerge { inputs, output } => sweep_merge(&inputs, output.as_deref()),
        Command::Figures(args) => crate::figures_cmd::run(&args),
        Command::Tree {
            output,
            height,
            crown_base,
            crown_diameter,
            crown,
            lai,
            leaf_radius,
            mean_inclination,
            trunk_diameter,
            seed,
        } => {
            use sylva_gen::leaf_cloud::{Lad, LeafShape};
            use sylva_gen::tree::{CrownForm, TreeParams};
            let crown = match crown.as_str() {
                "ellipsoid" => CrownForm::Ellipsoid,
                "cone" => CrownForm::Cone,
                "cylinder" => CrownForm::Cylinder,
                other => anyhow::bail!("--crown `{other}`: use ellipsoid, cone or cylinder"),
            };
            let params = TreeParams {
                height_m: height,
                crown_base_m: crown_base,
                crown_diameter_m: crown_diameter,
                crown,
                crown_lai: lai,
                leaf: LeafShape::Disc {
                    radius: leaf_radius,
                },
                lad: Lad::MeanInclination(mean_inclination),
                trunk_diameter_m: trunk_diameter,
                ..TreeParams::oasis_tree_belt()
            };
            let mesh = sylva_gen::tree::build(&params, seed).map_err(|e| anyhow::anyhow!("{e}"))?;
            let names = ["trunk".to_string(), "leaf".to_string()];
            sylva_gen::tree::write_obj(&mesh, &names, &output)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            println!(
                "wrote {} ({} triangles; OBJ materials `trunk` and `leaf`)",
                output.display(),
                mesh.triangles.len()
            );
            Ok(())
        }
        Command::Bench {
            trees,
            backend,
            spp,
            cpu_spp,
            pixels,
            device,
            output,
            tir,
            samples_per_launch,
            progress,
        } => crate::commands::bench(
            &trees,
            &backend,
            BenchOptions {
                spp,
                cpu_spp,
                pixels,
                tir,
                samples_per_launch,
            },
            device.as_deref(),
            output.as_deref(),
            progress,
        ),
    }
}

fn load(path: &Path) -> anyhow::Result<Experiment> {
    sylva_exp::load(path).map_err(|e| anyhow::anyhow!("{e}"))
}

/// The generation statistics that `generate` and `run` print: the generators' report (achieved
/// LAI and the like, per object) and the scene's sizes.
fn print_generation(report: &SceneReport, scene: &Scene) {
    for line in report.lines() {
        println!("{line}");
    }
    print_stats(&scene.stats());
}

fn print_stats(stats: &SceneStats) {
    println!(
        "scene: {} unique meshes, {} instances, {} unique triangles, {} instanced triangles",
        stats.meshes, stats.instances, stats.unique_triangles, stats.instanced_triangles
    );
    for m in &stats.materials {
        println!(
            "  material {:<12} area {:>12.2} m²  area index {:.4}",
            m.material, m.area_m2, m.area_index
        );
    }
}

fn generate(path: &Path, output: Option<PathBuf>, flatten: bool) -> anyhow::Result<()> {
    let exp = load(path)?;
    let t = Instant::now();
    let (scene, report) = exp
        .build_scene_with_report()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let generated = t.elapsed().as_secs_f64();
    let file = output.unwrap_or_else(|| exp.output.join("scene.glb"));
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    sylva_scene::glb::write_with_provenance(&scene, Some(&exp.provenance()), &file)
        .with_context(|| format!("writing {}", file.display()))?;
    print_generation(&report, &scene);
    let stats = scene.stats();
    println!(
        "generated in {generated:.2} s, written to {}",
        file.display()
    );
    if flatten {
        let flat = file.with_extension("flat.glb");
        sylva_scene::glb::write_flattened(&scene, &flat)
            .with_context(|| format!("writing {}", flat.display()))?;
        let bytes = std::fs::metadata(&flat).map_or(0, |m| m.len());
        println!(
            "flattened copy for viewers without instancing: {} ({:.1} MB, {} nodes, {} triangles drawn)",
            flat.display(),
            bytes as f64 / 1e6,
            stats.instances,
            stats.instanced_triangles
        );
        if stats.instances > FLAT_WARN_NODES || stats.instanced_triangles > FLAT_WARN_TRIANGLES {
            eprintln!(
                "warning: the flattened copy has {} nodes and {} triangles to draw; viewers build \
                 one object per node and may be slow or run out of memory (viewers that read \
                 EXT_mesh_gpu_instancing, such as three.js and Blender, open {} directly)",
                stats.instances,
                stats.instanced_triangles,
                file.display()
            );
        }
    }
    Ok(())
}

/// Above this many nodes a flattened export gets a warning (viewers create one object each).
const FLAT_WARN_NODES: usize = 100_000;
/// Above this many drawn triangles a flattened export gets a warning.
const FLAT_WARN_TRIANGLES: u64 = 100_000_000;

fn run(
    path: &Path,
    scene_file: Option<&Path>,
    force: bool,
    args: &RenderArgs,
    started: Instant,
) -> anyhow::Result<()> {
    let t = Instant::now();
    // Everything before this line: the process's start (loader, runtime) and parsing arguments.
    let process_start = Timing {
        stage: "process_start".into(),
        seconds: t.duration_since(started).as_secs_f64(),
    };
    let exp = load(path)?;
    // The --spp override against the samples and work budgets before the scene is built.
    exp.check_spp_override(args.spp)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    // The output folder is checked and locked before any work (issue 18: a path that cannot
    // hold the run, or a folder another run is writing, is refused now, not after the render).
    let out_dir = args.output.clone().unwrap_or_else(|| exp.output.clone());
    let folder = sylva_exp::lock_output(&out_dir).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut info = RunInfo {
        timings: vec![
            process_start,
            Timing {
                stage: "load".into(),
                seconds: t.elapsed().as_secs_f64(),
            },
        ],
        backend_requested: Some(args.backend.name().into()),
        spp_override: args.spp,
        process_started: Some(started),
        ..RunInfo::default()
    };
    // The backend (Vulkan: loading the driver, the device, the pipeline) is set up on its own
    // thread while the scene is read or generated, and so are the thermal bands' Planck tables
    // (which check_render would build); the run then waits only for what is left of them
    // (`backend_wait`), and run.json lists their stages as run `during` the scene's.
    let shape = exp.pass_shape();
    let ((scene, scene_stage), mut chosen, tables, waited) =
        std::thread::scope(|s| -> anyhow::Result<_> {
            let setup = s.spawn(|| {
                sylva_backend::choose(args.backend, args.device.as_deref(), args.threads, shape)
            });
            let tables = s.spawn(|| {
                let t = Instant::now();
                exp.prepare_planck_tables();
                Timing {
                    stage: "planck_tables".into(),
                    seconds: t.elapsed().as_secs_f64(),
                }
            });
            let scene = make_scene(&exp, scene_file, force, &mut info);
            let t = Instant::now();
            let chosen = sylva_exp::run::joined(setup);
            let tables = sylva_exp::run::joined(tables);
            let waited = t.elapsed().as_secs_f64();
            // A scene that cannot be made is the first error to report, as before the overlap.
            Ok((scene?, chosen?, tables, waited))
        })?;
    backend::print_notes(&chosen);
    info.notes.append(&mut chosen.notes);
    let mut setup = std::mem::take(&mut chosen.timings);
    setup.push(tables);
    info.concurrent.push(sylva_exp::Concurrent {
        during: scene_stage.into(),
        timings: setup,
    });
    info.timings.push(Timing {
        stage: "backend_wait".into(),
        seconds: waited,
    });
    let progress = Reporter::new(args.progress, args.quiet);
    let opts = RunOptions {
        output: args.output.clone(),
        execute: ExecuteOptions {
            spp: args.spp,
            progress: &progress,
            info,
        },
    };
    let report: RunReport =
        sylva_exp::render_scene_into(&exp, &scene, chosen.renderer.as_mut(), &opts, folder)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("rendering {}", exp.name))?;
    println!(
        "rendered {} on {} ({}) into {}",
        exp.name,
        chosen.renderer.backend(),
        chosen.renderer.device(),
        report.outputs.out_dir.display()
    );
    for row in &report.outputs.summary {
        println!(
            "  {:<16} vz {:>5.1} va {:>6.1}  {:<5} {:<3} {:>10.5} ± {}",
            row.sensor,
            row.view_zenith,
            row.view_azimuth,
            row.band,
            row.quantity.as_str(),
            row.value,
            format_stderr(row.stderr)
        );
    }
    if report.outputs.nodata > 0 {
        println!(
            "  {} no-data pixels (primary rays that saw the sky)",
            report.outputs.nodata
        );
    }
    Ok(())
}

/// The scene of `sylva run`: read from `scene_file` (its origin checked against the
/// experiment's, `force` to go on where they differ) or generated from `exp`, with its stage
/// timing and notes added to `info`; returns it and the name of that stage.
fn make_scene(
    exp: &sylva_exp::Experiment,
    scene_file: Option<&Path>,
    force: bool,
    info: &mut RunInfo,
) -> anyhow::Result<(Scene, &'static str)> {
    let t = Instant::now();
    let stage = if scene_file.is_some() {
        "read_scene"
    } else {
        "generate"
    };
    let timing = || Timing {
        stage: stage.into(),
        seconds: t.elapsed().as_secs_f64(),
    };
    match scene_file {
        Some(f) => {
            let (s, recorded) = sylva_scene::glb::read_with_provenance(f)
                .with_context(|| format!("reading scene {}", f.display()))?;
            info.timings.push(timing());
            info.scene_file = Some(f.to_path_buf());
            let notes = exp
                .check_scene_origin(&s, recorded.as_ref(), f, force)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            for note in notes {
                eprintln!("warning: {note}");
                info.notes.push(note);
            }
            Ok((s, stage))
        }
        None => {
            let (s, report) = exp
                .build_scene_with_report()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            info.timings.push(timing());
            print_generation(&report, &s);
            Ok((s, stage))
        }
    }
}

/// A standard error as `sylva run` prints it: `0.00123`, or `n/a` where it could not be
/// estimated (NaN: one sample per pixel, docs/EXPERIMENTS.md).
fn format_stderr(e: f64) -> String {
    if e.is_finite() {
        format!("{e:.5}")
    } else {
        "n/a".into()
    }
}

fn validate(path: &Path) -> anyhow::Result<()> {
    let exp = load(path)?;
    // A camera's height above a DEM ground, a DEM's CRS and extent and a tree list's extent
    // are known only once the files are read: build the scene for experiments with cameras, a
    // DEM or a tree list, and check every sensor against it (with the line).
    let cameras = exp.sensors.iter().any(|s| {
        matches!(
            s.kind,
            sylva_render::SensorKind::Perspective { .. } | sylva_render::SensorKind::Fisheye { .. }
        )
    });
    let files = exp.dem.is_some()
        || exp
            .objects
            .iter()
            .any(|o| matches!(o.placement, sylva_exp::Placement::File(_)));
    if cameras || files {
        let scene = exp.build_scene()?;
        exp.check_render(&scene, None)?;
    }
    let views: usize = exp.sensors.iter().map(|s| s.views.len()).sum();
    println!(
        "{}: ok ({} materials, {} objects, {} bands, {} sensors with {} views)",
        path.display(),
        exp.materials.len(),
        exp.objects.len(),
        exp.bands.len(),
        exp.sensors.len(),
        views
    );
    Ok(())
}

fn devices() -> anyhow::Result<()> {
    let devices = sylva_vk::list_devices().map_err(|e| anyhow::anyhow!("{e}"))?;
    if devices.is_empty() {
        println!("no Vulkan devices");
    }
    for d in devices {
        let status = if d.is_usable() {
            "ray tracing: yes".to_string()
        } else {
            format!("lacks {}", d.missing.join(", "))
        };
        println!(
            "{:>2}: {} [{:?}] {}",
            d.index,
            d.description(),
            d.device_type,
            status
        );
    }
    Ok(())
}

/// What `sylva bench` renders, beside the tree counts and backends.
struct BenchOptions {
    spp: u32,
    cpu_spp: Option<u32>,
    pixels: u32,
    tir: bool,
    samples_per_launch: Option<u32>,
}

fn bench(
    trees: &[usize],
    backends: &[String],
    options: BenchOptions,
    device: Option<&str>,
    output: Option<&Path>,
    progress: ProgressMode,
) -> anyhow::Result<()> {
    let BenchOptions {
        spp,
        cpu_spp,
        pixels,
        tir,
        samples_per_launch,
    } = options;
    let bar = Reporter::new(progress, false);
    let mut rows = Vec::new();
    let mut renderers: Vec<BenchRenderer> = Vec::new();
    for name in backends {
        renderers.push(match name.as_str() {
            "vulkan" => {
                let mut v =
                    backend::vulkan(device, PassShape::new(if tir { 3 } else { 2 }, false))?;
                if let Some(k) = samples_per_launch {
                    v.set_paths_per_launch(u64::from(pixels).pow(2) * u64::from(k));
                }
                BenchRenderer::Vulkan(Box::new(v))
            }
            "cpu" => BenchRenderer::Cpu(sylva_cpu::CpuRenderer::new(None)),
            other => anyhow::bail!("unknown bench backend `{other}` (use vulkan, cpu)"),
        });
    }
    for &n in trees {
        let params = sylva_bench::ForestParams {
            pixels,
            spp,
            thermal: tir,
            ..sylva_bench::ForestParams::sweep(n)
        };
        let t = Instant::now();
        let scene = sylva_bench::forest_scene(&params).map_err(|e| anyhow::anyhow!("{e}"))?;
        let generate_s = t.elapsed().as_secs_f64();
        for renderer in renderers.iter_mut() {
            let (p, r): (_, &mut dyn sylva_render::Renderer) = match renderer {
                BenchRenderer::Cpu(c) => (
                    sylva_bench::ForestParams {
                        spp: cpu_spp.unwrap_or(spp),
                        ..params
                    },
                    c,
                ),
                BenchRenderer::Vulkan(v) => (params, v.as_mut()),
            };
            let spec = sylva_bench::forest_spec(&p, &scene);
            let mut m =
                sylva_bench::measure(r, &scene, &spec, &bar).map_err(|e| anyhow::anyhow!("{e}"))?;
            m.generate_s = generate_s;
            if let BenchRenderer::Vulkan(v) = renderer {
                m.paths_per_launch = Some(v.paths_per_launch());
                if let Some(stats) = v.last_stats() {
                    m.device_memory_peak_bytes = Some(stats.device_memory_peak_bytes);
                    m.accel_bytes = Some(stats.blas_bytes + stats.tlas_bytes);
                }
            }
            println!(
                "{:>7} trees  {:<7} total {:>8.3} s  {}  {:.3e} samples/s  {:.3e} rays/s  device memory {}  BRF {:?}  (generate {:.2} s)",
                n,
                m.backend,
                m.total_s,
                m.stages.iter().map(|(s, v)| format!("{s} {v:.4}")).collect::<Vec<_>>().join(", "),
                m.samples_per_s,
                m.rays_per_s,
                m.device_memory_peak_bytes.map_or("-".to_string(), |b| format!("{:.1} MiB", b as f64 / 1048576.0)),
                m.image_brf,
                generate_s
            );
            rows.push(m);
        }
    }
    if let Some(out) = output {
        let json = serde_json::to_vec_pretty(&rows)?;
        sylva_exp::write_atomic(out, &json).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(())
}

/// A renderer of the benchmark, kept concrete so backend-specific statistics can be read.
enum BenchRenderer {
    Vulkan(Box<sylva_vk::VulkanRenderer>),
    Cpu(sylva_cpu::CpuRenderer),
}

fn sweep(
    path: &Path,
    shard: Option<&str>,
    images: bool,
    no_resume: bool,
    chunk: Option<usize>,
    args: &RenderArgs,
) -> anyhow::Result<()> {
    let sweep = sylva_sweep::load(path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let shard = shard
        .map(|s| {
            s.parse::<sylva_sweep::Shard>()
                .map_err(|e| anyhow::anyhow!("--shard {s}: {e}"))
        })
        .transpose()?;
    let devices = backend::sweep_devices(args.backend, args.device.as_deref())?;
    if chunk == Some(0) {
        anyhow::bail!("--chunk 0: a chunk holds at least one point");
    }
    let progress = Reporter::new(args.progress, args.quiet);
    let points = progress.sweep();
    let mut info = RunInfo {
        backend_requested: Some(args.backend.name().into()),
        spp_override: args.spp,
        ..RunInfo::default()
    };
    let mut opts = sylva_sweep::SweepOptions {
        output: args.output.clone(),
        shard,
        spp: args.spp,
        images: images.then_some(true),
        resume: !no_resume,
        progress: &points,
        render_progress: &sylva_render::NoProgress,
        info: RunInfo::default(),
    };
    let (report, backend_name) = match devices {
        Some(devices) => {
            let workers = backend::sweep_workers(&devices, sweep.base.pass_shape());
            if !args.quiet {
                eprintln!(
                    "sweeping on {} devices: {}",
                    workers.len(),
                    workers
                        .iter()
                        .map(|w| w.label.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            opts.info = info;
            let r = sylva_sweep::run_sweep_on(&sweep, workers, &opts, chunk)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            (r, "vulkan")
        }
        None => {
            let mut chosen = backend::choose(
                args.backend,
                args.device.as_deref(),
                args.threads,
                sweep.base.pass_shape(),
            )?;
            info.notes.append(&mut chosen.notes);
            opts.info = info;
            let r = sylva_sweep::run_sweep(&sweep, chosen.renderer.as_mut(), &opts)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            (r, chosen.renderer.backend())
        }
    };
    for note in &report.notes {
        eprintln!("note: {note}");
    }
    if report.skipped {
        println!(
            "shard already finished (resume): {}",
            report.out_dir.display()
        );
        return Ok(());
    }
    println!(
        "swept points {}..{} of {} on {}: {} rows, {} scene builds, {} acceleration-structure builds, into {}",
        report.points.start,
        report.points.end,
        sweep.len(),
        backend_name,
        report.table.rows.len(),
        report.scene_builds,
        report.accel_builds,
        report.out_dir.display()
    );
    Ok(())
}

fn sweep_merge(inputs: &[PathBuf], output: Option<&Path>) -> anyhow::Result<()> {
    let report = sylva_sweep::merge(inputs, output).map_err(|e| anyhow::anyhow!("{e}"))?;
    println!(
        "merged {} shards, {} rows, into {}",
        report.shards,
        report.table.rows.len(),
        report.out_dir.display()
    );
    Ok(())
}
