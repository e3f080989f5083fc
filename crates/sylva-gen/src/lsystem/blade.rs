//! Leaf blades: curved strips whose width tapers from the base to a pointed tip.

use glam::{DVec3, Vec3};
use sylva_scene::Mesh;

/// A leaf blade's shape (the `L(length, width, curvature, base)` module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blade {
    /// Length along the midrib (m).
    pub length: f64,
    /// Largest width (m).
    pub width: f64,
    /// Total bending of the midrib from base to tip (degrees, towards the turtle's −U, i.e.
    /// downwards for a leaf pointing up and out).
    pub curvature_deg: f64,
    /// Width at the base as a fraction of the largest width.
    pub base_fraction: f64,
}

/// Fraction of the largest width at relative position `s` ∈ [0, 1] along the midrib.
///
/// It rises from `base_fraction` at the base to 1 at s = 0.3 as a quarter sine, then tapers
/// as 1 − ((s − 0.3)/0.7)² to a point at the tip; slopes are continuous at s = 0.3.
pub fn blade_width(s: f64, base_fraction: f64) -> f64 {
    const WIDEST: f64 = 0.3;
    let s = s.clamp(0.0, 1.0);
    if s <= WIDEST {
        base_fraction + (1.0 - base_fraction) * (std::f64::consts::FRAC_PI_2 * s / WIDEST).sin()
    } else {
        1.0 - ((s - WIDEST) / (1.0 - WIDEST)).powi(2)
    }
}

/// Appends the blade with its base at `base`, heading `h`, width direction `l` and up `u`
/// (an orthonormal turtle frame, u = h × l), in `segments` pieces of a circular arc. The
/// triangles' geometric normals point to the +u side of the blade.
#[allow(clippy::too_many_arguments)]
pub(crate) fn push_blade(
    mesh: &mut Mesh,
    blade: &Blade,
    base: DVec3,
    h: DVec3,
    l: DVec3,
    u: DVec3,
    segments: usize,
    material: u32,
) {
    let n = segments.max(1);
    let ds = blade.length / n as f64;
    let dtheta = blade.curvature_deg.to_radians() / n as f64;
    let f = |p: DVec3| Vec3::new(p.x as f32, p.y as f32, p.z as f32);
    let first = mesh.positions.len() as u32;
    let mut p = base;
    let mut stations = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let w = 0.5 * blade.width * blade_width(k as f64 / n as f64, blade.base_fraction);
        stations.push((p, w));
        // The chord of the arc's k-th piece points along the heading turned by (k + ½) dθ.
        let a = (k as f64 + 0.5) * dtheta;
        p += ds * (h * a.cos() - u * a.sin());
    }
    for &(p, w) in &stations {
        mesh.positions.push(f(p - w * l)); // right edge
        mesh.positions.push(f(p + w * l)); // left edge
    }
    for k in 0..n as u32 {
        let (r0, l0, r1, l1) = (
            first + 2 * k,
            first + 2 * k + 1,
            first + 2 * k + 2,
            first + 2 * k + 3,
        );
        mesh.triangles.push([r0, r1, l0]);
        mesh.materials.push(material);
        if stations[k as usize + 1].1 > 0.0 {
            mesh.triangles.push([l0, r1, l1]);
            mesh.materials.push(material);
        }
    }
}
