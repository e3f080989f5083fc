//! Sylva parameter sweeps (docs/SWEEPS.md): an experiment file with a `sweep:` block of named
//! parameters (lists, ranges or seeded Latin-hypercube draws at any numeric key path), combined
//! as a grid or zipped, run point by point into one tidy table (CSV and Parquet), sharded for a
//! cluster (docs/CLUSTER.md) and merged.
//!
//! Key design decisions:
//! - **Decoupled from the experiment schema.** [`load`] reads the YAML as a generic value,
//!   removes the top-level `sweep:` block, validates the rest with [`sylva_exp::from_str`]
//!   (the block's lines are blanked, so diagnostics keep their lines), and makes each point by
//!   writing its values at the parameters' key paths in a copy of the value and validating the
//!   serialised result with `sylva_exp::from_str` too. A point is therefore exactly a plain
//!   experiment ([`Sweep::point_yaml`]) with the file's seed, and renders bit for bit like one.
//!   Diagnostics of points are moved back to the sweep file's lines by key path.
//! - **Reuse.** Points are ordered so that geometry-changing parameters (keys under `scene`, and
//!   `seed`) vary slowest; [`run_sweep`] builds the scene only when a point's geometry differs
//!   from the previous point's and otherwise swaps in the point's materials. Renderers cache
//!   their acceleration structures by [`sylva_scene::Scene::geometry_hash`] (the CPU renderer
//!   does), so a sweep over optics, temperatures, sun or views builds them once.
//! - **Numbers.** The table's `value`/`stderr` are `summary.csv`'s ([`summary_rows`], checked
//!   against [`sylva_exp::write_outputs`] by a test), written with round-trip precision.
//! - **Shards** are contiguous blocks of points ([`Shard`]); each writes its table and then a
//!   done file, so a killed shard leaves no done file and reruns alone, and a finished one is
//!   skipped. [`merge`] checks that every point appears exactly once and that all shards agree
//!   on N and on the sweep's hash.
//! - **Several devices.** [`run_sweep_on`] runs one worker thread per device over a shared queue
//!   of contiguous chunks of points; the table is the one-device table, and a device that fails
//!   gives its unfinished points back to the others.
//! - **Parquet** through the `parquet` crate alone (no Arrow): its low-level column writer is
//!   all a flat table of doubles and strings needs, and Arrow would add about a dozen crates to
//!   the build.
#![warn(missing_docs)]

pub mod block;
mod design;
mod error;
pub mod keypath;
pub mod merge;
pub mod progress;
pub mod run;
pub mod sweep;
pub mod table;
pub mod workers;

pub use block::{latin_hypercube, Combine, Parameter, Source, MAX_POINTS, RESERVED_COLUMNS};
pub use error::{Error, Result};
pub use keypath::KeyPath;
pub use merge::{merge, MergeReport};
pub use progress::{
    eta, format_eta, format_progress, rate, NoSweepProgress, PointsAsProgress, SweepProgress,
};
pub use run::{
    point_dir, read_done, run_sweep, stem, summary_rows, summary_rows_cached, sweep_hash,
    table_rows, DoneFile, PlanckCache, SceneCache, SweepOptions, SweepReport, ACCEL_STAGES,
};
pub use sweep::{from_str, load, Point, Shard, Sweep};
pub use table::{read_parquet, Row, Table};
pub use workers::{default_chunk, run_sweep_on, MakeRenderer, Worker};
