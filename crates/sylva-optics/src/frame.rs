//! Frame and angles (PHYSICS.md, "Frame and angles").
//!
//! Right-handed, metres: x east, y north, z up. Zenith θ from +z; azimuth φ clockwise from north
//! (+y) toward east (+x). Internally angles are radians; a value in degrees ends in `_deg`.

use glam::Vec3;

/// Unit direction for zenith `theta` and azimuth `phi` (radians): (sin θ sin φ, sin θ cos φ, cos θ).
pub fn dir(theta: f32, phi: f32) -> Vec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new(st * sp, st * cp, ct)
}

/// Unit direction from angles in degrees.
pub fn dir_deg(zenith_deg: f64, azimuth_deg: f64) -> Vec3 {
    dir(
        zenith_deg.to_radians() as f32,
        azimuth_deg.to_radians() as f32,
    )
}

/// Zenith and azimuth (radians, azimuth in [0, 2π)) of a unit direction.
pub fn angles(d: Vec3) -> (f32, f32) {
    let theta = d.z.clamp(-1.0, 1.0).acos();
    let mut phi = d.x.atan2(d.y);
    if phi < 0.0 {
        phi += std::f32::consts::TAU;
    }
    (theta, phi)
}

/// A signed principal-plane view zenith (positive on the sun's side) as an unsigned zenith and an
/// azimuth, both in degrees (EXPERIMENTS.md, `summary.csv`).
pub fn principal_plane_view_deg(signed_zenith_deg: f64, sun_azimuth_deg: f64) -> (f64, f64) {
    if signed_zenith_deg >= 0.0 {
        (signed_zenith_deg, sun_azimuth_deg.rem_euclid(360.0))
    } else {
        (
            -signed_zenith_deg,
            (sun_azimuth_deg + 180.0).rem_euclid(360.0),
        )
    }
}

/// An orthonormal basis (t, b) with t × b = n for unit `n` (Duff et al. 2017, branchless).
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bb = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_is_plus_y_and_east_is_plus_x() {
        let n = dir_deg(90.0, 0.0);
        assert!((n - Vec3::Y).length() < 1e-6);
        let e = dir_deg(90.0, 90.0);
        assert!((e - Vec3::X).length() < 1e-6);
        assert!((dir_deg(0.0, 123.0) - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn angles_invert_dir() {
        for &(t, p) in &[(0.3f32, 0.1f32), (1.2, 3.0), (0.7, 5.5)] {
            let (t2, p2) = angles(dir(t, p));
            assert!((t - t2).abs() < 1e-5 && (p - p2).abs() < 1e-5);
        }
    }

    #[test]
    fn basis_is_orthonormal() {
        for d in [Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.5, 0.2).normalize()] {
            let (t, b) = basis(d);
            assert!(t.dot(b).abs() < 1e-6 && t.dot(d).abs() < 1e-6 && b.dot(d).abs() < 1e-6);
            assert!((t.cross(b) - d).length() < 1e-5);
        }
    }

    #[test]
    fn signed_zenith_maps_to_the_anti_solar_azimuth() {
        assert_eq!(principal_plane_view_deg(30.0, 122.8), (30.0, 122.8));
        let (z, a) = principal_plane_view_deg(-30.0, 300.0);
        assert_eq!(z, 30.0);
        assert!((a - 120.0).abs() < 1e-9);
    }
}
