//! Errors of resolving a spec and of rendering.

/// A render error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The spec does not fit the scene or is out of range, in no one sensor.
    #[error("{0}")]
    Spec(String),
    /// One sensor of the spec does not fit the scene or is out of range: which sensor and which
    /// of its fields, so that a caller can point at its own input (the experiment file's key).
    #[error("sensor `{sensor}`: {message}")]
    Sensor {
        /// The sensor's name.
        sensor: String,
        /// What of it is wrong.
        field: SensorField,
        /// What is wrong, without the sensor's name.
        message: String,
    },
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

/// The part of a sensor that an [`Error::Sensor`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorField {
    /// Samples per pixel.
    Spp,
    /// An orthographic footprint (its range, or its reach from the local origin).
    Footprint,
    /// The image size: an orthographic view's pixel count, a camera's pixels, brf cells.
    Pixels,
    /// A camera's position (finite, within reach, above the ground).
    Position,
    /// A perspective camera's look direction.
    Look,
    /// A perspective camera's up vector.
    Up,
    /// A camera's field of view.
    FieldOfView,
    /// A fisheye's zenith rings.
    Rings,
    /// A brf sensor's start cells.
    Cells,
    /// The tile boundary the sensor needs (a brf sensor needs the periodic one).
    Boundary,
    /// A view's zenith.
    ViewZenith,
    /// The `stderr_target`.
    StderrTarget,
}

/// Result of rendering.
pub type Result<T> = std::result::Result<T, Error>;
