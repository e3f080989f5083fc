//! The directional-BRF sensor (docs/PHYSICS_CHOICES.md, "Directional BRF"): per sample, one
//! orthographic primary ray from a randomly chosen view direction; its hit tested for
//! visibility from every other direction, and one backward radiance estimate per visible side
//! shared by all directions, weighted by the balance heuristic over the directions' hit
//! densities. Per-cell sums of every direction and band.

use crate::path::radiance_from;
use crate::trace::{Traced, World};
use std::ops::Range;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::ortho_start;
use sylva_optics::surface::{facing_normal, offset_origin};
use sylva_optics::MAX_BANDS;
use sylva_render::brf_moments::{moments, sum_a, SUM_B, SUM_BB};
use sylva_render::{Pass, PassView};

/// Per-sample state of one cell, reused across its samples: per direction the signed
/// projected-area factor g_k = (n_f·v_k) / cos θ_k of the hit (positive: seen on the primary
/// ray's side; negative: on the other side of a thin surface; 0: hidden from v_k).
pub(crate) struct Scratch {
    g: Vec<f32>,
}

impl Scratch {
    /// State for `k` directions.
    pub(crate) fn new(k: usize) -> Scratch {
        Scratch { g: vec![0.0; k] }
    }
}

/// Index of sum `q` (`sylva_render::brf_moments`) of direction `k` in a cell's sums.
#[inline]
pub(crate) fn slot(k: usize, q: usize, n_bands: usize) -> usize {
    k * moments(n_bands) + q
}

/// Renders samples `samples` of cell (`col`, `row`) for the directions `views` (the
/// consecutive views of one brf sensor, which share `stream` and `grid`), adding each sample's
/// weight w_k and values A = w_k · L (a radiance, BRF = π · value in reflective bands) to the
/// direction's moments in `sums` at [`slot`]. Adds the rays traced to `rays`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_cell(
    world: &World,
    pass: &Pass,
    views: &[PassView],
    col: u32,
    row: u32,
    samples: Range<u32>,
    sums: &mut [f64],
    scratch: &mut Scratch,
    rays: &mut u64,
) {
    let first = &views[0];
    let grid = first.grid;
    let cell = row * grid.width + col;
    let n = pass.n_bands;
    let k_dirs = views.len();
    for sample in samples {
        let mut rng = Rng::new(pass.seed_key, first.stream, cell, sample);
        // 1: the launching direction j; 2–3: the start in the cell.
        let j = ((rng.next_f32() * k_dirs as f32) as usize).min(k_dirs - 1);
        let (u, v) = (rng.next_f32(), rng.next_f32());
        let v_j = views[j].to_sensor;
        let p = grid.cell_point(col, row, u, v);
        let mut front = [0.0f32; MAX_BANDS];
        let mut back = [0.0f32; MAX_BANDS];
        let mut total = 0.0f32;
        scratch.g.fill(0.0);
        if let Some(o) = ortho_start(p, v_j, &pass.prism, pass.periodic) {
            *rays += 1;
            if let Traced::Hit {
                x,
                n_geom,
                material,
            } = world.trace(o, -v_j)
            {
                let thin = pass.materials[material as usize].thin;
                let n_f = facing_normal(n_geom, -v_j);
                let mut any_back = false;
                for (k, view) in views.iter().enumerate() {
                    let v = view.to_sensor;
                    let c = n_f.dot(v);
                    // Direction j sees the hit by construction; any other needs a shadow ray
                    // from the side it looks at (a thin surface's back, or none).
                    let visible = k == j
                        || ((c > 0.0 || (c < 0.0 && thin)) && {
                            *rays += 1;
                            let side = if c > 0.0 { n_f } else { -n_f };
                            !world.occluded(offset_origin(x, side), v)
                        });
                    let g = if visible { c / v.z } else { 0.0 };
                    scratch.g[k] = g;
                    total += g.abs();
                    any_back |= g < 0.0;
                }
                front = radiance_from(world, pass, x, n_f, material, &mut rng, rays);
                if any_back {
                    back = radiance_from(world, pass, x, -n_f, material, &mut rng, rays);
                }
            }
        }
        for (k, &g) in scratch.g.iter().enumerate() {
            let (w, l) = if total > 0.0 && g != 0.0 {
                (
                    k_dirs as f32 * g.abs() / total,
                    if g > 0.0 { &front } else { &back },
                )
            } else {
                (0.0, &front)
            };
            let wb = w as f64 - 1.0;
            sums[slot(k, SUM_B, n)] += wb;
            sums[slot(k, SUM_BB, n)] += wb * wb;
            for (b, &lb) in l.iter().enumerate().take(n) {
                let a = (lb * w) as f64;
                let i = slot(k, sum_a(b), n);
                sums[i] += a;
                sums[i + 1] += a * a;
                sums[i + 2] += a * wb;
            }
        }
    }
}
