//! Errors of experiments: diagnostics with file, line, column and key path, and run failures.

use crate::span::SpanIndex;
use std::fmt;
use std::path::{Path, PathBuf};

/// One problem in an experiment file, located by file, line, column and key path.
///
/// Displays as `file:line:col: path: message`; the path is left out when the problem concerns the
/// whole file (e.g. malformed YAML), and `line:col` when the position is unknown (line 0: a
/// file that is not text, or a command-line option such as `--spp`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The experiment file.
    pub file: PathBuf,
    /// 1-based line (0 when unknown).
    pub line: usize,
    /// 1-based column (0 when unknown).
    pub column: usize,
    /// Key path such as `materials.leaf.optics.nir.reflectance` or `scene.objects[1].placement`;
    /// empty for the whole file.
    pub path: String,
    /// What is wrong, lower case, no trailing period.
    pub message: String,
}

impl Diagnostic {
    /// A problem at key `path` of `file`, at that key's line and column in `spans` (or its
    /// nearest ancestor's): how every check of a key reports.
    pub fn at_key(
        file: &Path,
        spans: &SpanIndex,
        path: &str,
        message: impl Into<String>,
    ) -> Diagnostic {
        let (line, column) = spans.locate(path);
        Diagnostic {
            file: file.to_path_buf(),
            line,
            column,
            path: path.to_string(),
            message: message.into(),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: ", self.file.display())?;
        } else {
            write!(f, "{}:{}:{}: ", self.file.display(), self.line, self.column)?;
        }
        if !self.path.is_empty() {
            write!(f, "{}: ", self.path)?;
        }
        f.write_str(&self.message)
    }
}

/// Every problem found in an experiment file, in file order.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

/// An error of loading, building, rendering or writing an experiment.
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
    /// The experiment file has problems; every one found is listed.
    #[error("{0}")]
    Invalid(Diagnostics),
    /// A generator failed while building object `object` (e.g. a malformed leaf file, or more
    /// trees than fit at the minimum distance); the diagnostic points at the object's key.
    #[error("{diagnostic}")]
    Generate {
        /// The object's name.
        object: String,
        /// Where in the experiment, and the generator's message.
        diagnostic: Diagnostic,
    },
    /// The built scene is invalid.
    #[error("scene: {0}")]
    Scene(#[from] sylva_scene::Error),
    /// The renderer failed or refused the spec.
    #[error("render: {0}")]
    Render(#[from] sylva_render::Error),
    /// The output folder cannot hold this run (a file, under a file, too long, foreign files,
    /// another writer holds it, not writable).
    #[error("{0}")]
    Folder(#[from] sylva_atomic::FolderError),
    /// An output could not be encoded.
    #[error("{}: {message}", path.display())]
    Output {
        /// The output file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

impl Error {
    /// The diagnostics of an [`Error::Invalid`] or [`Error::Generate`]; empty otherwise.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            Error::Invalid(d) => &d.0,
            Error::Generate { diagnostic, .. } => std::slice::from_ref(diagnostic),
            _ => &[],
        }
    }
}

/// Result of experiment operations.
pub type Result<T> = std::result::Result<T, Error>;
