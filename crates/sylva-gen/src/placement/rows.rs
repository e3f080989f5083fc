//! Crop rows: a lattice of plants along parallel rows, clipped to a region, seeded jitter.

use super::Placed;
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Where rows are planted.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// An axis-aligned rectangle [[x0, x1], [y0, y1]], half-open (x0 ≤ x < x1), so tiles
    /// side by side never hold the same plant twice.
    Extent([[f64; 2]; 2]),
    /// A simple polygon (vertices in order, not repeated at the end; even–odd rule).
    Polygon(Vec<[f64; 2]>),
}

impl Region {
    /// Whether (x, y) is inside.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Region::Extent([[x0, x1], [y0, y1]]) => {
                p[0] >= *x0 && p[0] < *x1 && p[1] >= *y0 && p[1] < *y1
            }
            Region::Polygon(v) => {
                let mut inside = false;
                let mut j = v.len() - 1;
                for i in 0..v.len() {
                    let (a, b) = (v[i], v[j]);
                    if (a[1] > p[1]) != (b[1] > p[1])
                        && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
                    {
                        inside = !inside;
                    }
                    j = i;
                }
                inside
            }
        }
    }

    fn bbox(&self) -> [[f64; 2]; 2] {
        match self {
            Region::Extent(e) => *e,
            Region::Polygon(v) => {
                let mut b = [[f64::MAX, f64::MIN], [f64::MAX, f64::MIN]];
                for p in v {
                    b[0] = [b[0][0].min(p[0]), b[0][1].max(p[0])];
                    b[1] = [b[1][0].min(p[1]), b[1][1].max(p[1])];
                }
                b
            }
        }
    }
}

/// Crop-row parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Rows {
    /// Distance between rows (m).
    pub row_width_m: f64,
    /// Distance between plants in a row (m).
    pub plant_spacing_m: f64,
    /// Direction of the rows, degrees clockwise from north (+y); 0 = rows along y.
    pub azimuth_deg: f64,
    /// A lattice point (the first plant of a row); `None` puts it half a spacing and half a
    /// row width inside the region's lower-left bounding-box corner.
    pub origin: Option<[f64; 2]>,
    /// The region to fill.
    pub region: Region,
    /// Uniform random offset of each plant, up to ± this along and across the row (m); a
    /// jittered plant that would leave the region is drawn again (up to 16 times, then kept
    /// on its lattice point).
    pub jitter_m: f64,
    /// Whether each plant gets a uniform random rotation about z.
    pub random_rotation: bool,
}

pub(super) fn rows(r: &Rows, seed: u64) -> Result<Vec<Placed>> {
    let finite_pos = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::Invalid(format!(
                "rows {name} must be positive, got {v}"
            )))
        }
    };
    finite_pos("row_width", r.row_width_m)?;
    finite_pos("plant_spacing", r.plant_spacing_m)?;
    if !(r.azimuth_deg.is_finite() && r.jitter_m.is_finite() && r.jitter_m >= 0.0) {
        return Err(Error::Invalid(
            "rows azimuth must be finite and jitter >= 0".into(),
        ));
    }
    match &r.region {
        Region::Extent([[x0, x1], [y0, y1]]) => {
            if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x1 <= x0 || y1 <= y0 {
                return Err(Error::Invalid(format!(
                    "rows extent must have x0 < x1 and y0 < y1, got {:?}",
                    r.region
                )));
            }
        }
        Region::Polygon(v) => {
            if v.len() < 3 || v.iter().flatten().any(|c| !c.is_finite()) {
                return Err(Error::Invalid(
                    "rows polygon needs at least 3 finite vertices".into(),
                ));
            }
        }
    }
    let az = r.azimuth_deg.to_radians();
    let along = [az.sin(), az.cos()];
    let across = [az.cos(), -az.sin()];
    let bb = r.region.bbox();
    let origin = r.origin.unwrap_or_else(|| {
        [
            bb[0][0] + 0.5 * (r.plant_spacing_m * along[0] + r.row_width_m * across[0]).abs(),
            bb[1][0] + 0.5 * (r.plant_spacing_m * along[1] + r.row_width_m * across[1]).abs(),
        ]
    });
    // Lattice index ranges covering the bounding box.
    let corners = [
        [bb[0][0], bb[1][0]],
        [bb[0][1], bb[1][0]],
        [bb[0][0], bb[1][1]],
        [bb[0][1], bb[1][1]],
    ];
    let (mut a_rng, mut c_rng) = ([f64::MAX, f64::MIN], [f64::MAX, f64::MIN]);
    for c in corners {
        let d = [c[0] - origin[0], c[1] - origin[1]];
        let a = (d[0] * along[0] + d[1] * along[1]) / r.plant_spacing_m;
        let k = (d[0] * across[0] + d[1] * across[1]) / r.row_width_m;
        a_rng = [a_rng[0].min(a), a_rng[1].max(a)];
        c_rng = [c_rng[0].min(k), c_rng[1].max(k)];
    }
    let (j0, j1) = (a_rng[0].floor() as i64 - 1, a_rng[1].ceil() as i64 + 1);
    let (k0, k1) = (c_rng[0].floor() as i64 - 1, c_rng[1].ceil() as i64 + 1);
    let n = (j1 - j0 + 1) as f64 * (k1 - k0 + 1) as f64;
    if n > 5e8 {
        return Err(Error::Invalid(format!(
            "rows would give about {n:.0} lattice points; too many"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for k in k0..=k1 {
        for j in j0..=j1 {
            let p = [
                origin[0]
                    + j as f64 * r.plant_spacing_m * along[0]
                    + k as f64 * r.row_width_m * across[0],
                origin[1]
                    + j as f64 * r.plant_spacing_m * along[1]
                    + k as f64 * r.row_width_m * across[1],
            ];
            if !r.region.contains(p) {
                continue;
            }
            let mut q = p;
            if r.jitter_m > 0.0 {
                for _ in 0..16 {
                    let (u, v) = (
                        rng.random_range(-1.0..1.0) * r.jitter_m,
                        rng.random_range(-1.0..1.0) * r.jitter_m,
                    );
                    let t = [
                        p[0] + u * along[0] + v * across[0],
                        p[1] + u * along[1] + v * across[1],
                    ];
                    if r.region.contains(t) {
                        q = t;
                        break;
                    }
                }
            }
            let mut placed = Placed::at(q[0], q[1]);
            if r.random_rotation {
                placed.rotation_deg = 360.0 * rng.random::<f64>();
            }
            out.push(placed);
        }
    }
    Ok(out)
}
