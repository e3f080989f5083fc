//! Sampling leaf inclinations from a leaf angle distribution (LAD).
//!
//! Every distribution is sampled exactly by inverting its cumulative distribution: closed forms
//! for de Wit's planophile, erectophile and uniform, and the closed-form CDF (in cos θ) of
//! Campbell's ellipsoidal distribution, inverted by safeguarded Newton iterations.

use super::Lad;
use crate::{Error, Result};
use std::f64::consts::{FRAC_PI_2, PI};

/// Smallest and largest Campbell parameter x searched for a mean inclination.
const X_RANGE: [f64; 2] = [0.01, 100.0];

/// A prepared inclination sampler (the ellipsoidal parameter solved once).
#[derive(Clone, Copy, Debug)]
pub(crate) enum InclinationSampler {
    Spherical,
    Planophile,
    Erectophile,
    Uniform,
    Horizontal,
    Vertical,
    Ellipsoidal(Campbell),
}

impl InclinationSampler {
    /// Prepares the sampler; an ellipsoidal mean inclination is converted to Campbell's x.
    pub(crate) fn new(lad: Lad) -> Result<Self> {
        Ok(match lad {
            Lad::Spherical => Self::Spherical,
            Lad::Planophile => Self::Planophile,
            Lad::Erectophile => Self::Erectophile,
            Lad::Uniform => Self::Uniform,
            Lad::Horizontal => Self::Horizontal,
            Lad::Vertical => Self::Vertical,
            Lad::MeanInclination(deg) => {
                Self::Ellipsoidal(Campbell::new(campbell_x_for_mean_inclination(deg)?))
            }
        })
    }

    /// The leaf inclination θ ∈ [0, π/2] (radians, angle of the normal from the zenith) for a
    /// uniform number `u` ∈ [0, 1).
    pub(crate) fn inclination(&self, u: f64) -> f64 {
        match self {
            Self::Spherical => (1.0 - u).clamp(0.0, 1.0).acos(),
            // F(θ) = (2θ + sin 2θ)/π.
            Self::Planophile => invert_monotone(
                |t| (2.0 * t + (2.0 * t).sin()) / PI - u,
                |t| 4.0 * t.cos().powi(2) / PI,
                0.0,
                FRAC_PI_2,
            ),
            // F(θ) = (2θ − sin 2θ)/π.
            Self::Erectophile => invert_monotone(
                |t| (2.0 * t - (2.0 * t).sin()) / PI - u,
                |t| 4.0 * t.sin().powi(2) / PI,
                0.0,
                FRAC_PI_2,
            ),
            Self::Uniform => u * FRAC_PI_2,
            Self::Horizontal => 0.0,
            Self::Vertical => FRAC_PI_2,
            Self::Ellipsoidal(c) => c.sample_cos(u).clamp(0.0, 1.0).acos(),
        }
    }
}

/// Solves f(t) = 0 for increasing f on [lo, hi] by Newton steps kept inside a shrinking bracket.
fn invert_monotone(f: impl Fn(f64) -> f64, df: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    let mut t = 0.5 * (lo + hi);
    for _ in 0..100 {
        let v = f(t);
        if v > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let d = df(t);
        let newton = t - v / d;
        let next = if d > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() < 1e-14 || hi - lo < 1e-14 {
            return next;
        }
        t = next;
    }
    t
}

/// Campbell's ellipsoidal LAD with parameter x (horizontal over vertical semi-axis; x = 1 is
/// spherical, x > 1 planophile, x < 1 erectophile). In μ = cos θ its density is
/// p(μ) ∝ 1 / (x² + (1 − x²) μ²)² on [0, 1].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Campbell {
    a: f64,
    b: f64,
    total: f64,
}

impl Campbell {
    pub(crate) fn new(x: f64) -> Self {
        let a = x * x;
        let b = 1.0 - x * x;
        let mut c = Campbell { a, b, total: 1.0 };
        c.total = c.primitive(1.0);
        c
    }

    /// ∫₀^μ dμ' / (a + b μ'²)², in closed form.
    fn primitive(&self, mu: f64) -> f64 {
        let (a, b) = (self.a, self.b);
        let inner = if b.abs() < 1e-9 {
            mu / a - b * mu.powi(3) / (3.0 * a * a)
        } else if b > 0.0 {
            (mu * (b / a).sqrt()).atan() / (a * b).sqrt()
        } else {
            (mu * (-b / a).sqrt()).atanh() / (-a * b).sqrt()
        };
        mu / (2.0 * a * (a + b * mu * mu)) + inner / (2.0 * a)
    }

    fn density(&self, mu: f64) -> f64 {
        1.0 / (self.a + self.b * mu * mu).powi(2) / self.total
    }

    /// μ = cos θ for a uniform `u` ∈ [0, 1), so that θ = acos μ has CDF u (θ grows with u).
    pub(crate) fn sample_cos(&self, u: f64) -> f64 {
        // P(θ ≤ t) = P(μ ≥ cos t) = u  ⇔  P(μ ≤ m) = 1 − u.
        invert_monotone(
            |m| self.primitive(m) / self.total - (1.0 - u),
            |m| self.density(m),
            0.0,
            1.0,
        )
    }
}

/// Mean inclination (radians) of Campbell's distribution with parameter x, by Simpson's rule
/// in θ with g(θ) ∝ sin θ / (cos²θ + x² sin²θ)².
pub(crate) fn campbell_mean_inclination(x: f64) -> f64 {
    let n = 4096;
    let h = FRAC_PI_2 / n as f64;
    let g = |t: f64| t.sin() / (t.cos().powi(2) + x * x * t.sin().powi(2)).powi(2);
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..=n {
        let t = i as f64 * h;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        num += w * t * g(t);
        den += w * g(t);
    }
    num / den
}

/// Campbell's x whose mean inclination equals `mean_deg`, by bisection on ln x.
///
/// # Errors
/// A mean inclination that is not finite or lies outside what x ∈ [0.01, 100] can represent
/// (about 1° to 89°); horizontal and vertical have their own LAD names.
pub(crate) fn campbell_x_for_mean_inclination(mean_deg: f64) -> Result<f64> {
    let target = mean_deg.to_radians();
    let hi_mean = campbell_mean_inclination(X_RANGE[0]);
    let lo_mean = campbell_mean_inclination(X_RANGE[1]);
    if !mean_deg.is_finite() || target < lo_mean || target > hi_mean {
        return Err(Error::Invalid(format!(
            "mean_inclination {mean_deg}° is outside the range of the ellipsoidal leaf angle \
             distribution ({:.2}° to {:.2}°); use `horizontal` or `vertical` for the extremes",
            lo_mean.to_degrees(),
            hi_mean.to_degrees()
        )));
    }
    // The mean inclination decreases as x grows.
    let (mut lo, mut hi) = (X_RANGE[0].ln(), X_RANGE[1].ln());
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if campbell_mean_inclination(mid.exp()) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((0.5 * (lo + hi)).exp())
}
