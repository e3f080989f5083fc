//! Errors of the generators.

use std::path::PathBuf;

/// A generator error; file errors name the file and, where known, the line.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A line of an input file is malformed.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A grammar (L-system) text is malformed at a line and column.
    #[error("{source_name}:{line}:{column}: {message}")]
    Grammar {
        /// The grammar's file name or label.
        source_name: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (characters).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// Parameters that cannot produce a scene (e.g. more trees than fit at the minimum distance).
    #[error("{0}")]
    Invalid(String),
}

/// Result of generators.
pub type Result<T> = std::result::Result<T, Error>;
