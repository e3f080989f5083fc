//! Seeded dart throwing with a minimum distance, accelerated by a uniform grid.

use super::Placed;
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Consecutive rejected darts after which the placement gives up.
pub const MAX_CONSECUTIVE_FAILURES: usize = 20_000;

/// Densest packing fraction of equal discs (hexagonal), π/(2√3).
const HEX_PACKING: f64 = 0.906_899_682_117_108_9;

pub(super) fn random(
    extent: [[f64; 2]; 2],
    count: usize,
    min_distance: f64,
    periodic: bool,
    seed: u64,
) -> Result<Vec<Placed>> {
    let [[x0, x1], [y0, y1]] = extent;
    if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x1 <= x0 || y1 <= y0 {
        return Err(Error::Invalid(format!(
            "random placement needs an extent [[x0, x1], [y0, y1]] with x0 < x1 and y0 < y1, \
             got {extent:?}"
        )));
    }
    if !min_distance.is_finite() || min_distance < 0.0 {
        return Err(Error::Invalid(format!(
            "min_distance must be a finite number >= 0, got {min_distance}"
        )));
    }
    let (w, h) = (x1 - x0, y1 - y0);
    let d = min_distance;
    // Discs of diameter d around the points cannot cover more than the densest packing.
    let needed = count as f64 * std::f64::consts::PI * d * d / 4.0;
    if d > 0.0 && count > 1 && needed > HEX_PACKING * (w + d) * (h + d) {
        return Err(Error::Invalid(format!(
            "{count} objects cannot be {d} m apart in a {w} m × {h} m extent (even hexagonal \
             packing fits fewer); lower count or min_distance"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // The caller bounds `count` (the experiment's instance budget); memory still grows only
    // as points are placed, so a huge count fails by running out of darts, not by aborting.
    let mut out: Vec<Placed> = Vec::with_capacity(count.min(1 << 16));
    let mut grid = Grid::new(w, h, d, count, periodic);
    let mut failures = 0usize;
    while out.len() < count {
        let p = [x0 + w * rng.random::<f64>(), y0 + h * rng.random::<f64>()];
        let local = [p[0] - x0, p[1] - y0];
        if d > 0.0 && grid.too_close(local) {
            failures += 1;
            if failures >= MAX_CONSECUTIVE_FAILURES {
                return Err(Error::Invalid(format!(
                    "could place only {} of {count} objects {d} m apart in a {w} m × {h} m \
                     extent ({MAX_CONSECUTIVE_FAILURES} darts in a row missed); lower count or \
                     min_distance",
                    out.len()
                )));
            }
            continue;
        }
        failures = 0;
        if d > 0.0 {
            grid.insert(local, p, [x0, y0]);
        }
        out.push(Placed::at(p[0], p[1]));
    }
    Ok(out)
}

/// Cells at least `d` wide, so that only the 3 × 3 neighbourhood can hold points closer than d.
/// Each cell's points form a linked list through `next` (no allocation per cell or per dart),
/// and the points' coordinates relative to the extent's corner are kept in `local`, in the
/// order they were placed.
struct Grid {
    nx: usize,
    ny: usize,
    cell: [f64; 2],
    w: f64,
    h: f64,
    d2: f64,
    periodic: bool,
    /// Per cell, the last point inserted into it (`NONE` for none).
    head: Vec<u32>,
    /// Per point, the point inserted into its cell before it (`NONE` for none).
    next: Vec<u32>,
    /// Per point, `xy − corner`, exactly as the distance test computes it.
    local: Vec<[f64; 2]>,
}

/// No point (an empty cell or the end of a cell's list).
const NONE: u32 = u32::MAX;

impl Grid {
    fn new(w: f64, h: f64, d: f64, count: usize, periodic: bool) -> Self {
        // No more cells than about 4 per point, whatever the distance.
        let floor = (w * h / (4.0 * count.max(1) as f64)).sqrt();
        let size = d.max(floor).max(1e-300);
        let nx = ((w / size).floor() as usize).clamp(1, 1 << 15);
        let ny = ((h / size).floor() as usize).clamp(1, 1 << 15);
        Grid {
            nx,
            ny,
            cell: [w / nx as f64, h / ny as f64],
            w,
            h,
            d2: d * d,
            periodic,
            head: if d > 0.0 {
                vec![NONE; nx * ny]
            } else {
                Vec::new()
            },
            next: Vec::new(),
            local: Vec::new(),
        }
    }

    fn index(&self, p: [f64; 2]) -> (usize, usize) {
        let i = ((p[0] / self.cell[0]) as usize).min(self.nx - 1);
        let j = ((p[1] / self.cell[1]) as usize).min(self.ny - 1);
        (i, j)
    }

    /// Adds the point `q` (global coordinates) at `local` = `q − corner`; ids are consecutive.
    fn insert(&mut self, local: [f64; 2], q: [f64; 2], corner: [f64; 2]) {
        let (i, j) = self.index(local);
        let c = j * self.nx + i;
        let id = self.local.len() as u32;
        self.next.push(self.head[c]);
        self.head[c] = id;
        self.local.push([q[0] - corner[0], q[1] - corner[1]]);
    }

    /// The distinct cells `i − 1`, `i`, `i + 1` of `n`, wrapped when periodic, else clipped.
    fn neighbours(n: usize, i: usize, periodic: bool) -> ([usize; 3], usize) {
        if periodic {
            if n >= 3 {
                ([(i + n - 1) % n, i, (i + 1) % n], 3)
            } else {
                ([0, 1, 0], n)
            }
        } else {
            let lo = i.saturating_sub(1);
            let hi = (i + 1).min(n - 1);
            ([lo, lo + 1, lo + 2], hi - lo + 1)
        }
    }

    fn too_close(&self, p: [f64; 2]) -> bool {
        let (i, j) = self.index(p);
        let (rows, nr) = Self::neighbours(self.ny, j, self.periodic);
        let (cols, nc) = Self::neighbours(self.nx, i, self.periodic);
        for &jj in &rows[..nr] {
            for &ii in &cols[..nc] {
                let mut id = self.head[jj * self.nx + ii];
                while id != NONE {
                    let q = self.local[id as usize];
                    let mut dx = (q[0] - p[0]).abs();
                    let mut dy = (q[1] - p[1]).abs();
                    if self.periodic {
                        dx = dx.min(self.w - dx);
                        dy = dy.min(self.h - dy);
                    }
                    if dx * dx + dy * dy < self.d2 {
                        return true;
                    }
                    id = self.next[id as usize];
                }
            }
        }
        false
    }
}
