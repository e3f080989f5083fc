//! Errors of sweeps: invalid `sweep:` blocks and sweep points (with file, line and key), runs,
//! tables and merges.

use std::path::PathBuf;
use sylva_exp::Diagnostics;

/// An error of loading, running or merging a sweep.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The base experiment is invalid, or building or rendering it failed (diagnostics point at
    /// the lines of the sweep file).
    #[error("{0}")]
    Experiment(#[from] sylva_exp::Error),
    /// The `sweep:` block has problems; every one found is listed, each as
    /// `file:line:column: sweep.parameters.NAME...: message`.
    #[error("{0}")]
    Invalid(Diagnostics),
    /// One sweep point is an invalid experiment, or failed to build or render; the diagnostics
    /// of `source` point at the lines of the sweep file.
    #[error("sweep point {point} ({values}): {source}")]
    Point {
        /// The point's index.
        point: usize,
        /// Its parameter values, `name = value, ...`.
        values: String,
        /// What failed.
        source: Box<sylva_exp::Error>,
    },
    /// Every device of a multi-device sweep failed before the points were done.
    #[error("every device failed with {unfinished} points of the sweep unfinished:\n{}", .failures.join("\n"))]
    Devices {
        /// Points with no rows.
        unfinished: usize,
        /// Each device's failure.
        failures: Vec<String>,
    },
    /// Several sweep points are invalid (each is listed).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Points(Vec<Error>),
    /// A malformed `--shard I/N`.
    #[error("--shard {spec}: {message}")]
    Shard {
        /// The text given.
        spec: String,
        /// What is wrong with it.
        message: String,
    },
    /// A sweep table that could not be read or encoded.
    #[error("{}: {message}", path.display())]
    Table {
        /// The table file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Shard tables that do not merge: every problem found (missing or duplicated points,
    /// unfinished shards, disagreeing shard counts or sweep hashes).
    #[error("cannot merge the sweep's shards:\n{}", .0.join("\n"))]
    Merge(Vec<String>),
}

impl Error {
    /// The diagnostics of an invalid sweep block, base experiment or point; empty otherwise.
    pub fn diagnostics(&self) -> Vec<sylva_exp::Diagnostic> {
        match self {
            Error::Invalid(d) => d.0.clone(),
            Error::Experiment(e) => e.diagnostics().to_vec(),
            Error::Point { source, .. } => source.diagnostics().to_vec(),
            Error::Points(v) => v.iter().flat_map(Error::diagnostics).collect(),
            _ => Vec::new(),
        }
    }
}

/// Result of sweep operations.
pub type Result<T> = std::result::Result<T, Error>;
