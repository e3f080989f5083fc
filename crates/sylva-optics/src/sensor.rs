//! Sensor sample starts (PHYSICS.md, "Sensors").
//!
//! Image convention: row 0 is the northern edge of the footprint (largest y), column 0 the
//! western edge (smallest x); pixel index = row × width + column.

use crate::boundary::Prism;
use glam::Vec3;

/// An orthographic view's footprint grid on the reference plane z = `z_ref`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrthoGrid {
    /// West and east edges of the footprint (m).
    pub x: [f32; 2],
    /// South and north edges of the footprint (m).
    pub y: [f32; 2],
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Height of the reference plane (m).
    pub z_ref: f32,
}

impl OrthoGrid {
    /// The point on the reference plane at fractional position (`u`, `v`) in [0, 1)² of cell
    /// (`col`, `row`).
    pub fn cell_point(&self, col: u32, row: u32, u: f32, v: f32) -> Vec3 {
        let cw = (self.x[1] - self.x[0]) / self.width as f32;
        let ch = (self.y[1] - self.y[0]) / self.height as f32;
        let x = self.x[0] + (col as f32 + u) * cw;
        let y = self.y[1] - (row as f32 + v) * ch;
        Vec3::new(x, y, self.z_ref)
    }
}

/// The start of an orthographic sample through reference-plane point `p` for view direction
/// `to_sensor` (unit, pointing up): the point on the line through `p` along `to_sensor` at the
/// prism's top, travelling −`to_sensor`. Under `periodic` the start is wrapped into the tile;
/// under `open` a start outside the footprint is moved along the ray to where it enters the
/// prism (returns `None` when the line misses the prism above the reference plane).
pub fn ortho_start(p: Vec3, to_sensor: Vec3, prism: &Prism, periodic: bool) -> Option<Vec3> {
    let t = (prism.z[1] - p.z) / to_sensor.z;
    let start = p + to_sensor * t;
    if periodic {
        return Some(prism.wrap_point(start));
    }
    if prism.contains_xy(start) {
        return Some(start);
    }
    // Walk from `start` along d = −to_sensor to the entry of the prism's footprint.
    let d = -to_sensor;
    let mut t_enter = 0.0f32;
    let mut t_leave = f32::INFINITY;
    for axis in 0..2 {
        let (lo, hi) = if axis == 0 {
            (prism.x[0], prism.x[1])
        } else {
            (prism.y[0], prism.y[1])
        };
        let o = start[axis];
        let dv = d[axis];
        if dv == 0.0 {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo - o) / dv, (hi - o) / dv);
        t_enter = t_enter.max(a.min(b));
        t_leave = t_leave.min(a.max(b));
    }
    if t_enter > t_leave || t_enter > t {
        return None;
    }
    let mut q = start + d * t_enter;
    q.x = q.x.clamp(prism.x[0], prism.x[1]);
    q.y = q.y.clamp(prism.y[0], prism.y[1]);
    Some(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_zero_is_north() {
        let g = OrthoGrid {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            width: 10,
            height: 10,
            z_ref: 0.0,
        };
        assert_eq!(g.cell_point(0, 0, 0.5, 0.5), Vec3::new(0.5, 9.5, 0.0));
        assert_eq!(g.cell_point(9, 9, 0.5, 0.5), Vec3::new(9.5, 0.5, 0.0));
    }

    #[test]
    fn oblique_start_lies_on_the_view_line() {
        let prism = Prism {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            z: [0.0, 4.0],
        };
        let v = crate::frame::dir_deg(45.0, 90.0);
        let p = Vec3::new(9.0, 5.0, 0.0);
        let s = ortho_start(p, v, &prism, true).expect("periodic always starts");
        assert!((s - Vec3::new(3.0, 5.0, 4.0)).length() < 1e-5, "{s}");
        let o = ortho_start(p, v, &prism, false).expect("enters the prism");
        assert!((o - Vec3::new(10.0, 5.0, 1.0)).length() < 1e-5, "{o}");
    }
}
