//! One pixel sample (docs/PHYSICS_CHOICES.md, "One sample" and "Cameras"), line for line, and
//! the per-pixel loop that sums samples in sample order.
//!
//! Every physical quantity comes from `sylva_optics`; this file only orders the calls, draws the
//! random numbers in the documented order and keeps the books.

use crate::trace::{Traced, World};
use std::ops::Range;
use sylva_optics::estimator::next_segment;
use sylva_optics::rng::Rng;
use sylva_optics::sensor::{camera_start, ortho_start, Fisheye};
use sylva_optics::surface::{facing_normal, offset_origin, sun_bsdf};
use sylva_optics::{Bands, MAX_BANDS};
use sylva_render::{Pass, PassCamera, PassView};

/// Sums of one pixel's samples in every band, accumulated in sample order in `f64`, kept across
/// rounds (samples [done, total) add to them).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PixelSums {
    pub(crate) sum: [f64; MAX_BANDS],
    pub(crate) sum_sq: [f64; MAX_BANDS],
    /// Fisheye only: samples that escaped to the sky (the gap indicator's sum, and its square's).
    pub(crate) gaps: f64,
    pub(crate) nodata: bool,
}

impl PixelSums {
    /// Empty sums of pixel (`col`, `row`) of `view`; a fisheye pixel whose centre lies outside
    /// the image circle starts (and stays) no-data and is never traced.
    pub(crate) fn new(view: &PassView, col: u32, row: u32) -> PixelSums {
        let nodata = match &view.camera {
            PassCamera::Fisheye(f) => f.pixel_axis_angle(col, row).is_none(),
            _ => false,
        };
        PixelSums {
            sum: [0.0; MAX_BANDS],
            sum_sq: [0.0; MAX_BANDS],
            gaps: 0.0,
            nodata,
        }
    }
}

/// How a backward path from a sensor ended.
enum PathEnd {
    /// The radiance it carried.
    Done(Bands<f32>),
    /// The primary ray (depth 0) escaped through the top.
    Escaped,
    /// The primary ray (depth 0) was lost through the bottom.
    Lost,
}

/// Renders samples `samples` of pixel (`col`, `row`) of `view` (an image camera, not `Brf`),
/// in order, adding to `out`. Adds the rays traced to `rays`. A pixel with a no-data sample
/// stops there (its value is NaN whatever follows), in this round and every later one.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_pixel(
    world: &World,
    pass: &Pass,
    view: &PassView,
    col: u32,
    row: u32,
    samples: Range<u32>,
    out: &mut PixelSums,
    rays: &mut u64,
) {
    if out.nodata {
        return;
    }
    let pixel = row * view.grid.width + col;
    let n = pass.n_bands;
    for sample in samples {
        let mut rng = Rng::new(pass.seed_key, view.stream, pixel, sample);
        let s = match &view.camera {
            PassCamera::Ortho => ortho_sample(world, pass, view, col, row, &mut rng, rays),
            PassCamera::Pinhole(cam) => {
                let (u, v) = (rng.next_f32(), rng.next_f32());
                let d = cam.ray_dir(col, row, u, v);
                camera_start(cam.position, d, &pass.prism, pass.periodic).and_then(|o| {
                    match path(world, pass, o, d, &mut rng, rays) {
                        PathEnd::Done(l) => Some(l),
                        PathEnd::Escaped | PathEnd::Lost => None,
                    }
                })
            }
            PassCamera::Fisheye(fish) => {
                let (l, gap) = fisheye_sample(world, pass, fish, col, row, &mut rng, rays);
                if gap {
                    out.gaps += 1.0;
                }
                Some(l)
            }
            // Brf views are rendered by `crate::brf`; never reached through here.
            PassCamera::Brf => None,
        };
        // A black surround turns a primary ray that meets no surface into radiance 0.
        let s = s.or_else(|| pass.surround_black.then_some([0.0f32; MAX_BANDS]));
        match s {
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
}

/// One orthographic sample's radiance per band, or `None` when the sample is no-data.
#[inline]
fn ortho_sample(
    world: &World,
    pass: &Pass,
    view: &PassView,
    col: u32,
    row: u32,
    rng: &mut Rng,
    rays: &mut u64,
) -> Option<Bands<f32>> {
    let (u, v) = (rng.next_f32(), rng.next_f32());
    let p = view.grid.cell_point(col, row, u, v);
    let o = ortho_start(p, view.to_sensor, &pass.prism, pass.periodic)?;
    match path(world, pass, o, -view.to_sensor, rng, rays) {
        PathEnd::Done(l) => Some(l),
        PathEnd::Escaped | PathEnd::Lost => None,
    }
}

/// One fisheye sample: its radiance per band and whether it is a gap (the ray escaped to the
/// sky without meeting a surface). A sample never makes the pixel no-data.
#[inline]
fn fisheye_sample(
    world: &World,
    pass: &Pass,
    fish: &Fisheye,
    col: u32,
    row: u32,
    rng: &mut Rng,
    rays: &mut u64,
) -> (Bands<f32>, bool) {
    let (u, v) = (rng.next_f32(), rng.next_f32());
    // A jittered point outside the circle falls back to the pixel centre (no extra draw); the
    // centre is inside, or the pixel would be no-data and not traced.
    let d = fish
        .ray_dir(col, row, u, v)
        .or_else(|| fish.ray_dir(col, row, 0.5, 0.5))
        .expect("pixels whose centre lies outside the circle are no-data and never traced");
    let sky = || {
        let mut l = [0.0f32; MAX_BANDS];
        l[..pass.n_bands].copy_from_slice(&pass.sky_radiance[..pass.n_bands]);
        l
    };
    let Some(o) = camera_start(fish.position, d, &pass.prism, pass.periodic) else {
        return (sky(), true);
    };
    match path(world, pass, o, d, rng, rays) {
        PathEnd::Done(l) => (l, false),
        PathEnd::Escaped => (sky(), true),
        PathEnd::Lost => ([0.0f32; MAX_BANDS], false),
    }
}

/// The backward path loop from `o` along `d` (docs/PHYSICS_CHOICES.md, "One sample"), drawing
/// from `rng` after the start's draws. A primary ray that escapes or is lost is reported as
/// such (each camera has its own rule for it).
#[inline]
fn path(
    world: &World,
    pass: &Pass,
    o: glam::Vec3,
    d: glam::Vec3,
    rng: &mut Rng,
    rays: &mut u64,
) -> PathEnd {
    *rays += 1;
    match world.trace(o, d) {
        Traced::Hit {
            x,
            n_geom,
            material,
        } => PathEnd::Done(radiance_from(
            world,
            pass,
            x,
            facing_normal(n_geom, d),
            material,
            rng,
            rays,
        )),
        Traced::Escaped => PathEnd::Escaped,
        Traced::Lost => PathEnd::Lost,
    }
}

/// The radiance leaving the depth-0 vertex `x` (material `material`) on the side of facing
/// normal `n_f`: the path loop of "One sample" from its first vertex on (sun term, emission,
/// continuation; sky on escape), drawing from `rng`. Lambertian surfaces make it the same for
/// every direction on that side, which the directional-BRF sensor relies on.
#[inline]
pub(crate) fn radiance_from(
    world: &World,
    pass: &Pass,
    mut x: glam::Vec3,
    mut n_f: glam::Vec3,
    mut material: u32,
    rng: &mut Rng,
    rays: &mut u64,
) -> Bands<f32> {
    let n = pass.n_bands;
    let mut beta = [1.0f32; MAX_BANDS];
    let mut l = [0.0f32; MAX_BANDS];
    let mut depth = 0;
    loop {
        let m = &pass.materials[material as usize];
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
        let Some((o, d)) = next_segment(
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
        depth += 1;
        *rays += 1;
        match world.trace(o, d) {
            Traced::Hit {
                x: x_next,
                n_geom,
                material: m_next,
            } => {
                (x, n_f, material) = (x_next, facing_normal(n_geom, d), m_next);
            }
            Traced::Escaped => {
                for b in 0..n {
                    l[b] += beta[b] * pass.sky_radiance[b];
                }
                break;
            }
            Traced::Lost => break,
        }
    }
    l
}
