//! Validation of one sensor: its kind, samples and `stderr_target`, and the geometry and
//! views of the orthographic kinds (`orthographic`, `principal_plane`, `zenith_sweep`); the
//! camera and `brf` kinds are in [`super::sensors`].

use crate::schema::SensorDef;
use sylva_render::{Sensor, SensorKind, Sun, View};
use sylva_scene::Tile;

use super::validate::is_simple_name;
use super::{sensors, Validator, MAX_VIEW_PIXELS};

impl Validator<'_> {
    pub(super) fn sensor(
        &mut self,
        name: &str,
        s: &SensorDef,
        tile: &Tile,
        tile_ok: bool,
        sun: &Sun,
        ground: sensors::GroundAt,
    ) -> Option<Sensor> {
        let key = format!("sensors.{name}");
        let mut ok = true;
        if !is_simple_name(name) {
            self.err(
                &key,
                format!("sensor name `{name}` may use only letters, digits, `_` and `-`"),
            );
            ok = false;
        }
        let kinds: Vec<&str> = [
            ("orthographic", s.orthographic.is_some()),
            ("principal_plane", s.principal_plane.is_some()),
            ("zenith_sweep", s.zenith_sweep.is_some()),
            ("perspective", s.perspective.is_some()),
            ("fisheye", s.fisheye.is_some()),
            ("brf", s.brf.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, given)| given.then_some(k))
        .collect();
        const ALL: &str = "`orthographic`, `principal_plane`, `zenith_sweep`, `perspective`, \
                           `fisheye` or `brf`";
        let kind_key = match kinds.as_slice() {
            [k] => *k,
            [] => {
                self.err(&key, format!("missing {ALL}"));
                return None;
            }
            [a, b, ..] => {
                self.err(
                    &key,
                    format!("give one of {ALL}, not several (`{a}` and `{b}` given)"),
                );
                return None;
            }
        };
        let brf_cells = s
            .brf
            .as_ref()
            .map(|b| b.cells.unwrap_or(sensors::DEFAULT_BRF_CELLS));
        let spp = self.sensor_spp(&key, s.spp, s.paths, brf_cells);
        ok &= spp.is_some();
        let (target, spp) = match (&s.stderr_target, spp) {
            (Some(t), Some(n)) => match self.stderr_target(&format!("{key}.stderr_target"), t, n) {
                Some((t, first)) => (Some(t), first),
                None => {
                    ok = false;
                    (None, n)
                }
            },
            (_, n) => (None, n.unwrap_or(1)),
        };
        let geometry = match kind_key {
            "perspective" | "fisheye" | "brf" => {
                for (field, given) in [
                    ("resolution", s.resolution.is_some()),
                    ("footprint", s.footprint.is_some()),
                    ("z_ref", s.z_ref.is_some()),
                ] {
                    if given {
                        self.err(
                            &format!("{key}.{field}"),
                            format!("`{field}` is for orthographic sensors, not `{kind_key}` ones"),
                        );
                        ok = false;
                    }
                }
                let k = format!("{key}.{kind_key}");
                if let Some(p) = &s.perspective {
                    self.perspective(&k, p, ground).map(|(g, v)| (g, vec![v]))
                } else if let Some(f) = &s.fisheye {
                    self.fisheye(&k, f, ground).map(|(g, v)| (g, vec![v]))
                } else {
                    let b = s.brf.as_ref().expect("one of the three");
                    self.brf(&k, b, tile, sun)
                }
            }
            _ => self.orthographic_sensor(&key, kind_key, s, tile, tile_ok, sun),
        };
        let (kind, views) = geometry?;
        ok.then(|| Sensor {
            name: name.to_string(),
            kind,
            views,
            spp,
            stderr_target: target,
        })
    }

    /// The geometry and views of an `orthographic`, `principal_plane` or `zenith_sweep` sensor
    /// at `key`.
    fn orthographic_sensor(
        &mut self,
        key: &str,
        kind_key: &str,
        s: &SensorDef,
        tile: &Tile,
        tile_ok: bool,
        sun: &Sun,
    ) -> Option<(SensorKind, Vec<View>)> {
        let mut ok = true;
        if s.paths.is_some() {
            // Reported by `sensor_spp`.
            ok = false;
        }
        // The block's own resolution, footprint and z_ref, or the sensor level's.
        let inner = match (&s.orthographic, &s.principal_plane, &s.zenith_sweep) {
            (Some(o), _, _) => (o.resolution, o.footprint, o.z_ref),
            (_, Some(p), _) => (p.resolution, p.footprint, p.z_ref),
            (_, _, Some(z)) => (z.resolution, z.footprint, z.z_ref),
            (None, None, None) => unreachable!("the caller checked the kind"),
        };
        let mut pick = |v: &mut Self, field: &str, a: bool, b: bool| -> bool {
            if a && b {
                v.err(
                    &format!("{key}.{field}"),
                    format!("`{field}` is given both here and in `{kind_key}`"),
                );
                ok = false;
            }
            a
        };
        let res = if pick(
            self,
            "resolution",
            inner.0.is_some(),
            s.resolution.is_some(),
        ) {
            (inner.0, format!("{key}.{kind_key}.resolution"))
        } else {
            (s.resolution, format!("{key}.resolution"))
        };
        let fp = if pick(self, "footprint", inner.1.is_some(), s.footprint.is_some()) {
            (inner.1, format!("{key}.{kind_key}.footprint"))
        } else {
            (s.footprint, format!("{key}.footprint"))
        };
        let zr = if pick(self, "z_ref", inner.2.is_some(), s.z_ref.is_some()) {
            (inner.2, format!("{key}.{kind_key}.z_ref"))
        } else {
            (s.z_ref, format!("{key}.z_ref"))
        };
        let resolution = match res.0 {
            Some(r) => {
                ok &= self.size(&res.1, r);
                r
            }
            None => {
                self.err(
                    key,
                    "missing field `resolution` (ground size of a pixel, m)",
                );
                ok = false;
                1.0
            }
        };
        if let Some(f) = fp.0 {
            ok &= self.range_pair(&format!("{}[0]", fp.1), f[0], "footprint x range");
            ok &= self.range_pair(&format!("{}[1]", fp.1), f[1], "footprint y range");
            for (i, r) in f.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    ok &= self.world_xy(&format!("{}[{i}][{j}]", fp.1), *v);
                }
            }
        }
        if let Some(z) = zr.0 {
            ok &= self.finite(&zr.1, z) && self.in_range(&zr.1, z, sylva_scene::range::WORLD_Z);
        }
        if ok && (tile_ok || fp.0.is_some()) {
            let f = fp.0.unwrap_or([tile.x, tile.y]);
            let path = if fp.0.is_some() {
                fp.1.clone()
            } else {
                res.1.clone()
            };
            let mut pixels = 1u64;
            // Counted in f64 too: a tiny resolution gives more pixels than a u64 holds.
            let mut pixels_f = 1.0f64;
            for (axis, (lo, hi)) in [("x", (f[0][0], f[0][1])), ("y", (f[1][0], f[1][1]))] {
                let cells = (hi - lo) / resolution;
                let r = cells.round();
                if r < 1.0 || (cells - r).abs() > 1e-6 * r.max(1.0) {
                    self.err(
                        &path,
                        format!(
                            "the footprint's {axis} range {lo}..{hi} is not a whole number of \
                             {resolution} m pixels"
                        ),
                    );
                    ok = false;
                } else {
                    pixels = pixels.saturating_mul(r as u64);
                    pixels_f *= r;
                }
            }
            if ok && pixels > MAX_VIEW_PIXELS {
                let n = if pixels_f < 1e15 {
                    format!("{pixels}")
                } else {
                    format!("{pixels_f:e}")
                };
                self.err(
                    &res.1,
                    format!("{n} pixels per image exceeds the limit of {MAX_VIEW_PIXELS}"),
                );
                ok = false;
            }
        }
        let views = if let Some(o) = &s.orthographic {
            ok &= self.within(
                &format!("{key}.orthographic.zenith"),
                o.zenith,
                0.0,
                90.0,
                true,
            );
            let akey = format!("{key}.orthographic.azimuth");
            ok &= self.finite(&akey, o.azimuth)
                && self.in_range(&akey, o.azimuth, sylva_scene::range::ANGLE_DEG);
            vec![View {
                label: String::new(),
                zenith_deg: o.zenith,
                azimuth_deg: o.azimuth.rem_euclid(360.0),
                signed_zenith_deg: None,
            }]
        } else if let Some(z) = &s.zenith_sweep {
            let (views, zok) = self.zenith_sweep(key, z);
            ok &= zok;
            views
        } else {
            let p = s.principal_plane.as_ref().expect("one of the three");
            let zkey = format!("{key}.principal_plane.zeniths");
            match self.principal_plane_views(&zkey, p.zeniths, sun) {
                Some(v) => v,
                None => {
                    ok = false;
                    Vec::new()
                }
            }
        };
        ok.then_some((
            SensorKind::Orthographic {
                resolution_m: resolution,
                footprint: fp.0,
                z_ref: zr.0,
            },
            views,
        ))
    }
}
