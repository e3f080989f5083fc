//! Errors of building figures and tables.

use std::path::PathBuf;

/// A figure or table error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input data are unusable; `what` names the panel and series.
    #[error("{what}: {message}")]
    Input {
        /// The panel (and series) at fault, e.g. `panel 2 "NIR BRF", series "CPU"`.
        what: String,
        /// What is wrong with it.
        message: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("embedded font {name}: {message}")]
    Font {
        /// The font file name.
        name: &'static str,
        /// What went wrong.
        message: String,
    },
    /// plotters failed while drawing a figure.
    #[error("drawing {path}: {message}")]
    Plot {
        /// The output file being drawn.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
    /// Encoding the PNG failed.
    #[error("encoding {path}: {source}")]
    Png {
        /// The PNG file being encoded.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// Creating, writing or renaming an output file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or directory at fault.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Result of building a figure or table.
pub type Result<T> = std::result::Result<T, Error>;
