//! Validation of the camera and directional-BRF sensors (`perspective`, `fisheye`, `brf`) and of
//! `stderr_target` (issue 9): YAML definitions → [`SensorKind`], views and [`StderrTarget`].

use super::{sweep_labels, Validator, MAX_SWEEP_VIEWS, MAX_VIEW_PIXELS};
use crate::schema::{
    BrfDef, FisheyeDef, HemisphereDef, LookDirection, PerspectiveDef, StderrTargetDef,
};
use glam::DVec3;
use sylva_render::{SensorKind, StderrTarget, Sun, View};
use sylva_scene::{Boundary, Tile};

/// Default `brf.cells`.
pub const DEFAULT_BRF_CELLS: u32 = 128;
/// Largest `brf.cells`.
pub const MAX_BRF_CELLS: u32 = 10_000;
/// Most fisheye rings.
pub const MAX_FISHEYE_RINGS: u32 = 1000;
/// Largest `stderr_target.max_spp`, and the cap of its default 64 × spp.
pub const MAX_TARGET_SPP: u32 = 65_536;
/// First round of the scalar `stderr_target: X` form, whose `spp` is the cap.
pub const SCALAR_TARGET_FIRST_SPP: u32 = 16;

/// What the validator knows about the ground when it checks a camera's height: flat at this
/// height, or unknown until the scene is built (a DEM), or absent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum GroundAt {
    /// No ground.
    None,
    /// A flat ground at this height.
    Flat(f64),
    /// A DEM: checked when the scene is built (`Pass::new`, mapped by
    /// [`crate::Experiment::check_render`]).
    Dem,
}

/// The unit direction of (zenith, azimuth) in degrees, in f64.
fn dir(zenith_deg: f64, azimuth_deg: f64) -> DVec3 {
    let (st, ct) = zenith_deg.to_radians().sin_cos();
    let (sa, ca) = azimuth_deg.to_radians().sin_cos();
    DVec3::new(st * sa, st * ca, ct)
}

/// Zenith and azimuth (degrees, azimuth in [0, 360)) of unit `d`.
fn angles(d: DVec3) -> (f64, f64) {
    let z = d.z.clamp(-1.0, 1.0).acos().to_degrees();
    let a = if d.x == 0.0 && d.y == 0.0 {
        0.0
    } else {
        d.x.atan2(d.y).to_degrees().rem_euclid(360.0)
    };
    (z, a)
}

/// A label for a direction: `vz30_va120` (decimals only where needed).
fn direction_label(zenith: f64, azimuth: f64) -> String {
    let n = |x: f64| crate::summary::csv_number((x * 1e4).round() / 1e4);
    format!("vz{}_va{}", n(zenith), n(azimuth))
}

impl Validator<'_> {
    /// A direction (`look`, `up`): finite components, scaled so that the largest is ±1 (a
    /// direction of any size, 1e300 included, keeps its digits through normalising and f32);
    /// `None` after reporting, and the zero vector as it is (the caller refuses it).
    fn direction(&mut self, path: &str, v: &[f64; 3]) -> Option<DVec3> {
        let mut ok = true;
        for (i, x) in v.iter().enumerate() {
            ok &= self.finite(&format!("{path}[{i}]"), *x);
        }
        let d = DVec3::from_array(*v);
        let m = d.abs().max_element();
        ok.then(|| if m > 0.0 { d / m } else { d })
    }

    /// A point in world coordinates (a camera's `target` or `look_at`), under the world range
    /// rules ([`Validator::world_point`]).
    fn point(&mut self, path: &str, v: &[f64; 3]) -> Option<DVec3> {
        self.world_point(path, v).then(|| DVec3::from_array(*v))
    }

    /// A camera's `position`: x and y under [`sylva_scene::range::WORLD_XY`], z finite. A
    /// camera may be higher than any ground; how far from the tile it may be is the local
    /// rule's, checked with the pass (`sylva_scene::local`: within 16384 m of the origin).
    fn camera_position(&mut self, path: &str, v: &[f64; 3]) -> Option<DVec3> {
        let ok = self.world_xy(&format!("{path}[0]"), v[0])
            & self.world_xy(&format!("{path}[1]"), v[1])
            & self.finite(&format!("{path}[2]"), v[2]);
        ok.then(|| DVec3::from_array(*v))
    }

    /// A camera position above the ground where the ground's height is known now.
    fn camera_height(&mut self, path: &str, p: DVec3, ground: GroundAt) -> bool {
        if let GroundAt::Flat(h) = ground {
            if p.z <= h {
                self.err(
                    path,
                    format!(
                        "the camera at [{}, {}, {}] is below the ground (flat at z = {h}); it \
                         must be above it",
                        p.x, p.y, p.z
                    ),
                );
                return false;
            }
        }
        true
    }

    /// Refuses `key.field` when present: it belongs to another form of the block.
    fn not_here(&mut self, key: &str, field: &str, given: bool, why: &str) -> bool {
        if given {
            self.err(&format!("{key}.{field}"), format!("`{field}` {why}"));
        }
        !given
    }

    /// `perspective` at `key` (`sensors.NAME.perspective`).
    pub(crate) fn perspective(
        &mut self,
        key: &str,
        p: &PerspectiveDef,
        ground: GroundAt,
    ) -> Option<(SensorKind, View)> {
        let mut ok = true;
        let fkey = format!("{key}.fov");
        if self.finite(&fkey, p.fov) && !(p.fov > 0.0 && p.fov < 180.0) {
            self.err(
                &fkey,
                format!(
                    "a perspective camera's field of view must be in (0, 180) degrees, not {} \
                     (use a `fisheye` for a hemisphere)",
                    p.fov
                ),
            );
            ok = false;
        }
        ok &= p.fov.is_finite();
        let [w, h] = p.pixels;
        if w == 0 || h == 0 {
            self.err(
                &format!("{key}.pixels"),
                format!("the image needs at least 1 × 1 pixels, not {w} × {h}"),
            );
            ok = false;
        } else if u64::from(w) * u64::from(h) > MAX_VIEW_PIXELS {
            self.err(
                &format!("{key}.pixels"),
                format!("{w} × {h} pixels per image exceeds the limit of {MAX_VIEW_PIXELS}"),
            );
            ok = false;
        }
        // The camera: `position` + `look`/`look_at`, or `target` + distance and angles.
        let (position, look, look_path) = match (p.position, p.target) {
            (Some(_), Some(_)) => {
                self.err(
                    key,
                    "give `position` (with `look` or `look_at`) or `target` (with `distance` \
                     and `zenith`), not both",
                );
                return None;
            }
            (None, None) => {
                self.err(
                    key,
                    "missing `position` (with `look` or `look_at`) or `target` (with \
                     `distance` and `zenith`)",
                );
                return None;
            }
            (Some(pos), None) => {
                let why = "belongs to the `target` form; with `position` give `look` or `look_at`";
                ok &= self.not_here(key, "distance", p.distance.is_some(), why);
                ok &= self.not_here(key, "zenith", p.zenith.is_some(), why);
                ok &= self.not_here(key, "azimuth", p.azimuth.is_some(), why);
                let pos_v = self.camera_position(&format!("{key}.position"), &pos);
                let look = match (p.look, p.look_at) {
                    (Some(_), Some(_)) => {
                        self.err(key, "give `look` or `look_at`, not both");
                        None
                    }
                    (None, None) => {
                        self.err(key, "missing `look` (a direction) or `look_at` (a point)");
                        None
                    }
                    (Some(l), None) => {
                        let lkey = format!("{key}.look");
                        self.direction(&lkey, &l).and_then(|d| {
                            if d.length() > 0.0 {
                                Some((d, lkey))
                            } else {
                                self.err(&lkey, "the look direction must not be zero");
                                None
                            }
                        })
                    }
                    (None, Some(t)) => {
                        let lkey = format!("{key}.look_at");
                        let t = self.point(&lkey, &t);
                        match (t, pos_v) {
                            (Some(t), Some(pv)) if t == pv => {
                                self.err(&lkey, "the point looked at is the camera's position");
                                None
                            }
                            (Some(t), Some(pv)) => Some((t - pv, lkey)),
                            _ => None,
                        }
                    }
                };
                let pos_v =
                    pos_v.filter(|&pv| self.camera_height(&format!("{key}.position"), pv, ground));
                match (pos_v, look) {
                    (Some(pv), Some((l, lk))) => (pv, l, lk),
                    _ => return None,
                }
            }
            (None, Some(t)) => {
                let why = "belongs to the `position` form; with `target` the camera looks at it";
                ok &= self.not_here(key, "look", p.look.is_some(), why);
                ok &= self.not_here(key, "look_at", p.look_at.is_some(), why);
                let t = self.point(&format!("{key}.target"), &t);
                let distance = match p.distance {
                    Some(d) => self.size(&format!("{key}.distance"), d).then_some(d),
                    None => {
                        self.err(key, "missing `distance` (m, from the target to the camera)");
                        None
                    }
                };
                let zenith = match p.zenith {
                    Some(z) => self
                        .within(&format!("{key}.zenith"), z, 0.0, 180.0, true)
                        .then_some(z),
                    None => {
                        self.err(
                            key,
                            "missing `zenith` (of the direction from the target to the camera)",
                        );
                        None
                    }
                };
                let azimuth = p.azimuth.unwrap_or(0.0);
                let az_ok = self.finite(&format!("{key}.azimuth"), azimuth);
                let (Some(t), Some(d), Some(z), true) = (t, distance, zenith, az_ok) else {
                    return None;
                };
                let to_camera = dir(z, azimuth);
                let pos = t + d * to_camera;
                if !self.camera_height(key, pos, ground) {
                    return None;
                }
                (pos, -to_camera, format!("{key}.zenith"))
            }
        };
        let (up, up_path) = match p.up {
            Some(u) => {
                let upath = format!("{key}.up");
                let v = self.direction(&upath, &u)?;
                if v.length() == 0.0 {
                    self.err(&upath, "the up direction must not be zero");
                    return None;
                }
                (v, upath)
            }
            None => (DVec3::Y, key.to_string()),
        };
        let f = look.normalize();
        if f.cross(up.normalize()).length() < 1e-4 {
            let what = if let Some(u) = p.up {
                format!("the up direction {u:?}")
            } else {
                "the default up direction (north, [0, 1, 0])".into()
            };
            self.err(
                &up_path,
                format!(
                    "{what} is parallel to the look direction (from `{}`): give an `up` that is \
                     not, e.g. [0, 0, 1] for an oblique camera",
                    look_path.rsplit('.').next().unwrap_or("look")
                ),
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        let (zenith_deg, azimuth_deg) = angles(-f);
        Some((
            SensorKind::Perspective {
                position: position.to_array(),
                look: look.to_array(),
                up: up.to_array(),
                fov_deg: p.fov,
                width: w,
                height: h,
            },
            View {
                label: String::new(),
                zenith_deg,
                azimuth_deg,
                signed_zenith_deg: None,
            },
        ))
    }

    /// `fisheye` at `key`.
    pub(crate) fn fisheye(
        &mut self,
        key: &str,
        f: &FisheyeDef,
        ground: GroundAt,
    ) -> Option<(SensorKind, View)> {
        let mut ok = true;
        let fkey = format!("{key}.fov");
        if self.finite(&fkey, f.fov) && !(f.fov > 0.0 && f.fov <= 180.0) {
            self.err(
                &fkey,
                format!(
                    "a fisheye's field of view must be in (0, 180] degrees, not {} (180 is the \
                     hemisphere)",
                    f.fov
                ),
            );
            ok = false;
        }
        ok &= f.fov.is_finite();
        if f.pixels == 0 {
            self.err(
                &format!("{key}.pixels"),
                "the image needs at least 1 × 1 pixels, not 0",
            );
            ok = false;
        } else if u64::from(f.pixels) * u64::from(f.pixels) > MAX_VIEW_PIXELS {
            self.err(
                &format!("{key}.pixels"),
                format!(
                    "{0} × {0} pixels per image exceeds the limit of {MAX_VIEW_PIXELS}",
                    f.pixels
                ),
            );
            ok = false;
        }
        let rings = match f.rings {
            Some(r) if r == 0 || r > MAX_FISHEYE_RINGS => {
                self.err(
                    &format!("{key}.rings"),
                    format!("must be from 1 to {MAX_FISHEYE_RINGS}, not {r}"),
                );
                ok = false;
                1
            }
            Some(r) => r,
            None => ((f.fov / 20.0).ceil() as u32).clamp(1, MAX_FISHEYE_RINGS),
        };
        let pkey = format!("{key}.position");
        let pos = self.camera_position(&pkey, &f.position);
        ok &= pos.is_some_and(|p| self.camera_height(&pkey, p, ground));
        if !ok {
            return None;
        }
        let looking_up = f.direction == LookDirection::Up;
        Some((
            SensorKind::Fisheye {
                position: f.position,
                looking_up,
                fov_deg: f.fov,
                size: f.pixels,
                rings,
            },
            View {
                label: String::new(),
                // The direction toward the sensor: the optical axis reversed.
                zenith_deg: if looking_up { 180.0 } else { 0.0 },
                azimuth_deg: 0.0,
                signed_zenith_deg: None,
            },
        ))
    }

    /// Views of a signed-zenith principal-plane sweep at `zkey` (`...principal_plane.zeniths`).
    pub(crate) fn principal_plane_views(
        &mut self,
        zkey: &str,
        zeniths: [f64; 3],
        sun: &Sun,
    ) -> Option<Vec<View>> {
        let [start, stop, step] = zeniths;
        let mut zok = true;
        for (i, v) in zeniths.iter().enumerate() {
            zok &= self.finite(&format!("{zkey}[{i}]"), *v);
        }
        if zok {
            if !(start > -90.0 && stop < 90.0) {
                self.err(zkey, "every view zenith must lie in (−90, 90)");
                zok = false;
            }
            if start > stop {
                self.err(zkey, format!("start {start} is greater than stop {stop}"));
                zok = false;
            }
            if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                self.err(
                    &format!("{zkey}[2]"),
                    format!("step must be positive, not {step}"),
                );
                zok = false;
            }
        }
        if !zok {
            return None;
        }
        let n = match sweep_count(start, stop, step) {
            Ok(n) => n,
            Err(m) => {
                self.err(zkey, m);
                return None;
            }
        };
        let zs: Vec<f64> = (0..n).map(|k| start + k as f64 * step).collect();
        let labels = sweep_labels(&zs);
        Some(
            zs.iter()
                .zip(labels)
                .map(|(z, label)| {
                    let (vz, va) =
                        sylva_optics::frame::principal_plane_view_deg(*z, sun.azimuth_deg);
                    View {
                        label,
                        zenith_deg: vz,
                        azimuth_deg: va,
                        signed_zenith_deg: Some(*z),
                    }
                })
                .collect(),
        )
    }

    fn hemisphere_views(&mut self, hkey: &str, h: &HemisphereDef) -> Option<Vec<View>> {
        let mut ok = true;
        let (zs, az) = match (h.step, h.zenith_step, h.azimuth_step) {
            (Some(s), None, None) => (s, s),
            (None, Some(z), Some(a)) => (z, a),
            (Some(_), _, _) => {
                self.err(
                    hkey,
                    "give `step` or `zenith_step` and `azimuth_step`, not both",
                );
                return None;
            }
            _ => {
                self.err(
                    hkey,
                    "missing `step` (or both `zenith_step` and `azimuth_step`)",
                );
                return None;
            }
        };
        let zp = if h.step.is_some() {
            "step"
        } else {
            "zenith_step"
        };
        let ap = if h.step.is_some() {
            "step"
        } else {
            "azimuth_step"
        };
        ok &= self.positive(&format!("{hkey}.{zp}"), zs);
        ok &= self.positive(&format!("{hkey}.{ap}"), az);
        if !ok {
            return None;
        }
        let max_z = match h.max_zenith {
            Some(m) => {
                if !self.within(&format!("{hkey}.max_zenith"), m, 0.0, 90.0, true) {
                    return None;
                }
                m
            }
            None => {
                let k = (90.0 / zs - 1e-9).ceil() - 1.0;
                k.max(0.0) * zs
            }
        };
        // Counted in f64 before any view is made: a tiny step gives a count beyond u64.
        let nz = (max_z / zs + 1e-9).floor() + 1.0;
        let na = (360.0 / az - 1e-9).ceil().max(1.0);
        let total = 1.0 + (nz - 1.0) * na;
        if total.is_nan() || total > MAX_SWEEP_VIEWS as f64 {
            self.err(
                hkey,
                format!(
                    "{} directions exceed the limit of {MAX_SWEEP_VIEWS}",
                    count_text(total)
                ),
            );
            return None;
        }
        let (nz, na) = (nz as u64, na as u64);
        let mut views = Vec::new();
        for iz in 0..nz {
            let z = iz as f64 * zs;
            let n_az = if iz == 0 { 1 } else { na };
            for ia in 0..n_az {
                let a = ia as f64 * az;
                views.push(View {
                    label: direction_label(z, a),
                    zenith_deg: z,
                    azimuth_deg: a,
                    signed_zenith_deg: None,
                });
            }
        }
        Some(views)
    }

    /// `brf` at `key`: its kind and directions.
    pub(crate) fn brf(
        &mut self,
        key: &str,
        b: &BrfDef,
        tile: &Tile,
        sun: &Sun,
    ) -> Option<(SensorKind, Vec<View>)> {
        let mut ok = true;
        if tile.boundary != Boundary::Periodic {
            self.err(
                key,
                "a `brf` sensor needs `scene.boundary: periodic` (the BRF of an open plot \
                 depends on its edges); use orthographic views of a footprint instead",
            );
            ok = false;
        }
        let cells = b.cells.unwrap_or(DEFAULT_BRF_CELLS);
        if cells == 0 || cells > MAX_BRF_CELLS {
            self.err(
                &format!("{key}.cells"),
                format!("must be from 1 to {MAX_BRF_CELLS}, not {cells}"),
            );
            ok = false;
        }
        let given = [
            b.directions.is_some(),
            b.principal_plane.is_some(),
            b.hemisphere.is_some(),
        ]
        .iter()
        .filter(|&&g| g)
        .count();
        if given != 1 {
            self.err(
                key,
                format!(
                    "give exactly one of `directions`, `principal_plane` or `hemisphere` ({given} \
                     given)"
                ),
            );
            return None;
        }
        let views = if let Some(dirs) = &b.directions {
            let dkey = format!("{key}.directions");
            if dirs.is_empty() {
                self.err(&dkey, "at least one direction is needed");
                return None;
            }
            if dirs.len() > MAX_SWEEP_VIEWS {
                self.err(
                    &dkey,
                    format!(
                        "{} directions exceed the limit of {MAX_SWEEP_VIEWS}",
                        dirs.len()
                    ),
                );
                return None;
            }
            let mut views: Vec<View> = Vec::new();
            for (i, [z, a]) in dirs.iter().enumerate() {
                let ikey = format!("{dkey}[{i}]");
                let zok = self.within(&format!("{ikey}[0]"), *z, 0.0, 90.0, true);
                let aok = self.finite(&format!("{ikey}[1]"), *a);
                if !(zok && aok) {
                    ok = false;
                    continue;
                }
                let a = if *z == 0.0 { 0.0 } else { a.rem_euclid(360.0) };
                let label = direction_label(*z, a);
                if let Some(j) = views.iter().position(|v| v.label == label) {
                    self.err(
                        &ikey,
                        format!("direction [{z}, {a}] is given twice (also at [{j}])"),
                    );
                    ok = false;
                    continue;
                }
                views.push(View {
                    label,
                    zenith_deg: *z,
                    azimuth_deg: a,
                    signed_zenith_deg: None,
                });
            }
            views
        } else if let Some(p) = &b.principal_plane {
            self.principal_plane_views(&format!("{key}.principal_plane.zeniths"), p.zeniths, sun)?
        } else {
            let h = b.hemisphere.as_ref().expect("one of three");
            self.hemisphere_views(&format!("{key}.hemisphere"), h)?
        };
        ok.then_some((SensorKind::Brf { cells }, views))
    }

    /// The sensor's spp: `spp`, or for a `brf` sensor `paths` / cells². `key` is the sensor's.
    pub(crate) fn sensor_spp(
        &mut self,
        key: &str,
        spp: Option<u32>,
        paths: Option<u64>,
        brf_cells: Option<u32>,
    ) -> Option<u32> {
        match (spp, paths, brf_cells) {
            (Some(_), Some(_), _) => {
                self.err(&format!("{key}.paths"), "give `spp` or `paths`, not both");
                None
            }
            (None, Some(_), None) => {
                self.err(
                    &format!("{key}.paths"),
                    "`paths` is for `brf` sensors; give `spp` (samples per pixel)",
                );
                None
            }
            (None, Some(p), Some(cells)) => {
                let c2 = u64::from(cells.max(1)).pow(2);
                let spp = p.div_ceil(c2);
                if p == 0 {
                    self.err(&format!("{key}.paths"), "must be at least 1");
                    None
                } else if spp > u64::from(u32::MAX) {
                    self.err(
                        &format!("{key}.paths"),
                        format!("{p} paths over {cells}² cells is more than 2³² per cell"),
                    );
                    None
                } else {
                    Some(spp as u32)
                }
            }
            (Some(0), None, _) => {
                self.err(&format!("{key}.spp"), "must be at least 1");
                None
            }
            (Some(s), None, _) => Some(s),
            (None, None, Some(_)) => {
                self.err(
                    key,
                    "missing field `spp` (samples per start cell) or `paths` (in all)",
                );
                None
            }
            (None, None, None) => {
                self.err(key, "missing field `spp` (samples per pixel)");
                None
            }
        }
    }

    /// `stderr_target` at `key` (`sensors.NAME.stderr_target`) for a sensor of `spp`: the
    /// target and the spp of the first round.
    pub(crate) fn stderr_target(
        &mut self,
        key: &str,
        t: &StderrTargetDef,
        spp: u32,
    ) -> Option<(StderrTarget, u32)> {
        match t {
            StderrTargetDef::Brf(v) => {
                if !self.positive(key, *v) {
                    return None;
                }
                if spp > MAX_TARGET_SPP {
                    self.err(
                        key,
                        format!(
                            "with `stderr_target: X` spp is the cap, at most {MAX_TARGET_SPP}, \
                             not {spp}"
                        ),
                    );
                    return None;
                }
                Some((
                    StderrTarget {
                        brf: Some(*v),
                        bt_k: None,
                        per_pixel: false,
                        max_spp: spp,
                    },
                    spp.min(SCALAR_TARGET_FIRST_SPP),
                ))
            }
            StderrTargetDef::Full(f) => {
                let mut ok = true;
                if f.brf.is_none() && f.bt.is_none() {
                    self.err(
                        key,
                        "give a target: `brf` (BRF standard error) or `bt` (K), or both",
                    );
                    ok = false;
                }
                if let Some(b) = f.brf {
                    ok &= self.positive(&format!("{key}.brf"), b);
                }
                if let Some(b) = f.bt {
                    ok &= self.positive(&format!("{key}.bt"), b);
                }
                let max_spp = match f.max_spp {
                    Some(m) if m < spp || m > MAX_TARGET_SPP => {
                        self.err(
                            &format!("{key}.max_spp"),
                            format!(
                                "must be from the first round's spp ({spp}) to \
                                 {MAX_TARGET_SPP}, not {m}"
                            ),
                        );
                        ok = false;
                        m
                    }
                    Some(m) => m,
                    None => spp.saturating_mul(64).min(MAX_TARGET_SPP).max(spp),
                };
                if f.max_spp.is_none() && spp > MAX_TARGET_SPP {
                    self.err(
                        key,
                        format!("a first round of {spp} spp exceeds the cap of {MAX_TARGET_SPP}"),
                    );
                    ok = false;
                }
                ok.then_some((
                    StderrTarget {
                        brf: f.brf,
                        bt_k: f.bt,
                        per_pixel: f.per_pixel,
                        max_spp,
                    },
                    spp,
                ))
            }
        }
    }
}

/// Views of a zenith sweep from `start` to `stop` by `step` (degrees; the caller has checked
/// that they are finite, `start ≤ stop` and `step > 0`), counted in f64 before any view is
/// made, so that a tiny step is refused instead of overflowing the count.
///
/// # Errors
/// A message when the count exceeds [`MAX_SWEEP_VIEWS`].
pub(crate) fn sweep_count(start: f64, stop: f64, step: f64) -> Result<usize, String> {
    let n = ((stop - start) / step + 1e-9).floor() + 1.0;
    if n <= MAX_SWEEP_VIEWS as f64 {
        Ok(n as usize)
    } else {
        Err(format!(
            "{} views exceed the limit of {MAX_SWEEP_VIEWS} per sweep (step {step})",
            count_text(n)
        ))
    }
}

/// A count in f64 as text: whole up to 10¹⁵, else in exponent form.
fn count_text(n: f64) -> String {
    if n < 1e15 {
        format!("{n}")
    } else {
        format!("{n:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_and_angles() {
        assert_eq!(direction_label(30.0, 120.0), "vz30_va120");
        assert_eq!(direction_label(12.5, 302.8), "vz12.5_va302.8");
        let (z, a) = angles(dir(30.0, 120.0));
        assert!((z - 30.0).abs() < 1e-9 && (a - 120.0).abs() < 1e-9);
        assert_eq!(angles(DVec3::Z), (0.0, 0.0));
    }
}
