//! The directional-BRF sensor (docs/PHYSICS_CHOICES.md, "Directional BRF"): forward sun and sky
//! photons from the cells of the tile's top, each vertex connected to every view direction with
//! a shadow ray toward the viewer; per-cell sums of every direction and band.

use crate::trace::{Traced, World};
use glam::Vec3;
use std::ops::Range;
use sylva_optics::estimator::next_segment;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::{photon_start, view_connection};
use sylva_optics::surface::{facing_normal, offset_origin, sample_cosine};
use sylva_optics::{Bands, MAX_BANDS};
use sylva_render::{Pass, PassView};

/// Per-sample accumulators of one cell, reused across its samples.
pub(crate) struct Scratch {
    sun: Vec<Bands<f32>>,
    sky: Vec<Bands<f32>>,
}

impl Scratch {
    /// Accumulators for `k` directions.
    pub(crate) fn new(k: usize) -> Scratch {
        Scratch {
            sun: vec![[0.0; MAX_BANDS]; k],
            sky: vec![[0.0; MAX_BANDS]; k],
        }
    }
}

/// Index of the sum of direction `k`, band `b` in a cell's sums (the sum of squares follows it).
#[inline]
pub(crate) fn slot(k: usize, b: usize, n_bands: usize) -> usize {
    2 * (k * n_bands + b)
}

/// Renders samples `samples` of cell (`col`, `row`) for the directions `views` (the
/// consecutive views of one brf sensor, which share `stream` and `grid`), adding each sample's
/// value per direction and band, (acc_sun + acc_sky) / π, and its square to `sums` at
/// [`slot`]. Adds the rays traced to `rays`.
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
    let mut e_sun = [0.0f32; MAX_BANDS];
    let mut e_sky = [0.0f32; MAX_BANDS];
    for b in 0..n {
        if !pass.thermal[b] {
            e_sun[b] = pass.direct_fraction[b];
            e_sky[b] = 1.0 - pass.direct_fraction[b];
        }
    }
    for sample in samples {
        let mut rng = Rng::new(pass.seed_key, first.stream, cell, sample);
        for a in scratch.sun.iter_mut().chain(scratch.sky.iter_mut()) {
            *a = [0.0; MAX_BANDS];
        }
        // 1–2: the sun photon.
        let (u, v) = (rng.next_f32(), rng.next_f32());
        let o = photon_start(&grid, col, row, u, v, &pass.prism);
        photon(
            world,
            pass,
            views,
            o,
            -pass.to_sun,
            &e_sun,
            &mut rng,
            &mut scratch.sun,
            rays,
        );
        // 3–4: the sky photon.
        let (u, v) = (rng.next_f32(), rng.next_f32());
        let o = photon_start(&grid, col, row, u, v, &pass.prism);
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let d = sample_cosine(-Vec3::Z, u1, u2);
        photon(
            world,
            pass,
            views,
            o,
            d,
            &e_sky,
            &mut rng,
            &mut scratch.sky,
            rays,
        );
        for k in 0..views.len() {
            for b in 0..n {
                let x = ((scratch.sun[k][b] + scratch.sky[k][b]) / std::f32::consts::PI) as f64;
                let i = slot(k, b, n);
                sums[i] += x;
                sums[i + 1] += x * x;
            }
        }
    }
}

/// One forward photon of horizontal flux `e` per unit area from `o` along `d`: at every vertex
/// the connection to each direction of `views`, in view order, adds e · β · w to `acc[k]`
/// where the shadow ray toward the viewer escapes; then the continuation, as in the backward
/// loop (no sun term, no emission, no sky term).
#[allow(clippy::too_many_arguments)]
#[inline]
fn photon(
    world: &World,
    pass: &Pass,
    views: &[PassView],
    mut o: Vec3,
    mut d: Vec3,
    e: &Bands<f32>,
    rng: &mut Rng,
    acc: &mut [Bands<f32>],
    rays: &mut u64,
) {
    let n = pass.n_bands;
    let mut beta = [1.0f32; MAX_BANDS];
    let mut w = [0.0f32; MAX_BANDS];
    for depth in 0..pass.max_depth {
        *rays += 1;
        let Traced::Hit {
            x,
            n_geom,
            material,
        } = world.trace(o, d)
        else {
            break;
        };
        let m = &pass.materials[material as usize];
        let n_f = facing_normal(n_geom, d);
        for (k, view) in views.iter().enumerate() {
            let v = view.to_sensor;
            if let Some(side) = view_connection(&m.optics, n, n_f, v, &mut w) {
                *rays += 1;
                if !world.occluded(offset_origin(x, side), v) {
                    for b in 0..n {
                        acc[k][b] += e[b] * beta[b] * w[b];
                    }
                }
            }
        }
        let Some((o_next, d_next)) = next_segment(
            &m.optics,
            n,
            x,
            n_f,
            depth,
            pass.min_depth,
            pass.max_depth,
            rng,
            &mut beta,
        ) else {
            break;
        };
        (o, d) = (o_next, d_next);
    }
}
