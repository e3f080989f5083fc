//! Resource budgets of an experiment and the optional top-level `limits:` block that raises
//! them (docs/EXPERIMENTS.md, "limits"; docs/ROBUSTNESS.md, "Resource budgets").
//!
//! Every budget is checked before the memory or time it guards is taken: samples and pixels
//! when the experiment is validated, random and explicit instances and predicted leaf
//! triangles at validation too, and at `generate` the instances and triangles actually built,
//! the L-system word as it grows and the DEM's cells before a reader allocates them. Each error
//! gives the value, the limit and the `limits:` key that raises it.

use crate::experiment::{Experiment, Geometry, Object, Placement, Validator};
use schemars::JsonSchema;
use serde::Deserialize;
use sylva_render::{Sensor, SensorKind};
use sylva_scene::Tile;

/// Default of `limits.max_samples`: pixels × spp over every view of every sensor of a run
/// (10¹², a day or so of CPU time).
pub const DEFAULT_MAX_SAMPLES: u64 = 1_000_000_000_000;
/// Default of `limits.max_work`: samples × the path vertices each costs at least
/// ([`path_vertices`]) × the band passes ([`band_passes`]) over every sensor of a run, 10¹¹ (a
/// quarter of an hour on a GPU tracing 10⁸ vertices a second, days on a CPU core).
pub const DEFAULT_MAX_WORK: u64 = 100_000_000_000;
/// Default of `limits.max_pixels`: pixels of all views of a run together, which the renderer
/// holds at once, counted by [`pixel_units`] for more than 2 bands: 2.5·10⁷, about 5 GB (a CPU
/// run of 2 bands peaks at about 200 B a pixel, measured at 4·10⁶ pixels), so that the default
/// budgets together fit a 16 GiB machine.
pub const DEFAULT_MAX_PIXELS: u64 = 25_000_000;
/// The pixels `max_pixels` counts for `pixels` pixels of a run of `bands` bands: pixels ×
/// (bands + 4) / 6, bands at least 2, so a 2-band run counts its pixels and every further band
/// a sixth of a pixel (33 B of the 200: a CPU run's images, output channels and pass
/// accumulators grow by about 27 B a pixel per band, tests/budgets.rs).
pub fn pixel_units(pixels: u64, bands: u64) -> u64 {
    let per = u128::from(bands.max(2)) + 4;
    u64::try_from(u128::from(pixels) * per / 6).unwrap_or(u64::MAX)
}

/// The passes a run of `bands` bands makes over the scene: ⌈bands / MAX_BANDS⌉, at least 1
/// (sylva_render::render_bands); each traces every sample again, so `max_work` counts them.
pub fn band_passes(bands: u64) -> u64 {
    bands.div_ceil(sylva_optics::MAX_BANDS as u64).max(1)
}

/// The factor `× N passes (B bands)` of a work message, empty for one pass.
fn passes_text(bands: u64) -> String {
    match band_passes(bands) {
        1 => String::new(),
        p => format!(" × {p} passes ({bands} bands)"),
    }
}

/// The factor of a pixel message, empty for up to 2 bands.
fn units_text(bands: u64) -> String {
    if bands <= 2 {
        String::new()
    } else {
        format!(" × ({bands} + 4)/6 for {bands} bands")
    }
}

/// Default of `limits.max_triangles`: triangles of the scene's unique meshes (every variant
/// and the ground; instancing does not multiply them): 3·10⁷, about 4 GB at `generate` and
/// 7.5 GB in a CPU run (135 and 250 B a triangle, measured at 10⁶ leaf triangles).
pub const DEFAULT_MAX_TRIANGLES: u64 = 30_000_000;
/// Default of `limits.max_instances`: placed objects of the scene, 10⁷.
pub const DEFAULT_MAX_INSTANCES: u64 = 10_000_000;
/// Default of `limits.max_lsystem_modules`: modules of one derived L-system word, 10⁶ (the
/// `sylva_gen::lsystem::Limits` default).
pub const DEFAULT_MAX_LSYSTEM_MODULES: u64 = 1_000_000;
/// Default of `limits.max_dem_cells`: grid cells or points of the DEM
/// ([`sylva_gen::terrain::MAX_DEM_CELLS`], 2.5·10⁷).
pub const DEFAULT_MAX_DEM_CELLS: u64 = sylva_gen::terrain::MAX_DEM_CELLS;

/// The largest value any limit may be raised to (2⁶²): beyond it the budget means nothing.
const LIMIT_CEILING: f64 = 4.611_686_018_427_388e18;

/// `limits:` as written: each key optional, a whole number ≥ 1 (`1e12` is fine).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsDef {
    /// Pixels × spp over every view of every sensor. Default [`DEFAULT_MAX_SAMPLES`].
    pub max_samples: Option<f64>,
    /// Samples × path vertices over every sensor. Default [`DEFAULT_MAX_WORK`].
    pub max_work: Option<f64>,
    /// Pixels of all views together. Default [`DEFAULT_MAX_PIXELS`]. One view is also capped at
    /// [`crate::experiment::MAX_VIEW_PIXELS`], which this does not raise.
    pub max_pixels: Option<f64>,
    /// Triangles of the scene's unique meshes. Default [`DEFAULT_MAX_TRIANGLES`].
    pub max_triangles: Option<f64>,
    /// Placed objects. Default [`DEFAULT_MAX_INSTANCES`].
    pub max_instances: Option<f64>,
    /// Modules of one derived L-system word. Default [`DEFAULT_MAX_LSYSTEM_MODULES`].
    pub max_lsystem_modules: Option<f64>,
    /// DEM grid cells or points. Default [`DEFAULT_MAX_DEM_CELLS`].
    pub max_dem_cells: Option<f64>,
}

/// The budgets in force: the defaults, raised (or lowered) by `limits:`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Pixels × spp over every view of every sensor.
    pub max_samples: u64,
    /// Samples × path vertices over every sensor.
    pub max_work: u64,
    /// Pixels of all views together.
    pub max_pixels: u64,
    /// Triangles of the scene's unique meshes.
    pub max_triangles: u64,
    /// Placed objects.
    pub max_instances: u64,
    /// Modules of one derived L-system word.
    pub max_lsystem_modules: u64,
    /// DEM grid cells or points.
    pub max_dem_cells: u64,
}

impl Default for Limits {
    /// The `DEFAULT_*` constants of this module.
    fn default() -> Self {
        Limits {
            max_samples: DEFAULT_MAX_SAMPLES,
            max_work: DEFAULT_MAX_WORK,
            max_pixels: DEFAULT_MAX_PIXELS,
            max_triangles: DEFAULT_MAX_TRIANGLES,
            max_instances: DEFAULT_MAX_INSTANCES,
            max_lsystem_modules: DEFAULT_MAX_LSYSTEM_MODULES,
            max_dem_cells: DEFAULT_MAX_DEM_CELLS,
        }
    }
}

/// "how to raise it" for the key `key`.
pub(crate) fn raise(key: &str) -> String {
    format!("raise it with `limits: {{{key}: N}}` at the top of the experiment")
}

impl Limits {
    /// The limits of `def` over the defaults, without reporting bad values (they fall back to
    /// the default; [`check`] reports them when the experiment is validated).
    pub fn from_def(def: Option<&LimitsDef>) -> Limits {
        let mut l = Limits::default();
        if let Some(d) = def {
            for (slot, v) in l.slots(d) {
                if let Some(v) = v.filter(|v| valid(*v)) {
                    *slot = v as u64;
                }
            }
        }
        l
    }

    fn slots<'a>(&'a mut self, d: &LimitsDef) -> [(&'a mut u64, Option<f64>); 7] {
        [
            (&mut self.max_samples, d.max_samples),
            (&mut self.max_work, d.max_work),
            (&mut self.max_pixels, d.max_pixels),
            (&mut self.max_triangles, d.max_triangles),
            (&mut self.max_instances, d.max_instances),
            (&mut self.max_lsystem_modules, d.max_lsystem_modules),
            (&mut self.max_dem_cells, d.max_dem_cells),
        ]
    }

    /// The L-system expansion limits: [`Limits::max_lsystem_modules`] and the default
    /// iteration limit.
    pub fn lsystem(&self) -> sylva_gen::lsystem::Limits {
        sylva_gen::lsystem::Limits {
            max_symbols: usize::try_from(self.max_lsystem_modules).unwrap_or(usize::MAX),
            ..sylva_gen::lsystem::Limits::default()
        }
    }

    /// An error message when `value` (what `what` counts) exceeds the limit `key`, else `None`.
    pub fn exceeded(&self, key: &str, what: &str, value: u64) -> Option<String> {
        let limit = match key {
            "max_samples" => self.max_samples,
            "max_work" => self.max_work,
            "max_pixels" => self.max_pixels,
            "max_triangles" => self.max_triangles,
            "max_instances" => self.max_instances,
            "max_lsystem_modules" => self.max_lsystem_modules,
            "max_dem_cells" => self.max_dem_cells,
            _ => return None,
        };
        (value > limit).then(|| {
            format!(
                "{what} = {value} exceeds the limit {key} = {limit} ({})",
                raise(key)
            )
        })
    }
}

/// The path vertices a sample costs at least: every path runs to `min_depth` vertices before
/// Russian roulette may end it, plus the vertex where roulette is first drawn, at most
/// `max_depth` (each vertex is a traced ray and a shadow ray).
pub fn path_vertices(min_depth: u32, max_depth: u32) -> u64 {
    u64::from(min_depth.saturating_add(1).min(max_depth).max(1))
}

fn valid(v: f64) -> bool {
    v.is_finite() && v >= 1.0 && v.fract() == 0.0 && v <= LIMIT_CEILING
}

impl Experiment {
    /// The budgets of this experiment: the defaults raised by its `limits:` block.
    pub fn limits(&self) -> Limits {
        Limits::from_def(self.source.limits.as_ref())
    }

    /// Checks a command-line spp override (`--spp N`, which replaces every sensor's `spp`
    /// after validation) against the samples budget.
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] naming `--spp`, the samples and the limit.
    pub fn check_spp_override(&self, spp: Option<u32>) -> crate::Result<()> {
        let Some(spp) = spp else { return Ok(()) };
        let limits = self.limits();
        let mut total = 0u64;
        for s in &self.sensors {
            let per_view = view_pixels(&s.kind, &self.tile).unwrap_or(0);
            let spp = s.stderr_target.map_or(spp, |t| t.max_spp.max(spp));
            total = total.saturating_add(
                per_view
                    .saturating_mul(s.views.len() as u64)
                    .saturating_mul(u64::from(spp)),
            );
        }
        let what = format!("samples of all sensors at --spp {spp}");
        let pv = path_vertices(self.min_depth, self.max_depth);
        let bands = self.bands.len() as u64;
        let work = format!(
            "work (samples of all sensors at --spp {spp} × {pv} path vertices{})",
            passes_text(bands)
        );
        let cost = total.saturating_mul(pv).saturating_mul(band_passes(bands));
        match limits
            .exceeded("max_samples", &what, total)
            .or_else(|| limits.exceeded("max_work", &work, cost))
        {
            None => Ok(()),
            Some(m) => Err(crate::Error::Invalid(crate::Diagnostics(vec![
                crate::Diagnostic {
                    file: self.file.clone(),
                    line: 0,
                    column: 0,
                    path: "--spp".into(),
                    message: m,
                },
            ]))),
        }
    }
}

/// Pixels of one view of sensor kind `kind` over `tile`, when it can be told.
fn view_pixels(kind: &SensorKind, tile: &Tile) -> Option<u64> {
    #[allow(unreachable_patterns)]
    match kind {
        SensorKind::Orthographic {
            resolution_m,
            footprint,
            ..
        } => {
            let f = footprint.unwrap_or([tile.x, tile.y]);
            let n = |r: [f64; 2]| ((r[1] - r[0]) / resolution_m).round();
            let (w, h) = (n(f[0]), n(f[1]));
            (w.is_finite() && h.is_finite() && w >= 0.0 && h >= 0.0)
                .then(|| (w as u64).saturating_mul(h as u64))
        }
        SensorKind::Perspective { width, height, .. } => {
            Some(u64::from(*width) * u64::from(*height))
        }
        SensorKind::Fisheye { size, .. } => Some(u64::from(*size) * u64::from(*size)),
        // A directional-BRF sensor holds no image; its samples are start cells, not pixels.
        _ => None,
    }
}

/// Checks the `limits:` block itself and every budget that validation can see: samples, work
/// and pixels of the sensors (work counting the band passes, pixels the bands' images),
/// instances of random and explicit placements, and leaf triangles of leaf clouds and trees
/// (predicted from the leaf count). Reports through `v`.
pub(crate) fn check(
    v: &mut Validator<'_>,
    def: Option<&LimitsDef>,
    tile: &Tile,
    objects: &[Object],
    sensors: &[Sensor],
    path_vertices: u64,
    bands: u64,
) {
    let passes = band_passes(bands);
    let (ptext, wtext) = (passes_text(bands), units_text(bands));
    if let Some(d) = def {
        let mut probe = Limits::default();
        let names = [
            "max_samples",
            "max_work",
            "max_pixels",
            "max_triangles",
            "max_instances",
            "max_lsystem_modules",
            "max_dem_cells",
        ];
        for (name, (_, value)) in names.iter().zip(probe.slots(d)) {
            if let Some(x) = value {
                if !valid(x) {
                    v.err(
                        &format!("limits.{name}"),
                        format!("must be a whole number from 1 to 4.6e18, not {x}"),
                    );
                }
            }
        }
    }
    let limits = Limits::from_def(def);

    // Sensors: per sensor, then the run as a whole.
    let (mut all_pixels, mut all_samples) = (0u64, 0u64);
    let mut reported = false;
    for s in sensors {
        if s.views.is_empty() {
            v.err(
                &format!("sensors.{}", s.name),
                "the sensor has no views: it would render nothing",
            );
            reported = true;
        }
        let Some(per_view) = view_pixels(&s.kind, tile) else {
            continue;
        };
        let views = s.views.len() as u64;
        let pixels = per_view.saturating_mul(views);
        // With a standard-error target, sampling may go on up to its `max_spp`.
        let spp = s.stderr_target.map_or(s.spp, |t| t.max_spp.max(s.spp));
        let samples = pixels.saturating_mul(u64::from(spp));
        all_pixels = all_pixels.saturating_add(pixels);
        all_samples = all_samples.saturating_add(samples);
        let key = format!("sensors.{}", s.name);
        let shape = format!("{views} view(s) × {per_view} pixels");
        let held = pixel_units(pixels, bands);
        if let Some(m) = limits.exceeded("max_pixels", &format!("pixels ({shape}{wtext})"), held) {
            v.err(&key, m);
            reported = true;
        }
        let what = format!("samples ({shape} × {spp} spp)");
        if let Some(m) = limits.exceeded("max_samples", &what, samples) {
            v.err(&key, m);
            reported = true;
        } else {
            let what = format!("work ({shape} × {spp} spp × {path_vertices} path vertices{ptext})");
            let work = samples.saturating_mul(path_vertices).saturating_mul(passes);
            if let Some(m) = limits.exceeded("max_work", &what, work) {
                v.err(&key, m);
                reported = true;
            }
        }
    }
    if !reported {
        let what = format!("pixels of all sensors{wtext}");
        let held = pixel_units(all_pixels, bands);
        if let Some(m) = limits.exceeded("max_pixels", &what, held) {
            v.err("sensors", m);
        }
        if let Some(m) = limits.exceeded("max_samples", "samples of all sensors", all_samples) {
            v.err("sensors", m);
        } else {
            let what =
                format!("work (samples of all sensors × {path_vertices} path vertices{ptext})");
            let work = all_samples
                .saturating_mul(path_vertices)
                .saturating_mul(passes);
            if let Some(m) = limits.exceeded("max_work", &what, work) {
                v.err("sensors", m);
            }
        }
    }

    // Instances and predicted leaf triangles.
    let (mut instances, mut triangles) = (0u64, 0u64);
    for o in objects {
        let n = match &o.placement {
            Placement::Random { count, .. } => {
                let n = *count as u64;
                let what = format!("random placement count {n}: instances");
                if let Some(m) = limits.exceeded("max_instances", &what, n) {
                    v.err(&format!("{}.placement.random.count", o.key), m);
                    return;
                }
                n
            }
            Placement::At(p) => p.len() as u64,
            Placement::Rows(r) => {
                // The rows' plants as the validator estimates them (region area over the
                // area of one plant), before `generate` creates them all.
                let area = crate::experiment::region_area(&r.region);
                let n = (area / (r.row_width_m * r.plant_spacing_m)).ceil();
                let n = if n.is_finite() && n >= 0.0 {
                    n as u64
                } else {
                    u64::MAX
                };
                let what = format!("about {n} plants in the rows: instances");
                if let Some(m) = limits.exceeded("max_instances", &what, n) {
                    v.err(&format!("{}.placement.rows", o.key), m);
                    return;
                }
                n
            }
            _ => 0,
        };
        instances = instances.saturating_add(n);
        if let Some(m) = limits.exceeded("max_instances", "instances of the scene", instances) {
            v.err(&format!("{}.placement", o.key), m);
            return;
        }
        // Leaf counts as `generate` will compute them: their errors (a cloud over its own
        // triangle budget, a crown of no leaf) are reported now, not after other objects.
        let leaves = match &o.geometry {
            Geometry::LeafCloud(c) => match c.leaf_count() {
                Ok(n) => Some(n.saturating_mul(c.leaf.triangles() as u64)),
                Err(e) => {
                    v.err(&format!("{}.leaf_cloud", o.key), e.to_string());
                    return;
                }
            },
            Geometry::Tree { params, variants } => match params.leaf_cloud().and_then(|c| {
                c.leaf_count().map(|n| {
                    n.saturating_mul(c.leaf.triangles() as u64)
                        .saturating_mul(variants.count as u64)
                })
            }) {
                Ok(n) => Some(n),
                Err(e) => {
                    v.err(&format!("{}.tree", o.key), e.to_string());
                    return;
                }
            },
            _ => None,
        };
        triangles = triangles.saturating_add(leaves.unwrap_or(0));
        let what = "leaf triangles of the scene's meshes";
        if let Some(m) = limits.exceeded("max_triangles", what, triangles) {
            v.err(&o.key, m);
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_apply_and_keys_raise_them() {
        assert_eq!(Limits::from_def(None), Limits::default());
        let d = LimitsDef {
            max_samples: Some(1e14),
            max_dem_cells: Some(5.0),
            max_instances: Some(2.5), // not a whole number: the default stays
            ..LimitsDef::default()
        };
        let l = Limits::from_def(Some(&d));
        assert_eq!(l.max_samples, 100_000_000_000_000);
        assert_eq!(l.max_dem_cells, 5);
        assert_eq!(l.max_instances, DEFAULT_MAX_INSTANCES);
        assert_eq!(l.lsystem().max_symbols, 1_000_000);
    }

    #[test]
    fn exceeded_names_value_limit_and_key() {
        let l = Limits::default();
        assert!(l
            .exceeded("max_pixels", "pixels", DEFAULT_MAX_PIXELS)
            .is_none());
        let m = l
            .exceeded("max_pixels", "pixels", DEFAULT_MAX_PIXELS + 1)
            .expect("over");
        assert!(m.contains("25000001"), "{m}");
        assert!(m.contains("max_pixels = 25000000"), "{m}");
        assert!(m.contains("limits: {max_pixels: N}"), "{m}");
    }

    #[test]
    fn a_path_costs_min_depth_plus_one_vertices_at_most_max_depth() {
        assert_eq!(path_vertices(3, 256), 4);
        assert_eq!(path_vertices(3, 3), 3);
        assert_eq!(path_vertices(1, 1), 1);
        assert_eq!(path_vertices(u32::MAX, u32::MAX), u64::from(u32::MAX));
    }

    #[test]
    fn only_whole_positive_numbers_are_limits() {
        for ok in [1.0, 1e12, 4e18] {
            assert!(valid(ok), "{ok}");
        }
        for bad in [0.0, -1.0, 0.5, 1e19, f64::NAN, f64::INFINITY] {
            assert!(!valid(bad), "{bad}");
        }
    }
}

#[cfg(test)]
mod experiment_tests {
    use crate::Error;
    use std::path::Path;

    /// A small experiment: `count` random crowns, an `n` × `n`-pixel image at `spp`, and the
    /// `limits:` line `limits` (may be empty).
    fn yaml(count: u64, n: u32, spp: u32, limits: &str) -> String {
        format!(
            "scene:
  extent: [[0, 10], [0, 10]]
  ground: {{material: soil}}
  objects:
    - name: crowns
      leaf_cloud:
        shape: {{sphere: {{radius: 1}}}}
        leaf: {{shape: square, size: 0.1, lad: spherical}}
        count: 100
        material: soil
      placement: {{random: {{count: {count}}}}}
materials:
  soil: {{optics: {{red: {{reflectance: 0.1}}}}}}
bands:
  red: {{range_um: [0.6, 0.7], direct_fraction: 0.8}}
illumination:
  sun: {{zenith: 30, azimuth: 0}}
sensors:
  nadir:
    orthographic: {{zenith: 0, azimuth: 0, resolution: {}}}
    spp: {spp}
{limits}
",
            10.0 / f64::from(n)
        )
    }

    fn errors(text: &str) -> String {
        match crate::from_str(text, Path::new("/nowhere/e.yaml")) {
            Ok(_) => String::new(),
            Err(Error::Invalid(d)) => d.to_string(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn raising_a_limit_lets_the_experiment_validate() {
        // 10⁴ pixels at 10⁹ spp = 10¹³ samples: over the default, fine when raised.
        let over = yaml(2, 100, 1_000_000_000, "");
        let e = errors(&over);
        assert!(
            e.contains("sensors.nadir") && e.contains("max_samples = 1000000000000"),
            "{e}"
        );
        // 10¹³ samples of at least 4 path vertices each (min_depth 3) are 4·10¹³ of work,
        // over its default too.
        let e = errors(&yaml(2, 100, 1_000_000_000, "limits: {max_samples: 1e13}"));
        assert!(
            e.contains(
                "work (1 view(s) × 10000 pixels × 1000000000 spp × 4 path vertices) = \
                 40000000000000 exceeds the limit max_work = 100000000000"
            ),
            "{e}"
        );
        assert_eq!(
            errors(&yaml(
                2,
                100,
                1_000_000_000,
                "limits: {max_samples: 1e13, max_work: 4e13}"
            )),
            ""
        );
        // Under the sample budget but over the work budget: 100 pixels × 4.3·10⁹ spp.
        let e = errors(&yaml(2, 10, u32::MAX, ""));
        assert!(e.contains("max_work") && !e.contains("max_samples"), "{e}");
        // Instances: 2·10⁷ random crowns.
        let e = errors(&yaml(20_000_000, 10, 1, ""));
        assert!(
            e.contains("placement.random.count") && e.contains("max_instances"),
            "{e}"
        );
        let ok = yaml(20_000_000, 10, 1, "limits: {max_instances: 2e7}");
        assert_eq!(errors(&ok), "");
        // Pixels: 2·10⁸ pixels are over the default of all views together, but one view is
        // also capped at MAX_VIEW_PIXELS (10⁸), which `limits` does not raise.
        let e = errors(&yaml(2, 20_000, 1, "limits: {max_pixels: 1e9}"));
        assert!(e.contains("exceeds the limit of 100000000"), "{e}");
        // Lowering works too, and the experiment's limits are what `limits()` returns.
        let e = errors(&yaml(2, 10, 4, "limits: {max_samples: 399}"));
        assert!(
            e.contains("= 400 exceeds the limit max_samples = 399"),
            "{e}"
        );
        let exp = crate::from_str(
            &yaml(
                2,
                10,
                4,
                "limits: {max_dem_cells: 7, max_lsystem_modules: 9, max_samples: 1e9}",
            ),
            Path::new("/nowhere/e.yaml"),
        )
        .unwrap();
        let l = exp.limits();
        assert_eq!((l.max_dem_cells, l.max_lsystem_modules), (7, 9));
        assert_eq!(l.max_samples, 1_000_000_000);
        assert_eq!(l.max_pixels, super::DEFAULT_MAX_PIXELS);
        // An --spp override is checked against the same budget.
        assert!(exp.check_spp_override(Some(4)).is_ok());
        let e = exp
            .check_spp_override(Some(4_000_000_000))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--spp") && e.contains("max_samples"), "{e}");
        // A command-line option has no position in the file: no made-up `:0:0`.
        assert!(e.starts_with("/nowhere/e.yaml: --spp: "), "{e}");
    }

    #[test]
    fn bad_limits_are_reported_where_they_are() {
        let e = errors(&yaml(2, 10, 4, "limits: {max_triangles: -3}"));
        assert!(
            e.contains("e.yaml:22:") && e.contains("limits.max_triangles"),
            "{e}"
        );
        let e = errors(&yaml(2, 10, 4, "limits: {max_triangle: 3}"));
        assert!(
            e.contains("max_triangle") && e.contains("max_triangles"),
            "{e}"
        );
        // 100 square leaves are 200 triangles.
        let e = errors(&yaml(2, 10, 4, "limits: {max_triangles: 199}"));
        assert!(
            e.contains("= 200 exceeds the limit max_triangles = 199"),
            "{e}"
        );
        assert_eq!(errors(&yaml(2, 10, 4, "limits: {max_triangles: 202}")), "");
    }

    #[test]
    fn deep_yaml_is_refused_before_parsing() {
        let deep = format!("name: {}{}\n", "[".repeat(150_000), "]".repeat(150_000));
        let t = std::time::Instant::now();
        let e = errors(&deep);
        assert!(
            e.contains("e.yaml:1:") && e.contains("nested more than 64"),
            "{e}"
        );
        assert!(t.elapsed().as_secs_f64() < 1.0);
    }
}
