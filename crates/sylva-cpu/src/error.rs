//! Errors of the CPU renderer.

/// A CPU-renderer error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The worker thread pool could not be created.
    #[error("cannot start {threads} render threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// What rayon reported.
        reason: String,
    },
    /// An instance's transform cannot be inverted, so rays cannot be taken into its mesh frame.
    #[error("traced instance {instance} (mesh {mesh}): transform is singular (determinant {det})")]
    SingularTransform {
        /// Index in [`sylva_scene::Scene::traced_instances`].
        instance: usize,
        /// Its mesh.
        mesh: u32,
        /// Determinant of its linear part.
        det: f32,
    },
    /// A mesh or the instance list is too large for 31-bit primitive indices.
    #[error("{what} has {count} primitives, more than the {max} one acceleration structure holds")]
    TooLarge {
        /// Which mesh or the instance list.
        what: String,
        /// How many primitives it has.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// An instance refers to a mesh that does not exist.
    #[error("traced instance {instance}: mesh index {mesh} out of range ({meshes} meshes)")]
    MeshIndex {
        /// Index in the traced instance list.
        instance: usize,
        /// The bad mesh index.
        mesh: u32,
        /// Number of meshes.
        meshes: usize,
    },
}

/// Result of CPU-renderer operations.
pub type Result<T> = std::result::Result<T, Error>;

impl From<Error> for sylva_render::Error {
    fn from(e: Error) -> Self {
        sylva_render::Error::Backend {
            backend: "cpu",
            message: e.to_string(),
        }
    }
}
