//! Maize plants from `lsystems/corn.lsys`, calibrated to a height, a mean leaf inclination and
//! a leaf area per plant.
//!
//! Calibration runs in three independent steps, each exact up to a bisection tolerance:
//! 1. the blade insertion angle is solved so the area-weighted mean leaf inclination equals
//!    the target (the inclination does not depend on stem length or blade width);
//! 2. the stem length is solved so the plant's top (highest vertex) is at the target height;
//! 3. the blade widths are scaled so the one-sided leaf area equals the target (the area is
//!    linear in the width; widths are horizontal, so height and inclination do not change).

use crate::lsystem::{interpret, Grammar, Limits, TurtleOptions};
use crate::{Error, Result};
use sylva_scene::Mesh;

/// The bundled maize grammar (`lsystems/corn.lsys`).
pub const CORN_LSYS: &str = include_str!("../../../lsystems/corn.lsys");

/// Parameters of a maize plant.
#[derive(Clone, Debug, PartialEq)]
pub struct CornParams {
    /// Height of the plant's top above its base (m).
    pub height_m: f64,
    /// Number of leaves.
    pub leaves: u32,
    /// Blade length of the longest leaf (m).
    pub leaf_length_m: f64,
    /// Largest width of the longest leaf (m); scaled when `target_leaf_area_m2` is set.
    pub leaf_width_m: f64,
    /// Area-weighted mean leaf inclination (degrees from horizontal of the blade = zenith
    /// angle of its normal).
    pub mean_inclination_deg: f64,
    /// Bending of each blade from base to tip (degrees).
    pub curvature_deg: f64,
    /// Divergence angle between successive leaves (degrees; 180 = alternate).
    pub phyllotaxy_deg: f64,
    /// Stem diameter (m).
    pub stem_diameter_m: f64,
    /// Random deviation of each leaf's azimuth (± degrees), for variants.
    pub azimuth_jitter_deg: f64,
    /// Random relative deviation of each blade's size (±), for variants.
    pub size_jitter: f64,
    /// One-sided leaf area per plant to reach (m²); `None` keeps `leaf_width_m`.
    pub target_leaf_area_m2: Option<f64>,
    /// Material of the stem.
    pub stem_material: u32,
    /// Material of the blades.
    pub leaf_material: u32,
}

impl CornParams {
    /// The oasis corn: 1.6 m, 12 leaves, mean inclination 57.3°, leaf area 0.325 m² per plant
    /// (LAI 2.6 in rows 0.5 m apart with plants every 0.25 m).
    pub fn oasis() -> Self {
        CornParams {
            height_m: 1.6,
            leaves: 12,
            leaf_length_m: 0.8,
            leaf_width_m: 0.085,
            mean_inclination_deg: 57.3,
            curvature_deg: 50.0,
            phyllotaxy_deg: 180.0,
            stem_diameter_m: 0.02,
            azimuth_jitter_deg: 0.0,
            size_jitter: 0.0,
            target_leaf_area_m2: Some(leaf_area_for_lai(2.6, 0.5, 0.25)),
            stem_material: 0,
            leaf_material: 1,
        }
    }

    fn validate(&self) -> Result<()> {
        let pos = [
            ("height", self.height_m),
            ("leaf_length", self.leaf_length_m),
            ("leaf_width", self.leaf_width_m),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Invalid(format!(
                    "corn {name} must be positive, got {v}"
                )));
            }
        }
        let nonneg = [
            ("curvature", self.curvature_deg),
            ("stem_diameter", self.stem_diameter_m),
            ("azimuth_jitter", self.azimuth_jitter_deg),
            ("size_jitter", self.size_jitter),
        ];
        for (name, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Invalid(format!("corn {name} must be >= 0, got {v}")));
            }
        }
        if self.size_jitter >= 1.0 || !self.phyllotaxy_deg.is_finite() {
            return Err(Error::Invalid(
                "corn size_jitter must be < 1 and phyllotaxy finite".into(),
            ));
        }
        if self.leaves == 0 || self.leaves > 100 {
            return Err(Error::Invalid(format!(
                "corn leaves must be 1 to 100, got {}",
                self.leaves
            )));
        }
        if !(self.mean_inclination_deg > 0.0 && self.mean_inclination_deg < 90.0) {
            return Err(Error::Invalid(format!(
                "corn mean_inclination must be between 0 and 90 degrees, got {}",
                self.mean_inclination_deg
            )));
        }
        if let Some(a) = self.target_leaf_area_m2 {
            if !(a.is_finite() && a > 0.0) {
                return Err(Error::Invalid(format!(
                    "corn target leaf area must be positive, got {a}"
                )));
            }
        }
        Ok(())
    }
}

/// One-sided leaf area per plant (m²) that gives `lai` with rows `row_width_m` apart and
/// plants `plant_spacing_m` apart in a row.
pub fn leaf_area_for_lai(lai: f64, row_width_m: f64, plant_spacing_m: f64) -> f64 {
    lai * row_width_m * plant_spacing_m
}

/// A calibrated plant and what it achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct CornPlant {
    /// Stem and blades, base at the origin, stem along +z.
    pub mesh: Mesh,
    /// One-sided blade area (m²).
    pub leaf_area_m2: f64,
    /// Area-weighted mean blade inclination (degrees).
    pub mean_inclination_deg: f64,
    /// Highest vertex above the base (m).
    pub height_m: f64,
    /// The solved blade insertion angle (degrees from the stem).
    pub insertion_deg: f64,
    /// The solved stem length (m).
    pub stem_m: f64,
    /// The blade width used (m).
    pub leaf_width_m: f64,
}

impl CornPlant {
    /// The LAI of this plant in rows `row_width_m` apart, plants `plant_spacing_m` apart.
    pub fn lai(&self, row_width_m: f64, plant_spacing_m: f64) -> f64 {
        self.leaf_area_m2 / (row_width_m * plant_spacing_m)
    }
}

/// One-sided area (m²) and area-weighted mean inclination (degrees; acos |n_z|) of the
/// triangles of `mesh` with `material`.
pub fn leaf_stats(mesh: &Mesh, material: u32) -> (f64, f64) {
    let (mut area, mut weighted) = (0.0, 0.0);
    for (i, &m) in mesh.materials.iter().enumerate() {
        if m != material {
            continue;
        }
        let [p, q, r] = mesh.triangle(i);
        let n = (q - p).as_dvec3().cross((r - p).as_dvec3());
        let a = 0.5 * n.length();
        if a > 0.0 {
            area += a;
            weighted += a * (n.z.abs() / n.length()).min(1.0).acos();
        }
    }
    (
        area,
        if area > 0.0 {
            (weighted / area).to_degrees()
        } else {
            0.0
        },
    )
}

/// The bundled grammar, parsed.
///
/// # Errors
/// Never for the bundled file (its parse is tested); the `Result` keeps one code path.
pub fn grammar() -> Result<Grammar> {
    Grammar::parse(CORN_LSYS, "lsystems/corn.lsys")
}

struct Builder<'a> {
    grammar: &'a Grammar,
    p: &'a CornParams,
    seed: u64,
}

impl Builder<'_> {
    fn mesh(&self, insertion: f64, stem: f64, width: f64) -> Result<Mesh> {
        let p = self.p;
        let overrides = [
            ("leaves", p.leaves as f64),
            ("stem", stem),
            ("leaf_length", p.leaf_length_m),
            ("leaf_width", width),
            ("insertion", insertion),
            ("curvature", p.curvature_deg),
            ("phyllotaxy", p.phyllotaxy_deg),
            ("azimuth_jitter", p.azimuth_jitter_deg),
            ("size_jitter", p.size_jitter),
            ("stem_diameter", p.stem_diameter_m),
        ];
        let word = self
            .grammar
            .expand(&overrides, self.seed, &Limits::default())?;
        let opts = TurtleOptions {
            stem_material: p.stem_material,
            leaf_material: p.leaf_material,
            ..TurtleOptions::default()
        };
        let mut mesh = interpret(&word, &opts)?.mesh;
        mesh.name = "corn".into();
        Ok(mesh)
    }

    fn inclination(&self, insertion: f64) -> Result<f64> {
        let mesh = self.mesh(insertion, self.p.height_m, self.p.leaf_width_m)?;
        Ok(leaf_stats(&mesh, self.p.leaf_material).1)
    }

    fn top(&self, insertion: f64, stem: f64) -> Result<f64> {
        let mesh = self.mesh(insertion, stem, self.p.leaf_width_m)?;
        Ok(mesh.bounds().max.z as f64)
    }
}

/// Solves increasing-or-decreasing f(x) = target on [lo, hi] by bisection (60 halvings).
fn bisect(lo: f64, hi: f64, target: f64, f: impl Fn(f64) -> Result<f64>) -> Result<f64> {
    let (mut a, mut b) = (lo, hi);
    let fa = f(a)? - target;
    let fb = f(b)? - target;
    if fa * fb > 0.0 {
        return Err(Error::Invalid(String::new()));
    }
    let rising = fb > fa;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if (f(m)? - target > 0.0) == rising {
            b = m;
        } else {
            a = m;
        }
    }
    Ok(0.5 * (a + b))
}

/// Builds one plant from the bundled grammar, calibrated as the module doc says. The seed
/// drives the grammar's jitter (no effect when both jitters are 0).
///
/// # Errors
/// Invalid parameters, or targets the grammar cannot reach (e.g. a mean inclination below
/// what the blade curvature alone gives, or leaves taller than the target height); the
/// message says which.
pub fn build(p: &CornParams, seed: u64) -> Result<CornPlant> {
    build_with(&grammar()?, p, seed)
}

/// Like [`build`] with another grammar that declares the same parameters as `corn.lsys`.
///
/// # Errors
/// As [`build`], plus grammar errors.
pub fn build_with(grammar: &Grammar, p: &CornParams, seed: u64) -> Result<CornPlant> {
    p.validate()?;
    let b = Builder { grammar, p, seed };
    let target = p.mean_inclination_deg;
    let insertion = bisect(0.0, 90.0, target, |x| b.inclination(x)).map_err(|_| {
        Error::Invalid(format!(
            "corn: no insertion angle in 0..90° gives a mean leaf inclination of {target}° with \
             a blade curvature of {}° (reachable: {:.1}° to {:.1}°); change curvature",
            p.curvature_deg,
            b.inclination(0.0).unwrap_or(f64::NAN),
            b.inclination(90.0).unwrap_or(f64::NAN),
        ))
    })?;
    let stem =
        bisect(0.0, 2.0 * p.height_m, p.height_m, |s| b.top(insertion, s)).map_err(|_| {
            Error::Invalid(format!(
                "corn: leaves of {} m reach above the target height of {} m even on a zero stem",
                p.leaf_length_m, p.height_m
            ))
        })?;
    let mut width = p.leaf_width_m;
    let mut mesh = b.mesh(insertion, stem, width)?;
    if let Some(target_area) = p.target_leaf_area_m2 {
        let (area, _) = leaf_stats(&mesh, p.leaf_material);
        width *= target_area / area;
        // The area is reached by widening the leaves: a width beyond what the scene's geometry
        // holds is refused here, at the corn's key, not as geometry out of reach later.
        sylva_scene::range::SIZE.check(width).map_err(|m| {
            Error::Invalid(format!(
                "corn: a leaf area of {target_area:.3e} m² per plant needs leaves {width:.3e} m \
                 wide (the plant's leaves have {area:.3} m² at width {} m): {m}",
                p.leaf_width_m
            ))
        })?;
        mesh = b.mesh(insertion, stem, width)?;
    }
    let (leaf_area_m2, mean_inclination_deg) = leaf_stats(&mesh, p.leaf_material);
    let height_m = mesh.bounds().max.z as f64;
    Ok(CornPlant {
        mesh,
        leaf_area_m2,
        mean_inclination_deg,
        height_m,
        insertion_deg: insertion,
        stem_m: stem,
        leaf_width_m: width,
    })
}

/// `k` plants from seeds derived from `seed`, each calibrated to the same targets, to be
/// instanced many times (the jitters give them different leaf azimuths and sizes).
///
/// # Errors
/// As [`build`].
pub fn variants(p: &CornParams, k: usize, seed: u64) -> Result<Vec<CornPlant>> {
    let g = grammar()?;
    (0..k as u64)
        .map(|i| build_with(&g, p, crate::seed::derive(seed, i)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oasis_corn_meets_its_targets() {
        let p = CornParams::oasis();
        let c = build(&p, 1).unwrap();
        let lai = c.lai(0.5, 0.25);
        assert!((lai - 2.6).abs() < 0.01 * 2.6, "LAI {lai}");
        assert!((c.leaf_area_m2 - 0.325).abs() < 0.01 * 0.325);
        assert!(
            (c.mean_inclination_deg - 57.3).abs() < 2.0,
            "{}",
            c.mean_inclination_deg
        );
        assert!((c.height_m - 1.6).abs() < 1e-3, "{}", c.height_m);
        // 12 blades on alternate sides: the blades of leaves i and i+1 point opposite ways.
        let blade_tris = c.mesh.materials.iter().filter(|&&m| m == 1).count();
        assert_eq!(blade_tris, 12 * 19);
        assert!(c.mesh.materials.contains(&0));
        let b = c.mesh.bounds();
        assert!(b.min.z > -0.01 && b.max.x > 0.2 && b.min.x < -0.2, "{b:?}");
        // A realistic blade: 5 to 15 cm wide.
        assert!((0.05..0.15).contains(&c.leaf_width_m), "{}", c.leaf_width_m);
    }

    #[test]
    fn other_targets_and_variants() {
        let p = CornParams {
            height_m: 2.2,
            leaves: 15,
            mean_inclination_deg: 45.0,
            target_leaf_area_m2: Some(0.5),
            azimuth_jitter_deg: 20.0,
            size_jitter: 0.15,
            ..CornParams::oasis()
        };
        let v = variants(&p, 3, 9).unwrap();
        assert_eq!(v.len(), 3);
        for c in &v {
            assert!((c.leaf_area_m2 - 0.5).abs() < 0.005, "{}", c.leaf_area_m2);
            assert!((c.mean_inclination_deg - 45.0).abs() < 0.1);
            assert!((c.height_m - 2.2).abs() < 1e-3);
        }
        assert_ne!(v[0].mesh, v[1].mesh);
        assert_eq!(v, variants(&p, 3, 9).unwrap());
        // Without a target area the width is kept.
        let q = CornParams {
            target_leaf_area_m2: None,
            ..CornParams::oasis()
        };
        assert_eq!(build(&q, 0).unwrap().leaf_width_m, q.leaf_width_m);
    }

    #[test]
    fn unreachable_targets_are_errors() {
        let e = build(
            &CornParams {
                mean_inclination_deg: 5.0,
                ..CornParams::oasis()
            },
            0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("insertion angle"), "{e}");
        let e = build(
            &CornParams {
                height_m: 0.2,
                ..CornParams::oasis()
            },
            0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("height"), "{e}");
        assert!(build(
            &CornParams {
                leaves: 0,
                ..CornParams::oasis()
            },
            0
        )
        .is_err());
        assert!(build(
            &CornParams {
                leaf_width_m: -1.0,
                ..CornParams::oasis()
            },
            0
        )
        .is_err());
        assert!(build(
            &CornParams {
                target_leaf_area_m2: Some(f64::NAN),
                ..CornParams::oasis()
            },
            0
        )
        .is_err());
    }

    #[test]
    fn leaf_stats_of_known_triangles() {
        let s = 0.5f32.sqrt();
        let mesh = Mesh {
            name: String::new(),
            // A horizontal and a 45°-tilted unit right triangle.
            positions: vec![
                glam::Vec3::ZERO,
                glam::Vec3::X,
                glam::Vec3::Y,
                glam::Vec3::ZERO,
                glam::Vec3::X,
                glam::Vec3::new(0.0, s, s),
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
            materials: vec![1, 1],
        };
        let (a, t) = leaf_stats(&mesh, 1);
        assert!((a - 1.0).abs() < 1e-6 && (t - 22.5).abs() < 1e-4, "{a} {t}");
        assert_eq!(leaf_stats(&mesh, 0), (0.0, 0.0));
    }
}
