//! Errors of the scene model and its file format.

use std::path::PathBuf;

/// An error in a scene or its file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene's content is inconsistent (an index out of range, a non-finite coordinate, ...).
    #[error("invalid scene: {0}")]
    Invalid(String),
    /// Reading or writing a scene file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A scene file is not a valid Sylva `.glb`.
    #[error("{path}: not a valid Sylva scene file: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Result of scene operations.
pub type Result<T> = std::result::Result<T, Error>;
