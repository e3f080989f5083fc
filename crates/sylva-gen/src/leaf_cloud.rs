//! Leaf clouds: a crown volume filled with small flat leaves (EXPERIMENTS.md, `leaf_cloud`).

mod crown;
mod lad;

use crate::flat_leaf::{perpendicular, push_leaf};
use crate::{Error, Result};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use sylva_scene::Mesh;

pub use crate::flat_leaf::{mesh_area, DISC_SEGMENTS};

/// The most leaf triangles one leaf cloud may have (about 1.6 GB of f32 vertices at the limit).
pub const MAX_LEAF_TRIANGLES: u64 = 50_000_000;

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

impl LeafCloud {
    /// The number of leaves the cloud will have (from its LAI or count).
    ///
    /// # Errors
    /// Invalid sizes, a negative or non-finite LAI, or more triangles than
    /// [`MAX_LEAF_TRIANGLES`].
    pub fn leaf_count(&self) -> Result<u64> {
        self.shape.validate()?;
        let leaf_area = match self.leaf {
            LeafShape::Disc { radius } => check_positive("leaf radius", radius)?,
            LeafShape::Square { size } => check_positive("leaf size", size)?,
        }
        .powi(2)
            * match self.leaf {
                LeafShape::Disc { .. } => PI,
                LeafShape::Square { .. } => 1.0,
            };
        if let Some(bad) = self.offset.iter().find(|v| !v.is_finite()) {
            return Err(Error::Invalid(format!(
                "leaf cloud offset must be finite, got {bad}"
            )));
        }
        let count = match self.amount {
            Amount::Lai(lai) => {
                if !lai.is_finite() || lai < 0.0 {
                    return Err(Error::Invalid(format!(
                        "leaf cloud lai must be a finite number >= 0, got {lai}"
                    )));
                }
                let n = (lai * self.shape.max_cross_section() / leaf_area).round();
                if n > MAX_LEAF_TRIANGLES as f64 {
                    return Err(budget_error(n, &self.leaf));
                }
                if n == 0.0 && lai > 0.0 {
                    return Err(Error::Invalid(format!(
                        "leaf cloud lai {lai} over a crown cross-section of {:.3} m² gives 0 \
                         leaves of {leaf_area:.3} m² each: use smaller leaves (or a larger lai)",
                        self.shape.max_cross_section()
                    )));
                }
                n as u64
            }
            Amount::Count(n) => n,
        };
        let triangles = count as f64 * self.leaf.triangles() as f64;
        if triangles > MAX_LEAF_TRIANGLES as f64 {
            return Err(budget_error(count as f64, &self.leaf));
        }
        Ok(count)
    }
}

fn budget_error(count: f64, leaf: &LeafShape) -> Error {
    Error::Invalid(format!(
        "leaf cloud needs {count:.0} leaves ({:.0} triangles), more than the budget of \
         {MAX_LEAF_TRIANGLES} triangles; use larger leaves or a lower lai/count",
        count * leaf.triangles() as f64
    ))
}

fn check_positive(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::Invalid(format!(
            "{name} must be a positive finite length, got {v}"
        )))
    }
}

/// Builds the leaf cloud's mesh in the object frame (origin on the ground), seeded.
///
/// Leaf centres are uniform in the crown volume (rejection sampling; a leaf's edge may reach
/// past the crown surface by up to its size). Leaf normals have their inclination from the
/// LAD, a uniform azimuth and point upwards (n_z ≥ 0); each leaf is turned by a uniform angle
/// about its normal. With [`Amount::Lai`] the count is round(LAI × largest horizontal
/// cross-section / leaf area). The stream is `ChaCha8Rng::seed_from_u64(seed)`.
///
/// # Errors
/// Non-positive sizes, a negative or non-finite LAI, an unrepresentable mean inclination, or
/// more leaf triangles than [`MAX_LEAF_TRIANGLES`].
pub fn build(cloud: &LeafCloud, seed: u64) -> Result<Mesh> {
    let count = cloud.leaf_count()?;
    let sampler = lad::InclinationSampler::new(cloud.lad)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let offset = DVec3::from_array(cloud.offset);
    let per_leaf = cloud.leaf.triangles();
    let verts = match cloud.leaf {
        LeafShape::Disc { .. } => DISC_SEGMENTS,
        LeafShape::Square { .. } => 4,
    };
    let mut mesh = Mesh {
        name: "leaf_cloud".into(),
        positions: Vec::with_capacity(count as usize * verts),
        triangles: Vec::with_capacity(count as usize * per_leaf),
        materials: Vec::with_capacity(count as usize * per_leaf),
    };
    for _ in 0..count {
        let centre = cloud.shape.sample(&mut rng) + offset;
        let theta = sampler.inclination(rng.random::<f64>());
        let phi = 2.0 * PI * rng.random::<f64>();
        let psi = 2.0 * PI * rng.random::<f64>();
        let n = DVec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        let u0 = perpendicular(n);
        let u = psi.cos() * u0 + psi.sin() * n.cross(u0);
        push_leaf(&mut mesh, &cloud.leaf, centre, n, u, cloud.material);
    }
    Ok(mesh)
}

/// Campbell's ellipsoidal parameter x whose mean leaf inclination is `mean_deg` degrees.
///
/// # Errors
/// A mean outside what x ∈ [0.01, 100] represents (about 0.9° to 89°).
pub fn campbell_x(mean_deg: f64) -> Result<f64> {
    lad::campbell_x_for_mean_inclination(mean_deg)
}

/// Reads explicit disc leaves, one per line `radius xc yc zc nx ny nz` relative to the crown
/// centre (gzip when the name ends in `.gz`), placed at `offset` from the object origin.
///
/// Blank lines and lines starting with `#` are skipped. Each disc is a [`DISC_SEGMENTS`]-gon
/// of area π r²; its in-plane orientation is fixed by its normal (no randomness).
///
/// # Errors
/// A missing file or a malformed line (the error names file and line).
pub fn from_leaf_file(path: &Path, offset: [f64; 3], material: u32) -> Result<Mesh> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = sylva_scene::input::open_capped(path, sylva_scene::input::MAX_LEAF_FILE_BYTES)
        .map_err(io)?;
    let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(flate2::read::MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    let offset = DVec3::from_array(offset);
    let mut mesh = Mesh {
        name: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "leaf_file".into()),
        ..Mesh::default()
    };
    for (i, line) in BufReader::new(reader).lines().enumerate() {
        let line = line.map_err(io)?;
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let parse_err = |message: String| Error::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            message,
        };
        let fields: Vec<&str> = text.split_whitespace().collect();
        if fields.len() != 7 {
            return Err(parse_err(format!(
                "expected 7 numbers `radius xc yc zc nx ny nz`, found {} fields",
                fields.len()
            )));
        }
        const NAMES: [&str; 7] = ["radius", "xc", "yc", "zc", "nx", "ny", "nz"];
        let mut v = [0.0f64; 7];
        for (k, f) in fields.iter().enumerate() {
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    parse_err(format!(
                        "field {} ({}): `{f}` is not a finite number",
                        k + 1,
                        NAMES[k]
                    ))
                })?;
        }
        if v[0] <= 0.0 {
            return Err(parse_err(format!("radius must be positive, got {}", v[0])));
        }
        let n = DVec3::new(v[4], v[5], v[6]);
        if n.length() < 1e-12 {
            return Err(parse_err("normal (nx ny nz) is zero".into()));
        }
        let n = n.normalize();
        let centre = DVec3::new(v[1], v[2], v[3]) + offset;
        let leaf = LeafShape::Disc { radius: v[0] };
        if (mesh.triangles.len() + leaf.triangles()) as u64 > MAX_LEAF_TRIANGLES {
            return Err(parse_err(format!(
                "more leaves than the budget of {MAX_LEAF_TRIANGLES} triangles"
            )));
        }
        push_leaf(&mut mesh, &leaf, centre, n, perpendicular(n), material);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests;
