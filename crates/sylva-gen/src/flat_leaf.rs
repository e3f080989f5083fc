//! Flat leaves as triangles: discs as equal-area polygons, squares as two triangles.

use crate::leaf_cloud::LeafShape;
use glam::{DVec3, Vec3};
use std::f64::consts::PI;
use sylva_scene::Mesh;

/// Polygon corners of a disc leaf; the polygon is scaled so its area is exactly π r².
pub const DISC_SEGMENTS: usize = 12;

impl LeafShape {
    /// One-sided area of one leaf (m²).
    pub fn area(&self) -> f64 {
        match *self {
            LeafShape::Disc { radius } => PI * radius * radius,
            LeafShape::Square { size } => size * size,
        }
    }

    /// Triangles per leaf.
    pub fn triangles(&self) -> usize {
        match self {
            LeafShape::Disc { .. } => DISC_SEGMENTS - 2,
            LeafShape::Square { .. } => 2,
        }
    }
}

/// Any unit vector perpendicular to the unit vector `n`.
pub(crate) fn perpendicular(n: DVec3) -> DVec3 {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    n.cross(a).normalize()
}

/// Appends one flat leaf centred at `centre` with unit normal `n` and unit in-plane direction
/// `u` (⊥ n). Triangles wind counter-clockwise about `n`, so their geometric normal is `n`.
pub(crate) fn push_leaf(
    mesh: &mut Mesh,
    shape: &LeafShape,
    centre: DVec3,
    n: DVec3,
    u: DVec3,
    material: u32,
) {
    let v = n.cross(u);
    let base = mesh.positions.len() as u32;
    let to_f32 = |p: DVec3| Vec3::new(p.x as f32, p.y as f32, p.z as f32);
    match *shape {
        LeafShape::Disc { radius } => {
            let k = DISC_SEGMENTS as f64;
            // A regular k-gon of circumradius R has area (k/2) R² sin(2π/k).
            let big_r = radius * (2.0 * PI / (k * (2.0 * PI / k).sin())).sqrt();
            for i in 0..DISC_SEGMENTS {
                let a = 2.0 * PI * i as f64 / k;
                mesh.positions
                    .push(to_f32(centre + big_r * (a.cos() * u + a.sin() * v)));
            }
            for i in 1..DISC_SEGMENTS as u32 - 1 {
                mesh.triangles.push([base, base + i, base + i + 1]);
                mesh.materials.push(material);
            }
        }
        LeafShape::Square { size } => {
            let h = size / 2.0;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push(to_f32(centre + h * (su * u + sv * v)));
            }
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
            mesh.materials.extend([material, material]);
        }
    }
}

/// One-sided area of every triangle of `mesh` (m²), summed in f64.
pub fn mesh_area(mesh: &Mesh) -> f64 {
    (0..mesh.triangles.len())
        .map(|i| {
            let [p, q, r] = mesh.triangle(i);
            let (p, q, r) = (p.as_dvec3(), q.as_dvec3(), r.as_dvec3());
            0.5 * (q - p).cross(r - p).length()
        })
        .sum()
}
