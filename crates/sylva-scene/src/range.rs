//! The representable world: one range rule per numeric quantity of the inputs.
//!
//! Every reader and validator checks a number against the [`Range`] of what it is (a world
//! coordinate, a height, a size, a DEM cell, a scale, a model vertex, ...) instead of testing
//! finiteness or f32 overflow where it happens to be used. The ranges follow from
//! [`crate::local`]: the scene is f32 relative to one local origin and resolves 1 mm within
//! ±[`crate::local::MAX_LOCAL_M`] (16384 m) of it, so no size or height may exceed that, and no
//! feature may be smaller than what f32 still resolves there. World coordinates (f64) may be
//! projected or geographic coordinates anywhere on Earth. docs/ROBUSTNESS.md, "The
//! representable world", lists them.

use crate::local::MAX_LOCAL_M;

/// The range of one kind of number: `min ≤ v ≤ max` (or `min < v` when `min_open`), finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// What the number is, for messages (`a world x or y coordinate`).
    pub what: &'static str,
    /// The smallest value.
    pub min: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// The largest value.
    pub max: f64,
    /// Why the range ends there, for messages.
    pub why: &'static str,
}

/// A world x or y coordinate (m; the extent, tree lists, DEM points, positions): |v| ≤ 10⁸ m,
/// which holds every projected CRS on Earth (UTM northings reach 10⁷ m, Web Mercator 2·10⁷ m).
pub const WORLD_XY: Range = Range {
    what: "a world x or y coordinate (m)",
    min: -1e8,
    min_open: false,
    max: 1e8,
    why: "projected coordinates on Earth lie within ±10⁸ m",
};

/// A world height (m; DEM heights, tree-list `z`, the ground): |v| ≤ 10⁵ m, well beyond the
/// Earth's relief.
pub const WORLD_Z: Range = Range {
    what: "a world height (m)",
    min: -1e5,
    min_open: false,
    max: 1e5,
    why: "heights on Earth lie within ±10⁵ m",
};

/// A length that places or sizes geometry in the scene (m; an extent's side, a crown's radius
/// or height, an offset, a tree height): |v| ≤ [`MAX_LOCAL_M`], the reach of f32 geometry.
pub const LENGTH: Range = Range {
    what: "a length in the scene (m)",
    min: -MAX_LOCAL_M,
    min_open: false,
    max: MAX_LOCAL_M,
    why: "single-precision geometry resolves 1 mm only within 16384 m of the scene's origin",
};

/// A size (m; an extent's side, a radius, a leaf, a DEM cell): 0 < v ≤ [`MAX_LOCAL_M`].
pub const SIZE: Range = Range {
    what: "a size in the scene (m)",
    min: 0.0,
    min_open: true,
    max: MAX_LOCAL_M,
    why: "single-precision geometry resolves 1 mm only within 16384 m of the scene's origin",
};

/// A leaf's size (m): 10⁻³ m ≤ v ≤ 100 m. Below 1 mm the f32 spacing at the edge of the
/// largest scene (2 mm at 16384 m) is no longer small against the leaf.
pub const LEAF_SIZE: Range = Range {
    what: "a leaf size (m)",
    min: 1e-3,
    min_open: false,
    max: 100.0,
    why: "below 1 mm single precision no longer resolves a leaf; above 100 m it is no leaf",
};

/// A DEM cell size (m): 10⁻³ m ≤ v ≤ [`MAX_LOCAL_M`].
pub const DEM_CELL: Range = Range {
    what: "a DEM cell size (m)",
    min: 1e-3,
    min_open: false,
    max: MAX_LOCAL_M,
    why: "single-precision geometry resolves 1 mm only within 16384 m of the scene's origin",
};

/// A scale factor of an instance (tree lists, placements): 10⁻⁴ ≤ v ≤ 10⁴ (a model in
/// millimetres to one in decametres); what it makes of the model is then held to
/// [`crate::local`] like all geometry.
pub const SCALE: Range = Range {
    what: "a scale factor",
    min: 1e-4,
    min_open: false,
    max: 1e4,
    why: "a scale beyond 10⁴ or below 10⁻⁴ is a unit mistake, not a tree",
};

/// A vertex coordinate of a model file (OBJ, glTF) in the file's own units: |v| ≤ 10⁶ (a
/// 1000 km model in metres, or a 1 km one in millimetres).
pub const MODEL_COORDINATE: Range = Range {
    what: "a model vertex coordinate",
    min: -1e6,
    min_open: false,
    max: 1e6,
    why: "a model larger than 10⁶ units cannot fit the scene at any supported scale",
};

/// An angle in degrees (a rotation, an azimuth): |v| ≤ 10⁶ °.
pub const ANGLE_DEG: Range = Range {
    what: "an angle (degrees)",
    min: -1e6,
    min_open: false,
    max: 1e6,
    why: "a rotation of more than 10⁶ ° has lost its digits below a degree",
};

impl Range {
    /// Whether `v` lies in the range.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_open {
                v > self.min
            } else {
                v >= self.min
            })
            && v <= self.max
    }

    /// `v` when it lies in the range.
    ///
    /// # Errors
    /// A message giving the value, the range and why it ends there (`1e30 is outside the
    /// range of a scale factor, 0.0001 to 10000: ...`); the caller adds file, line and key.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            return Ok(v);
        }
        if !v.is_finite() {
            return Err(format!("{} must be a finite number, not {v}", self.what));
        }
        let open = if self.min_open { " (exclusive)" } else { "" };
        Err(format!(
            "{} is outside the range of {}, {}{open} to {} ({})",
            short(v),
            self.what,
            short(self.min),
            short(self.max),
            self.why
        ))
    }
}

/// `v` as written by a person: plain between 10⁻⁴ and 10⁶, else in exponent form.
fn short(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_range_takes_its_ends_and_refuses_beyond_them() {
        for r in [
            WORLD_XY,
            WORLD_Z,
            LENGTH,
            SIZE,
            LEAF_SIZE,
            DEM_CELL,
            SCALE,
            MODEL_COORDINATE,
            ANGLE_DEG,
        ] {
            assert!(r.contains(r.max), "{r:?}");
            assert_eq!(r.contains(r.min), !r.min_open, "{r:?}");
            for bad in [
                r.max * (1.0 + 1e-12) + 1e-300,
                r.min - r.min.abs() * 1e-12 - 1e-300,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1e25,
                3e38,
                -1e308,
            ] {
                assert!(!r.contains(bad), "{r:?} took {bad}");
                assert!(r.check(bad).is_err());
            }
        }
    }

    #[test]
    fn scene_lengths_are_the_local_reach() {
        assert_eq!(SIZE.max, MAX_LOCAL_M);
        assert_eq!(LENGTH.min, -MAX_LOCAL_M);
        // A world coordinate plus the largest scene still holds the mm in f64.
        assert!(WORLD_XY.max + MAX_LOCAL_M < 2f64.powi(53) * 1e-3);
    }

    #[test]
    fn messages_give_value_range_and_reason() {
        let e = SCALE.check(1e30).unwrap_err();
        assert_eq!(
            e,
            "1e30 is outside the range of a scale factor, 0.0001 to 10000 (a scale beyond 10⁴ or \
             below 10⁻⁴ is a unit mistake, not a tree)"
        );
        let e = SIZE.check(0.0).unwrap_err();
        assert!(
            e.starts_with("0 is outside") && e.contains("0 (exclusive) to 16384"),
            "{e}"
        );
        let e = WORLD_Z.check(f64::NAN).unwrap_err();
        assert_eq!(e, "a world height (m) must be a finite number, not NaN");
        assert_eq!(DEM_CELL.check(0.5), Ok(0.5));
    }
}
