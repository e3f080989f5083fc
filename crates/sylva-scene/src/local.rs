//! World and local coordinates: the one rule for what f32 geometry can hold exactly.
//!
//! Inputs (the extent, DEMs, tree lists, placements, camera positions) are world coordinates in
//! f64, often projected ones (UTM: x ≈ 4·10⁵ m, y ≈ 4·10⁶ m), where an f32 resolves only 3 cm
//! or 0.5 m. The scene is therefore built relative to one local origin ([`crate::Scene::origin`]:
//! world = local + origin), and only local coordinates become f32. [`check_local`] is the one
//! rule for how far from the origin a local coordinate may lie.

/// The largest |local coordinate| (m) a scene or camera may have: 2¹⁴ m = 16384 m, where the f32
/// spacing is 2⁻⁹ m ≈ 2 mm (and below it at most 2⁻¹⁰ m ≈ 1 mm), a twentieth of a 2 cm leaf or
/// less. Beyond it vertices, ray origins and the renderers' self-intersection offsets lose the
/// scale of a leaf, so a layout that needs more is refused rather than rendered wrong.
pub const MAX_LOCAL_M: f64 = 16384.0;

/// Checks that every component of the local point `p` (m) lies within ±[`MAX_LOCAL_M`] of the
/// origin; `what` names the point in the message (`the camera`, `the scene's geometry`).
///
/// # Errors
/// A message giving the point, the limit and the f32 spacing there.
pub fn check_local(what: &str, p: [f64; 3]) -> Result<(), String> {
    if p.iter().all(|v| v.abs() <= MAX_LOCAL_M) {
        return Ok(());
    }
    let far = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let spacing = if (far as f32).is_finite() {
        format!(
            " (f32 spacing there {:.3} m)",
            f64::from(f32_spacing(far as f32))
        )
    } else {
        String::new()
    };
    let far = if far < 1e15 {
        format!("{far}")
    } else {
        format!("{far:e}")
    };
    Err(format!(
        "{what} lies {far} m from the scene's local origin{spacing}, more than the {MAX_LOCAL_M} m \
         within which single-precision geometry resolves 1 mm: bring it closer to the tile, or \
         split the scene"
    ))
}

/// The spacing of f32 values at `v` (its unit in the last place).
fn f32_spacing(v: f32) -> f32 {
    let v = v.abs();
    f32::from_bits(v.to_bits() + 1) - v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_is_where_f32_resolves_two_millimetres() {
        assert_eq!(f32_spacing(MAX_LOCAL_M as f32), 2f32.powi(-9));
        assert_eq!(f32_spacing(MAX_LOCAL_M as f32 * 0.999), 2f32.powi(-10));
    }

    #[test]
    fn points_inside_pass_and_far_ones_are_named() {
        assert!(check_local("x", [MAX_LOCAL_M, -MAX_LOCAL_M, 0.0]).is_ok());
        let e = check_local("the camera", [0.0, 0.0, 1e7]).unwrap_err();
        assert!(e.contains("the camera lies 10000000 m"), "{e}");
        assert!(e.contains("f32 spacing there 1.000 m"), "{e}");
        assert!(check_local("x", [f64::INFINITY, 0.0, 0.0]).is_err());
        assert!(check_local("x", [f64::NAN, 0.0, 0.0]).is_err());
        let e = check_local("x", [1e300, 0.0, 0.0]).unwrap_err();
        assert!(
            e.contains("lies 1e300 m from") && !e.contains("spacing"),
            "{e}"
        );
        assert!(check_local("x", [MAX_LOCAL_M + 1.0, 0.0, 0.0]).is_err());
    }
}
