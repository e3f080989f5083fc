//! One pixel sample (docs/PHYSICS_CHOICES.md, "One sample"), line for line, and the per-tile
//! loop that sums samples in sample order.
//!
//! Every physical quantity comes from `sylva_optics`; this file only orders the calls, draws the
//! random numbers in the documented order and keeps the books.

use crate::trace::{Traced, World};
use sylva_optics::estimator::roulette;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::ortho_start;
use sylva_optics::surface::{
    choose_lobe, facing_normal, offset_origin, sample_cosine, sun_bsdf, Lobe,
};
use sylva_optics::{Bands, MAX_BANDS};
use sylva_render::{Pass, PassView};

/// Sums of one pixel's samples in every band, accumulated in sample order in `f64`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PixelSums {
    pub(crate) sum: [f64; MAX_BANDS],
    pub(crate) sum_sq: [f64; MAX_BANDS],
    pub(crate) nodata: bool,
}

/// Renders pixel `(col, row)` of `view`: all its samples, in order. Adds the rays traced to
/// `rays`. A pixel with a no-data sample stops there (its value is NaN whatever follows).
pub(crate) fn render_pixel(
    world: &World,
    pass: &Pass,
    view: &PassView,
    col: u32,
    row: u32,
    rays: &mut u64,
) -> PixelSums {
    let pixel = row * view.grid.width + col;
    let mut out = PixelSums {
        sum: [0.0; MAX_BANDS],
        sum_sq: [0.0; MAX_BANDS],
        nodata: false,
    };
    let n = pass.n_bands;
    for sample in 0..view.spp {
        match radiance(world, pass, view, col, row, pixel, sample, rays) {
            Some(l) => {
                for (b, &lb) in l.iter().enumerate().take(n) {
                    let v = lb as f64;
                    out.sum[b] += v;
                    out.sum_sq[b] += v * v;
                }
            }
            None => {
                out.nodata = true;
                break;
            }
        }
    }
    out
}

/// One sample's radiance per band, or `None` when the sample is no-data.
#[allow(clippy::too_many_arguments)]
#[inline]
fn radiance(
    world: &World,
    pass: &Pass,
    view: &PassView,
    col: u32,
    row: u32,
    pixel: u32,
    sample: u32,
    rays: &mut u64,
) -> Option<Bands<f32>> {
    let n = pass.n_bands;
    let mut rng = Rng::new(pass.seed_key, view.stream, pixel, sample);
    let (u, v) = (rng.next_f32(), rng.next_f32());
    let p = view.grid.cell_point(col, row, u, v);
    let mut o = ortho_start(p, view.to_sensor, &pass.prism, pass.periodic)?;
    let mut d = -view.to_sensor;
    let mut beta = [1.0f32; MAX_BANDS];
    let mut l = [0.0f32; MAX_BANDS];
    for depth in 0..pass.max_depth {
        *rays += 1;
        let (x, n_geom, material) = match world.trace(o, d) {
            Traced::Hit {
                x,
                n_geom,
                material,
            } => (x, n_geom, material),
            Traced::Escaped => {
                if depth == 0 {
                    return None;
                }
                for b in 0..n {
                    l[b] += beta[b] * pass.sky_radiance[b];
                }
                break;
            }
            Traced::Lost => {
                if depth == 0 {
                    return None;
                }
                break;
            }
        };
        let m = &pass.materials[material as usize];
        let n_f = facing_normal(n_geom, d);
        let c = n_f.dot(pass.to_sun);
        let mut sunlit = false;
        if c > 0.0 || m.thin {
            let s_org = offset_origin(x, if c > 0.0 { n_f } else { -n_f });
            *rays += 1;
            sunlit = !world.occluded(s_org, pass.to_sun);
            if sunlit {
                let (f, abs_c) = sun_bsdf(&m.optics, n, c);
                for b in 0..n {
                    l[b] += beta[b] * f[b] * abs_c * pass.sun_irradiance[b];
                }
            }
        }
        let emission = if sunlit {
            &m.emission_sunlit
        } else {
            &m.emission_shaded
        };
        for b in 0..n {
            l[b] += beta[b] * emission[b];
        }
        if depth + 1 == pass.max_depth {
            break;
        }
        let Some(lobe) = choose_lobe(&m.optics, n, rng.next_f32(), &mut beta) else {
            break;
        };
        let n_out = if lobe == Lobe::Reflect { n_f } else { -n_f };
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        d = sample_cosine(n_out, u1, u2);
        o = offset_origin(x, n_out);
        if depth + 1 >= pass.min_depth && !roulette(&mut beta, n, rng.next_f32()) {
            break;
        }
    }
    Some(l)
}
