//! Geometry of the crown volumes: validation, bounding box, containment, cross-section.

use super::CrownShape;
use crate::{Error, Result};
use glam::DVec3;
use std::f64::consts::PI;

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::Invalid(format!(
            "crown {name} must be a positive finite length, got {v}"
        )))
    }
}

impl CrownShape {
    /// Checks that every size is positive and finite.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the offending size.
    pub fn validate(&self) -> Result<()> {
        match *self {
            CrownShape::Box { size } => {
                positive("box size x", size[0])?;
                positive("box size y", size[1])?;
                positive("box size z", size[2])
            }
            CrownShape::Sphere { radius } => positive("sphere radius", radius),
            CrownShape::Ellipsoid { radii } => {
                positive("ellipsoid radius x", radii[0])?;
                positive("ellipsoid radius y", radii[1])?;
                positive("ellipsoid radius z", radii[2])
            }
            CrownShape::Cylinder { radius, height } => {
                positive("cylinder radius", radius)?;
                positive("cylinder height", height)
            }
            CrownShape::Cone { radius, height } => {
                positive("cone radius", radius)?;
                positive("cone height", height)
            }
        }
    }

    /// Half extents of the axis-aligned bounding box about the shape centre (m).
    pub fn half_extents(&self) -> [f64; 3] {
        match *self {
            CrownShape::Box { size } => [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
            CrownShape::Sphere { radius } => [radius; 3],
            CrownShape::Ellipsoid { radii } => radii,
            CrownShape::Cylinder { radius, height } | CrownShape::Cone { radius, height } => {
                [radius, radius, height / 2.0]
            }
        }
    }

    /// Whether the point `p` (relative to the shape centre) lies inside or on the shape.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let [x, y, z] = p;
        match *self {
            CrownShape::Box { size } => {
                x.abs() <= size[0] / 2.0 && y.abs() <= size[1] / 2.0 && z.abs() <= size[2] / 2.0
            }
            CrownShape::Sphere { radius } => x * x + y * y + z * z <= radius * radius,
            CrownShape::Ellipsoid { radii } => {
                (x / radii[0]).powi(2) + (y / radii[1]).powi(2) + (z / radii[2]).powi(2) <= 1.0
            }
            CrownShape::Cylinder { radius, height } => {
                z.abs() <= height / 2.0 && x * x + y * y <= radius * radius
            }
            CrownShape::Cone { radius, height } => {
                let r = radius * (0.5 - z / height);
                z.abs() <= height / 2.0 && x * x + y * y <= r * r
            }
        }
    }

    /// Area of the largest horizontal cross-section (m²), the reference area of the crown LAI.
    pub fn max_cross_section(&self) -> f64 {
        match *self {
            CrownShape::Box { size } => size[0] * size[1],
            CrownShape::Sphere { radius } => PI * radius * radius,
            CrownShape::Ellipsoid { radii } => PI * radii[0] * radii[1],
            CrownShape::Cylinder { radius, .. } | CrownShape::Cone { radius, .. } => {
                PI * radius * radius
            }
        }
    }

    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        match *self {
            CrownShape::Box { size } => size[0] * size[1] * size[2],
            CrownShape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            CrownShape::Ellipsoid { radii } => 4.0 / 3.0 * PI * radii[0] * radii[1] * radii[2],
            CrownShape::Cylinder { radius, height } => PI * radius * radius * height,
            CrownShape::Cone { radius, height } => PI * radius * radius * height / 3.0,
        }
    }

    /// A uniform point in the shape by rejection from its bounding box.
    pub(crate) fn sample(&self, rng: &mut impl rand::Rng) -> DVec3 {
        let h = self.half_extents();
        loop {
            let p = [
                (2.0 * rng.random::<f64>() - 1.0) * h[0],
                (2.0 * rng.random::<f64>() - 1.0) * h[1],
                (2.0 * rng.random::<f64>() - 1.0) * h[2],
            ];
            if self.contains(p) {
                return DVec3::from_array(p);
            }
        }
    }
}
