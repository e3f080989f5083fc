//! Leaf clouds: a crown volume filled with small flat leaves (EXPERIMENTS.md, `leaf_cloud`).

use crate::Result;
use std::path::Path;
use sylva_scene::Mesh;

/// The crown volume, centred on its own origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CrownShape {
    /// Axis-aligned box of full `size` (m).
    Box {
        /// Full edge lengths x, y, z.
        size: [f64; 3],
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Axis-aligned ellipsoid.
    Ellipsoid {
        /// Semi-axes x, y, z (m).
        radii: [f64; 3],
    },
    /// Vertical cylinder, centred on its mid-height.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
    /// Vertical cone, apex up, centred on its mid-height.
    Cone {
        /// Base radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
}

/// The leaf's flat shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LeafShape {
    /// A disc of `radius` (m), as a triangle fan whose area equals π r².
    Disc {
        /// Radius (m).
        radius: f64,
    },
    /// A square of side `size` (m), two triangles.
    Square {
        /// Side (m).
        size: f64,
    },
}

/// Leaf angle distribution of the leaf normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lad {
    /// Normals uniform on the sphere (G = 0.5).
    Spherical,
    /// de Wit planophile, g(θ) = (2/π)(1 + cos 2θ).
    Planophile,
    /// de Wit erectophile, g(θ) = (2/π)(1 − cos 2θ).
    Erectophile,
    /// de Wit uniform, g(θ) = 2/π.
    Uniform,
    /// All leaves horizontal.
    Horizontal,
    /// All leaves vertical.
    Vertical,
    /// Ellipsoidal (Campbell) distribution with this mean inclination (degrees).
    MeanInclination(f64),
}

/// How many leaves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Amount {
    /// One-sided leaf area over the crown's largest horizontal cross-section.
    Lai(f64),
    /// A number of leaves.
    Count(u64),
}

/// A leaf cloud's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct LeafCloud {
    /// The crown volume.
    pub shape: CrownShape,
    /// The crown centre relative to the object origin (m).
    pub offset: [f64; 3],
    /// Leaf shape and size.
    pub leaf: LeafShape,
    /// Leaf angle distribution.
    pub lad: Lad,
    /// LAI or count.
    pub amount: Amount,
    /// Material index of every leaf triangle.
    pub material: u32,
}

/// Builds the leaf cloud's mesh in the object frame (origin on the ground), seeded.
///
/// # Errors
/// Non-positive sizes, a negative or non-finite LAI, or more leaves than the budget allows.
pub fn build(cloud: &LeafCloud, seed: u64) -> Result<Mesh> {
    let _ = (cloud, seed);
    Err(crate::Error::Invalid("leaf clouds are not implemented yet".into()))
}

/// Reads explicit disc leaves, one per line `radius xc yc zc nx ny nz` relative to the crown
/// centre (gzip when the name ends in `.gz`), placed at `offset` from the object origin.
///
/// # Errors
/// A missing file or a malformed line (the error names file and line).
pub fn from_leaf_file(path: &Path, offset: [f64; 3], material: u32) -> Result<Mesh> {
    let _ = (path, offset, material);
    Err(crate::Error::Invalid("leaf files are not implemented yet".into()))
}
