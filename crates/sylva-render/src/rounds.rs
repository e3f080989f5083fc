//! Sampling in rounds toward a target standard error (issue 9, "Target error"), and the
//! fisheye's gap-fraction rings. Both backends call [`next_round`] between rounds, so they stop
//! at the same sample counts for the same images.
//!
//! Rounds double the samples per pixel (spp, 2 spp, 4 spp, … capped at `max_spp`). Samples
//! keep their indices across rounds, so a render that stops after k rounds equals, sample for
//! sample, a render of that many spp without a target.

use crate::{BandImage, Pass, PassView, StderrTarget};
use sylva_optics::sensor::Fisheye;
use sylva_optics::thermal::PlanckTable;

/// The Planck table of each thermal band of the pass (`None` for reflective bands): what
/// [`achieved_error_in`] needs to express errors in kelvin.
pub fn thermal_tables(pass: &Pass) -> Vec<Option<PlanckTable>> {
    pass.spec
        .bands
        .iter()
        .map(crate::Band::planck_table)
        .collect()
}

/// The standard error of each band of a view in its target's unit — BRF (π · radiance) in
/// reflective bands, brightness temperature (K) in thermal bands — for the image mean or, with
/// `per_pixel`, the largest over valid pixels. NaN where the band has no valid pixel.
pub fn achieved_error(pass: &Pass, bands: &[BandImage], per_pixel: bool) -> Vec<f64> {
    achieved_error_in(&thermal_tables(pass), bands, per_pixel)
}

/// [`achieved_error`] with the thermal bands' tables given (`tables[b]` is `Some` for a
/// thermal band), for callers that hold no `Pass` (the output writer).
pub fn achieved_error_in(
    tables: &[Option<PlanckTable>],
    bands: &[BandImage],
    per_pixel: bool,
) -> Vec<f64> {
    bands
        .iter()
        .enumerate()
        .map(|(b, img)| {
            let table = tables.get(b).and_then(Option::as_ref);
            let in_unit = |mean: f64, se: f64| match table {
                Some(t) => t.temperature_stderr(mean, se),
                None => std::f64::consts::PI * se,
            };
            if per_pixel {
                let mut worst = f64::NAN;
                for (m, e) in img.mean.iter().zip(&img.stderr) {
                    if m.is_finite() {
                        let v = in_unit(*m as f64, *e as f64);
                        if v.is_nan() || worst.is_nan() || v > worst {
                            worst = v;
                        }
                    }
                }
                worst
            } else {
                let (m, se) = img.image_mean();
                if m.is_finite() {
                    in_unit(m, se)
                } else {
                    f64::NAN
                }
            }
        })
        .collect()
}

/// Whether every band with a target in its unit has reached it.
pub fn target_met(pass: &Pass, target: &StderrTarget, bands: &[BandImage]) -> bool {
    let tables = thermal_tables(pass);
    let err = achieved_error_in(&tables, bands, target.per_pixel);
    target_met_in(target, &tables, &err)
}

/// [`target_met`] from achieved errors `err` (in the unit of each band's target); a band
/// without valid pixels (NaN) counts as met, since more samples cannot improve it.
pub fn target_met_in(target: &StderrTarget, tables: &[Option<PlanckTable>], err: &[f64]) -> bool {
    err.iter().enumerate().all(|(b, &e)| {
        let t = if tables.get(b).is_some_and(Option::is_some) {
            target.bt_k
        } else {
            target.brf
        };
        t.is_none_or(|t| e.is_nan() || e <= t)
    })
}

/// After `done` samples per pixel with images `bands`, the total spp of the next round, or
/// `None` to stop: no target, the target met (checked from 2 spp on, when a variance exists)
/// or `max_spp` reached.
pub fn next_round(pass: &Pass, view: &PassView, bands: &[BandImage], done: u32) -> Option<u32> {
    let target = view.target?;
    if done >= target.max_spp {
        return None;
    }
    if done >= 2 && target_met(pass, &target, bands) {
        return None;
    }
    Some(done.saturating_mul(2).max(done + 1).min(target.max_spp))
}

/// One zenith ring of a fisheye image's gap fractions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GapRing {
    /// Inner edge, angle from the optical axis (degrees).
    pub zenith_lo_deg: f64,
    /// Outer edge (degrees).
    pub zenith_hi_deg: f64,
    /// Pixels whose centres fall in the ring.
    pub pixels: u64,
    /// Mean gap fraction of those pixels.
    pub gap_fraction: f64,
    /// Its standard error, sqrt(Σ σ²) / pixels.
    pub stderr: f64,
}

/// The gap fraction per ring of equal angular width over the fisheye's field of view, from a
/// fisheye view's [`crate::ViewImage::gap`] image (pixels by their centre's angle).
pub fn gap_rings(fish: &Fisheye, rings: u32, gap: &BandImage) -> Vec<GapRing> {
    let rings = rings.max(1);
    let width = fish.half_fov as f64 / rings as f64;
    let mut sum = vec![0.0f64; rings as usize];
    let mut var = vec![0.0f64; rings as usize];
    let mut count = vec![0u64; rings as usize];
    for row in 0..fish.size {
        for col in 0..fish.size {
            let Some(a) = fish.pixel_axis_angle(col, row) else {
                continue;
            };
            let i = (row * fish.size + col) as usize;
            let (m, e) = (gap.mean[i], gap.stderr[i]);
            if !m.is_finite() {
                continue;
            }
            let k = ((a as f64 / width) as usize).min(rings as usize - 1);
            sum[k] += m as f64;
            var[k] += (e as f64) * (e as f64);
            count[k] += 1;
        }
    }
    (0..rings as usize)
        .map(|k| {
            let n = count[k];
            GapRing {
                zenith_lo_deg: (k as f64 * width).to_degrees(),
                zenith_hi_deg: ((k + 1) as f64 * width).to_degrees(),
                pixels: n,
                gap_fraction: if n > 0 { sum[k] / n as f64 } else { f64::NAN },
                stderr: if n > 0 {
                    var[k].sqrt() / n as f64
                } else {
                    f64::NAN
                },
            }
        })
        .collect()
}
