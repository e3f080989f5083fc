//! Errors of resolving a spec and of rendering.

/// A render error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The spec does not fit the scene or is out of range.
    #[error("{0}")]
    Spec(String),
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] sylva_scene::Error),
    /// The backend failed (device lost, out of memory, ...).
    #[error("{backend} backend: {message}")]
    Backend {
        /// `cpu` or `vulkan`.
        backend: &'static str,
        /// What happened.
        message: String,
    },
    /// The caller cancelled the render ([`crate::Progress::cancelled`]).
    #[error("the render was cancelled")]
    Cancelled,
}

/// Result of rendering.
pub type Result<T> = std::result::Result<T, Error>;
