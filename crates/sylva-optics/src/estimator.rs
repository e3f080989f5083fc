//! Path-termination rules of the estimator (PHYSICS.md, "Estimator", step 3).

use crate::rng::Rng;
use crate::surface::{choose_lobe, offset_origin, sample_cosine, Lobe, Optics};
use crate::{Bands, Vec3};

/// Default depth after which Russian roulette starts.
pub const DEFAULT_MIN_DEPTH: u32 = 3;
/// Default hard maximum number of path vertices (reported in `run.json`).
pub const DEFAULT_MAX_DEPTH: u32 = 64;

/// Russian roulette on the throughput of the `n` bands with uniform `u` in [0, 1): the path
/// survives with probability q = min(1, max_b β_b), and then β is divided by q, which keeps the
/// estimate unbiased. Returns whether the path goes on.
pub fn roulette(beta: &mut Bands<f32>, n: usize, u: f32) -> bool {
    let mut q = 0.0f32;
    for &b in beta.iter().take(n) {
        q = q.max(b);
    }
    q = q.min(1.0);
    if q <= 0.0 || u >= q {
        return false;
    }
    let inv = 1.0 / q;
    for b in beta.iter_mut().take(n) {
        *b *= inv;
    }
    true
}

/// The step from a path vertex at `x` (facing normal `n_f`, the side the path arrived on) to
/// the next segment, shared by every sensor's backward paths: stop at `max_depth`; choose the lobe (updating β); draw a cosine
/// direction on its side; offset the origin; from depth + 1 ≥ `min_depth` play Russian
/// roulette. Random numbers in that order: lobe, u1, u2, roulette. Returns the next origin and
/// direction, or `None` when the path ends. Mirrored by `next_segment` in optics.glsl.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn next_segment(
    optics: &Bands<Optics>,
    n: usize,
    x: Vec3,
    n_f: Vec3,
    depth: u32,
    min_depth: u32,
    max_depth: u32,
    rng: &mut Rng,
    beta: &mut Bands<f32>,
) -> Option<(Vec3, Vec3)> {
    if depth + 1 == max_depth {
        return None;
    }
    let lobe = choose_lobe(optics, n, rng.next_f32(), beta)?;
    let n_out = if lobe == Lobe::Reflect { n_f } else { -n_f };
    let (u1, u2) = (rng.next_f32(), rng.next_f32());
    let d = sample_cosine(n_out, u1, u2);
    let o = offset_origin(x, n_out);
    if depth + 1 >= min_depth && !roulette(beta, n, rng.next_f32()) {
        return None;
    }
    Some((o, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roulette_is_unbiased_in_expectation() {
        let mut rng = crate::rng::Rng::new(3, 1, 4, 1);
        let n = 200_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let mut beta = [0.0f32; crate::MAX_BANDS];
            beta[0] = 0.3;
            beta[1] = 0.1;
            if roulette(&mut beta, 2, rng.next_f32()) {
                sum += beta[1] as f64;
            }
        }
        let mean = sum / n as f64;
        // Survivors carry 0.1/0.3 with probability 0.3: mean 0.1, sd of one draw ≈ 0.153.
        assert!(
            (mean - 0.1).abs() < 4.0 * 0.153 / (n as f64).sqrt(),
            "{mean}"
        );
    }

    #[test]
    fn full_throughput_always_survives() {
        let mut beta = [1.0f32; crate::MAX_BANDS];
        assert!(roulette(&mut beta, 3, 0.999_999));
        assert_eq!(beta[0], 1.0);
    }
}
