//! The representable world in validation: numbers of the experiment checked against their
//! quantity's range rule ([`sylva_scene::range`]), reported at their key.

use super::Validator;
use sylva_scene::range::{self, Range};

impl Validator<'_> {
    /// Checks `v` against the range rule `r`; reports at `path` and returns false outside it.
    pub(crate) fn in_range(&mut self, path: &str, v: f64, r: Range) -> bool {
        match r.check(v) {
            Ok(_) => true,
            Err(m) => {
                self.err(path, m);
                false
            }
        }
    }

    /// A size in the scene (m): positive, at most what f32 geometry reaches ([`range::SIZE`]).
    pub(crate) fn size(&mut self, path: &str, v: f64) -> bool {
        self.positive(path, v) && self.in_range(path, v, range::SIZE)
    }

    /// A leaf's size (m): positive and within [`range::LEAF_SIZE`].
    pub(crate) fn leaf_size(&mut self, path: &str, v: f64) -> bool {
        self.positive(path, v) && self.in_range(path, v, range::LEAF_SIZE)
    }

    /// A signed length in the scene (an offset, m): within [`range::LENGTH`].
    pub(crate) fn length(&mut self, path: &str, v: f64) -> bool {
        self.finite(path, v) && self.in_range(path, v, range::LENGTH)
    }

    /// A size that may be 0 (a trunk or stem diameter, m; 0 for none): non-negative, and a
    /// positive one within [`range::SIZE`].
    pub(crate) fn size_or_zero(&mut self, path: &str, v: f64) -> bool {
        self.non_negative(path, v) && (v == 0.0 || self.in_range(path, v, range::SIZE))
    }

    /// An angle in degrees: within [`range::ANGLE_DEG`].
    pub(crate) fn angle(&mut self, path: &str, v: f64) -> bool {
        self.finite(path, v) && self.in_range(path, v, range::ANGLE_DEG)
    }

    /// A world point `[x, y, z]` at `path` (a camera position, a point looked at): x and y
    /// within [`range::WORLD_XY`], z within [`range::WORLD_Z`], each reported at its index.
    pub(crate) fn world_point(&mut self, path: &str, v: &[f64; 3]) -> bool {
        let mut ok = self.world_xy(&format!("{path}[0]"), v[0]);
        ok &= self.world_xy(&format!("{path}[1]"), v[1]);
        let zkey = format!("{path}[2]");
        ok & (self.finite(&zkey, v[2]) && self.in_range(&zkey, v[2], range::WORLD_Z))
    }

    /// A world x or y coordinate (m): within [`range::WORLD_XY`].
    pub(crate) fn world_xy(&mut self, path: &str, v: f64) -> bool {
        self.finite(path, v) && self.in_range(path, v, range::WORLD_XY)
    }

    /// The extent's range `r` at `path` (`scene.extent[0]`), already checked to be finite
    /// and non-empty: both ends world coordinates, its side a size in the scene (the local
    /// origin is its corner, so the side is how far f32 geometry must reach).
    pub(crate) fn extent_side(&mut self, path: &str, r: [f64; 2]) -> bool {
        let ends =
            self.world_xy(&format!("{path}[0]"), r[0]) & self.world_xy(&format!("{path}[1]"), r[1]);
        ends && match range::SIZE.check(r[1] - r[0]) {
            Ok(_) => true,
            Err(m) => {
                self.err(path, format!("the extent's side {}: {m}", r[1] - r[0]));
                false
            }
        }
    }
}
