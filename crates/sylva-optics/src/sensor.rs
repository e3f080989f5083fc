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
    // Walk from `start` along −`to_sensor` to the entry of the prism's footprint.
    prism.slab_entry(start, -to_sensor, 2, t)
}

/// A pinhole (frame) camera: rays from `position` through the pixels of an image plane at unit
/// distance along `forward`. Row 0 is the image's top (toward `up`), column 0 its left edge
/// (away from `right`); a nadir camera with `up` = north gives the orthographic convention
/// (row 0 north, column 0 west).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    /// Centre of projection (m).
    pub position: Vec3,
    /// Unit look direction.
    pub forward: Vec3,
    /// Unit image-plane x axis (forward × up, normalised).
    pub right: Vec3,
    /// Unit image-plane y axis (right × forward).
    pub up: Vec3,
    /// tan(horizontal field of view / 2).
    pub tan_half_x: f32,
    /// tan(vertical field of view / 2) = tan_half_x · height / width (square pixels).
    pub tan_half_y: f32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl Pinhole {
    /// A camera at `position` looking along `look` with `up_hint` giving the image's up, a
    /// horizontal field of view of `fov_x_deg` (0 < fov < 180) and `width` × `height` pixels.
    /// Returns `None` when `look` is zero or parallel to `up_hint`, the field of view is out of
    /// range or the image is empty.
    pub fn new(
        position: Vec3,
        look: Vec3,
        up_hint: Vec3,
        fov_x_deg: f32,
        width: u32,
        height: u32,
    ) -> Option<Pinhole> {
        if width == 0 || height == 0 || !(fov_x_deg > 0.0 && fov_x_deg < 180.0) {
            return None;
        }
        let forward = look.try_normalize()?;
        let right = forward.cross(up_hint).try_normalize()?;
        let up = right.cross(forward);
        let tan_half_x = (fov_x_deg.to_radians() * 0.5).tan();
        Some(Pinhole {
            position,
            forward,
            right,
            up,
            tan_half_x,
            tan_half_y: tan_half_x * height as f32 / width as f32,
            width,
            height,
        })
    }

    /// Unit direction of the ray through fractional position (`u`, `v`) in [0, 1)² of pixel
    /// (`col`, `row`).
    pub fn ray_dir(&self, col: u32, row: u32, u: f32, v: f32) -> Vec3 {
        let sx = (2.0 * (col as f32 + u) / self.width as f32 - 1.0) * self.tan_half_x;
        let sy = (1.0 - 2.0 * (row as f32 + v) / self.height as f32) * self.tan_half_y;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }

    /// Continuous image coordinates (column, row) of world point `p`, or `None` when `p` is
    /// not in front of the camera. Pixel (c, r) covers [c, c + 1) × [r, r + 1).
    pub fn project(&self, p: Vec3) -> Option<(f32, f32)> {
        let q = p - self.position;
        let z = q.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let sx = q.dot(self.right) / z / self.tan_half_x;
        let sy = q.dot(self.up) / z / self.tan_half_y;
        Some((
            (sx + 1.0) * 0.5 * self.width as f32,
            (1.0 - sy) * 0.5 * self.height as f32,
        ))
    }
}

/// A hemispherical (fisheye) camera with the equidistant projection: a square image of
/// `size` × `size` pixels whose inscribed circle spans `half_fov` from the optical axis (+z when
/// looking up, −z when looking down), the angle from the axis growing linearly with the distance
/// from the image centre. Row 0 is north; looking down column 0 is west (a map), looking up
/// column 0 is east (the sky as seen from below). Pixels outside the circle see nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fisheye {
    /// Centre of projection (m).
    pub position: Vec3,
    /// Looking up (+z) rather than down.
    pub looking_up: bool,
    /// Half the field of view (radians), 0 < half_fov ≤ π/2.
    pub half_fov: f32,
    /// Image side in pixels.
    pub size: u32,
}

impl Fisheye {
    /// The fisheye at `position` with full field of view `fov_deg` (degrees) and `size` × `size`
    /// pixels.
    pub fn with_fov(position: Vec3, looking_up: bool, fov_deg: f64, size: u32) -> Fisheye {
        Fisheye {
            position,
            looking_up,
            half_fov: (fov_deg as f32).to_radians() * 0.5,
            size,
        }
    }

    /// Offset of fractional pixel position (`col` + `u`, `row` + `v`) from the image centre, in
    /// units of the circle's radius: (east-or-west, north).
    fn offset(&self, col: u32, row: u32, u: f32, v: f32) -> (f32, f32) {
        let n = self.size as f32;
        let ex = 2.0 * (col as f32 + u) / n - 1.0;
        let ey = 1.0 - 2.0 * (row as f32 + v) / n;
        (ex, ey)
    }

    /// Unit direction of the ray through fractional position (`u`, `v`) of pixel (`col`, `row`),
    /// or `None` outside the image circle.
    pub fn ray_dir(&self, col: u32, row: u32, u: f32, v: f32) -> Option<Vec3> {
        let (ex, ey) = self.offset(col, row, u, v);
        let r = (ex * ex + ey * ey).sqrt();
        if r > 1.0 {
            return None;
        }
        let theta = r * self.half_fov;
        let (st, ct) = theta.sin_cos();
        if r == 0.0 {
            return Some(Vec3::new(
                0.0,
                0.0,
                if self.looking_up { 1.0 } else { -1.0 },
            ));
        }
        let hx = if self.looking_up { -ex } else { ex } / r;
        let hy = ey / r;
        let z = if self.looking_up { ct } else { -ct };
        Some(Vec3::new(st * hx, st * hy, z))
    }

    /// Angle between the optical axis and the ray through pixel (`col`, `row`)'s centre
    /// (radians; the view zenith looking up, its supplement's complement looking down), or
    /// `None` when the centre lies outside the image circle.
    pub fn pixel_axis_angle(&self, col: u32, row: u32) -> Option<f32> {
        let (ex, ey) = self.offset(col, row, 0.5, 0.5);
        let r = (ex * ex + ey * ey).sqrt();
        (r <= 1.0).then_some(r * self.half_fov)
    }
}

/// The start of a camera ray from `position` along unit `d` in the prism: the position itself
/// when it lies inside (under `periodic` wrapped into the tile), else the point where the ray
/// enters the prism through its top (periodic: wrapped into the tile) or, under `open`, through
/// any face. `None` when the ray never enters the prism (it sees the sky or nothing).
pub fn camera_start(position: Vec3, d: Vec3, prism: &Prism, periodic: bool) -> Option<Vec3> {
    let mut o = position;
    if o.z > prism.z[1] {
        if d.z >= 0.0 {
            return None;
        }
        let t = (prism.z[1] - o.z) / d.z;
        o += d * t;
        o.z = prism.z[1];
    }
    if periodic {
        return (o.z >= prism.z[0]).then(|| prism.wrap_point(o));
    }
    if prism.contains_xy(o) && o.z >= prism.z[0] {
        return Some(o);
    }
    // Slab entry into the box under the open boundary.
    prism.slab_entry(o, d, 3, f32::INFINITY)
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

    #[test]
    fn nadir_pinhole_follows_the_map_convention_and_projects_back() {
        let cam = Pinhole::new(
            Vec3::new(5.0, 5.0, 100.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::Y,
            60.0,
            40,
            20,
        )
        .expect("valid camera");
        assert!((cam.right - Vec3::X).length() < 1e-6);
        assert!((cam.up - Vec3::Y).length() < 1e-6);
        // Row 0, column 0 looks north-west.
        let d = cam.ray_dir(0, 0, 0.0, 0.0);
        assert!(d.x < 0.0 && d.y > 0.0 && d.z < 0.0, "{d}");
        // The image edge is at half the field of view.
        let e = cam.ray_dir(40, 10, 0.0, 0.0);
        let angle = e.dot(cam.forward).acos().to_degrees();
        assert!((angle - 30.0).abs() < 1e-3, "{angle}");
        for &(c, r, u, v) in &[
            (3u32, 7u32, 0.25f32, 0.5f32),
            (39, 0, 0.9, 0.1),
            (20, 10, 0.0, 0.0),
        ] {
            let d = cam.ray_dir(c, r, u, v);
            let p = cam.position + d * 37.0;
            let (pc, pr) = cam.project(p).expect("in front");
            assert!((pc - (c as f32 + u)).abs() < 1e-3 && (pr - (r as f32 + v)).abs() < 1e-3);
        }
        assert!(cam.project(Vec3::new(5.0, 5.0, 200.0)).is_none());
        assert!(Pinhole::new(Vec3::ZERO, Vec3::Z, Vec3::Z, 60.0, 4, 4).is_none());
        assert!(Pinhole::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 180.0, 4, 4).is_none());
        assert!(Pinhole::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 60.0, 0, 4).is_none());
    }

    #[test]
    fn equidistant_fisheye_maps_radius_to_angle() {
        let up = Fisheye {
            position: Vec3::ZERO,
            looking_up: true,
            half_fov: std::f32::consts::FRAC_PI_2,
            size: 100,
        };
        // Centre: the axis. Top edge centre: the northern horizon. Left edge: east (looking up).
        let c = up.ray_dir(50, 50, 0.0, 0.0).expect("inside");
        assert!((c - Vec3::Z).length() < 1e-6);
        let n = up.ray_dir(50, 0, 0.0, 0.0).expect("on the circle");
        assert!((n - Vec3::Y).length() < 1e-5, "{n}");
        let e = up.ray_dir(0, 50, 0.0, 0.0).expect("on the circle");
        assert!((e - Vec3::X).length() < 1e-5, "{e}");
        // Half way out: 45° from the axis.
        let h = up.ray_dir(75, 50, 0.0, 0.0).expect("inside");
        assert!((h.z.acos().to_degrees() - 45.0).abs() < 1e-3);
        assert!(h.x < 0.0, "the right half looks west when looking up");
        assert!(
            up.ray_dir(0, 0, 0.1, 0.1).is_none(),
            "corner outside the circle"
        );
        let down = Fisheye {
            looking_up: false,
            ..up
        };
        let w = down.ray_dir(0, 50, 0.0, 0.0).expect("on the circle");
        assert!(
            (w + Vec3::X).length() < 1e-5,
            "looking down column 0 is west: {w}"
        );
        let d = down.ray_dir(50, 50, 0.0, 0.0).expect("inside");
        assert!((d + Vec3::Z).length() < 1e-6);
        let a = up.pixel_axis_angle(99, 50).expect("inside");
        assert!((a - 0.99 * std::f32::consts::FRAC_PI_2).abs() < 2e-4, "{a}");
    }

    #[test]
    fn camera_rays_enter_the_prism_where_the_line_does() {
        let prism = Prism {
            x: [0.0, 10.0],
            y: [0.0, 10.0],
            z: [-1.0, 5.0],
        };
        let d = Vec3::new(0.6, 0.0, -0.8);
        // From above: to the top plane, wrapped under periodic.
        let p = camera_start(Vec3::new(5.0, 5.0, 45.0), d, &prism, true).expect("enters");
        assert!((p - Vec3::new(5.0, 5.0, 5.0)).length() < 1e-4, "{p}");
        let q = camera_start(Vec3::new(5.0, 5.0, 8.0), d, &prism, false).expect("enters");
        assert!((q - Vec3::new(7.25, 5.0, 5.0)).length() < 1e-4, "{q}");
        // Open: a line that passes over the tile's edge above the top sees nothing; one that
        // reaches the top beside the tile enters through the west face.
        assert!(camera_start(Vec3::new(5.0, 5.0, 13.0), d, &prism, false).is_none());
        let w = camera_start(Vec3::new(-5.0, 5.0, 8.0), d, &prism, false).expect("enters");
        assert!(
            (w - Vec3::new(0.0, 5.0, 5.0 - 0.8 * 2.75 / 0.6)).length() < 1e-4,
            "{w}"
        );
        // Open: a ray that passes beside the tile sees nothing; an upward ray from above too.
        assert!(camera_start(Vec3::new(50.0, 5.0, 45.0), Vec3::Z * -1.0, &prism, false).is_none());
        assert!(camera_start(Vec3::new(5.0, 5.0, 45.0), Vec3::Z, &prism, true).is_none());
        // Inside: the position itself (wrapped when periodic).
        let r = camera_start(Vec3::new(12.0, 5.0, 1.0), Vec3::Z, &prism, true).expect("inside");
        assert!((r - Vec3::new(2.0, 5.0, 1.0)).length() < 1e-5);
        // Open, beside the tile at canopy height, looking into it: enters through the side.
        let s = camera_start(Vec3::new(-5.0, 5.0, 1.0), Vec3::X, &prism, false).expect("enters");
        assert!((s - Vec3::new(0.0, 5.0, 1.0)).length() < 1e-5);
    }
}
