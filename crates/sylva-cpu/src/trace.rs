//! Tracing inside the tile's prism (docs/PHYSICS_CHOICES.md, "Tracing inside the periodic
//! prism"): a ray is followed segment by segment to the prism's faces; under `periodic` it
//! re-enters through the opposite side face, under `open` it leaves.

use crate::accel::{Accel, Hit};
use glam::Vec3;
use sylva_optics::boundary::{Exit, Prism, MAX_WRAPS};
use sylva_optics::surface::refine_back;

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
                return self.refined_hit(o, d, h);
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

    /// The hit `h` of the segment from `o` along `d`; when its point `o + d·t` is too coarse
    /// for the origin offset ([`refine_back`]), intersected again from just before it. A miss
    /// of that short query (a ray through an edge) keeps the first hit.
    fn refined_hit(&self, o: Vec3, d: Vec3, h: Hit) -> Traced {
        let x = o + d * h.t;
        let hit = |x: Vec3, h: Hit| Traced::Hit {
            x,
            n_geom: h.normal,
            material: h.material,
        };
        if let Some(back) = refine_back(o, h.t, x) {
            let o2 = x - d * back;
            if let Some(h2) = self.accel.closest_hit(o2, d, 2.0 * back) {
                return hit(o2 + d * h2.t, h2);
            }
        }
        hit(x, h)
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Affine3A;
    use sylva_optics::rng::Rng;
    use sylva_optics::surface::offset_origin;
    use sylva_scene::{Instance, Mesh};

    /// A flat ground (z = 0) over a 20 m periodic tile under a prism `top` m tall.
    fn ground(top: f32) -> (Accel, Prism) {
        let mesh = Mesh {
            name: "ground".into(),
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(20.0, 0.0, 0.0),
                Vec3::new(20.0, 20.0, 0.0),
                Vec3::new(0.0, 20.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            materials: vec![0, 0],
        };
        let insts = [Instance {
            mesh: 0,
            transform: Affine3A::IDENTITY,
        }];
        let prism = Prism {
            x: [0.0, 20.0],
            y: [0.0, 20.0],
            z: [-1.0, top],
        };
        (Accel::build(&[mesh], &insts).expect("valid"), prism)
    }

    /// Of `n` nadir rays from the prism's top onto the ground near the origin corner, those
    /// whose shadow ray (offset up from the hit, toward a sun at 45°) is blocked by the ground
    /// it leaves; with `refine: false` the hit point is `o + d·t` as it was before refinement.
    fn self_shadowed(top: f32, n: u32, refine: bool) -> u32 {
        let (accel, prism) = ground(top);
        let world = World {
            accel: &accel,
            prism,
            periodic: true,
        };
        let sun = Vec3::new(1.0, 0.0, 1.0).normalize();
        let mut rng = Rng::new(7, 0, 0, 0);
        let mut blocked = 0;
        for _ in 0..n {
            let o = Vec3::new(2.0 * rng.next_f32(), 2.0 * rng.next_f32(), top);
            let x = if refine {
                match world.trace(o, -Vec3::Z) {
                    Traced::Hit { x, .. } => x,
                    t => panic!("{t:?}"),
                }
            } else {
                o - Vec3::Z * accel.closest_hit(o, -Vec3::Z, top + 1.0).expect("ground").t
            };
            if world.occluded(offset_origin(x, Vec3::Z), sun) {
                blocked += 1;
            }
        }
        blocked
    }

    #[test]
    fn a_long_ray_to_the_ground_leaves_a_point_its_shadow_ray_does_not_fall_back_through() {
        // The bug of issue 18: under a prism 500–2000 m tall (and already 40 m near the
        // origin), o + d·t lies ulp(t) from the ground, beyond the offset near the origin, and
        // the ground shadows itself.
        for top in [40.0f32, 506.05, 1006.05, 2006.05] {
            assert!(
                self_shadowed(top, 2000, false) > 20,
                "top {top}: no self-shadowing to fix"
            );
            assert_eq!(self_shadowed(top, 2000, true), 0, "top {top}");
        }
        // Short prisms, and a 10 km one (the ±16384 m local limit).
        for top in [6.05f32, 20.0, 10006.0] {
            assert_eq!(self_shadowed(top, 2000, true), 0, "top {top}");
        }
    }
}
