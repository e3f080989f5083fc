//! Bi-Lambertian surfaces (PHYSICS.md, "Surfaces" and "Estimator", steps 1 and 2).

use crate::{Bands, MAX_BANDS};
use glam::Vec3;

/// Reflectance ρ and transmittance τ of a material in one band (ρ, τ ≥ 0, ρ + τ ≤ 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Optics {
    /// Hemispherical reflectance ρ of either face (BRDF ρ/π).
    pub reflectance: f32,
    /// Hemispherical transmittance τ to the other face (BTDF τ/π); 0 is opaque.
    pub transmittance: f32,
}

impl Optics {
    /// Emissivity ε = 1 − ρ − τ (Kirchhoff; PHYSICS.md, "Thermal bands").
    pub fn emissivity(&self) -> f32 {
        (1.0 - self.reflectance - self.transmittance).max(0.0)
    }
}

/// The lobe a path continues into at a hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lobe {
    /// Back into the hemisphere of the facing normal.
    Reflect,
    /// Through to the other side.
    Transmit,
}

/// Probability of choosing reflection: p = Σ ρ_b / Σ (ρ_b + τ_b) over the `n` bands of the pass
/// (PHYSICS.md, Estimator, step 2). Returns 0 when the surface is black in every band.
pub fn reflect_probability(optics: &Bands<Optics>, n: usize) -> f32 {
    let mut sr = 0.0f32;
    let mut st = 0.0f32;
    for o in optics.iter().take(n) {
        sr += o.reflectance;
        st += o.transmittance;
    }
    let total = sr + st;
    if total > 0.0 {
        sr / total
    } else {
        0.0
    }
}

/// Chooses the continuation lobe with the uniform number `u` in [0, 1) and multiplies the
/// throughput `beta` by the lobe's weight (ρ_b / p or τ_b / (1 − p)). Returns `None` when the
/// surface absorbs everything in every band (the path ends).
pub fn choose_lobe(
    optics: &Bands<Optics>,
    n: usize,
    u: f32,
    beta: &mut Bands<f32>,
) -> Option<Lobe> {
    let mut sr = 0.0f32;
    let mut st = 0.0f32;
    for o in optics.iter().take(n) {
        sr += o.reflectance;
        st += o.transmittance;
    }
    let total = sr + st;
    if total <= 0.0 {
        return None;
    }
    let p = sr / total;
    if u < p {
        for b in 0..n {
            beta[b] *= optics[b].reflectance / p;
        }
        Some(Lobe::Reflect)
    } else {
        let q = 1.0 - p;
        for b in 0..n {
            beta[b] *= optics[b].transmittance / q;
        }
        Some(Lobe::Transmit)
    }
}

/// The sun term's BSDF value per band for cosine `c = n_f · s` (PHYSICS.md, Estimator, step 1):
/// ρ_b/π when `c > 0`, τ_b/π when `c < 0`. Returns the factors and |c|.
pub fn sun_bsdf(optics: &Bands<Optics>, n: usize, c: f32) -> (Bands<f32>, f32) {
    let mut f = [0.0f32; MAX_BANDS];
    let inv_pi = std::f32::consts::FRAC_1_PI;
    if c > 0.0 {
        for b in 0..n {
            f[b] = optics[b].reflectance * inv_pi;
        }
        (f, c)
    } else {
        for b in 0..n {
            f[b] = optics[b].transmittance * inv_pi;
        }
        (f, -c)
    }
}

/// A cosine-weighted direction in the hemisphere around unit `n` from uniform `u1, u2` in [0, 1)
/// (Malley's method: uniform on the disc, projected up). Its pdf is cos θ / π.
pub fn sample_cosine(n: Vec3, u1: f32, u2: f32) -> Vec3 {
    let r = u1.sqrt();
    let phi = std::f32::consts::TAU * u2;
    let (sp, cp) = phi.sin_cos();
    let x = r * cp;
    let y = r * sp;
    let z = (1.0 - u1).max(0.0).sqrt();
    let (t, b) = crate::frame::basis(n);
    (t * x + b * y + n * z).normalize()
}

/// Relative size of the origin offset that keeps a new ray off the surface it leaves.
pub const OFFSET_SCALE: f32 = 2e-6;

/// The origin of a ray leaving surface point `x` into the side of unit normal `n`: `x` moved
/// along `n` by OFFSET_SCALE · (1 + max |coordinate|) metres (about 0.2 mm at 100 m from the
/// origin, well above `f32` rounding there). Rays then start at t = 0.
pub fn offset_origin(x: Vec3, n: Vec3) -> Vec3 {
    x + n * (OFFSET_SCALE * (1.0 + max_abs(x)))
}

/// Above this ratio of a hit's reach |o|∞ + t to 1 + |x|∞, the point x = o + d·t is re-intersected
/// ([`refine_back`]).
pub const REFINE_RATIO: f32 = 2.0;

/// How far back along the ray a hit at `x = o + d·t` is re-intersected, or `None` when `x` is
/// already as precise as [`offset_origin`] needs.
///
/// The rounding error of `x` grows with the ray's reach |o|∞ + t (`t` is an `f32` distance),
/// while the origin offset covers only a few f32 ulps of |x|∞. After a long ray ends near the
/// local origin (a nadir ray falling 1000 m from the top of a tall prism to the ground at
/// (0.5, 0.5, 0)), x lies up to ulp(1000 m) = 6e-5 m from the surface, beyond the 3e-6 m offset,
/// and the next ray starts behind the surface. So when the reach exceeds [`REFINE_RATIO`] ·
/// (1 + |x|∞), the tracer intersects again from `x − d·back` over `(0, 2·back]`, where
/// `back` = OFFSET_SCALE · (1 + reach) clears that error; the new point's error is then of the
/// order of |x|∞'s own rounding (docs/PHYSICS_CHOICES.md, "Tracing inside the periodic prism").
pub fn refine_back(o: Vec3, t: f32, x: Vec3) -> Option<f32> {
    let reach = max_abs(o) + t;
    if reach <= REFINE_RATIO * (1.0 + max_abs(x)) {
        return None;
    }
    let back = OFFSET_SCALE * (1.0 + reach);
    (back < t).then_some(back)
}

/// The largest absolute coordinate.
fn max_abs(v: Vec3) -> f32 {
    v.x.abs().max(v.y.abs()).max(v.z.abs())
}

/// The facing normal: the unit geometric normal `n_geom` flipped toward the incoming ray, whose
/// direction of travel is `d` (PHYSICS.md, "Surfaces").
pub fn facing_normal(n_geom: Vec3, d: Vec3) -> Vec3 {
    if n_geom.dot(d) > 0.0 {
        -n_geom
    } else {
        n_geom
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optics(r: f32, t: f32) -> Bands<Optics> {
        let mut o = [Optics::default(); MAX_BANDS];
        o[0] = Optics {
            reflectance: r,
            transmittance: t,
        };
        o
    }

    #[test]
    fn single_band_weight_is_rho_plus_tau() {
        let o = optics(0.45, 0.3);
        for u in [0.1f32, 0.9] {
            let mut beta = [1.0f32; MAX_BANDS];
            choose_lobe(&o, 1, u, &mut beta).expect("not black");
            assert!((beta[0] - 0.75).abs() < 1e-6);
        }
    }

    #[test]
    fn black_surface_ends_the_path() {
        let mut beta = [1.0f32; MAX_BANDS];
        assert_eq!(choose_lobe(&optics(0.0, 0.0), 1, 0.5, &mut beta), None);
    }

    #[test]
    fn cosine_samples_have_mean_cosine_two_thirds() {
        // E[cos θ] under pdf cos θ/π is 2/3; E[cos² θ] is 1/2.
        let n = Vec3::new(0.2, -0.3, 0.9).normalize();
        let mut rng = crate::rng::Rng::new(1, 2, 3, 4);
        let m = 200_000;
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..m {
            let d = sample_cosine(n, rng.next_f32(), rng.next_f32());
            let c = d.dot(n) as f64;
            assert!(c >= -1e-6);
            s1 += c;
            s2 += c * c;
        }
        let mean = s1 / m as f64;
        let se = ((s2 / m as f64 - mean * mean) / m as f64).sqrt();
        assert!((mean - 2.0 / 3.0).abs() < 4.0 * se, "mean {mean} se {se}");
    }

    #[test]
    fn only_a_hit_reached_from_far_is_refined_and_back_clears_its_rounding() {
        // Rays whose reach is within twice 1 + |x|∞: x is as precise as its offset.
        assert_eq!(
            refine_back(Vec3::new(15.0, 5.0, 10.0), 10.0, Vec3::new(15.0, 5.0, 0.0)),
            None
        );
        assert_eq!(
            refine_back(
                Vec3::new(900.0, 0.0, 30.0),
                30.0,
                Vec3::new(900.0, 0.0, 0.0)
            ),
            None
        );
        // A ray from 30 m up to the ground 5 m from the origin is not (CPU trace tests:
        // self-shadowing starts near a reach of 9 · (1 + |x|∞)).
        assert!(refine_back(Vec3::new(5.0, 5.0, 30.0), 30.0, Vec3::new(5.0, 5.0, 0.0)).is_some());
        // A nadir ray falling 1006 m to the ground near the origin: x may be ulp(1006) = 6.1e-5
        // off, far more than its offset there (2e-6 · 1.5 = 3e-6), so it is refined from
        // farther back than that.
        let back = refine_back(
            Vec3::new(0.5, 0.5, 1006.0),
            1006.0,
            Vec3::new(0.5, 0.5, 0.0),
        )
        .expect("refined");
        assert!(back > 8.0 * 6.1e-5 && back < 0.01, "{back}");
        // Never from behind the ray's own origin.
        assert_eq!(
            refine_back(Vec3::new(1e4, 0.0, 0.0), 1e-6, Vec3::ZERO),
            None
        );
    }

    #[test]
    fn cosine_sampling_passes_chi_square_over_zenith_rings() {
        // Ring k of 10 equal-probability bins in cos² θ: each gets 1/10 of the samples.
        let mut rng = crate::rng::Rng::new(9, 0, 0, 0);
        let m = 100_000usize;
        let mut bins = [0usize; 10];
        for _ in 0..m {
            let d = sample_cosine(Vec3::Z, rng.next_f32(), rng.next_f32());
            let k = ((1.0 - d.z * d.z) * 10.0).floor().clamp(0.0, 9.0) as usize;
            bins[k] += 1;
        }
        let e = m as f64 / 10.0;
        let chi2: f64 = bins.iter().map(|&o| (o as f64 - e).powi(2) / e).sum();
        // 9 degrees of freedom: P(χ² > 27.9) = 0.001.
        assert!(chi2 < 27.9, "chi2 {chi2} bins {bins:?}");
    }
}
