//! Path-termination rules of the estimator (PHYSICS.md, "Estimator", step 3).

use crate::Bands;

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
