//! Tracing inside the tile's prism (docs/PHYSICS_CHOICES.md, "Tracing inside the periodic
//! prism"): a ray is followed segment by segment to the prism's faces; under `periodic` it
//! re-enters through the opposite side face, under `open` it leaves.

use crate::accel::Accel;
use glam::Vec3;
use sylva_optics::boundary::{Exit, Prism, MAX_WRAPS};

/// What a traced ray met.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Traced {
    /// A surface at `x` (inside the prism), with unit world geometric normal and material.
    Hit {
        /// The hit point.
        x: Vec3,
        /// Unit geometric normal.
        n_geom: Vec3,
        /// Material index.
        material: u32,
    },
    /// Left upward: the sky.
    Escaped,
    /// Left downward.
    Lost,
}

/// The geometry and boundary a path is traced in.
pub(crate) struct World<'a> {
    pub(crate) accel: &'a Accel,
    pub(crate) prism: Prism,
    pub(crate) periodic: bool,
}

impl World<'_> {
    /// The first surface along the unit direction `d` from `o`.
    pub(crate) fn trace(&self, o: Vec3, d: Vec3) -> Traced {
        let mut o = if self.periodic {
            self.prism.wrap_point(o)
        } else {
            o
        };
        for _ in 0..MAX_WRAPS {
            let exit = self.prism.exit(o, d);
            let t_exit = match exit {
                Exit::Top(t) | Exit::Bottom(t) | Exit::Side { t, .. } => t,
            };
            if let Some(h) = self.accel.closest_hit(o, d, t_exit) {
                return Traced::Hit {
                    x: o + d * h.t,
                    n_geom: h.normal,
                    material: h.material,
                };
            }
            match exit {
                Exit::Top(_) => return Traced::Escaped,
                Exit::Bottom(_) => return Traced::Lost,
                Exit::Side { t, axis } => {
                    if self.periodic {
                        o = self.prism.wrap_through(o + d * t, d, axis);
                    } else {
                        return up_or_down(d, false);
                    }
                }
            }
        }
        up_or_down(d, true)
    }

    /// Whether a surface lies along `d` from `o` before the ray escapes (the same loop with an
    /// any-hit query; a ray that is lost downward counts as occluded).
    pub(crate) fn occluded(&self, o: Vec3, d: Vec3) -> bool {
        let mut o = if self.periodic {
            self.prism.wrap_point(o)
        } else {
            o
        };
        for _ in 0..MAX_WRAPS {
            let exit = self.prism.exit(o, d);
            let t_exit = match exit {
                Exit::Top(t) | Exit::Bottom(t) | Exit::Side { t, .. } => t,
            };
            if self.accel.any_hit(o, d, t_exit) {
                return true;
            }
            match exit {
                Exit::Top(_) => return false,
                Exit::Bottom(_) => return true,
                Exit::Side { t, axis } => {
                    if self.periodic {
                        o = self.prism.wrap_through(o + d * t, d, axis);
                    } else {
                        return up_or_down(d, false) == Traced::Lost;
                    }
                }
            }
        }
        up_or_down(d, true) == Traced::Lost
    }
}

/// Escaped when going up (or level, once the wrap budget is spent), else lost.
fn up_or_down(d: Vec3, level_escapes: bool) -> Traced {
    if d.z > 0.0 || (level_escapes && d.z >= 0.0) {
        Traced::Escaped
    } else {
        Traced::Lost
    }
}
