//! The tile's prism and the periodic boundary (PHYSICS.md, "Boundary condition").
//!
//! A ray is traced inside the prism [x0, x1] × [y0, y1] × [z_bottom, z_top] only. Under the
//! periodic boundary a ray that leaves through a side face re-enters through the opposite face
//! with the same direction; the re-entry coordinate is set exactly to the opposite face, so no
//! rounding drift accumulates over many wraps.

use glam::Vec3;

/// Most side-face crossings one ray segment may make before it is declared escaped (going up)
/// or lost (going down); reached only by rays within about 1e-3 rad of the horizontal.
pub const MAX_WRAPS: u32 = 4096;

/// The tile's prism.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prism {
    /// West and east faces, x0 < x1.
    pub x: [f32; 2],
    /// South and north faces, y0 < y1.
    pub y: [f32; 2],
    /// The bottom (below all content) and the top (above all content).
    pub z: [f32; 2],
}

/// Where a ray leaves the prism first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exit {
    /// Through the top, at distance t: the ray has escaped to the sky.
    Top(f32),
    /// Through the bottom, at distance t: the ray is lost.
    Bottom(f32),
    /// Through a side face at distance t; `axis` 0 is x, 1 is y.
    Side {
        /// Distance along the ray.
        t: f32,
        /// 0 for an x face, 1 for a y face.
        axis: usize,
    },
}

impl Prism {
    /// The first face the ray from `o` (inside the prism) along `d` crosses.
    pub fn exit(&self, o: Vec3, d: Vec3) -> Exit {
        let tx = face_distance(o.x, d.x, self.x);
        let ty = face_distance(o.y, d.y, self.y);
        let tz = face_distance(o.z, d.z, self.z);
        if tz <= tx && tz <= ty {
            if d.z > 0.0 {
                Exit::Top(tz)
            } else {
                Exit::Bottom(tz)
            }
        } else if tx <= ty {
            Exit::Side { t: tx, axis: 0 }
        } else {
            Exit::Side { t: ty, axis: 1 }
        }
    }

    /// The point where a ray that left through side face `axis` at `p` re-enters the tile:
    /// that coordinate is set exactly to the opposite face.
    pub fn wrap_through(&self, mut p: Vec3, d: Vec3, axis: usize) -> Vec3 {
        let (lo, hi) = if axis == 0 {
            (self.x[0], self.x[1])
        } else {
            (self.y[0], self.y[1])
        };
        let v = if d[axis] > 0.0 { lo } else { hi };
        p[axis] = v;
        // The other horizontal coordinate may sit a rounding error outside after a corner exit.
        let other = 1 - axis;
        let (olo, ohi) = if other == 0 {
            (self.x[0], self.x[1])
        } else {
            (self.y[0], self.y[1])
        };
        p[other] = p[other].clamp(olo, ohi);
        p
    }

    /// A point moved into the tile by whole tile periods in x and y (the periodic image).
    pub fn wrap_point(&self, p: Vec3) -> Vec3 {
        Vec3::new(
            wrap_coord(p.x, self.x[0], self.x[1]),
            wrap_coord(p.y, self.y[0], self.y[1]),
            p.z,
        )
    }

    /// The side-face crossings of a periodic ray along unit `d` that rises or falls through the
    /// prism's whole height, on average over its start: h · (|d.x| / w_x + |d.y| / w_y) / |d.z|
    /// (a level ray: infinite). A ray that needs more than [`MAX_WRAPS`] is cut: declared
    /// escaped or lost where it should have met a surface.
    pub fn crossings(&self, d: Vec3) -> f64 {
        let (wx, wy, h) = self.sides();
        let across = (d.x as f64).abs() / wx + (d.y as f64).abs() / wy;
        if across == 0.0 {
            return 0.0;
        }
        h * across / (d.z as f64).abs()
    }

    /// The fraction of cosine-weighted directions about the vertical (how surfaces scatter)
    /// that [`Prism::crossings`] cuts at the worst azimuth: those below the zenith θc with
    /// tan θc = MAX_WRAPS / (h · √(1/w_x² + 1/w_y²)), a fraction cos² θc = 1 / (1 + tan² θc).
    pub fn cut_fraction(&self) -> f64 {
        let (wx, wy, h) = self.sides();
        let tan_c = MAX_WRAPS as f64 / (h * (1.0 / (wx * wx) + 1.0 / (wy * wy)).sqrt());
        1.0 / (1.0 + tan_c * tan_c)
    }

    /// The side widths and the height (m).
    fn sides(&self) -> (f64, f64, f64) {
        let w = |r: [f32; 2]| r[1] as f64 - r[0] as f64;
        (w(self.x), w(self.y), w(self.z))
    }

    /// Whether `p` lies inside the prism's footprint (closed interval).
    pub fn contains_xy(&self, p: Vec3) -> bool {
        p.x >= self.x[0] && p.x <= self.x[1] && p.y >= self.y[0] && p.y <= self.y[1]
    }

    /// Where the ray from `o` along `d` enters the slabs of the prism's first `axes` axes (2:
    /// the footprint's x and y faces, 3: the whole box), within distance `t_max`: the entry
    /// point clamped onto those slabs, or `None` when the ray misses them or enters later.
    pub fn slab_entry(&self, o: Vec3, d: Vec3, axes: usize, t_max: f32) -> Option<Vec3> {
        let faces = [self.x, self.y, self.z];
        let mut t_enter = 0.0f32;
        let mut t_leave = f32::INFINITY;
        for axis in 0..axes {
            let [lo, hi] = faces[axis];
            let (ov, dv) = (o[axis], d[axis]);
            if dv == 0.0 {
                if ov < lo || ov > hi {
                    return None;
                }
                continue;
            }
            let (a, b) = ((lo - ov) / dv, (hi - ov) / dv);
            t_enter = t_enter.max(a.min(b));
            t_leave = t_leave.min(a.max(b));
        }
        if t_enter > t_leave || t_enter > t_max {
            return None;
        }
        let mut q = o + d * t_enter;
        for axis in 0..axes {
            q[axis] = q[axis].clamp(faces[axis][0], faces[axis][1]);
        }
        Some(q)
    }
}

/// Distance along a ray coordinate to the face it travels toward (infinite when parallel).
fn face_distance(o: f32, d: f32, faces: [f32; 2]) -> f32 {
    if d > 0.0 {
        ((faces[1] - o) / d).max(0.0)
    } else if d < 0.0 {
        ((faces[0] - o) / d).max(0.0)
    } else {
        f32::INFINITY
    }
}

/// `v` moved into [lo, hi) by whole periods.
pub fn wrap_coord(v: f32, lo: f32, hi: f32) -> f32 {
    let w = hi - lo;
    let r = lo + (v - lo).rem_euclid(w);
    if r >= hi {
        lo
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: Prism = Prism {
        x: [0.0, 10.0],
        y: [0.0, 20.0],
        z: [0.0, 5.0],
    };

    #[test]
    fn slab_entry_finds_where_a_ray_enters() {
        // From x = −4 along +x (and down): enters the x slab at t = 4, inside the y slab.
        let d = Vec3::new(1.0, 0.0, -0.5);
        let o = Vec3::new(-4.0, 10.0, 4.0);
        assert_eq!(
            P.slab_entry(o, d, 2, f32::INFINITY),
            Some(Vec3::new(0.0, 10.0, 2.0))
        );
        assert_eq!(
            P.slab_entry(o, d, 3, f32::INFINITY),
            Some(Vec3::new(0.0, 10.0, 2.0))
        );
        // Entering later than t_max, or never (parallel outside a slab, or past its corner).
        assert_eq!(P.slab_entry(o, d, 2, 3.9), None);
        assert_eq!(
            P.slab_entry(Vec3::new(-4.0, 30.0, 4.0), Vec3::X, 2, f32::INFINITY),
            None
        );
        let past = Vec3::new(1.0, -1.0, 0.0).normalize();
        assert_eq!(
            P.slab_entry(Vec3::new(-4.0, 2.0, 1.0), past, 2, f32::INFINITY),
            None
        );
        // Two axes leave z free; three clamp the entry into the box, and a ray from above the
        // top enters through it.
        let high = Vec3::new(-1.0, 10.0, 9.0);
        assert_eq!(
            P.slab_entry(high, Vec3::X, 2, f32::INFINITY),
            Some(Vec3::new(0.0, 10.0, 9.0))
        );
        assert_eq!(P.slab_entry(high, Vec3::X, 3, f32::INFINITY), None);
        let down = Vec3::new(0.0, 0.0, -1.0);
        assert_eq!(
            P.slab_entry(Vec3::new(5.0, 5.0, 9.0), down, 3, f32::INFINITY),
            Some(Vec3::new(5.0, 5.0, 5.0))
        );
    }

    #[test]
    fn exits_through_the_nearest_face() {
        let o = Vec3::new(9.0, 10.0, 1.0);
        assert_eq!(P.exit(o, Vec3::X), Exit::Side { t: 1.0, axis: 0 });
        assert_eq!(P.exit(o, Vec3::Z), Exit::Top(4.0));
        assert_eq!(P.exit(o, -Vec3::Z), Exit::Bottom(1.0));
        assert_eq!(P.exit(o, -Vec3::Y), Exit::Side { t: 10.0, axis: 1 });
    }

    #[test]
    fn wrap_lands_on_the_opposite_face() {
        let p = P.wrap_through(Vec3::new(10.0, 3.0, 1.0), Vec3::X, 0);
        assert_eq!(p, Vec3::new(0.0, 3.0, 1.0));
        let p = P.wrap_through(Vec3::new(4.0, 0.0, 1.0), -Vec3::Y, 1);
        assert_eq!(p, Vec3::new(4.0, 20.0, 1.0));
    }

    #[test]
    fn crossings_count_the_side_faces_a_ray_passes_through_the_height() {
        // 5 m up at 45° along x over a 10 m side: 0.5 crossings.
        let d = Vec3::new(1.0, 0.0, 1.0).normalize();
        assert!((P.crossings(d) - 0.5).abs() < 1e-6, "{}", P.crossings(d));
        assert_eq!(P.crossings(Vec3::Z), 0.0);
        assert!(P.crossings(Vec3::X).is_infinite());
        // A 20 m tile under a 1000 m prism: cut are the directions beyond θc, tan θc =
        // 4096 / (1000 √2 / 20) at the worst azimuth (45°), cos² θc = 3.0e-4 of them.
        let tall = Prism {
            x: [0.0, 20.0],
            y: [0.0, 20.0],
            z: [-1.0, 999.0],
        };
        let f = tall.cut_fraction();
        assert!((f - 2.98e-4).abs() < 1e-6, "{f}");
        let theta_c = (1.0 - f).sqrt().acos() as f32; // cos θc = √f, so sin θc = √(1 − f)
        let theta_c = std::f32::consts::FRAC_PI_2 - theta_c;
        let at = |th: f32| {
            let s = th.sin() * std::f32::consts::FRAC_1_SQRT_2;
            tall.crossings(Vec3::new(s, s, th.cos()))
        };
        assert!(at(theta_c * 0.999) < MAX_WRAPS as f64 && at(theta_c * 1.001) > MAX_WRAPS as f64);
        // A 10 km prism over it cuts 2.9 % of diffuse directions.
        let taller = Prism {
            z: [-1.0, 9999.0],
            ..tall
        };
        assert!(
            (taller.cut_fraction() - 0.0289).abs() < 1e-4,
            "{}",
            taller.cut_fraction()
        );
    }

    #[test]
    fn wrap_point_uses_whole_periods() {
        assert_eq!(
            P.wrap_point(Vec3::new(-1.0, 45.0, 2.0)),
            Vec3::new(9.0, 5.0, 2.0)
        );
        assert_eq!(wrap_coord(10.0, 0.0, 10.0), 0.0);
    }
}
