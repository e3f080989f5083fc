//! Command-line arguments.

use crate::backend::Backend;
use crate::progress::ProgressMode;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  sylva run scenes/default.yaml                     generate and render, GPU if present
  sylva run scenes/forest385.yaml --backend cpu --spp 64 --output out/f385
  sylva generate scenes/oasis.yaml -o oasis.glb     build the scene once, print its statistics
  sylva render scenes/oasis.yaml --scene oasis.glb  render a generated scene
  sylva validate scenes/oasis.yaml                  check an experiment without running it
  sylva schema > sylva.schema.json                  the experiment file's JSON Schema, for editors
  sylva devices                                     list Vulkan devices and what each lacks
  sylva sweep scenes/sweeps/forest-lut.yaml         a look-up table of simulations
  sylva sweep-merge lut                             join a sharded sweep's tables
  sylva bench --trees 50000,300000                  the GPU performance sweep
  sylva figures all --output docs/figures           the paper's figures from earlier runs";

/// Sylva: 3D vegetation scenes and what remote-sensing sensors see of them (BRF and thermal
/// brightness-temperature images), path-traced with Vulkan ray tracing or on the CPU.
#[derive(Parser, Debug)]
#[command(name = "sylva", version, about, after_help = EXAMPLES)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Build the experiment's scene, write it as .glb and print its statistics.
    #[command(
        after_help = "Example:\n  sylva generate scenes/default.yaml -o out/default/scene.glb"
    )]
    Generate {
        /// The experiment file (YAML).
        experiment: PathBuf,
        /// Scene file to write (default: OUTPUT/scene.glb of the experiment).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Write a flattened copy for viewers without EXT_mesh_gpu_instancing (trimesh, ...):
        /// one plain glTF node per instance, beside the scene file as NAME.flat.glb (view only;
        /// Sylva renders the instanced file).
        #[arg(long)]
        flatten: bool,
    },
    /// Render the experiment's sensors (generating the scene unless --scene is given).
    #[command(
        after_help = "Example:\n  sylva render scenes/default.yaml --scene out/default/scene.glb --backend cpu"
    )]
    Render {
        /// The experiment file (YAML).
        experiment: PathBuf,
        /// A scene written by `sylva generate` to render instead of generating one.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Render a scene file generated from another experiment (other object names) anyway.
        #[arg(long, requires = "scene")]
        force: bool,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Generate the scene, then render it: the whole experiment.
    #[command(
        after_help = "Example:\n  sylva run scenes/default.yaml --spp 16 --output out/quick"
    )]
    Run {
        /// The experiment file (YAML).
        experiment: PathBuf,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Check an experiment file and report every problem with its line and key.
    Validate {
        /// The experiment file (YAML).
        experiment: PathBuf,
    },
    /// List Vulkan devices and which ray-tracing extensions or features each lacks.
    Devices,
    /// Print the JSON Schema of the experiment file, for editor completion and checking.
    #[command(
        after_help = "Example (docs/EXPERIMENTS.md, \"Editor support\"):\n  sylva schema > sylva.schema.json\n  then first line of an experiment: # yaml-language-server: $schema=./sylva.schema.json"
    )]
    Schema,
    /// Write a procedural tree (trunk + leaf-cloud crown) as OBJ + MTL, for use as a `model:`.
    #[command(
        after_help = "Example (the oasis tree belts, the defaults):\n  sylva tree -o poplar.obj --height 8.4 --lai 5.7 --mean-inclination 26.76"
    )]
    Tree {
        /// OBJ file to write (an .mtl is written beside it).
        #[arg(short, long)]
        output: PathBuf,
        /// Tree height (m).
        #[arg(long, default_value_t = 8.4)]
        height: f64,
        /// Height of the crown's base (m).
        #[arg(long, default_value_t = 3.0)]
        crown_base: f64,
        /// Crown diameter (m).
        #[arg(long, default_value_t = 4.0)]
        crown_diameter: f64,
        /// Crown form: ellipsoid, cone or cylinder.
        #[arg(long, default_value = "ellipsoid")]
        crown: String,
        /// Crown LAI: one-sided leaf area over the crown's horizontal cross-section.
        #[arg(long, default_value_t = 5.7)]
        lai: f64,
        /// Disc-leaf radius (m).
        #[arg(long, default_value_t = 0.05)]
        leaf_radius: f64,
        /// Mean leaf inclination (degrees, ellipsoidal distribution).
        #[arg(long, default_value_t = 26.76)]
        mean_inclination: f64,
        /// Trunk diameter (m); 0 for none.
        #[arg(long, default_value_t = 0.2)]
        trunk_diameter: f64,
        /// Seed of the leaf positions and angles.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Run every point of the experiment's `sweep:` block into one table (docs/SWEEPS.md).
    #[command(
        after_help = "Examples:\n  sylva sweep scenes/sweeps/lambertian-grid.yaml --backend cpu\n  sylva sweep scenes/sweeps/oasis-lut.yaml --shard 3/16 --output lut   (shards are 0-based)\n  sylva sweep scenes/sweeps/oasis-lut.yaml --device all   (one worker per GPU)"
    )]
    Sweep {
        /// The experiment file with a `sweep:` block.
        experiment: PathBuf,
        /// Run only shard I of N (0-based, contiguous blocks of points).
        #[arg(long)]
        shard: Option<String>,
        /// Write each point's images too.
        #[arg(long)]
        images: bool,
        /// Rerun a shard even when it finished before.
        #[arg(long)]
        no_resume: bool,
        /// Points per chunk of a sweep on several devices (`--device all` or a list); default
        /// about 8 chunks per device, at most 64 points.
        #[arg(long)]
        chunk: Option<usize>,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Join the tables of a sharded sweep, checking that no point is missing or duplicated.
    #[command(
        name = "sweep-merge",
        after_help = "Example:\n  sylva sweep-merge lut --output lut"
    )]
    SweepMerge {
        /// Shard output folders or shard CSV files.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Where to write sweep.csv and sweep.parquet (default: the first input folder).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Draw the paper's figures (PNG + SVG) or Table 1 (Markdown + CSV) from earlier runs.
    #[command(
        after_help = "Examples (docs/REPRODUCE.md):\n  sylva figures fig4 --cpu out/forest385-cpu --vulkan out/forest385-vulkan\n  sylva figures fig6 --oasis out/oasis\n  sylva figures table1 --perf out/perf --bench bench-vulkan.json\n  sylva figures all --output docs/figures"
    )]
    Figures(crate::figures_cmd::FiguresArgs),
    /// Time the performance sweep (N instanced trees, 1000 × 1000 nadir, red + NIR).
    #[command(
        after_help = "Example:\n  sylva bench --trees 50000,100000,200000,300000 --backend vulkan,cpu --output bench.json"
    )]
    Bench {
        /// Tree counts of the sweep, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![50_000usize, 100_000, 200_000, 300_000])]
        trees: Vec<usize>,
        /// Backends to time, comma separated (`vulkan`, `cpu`).
        #[arg(long, value_delimiter = ',', default_values_t = vec!["vulkan".to_string(), "cpu".to_string()])]
        backend: Vec<String>,
        /// Samples per pixel.
        #[arg(long, default_value_t = 16)]
        spp: u32,
        /// Samples per pixel on the CPU (default: --spp); rates are per sample, so a smaller CPU
        /// count still gives a fair speed-up.
        #[arg(long)]
        cpu_spp: Option<u32>,
        /// Image side in pixels.
        #[arg(long, default_value_t = 1000)]
        pixels: u32,
        /// Vulkan device name or index.
        #[arg(long)]
        device: Option<String>,
        /// Write the measurements as JSON here.
        #[arg(long)]
        output: Option<PathBuf>,
        /// Add a thermal band (TIR, 8–14 µm) to red + NIR: the cost of a TIR band.
        #[arg(long)]
        tir: bool,
        /// Vulkan: samples per pixel traced by one launch (default: the renderer's, 2^24 paths a
        /// launch on a GPU); 1 traces each sample in a launch of its own, one sample per
        /// invocation. The images do not depend on it.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        samples_per_launch: Option<u32>,
        /// Progress: a bar on a terminal, plain lines elsewhere (auto), or bar, lines, none.
        #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
        progress: ProgressMode,
    },
}

/// Options shared by `render` and `run`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Which renderer.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
    /// Vulkan device: a name substring (`lavapipe`, `H100`) or an index from `sylva devices`.
    #[arg(long)]
    pub device: Option<String>,
    /// Output folder (default: the experiment's `output`).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Samples per pixel for every sensor, instead of each sensor's `spp` (at least 1).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub spp: Option<u32>,
    /// CPU threads (default: all cores; 1 to 1024).
    #[arg(long, value_parser = threads)]
    pub threads: Option<usize>,
    /// Progress: a bar on a terminal, plain lines elsewhere (a log, a pipe: the first and last
    /// of each stage, one per tenth at most every 10 s between), or always bar, lines or none.
    #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
    pub progress: ProgressMode,
    /// No progress (`--progress none`).
    #[arg(short, long)]
    pub quiet: bool,
}

/// Parses `--threads`: a whole number from 1 to [`sylva_cpu::MAX_THREADS`] (thousands of
/// threads only slow the render down, and a huge pool can exhaust the system).
fn threads(s: &str) -> Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of threads"))?;
    if (1..=sylva_cpu::MAX_THREADS).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{n} is not in 1..={} (the machine has {} logical cores)",
            sylva_cpu::MAX_THREADS,
            std::thread::available_parallelism().map_or(1, |n| n.get())
        ))
    }
}
