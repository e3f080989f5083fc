//! Agreement statistics between a reference series and a test series (e.g. CPU and Vulkan).

/// How well a test series agrees with a reference series, over the pairs where both are finite.
///
/// Definitions, with `a` the reference, `b` the test and sums over the `n` kept pairs:
/// - `rmse = sqrt(Σ (b − a)² / n)`;
/// - `bias = Σ (b − a) / n` (positive when the test reads high);
/// - `r2` is the **squared Pearson correlation** `Sxy² / (Sxx · Syy)` with centred sums
///   `Sxy = Σ (a − ā)(b − b̄)`, `Sxx = Σ (a − ā)²`, `Syy = Σ (b − b̄)²`. It measures linear
///   association only (a constant offset or gain between the series does not lower it; `rmse`
///   and `bias` show those). It is *not* the coefficient of determination `1 − SS_res/SS_tot`
///   of the 1:1 line.
/// - `mean_a = ā`, `mean_b = b̄`.
///
/// With `n = 0` every value is NaN; with `n = 1` `rmse` and `bias` are defined and `r2` is NaN;
/// `r2` is NaN whenever either series is constant over the kept pairs (zero variance, up to
/// rounding: `Sxx ≤ n · (8 ε · max|a|)²`, likewise for `b`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agreement {
    /// Number of pairs used (both values finite).
    pub n: usize,
    /// Root-mean-square difference, in the series' unit.
    pub rmse: f64,
    /// Mean difference test − reference, in the series' unit.
    pub bias: f64,
    /// Squared Pearson correlation coefficient, in [0, 1], or NaN when undefined.
    pub r2: f64,
    /// Mean of the reference values used.
    pub mean_a: f64,
    /// Mean of the test values used.
    pub mean_b: f64,
}

/// Computes the [`Agreement`] of `test` against `reference`, pairing them by index.
///
/// Pairs where either value is NaN (or infinite) are skipped. When the slices differ in length,
/// the extra values of the longer one are ignored (callers that need equal lengths check them;
/// the figure functions do and return an error). Never panics.
pub fn agreement(reference: &[f64], test: &[f64]) -> Agreement {
    let pairs = || {
        reference
            .iter()
            .zip(test)
            .map(|(&a, &b)| (a, b))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
    };
    let mut n = 0usize;
    let (mut sum_a, mut sum_b, mut sum_d, mut sum_d2) = (0.0, 0.0, 0.0, 0.0);
    let (mut max_a, mut max_b) = (0.0f64, 0.0f64);
    for (a, b) in pairs() {
        n += 1;
        sum_a += a;
        sum_b += b;
        let d = b - a;
        sum_d += d;
        sum_d2 += d * d;
        max_a = max_a.max(a.abs());
        max_b = max_b.max(b.abs());
    }
    if n == 0 {
        return Agreement {
            n,
            rmse: f64::NAN,
            bias: f64::NAN,
            r2: f64::NAN,
            mean_a: f64::NAN,
            mean_b: f64::NAN,
        };
    }
    let nf = n as f64;
    let (mean_a, mean_b) = (sum_a / nf, sum_b / nf);
    // Second pass with centred values: the one-pass formula loses all digits for data with a
    // large mean and a small spread (brightness temperatures near 300 K).
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (a, b) in pairs() {
        let (da, db) = (a - mean_a, b - mean_b);
        sxx += da * da;
        syy += db * db;
        sxy += da * db;
    }
    let floor = |max: f64| nf * (8.0 * f64::EPSILON * max).powi(2);
    let r2 = if n < 2 || sxx <= floor(max_a) || syy <= floor(max_b) {
        f64::NAN
    } else {
        (sxy * sxy / (sxx * syy)).min(1.0)
    };
    Agreement {
        n,
        rmse: (sum_d2 / nf).sqrt(),
        bias: sum_d / nf,
        r2,
        mean_a,
        mean_b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn hand_computed_small_vectors() {
        // d = b − a = (0.5, 0, −0.5, 1): bias = 1/4, mse = 1.5/4.
        // Centred: a' = (−1.5, −0.5, 0.5, 1.5), b' = (−1.25, −0.75, −0.25, 2.25);
        // Sxy = 5.5, Sxx = 5, Syy = 7.25, r² = 30.25 / 36.25 = 121/145.
        let s = agreement(&[1.0, 2.0, 3.0, 4.0], &[1.5, 2.0, 2.5, 5.0]);
        assert_eq!(s.n, 4);
        assert!(close(s.bias, 0.25), "{s:?}");
        assert!(close(s.rmse, 0.375f64.sqrt()), "{s:?}");
        assert!(close(s.r2, 121.0 / 145.0), "{s:?}");
        assert!(close(s.mean_a, 2.5) && close(s.mean_b, 2.75), "{s:?}");
    }

    #[test]
    fn r2_is_pearson_not_one_to_one_determination() {
        // b = 2a + 1: perfectly correlated (r² = 1) though far from the 1:1 line.
        // d = a + 1 = (1, 2, 3): bias = 2, rmse = sqrt(14/3).
        let s = agreement(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]);
        assert!(close(s.r2, 1.0), "{s:?}");
        assert!(close(s.bias, 2.0), "{s:?}");
        assert!(close(s.rmse, (14.0f64 / 3.0).sqrt()), "{s:?}");
        // Anti-correlated: r² = 1 as well (the sign is squared away).
        let s = agreement(&[0.0, 1.0, 2.0], &[2.0, 1.0, 0.0]);
        assert!(close(s.r2, 1.0), "{s:?}");
        assert!(close(s.bias, 0.0), "{s:?}");
        // Uncorrelated: a' = (−1, 0, 1), b' = (−1/3, 2/3, −1/3): Sxy = 0.
        let s = agreement(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0]);
        assert!(s.r2.abs() < 1e-15, "{s:?}");
    }

    #[test]
    fn skips_nan_and_infinite_pairs() {
        let nan = f64::NAN;
        let full = agreement(&[1.0, 2.0, 3.0, 4.0], &[1.5, 2.0, 2.5, 5.0]);
        let gappy = agreement(
            &[1.0, nan, 2.0, 3.0, 7.0, 4.0, f64::INFINITY],
            &[1.5, 9.0, 2.0, 2.5, nan, 5.0, 1.0],
        );
        assert_eq!(gappy, full);
    }

    #[test]
    fn unequal_lengths_use_the_common_prefix() {
        let s = agreement(&[1.0, 2.0, 3.0, 4.0, 100.0], &[1.5, 2.0, 2.5, 5.0]);
        assert_eq!(s, agreement(&[1.0, 2.0, 3.0, 4.0], &[1.5, 2.0, 2.5, 5.0]));
    }

    #[test]
    fn degenerate_cases_give_nan_without_panicking() {
        // A constant series whose mean is not exactly representable: 0.1 · 3 / 3 ≠ 0.1, so the
        // centred sum is a rounding residue that must not produce an r².
        let s = agreement(&[0.1, 0.1, 0.1], &[0.2, 0.3, 0.4]);
        assert!(s.r2.is_nan(), "{s:?}");
        assert!(close(s.bias, 0.2), "{s:?}");
        let s = agreement(&[1.0, 2.0, 3.0], &[300.1, 300.1, 300.1]);
        assert!(s.r2.is_nan(), "{s:?}");
        // Identical constants: rmse and bias are exactly zero.
        let s = agreement(&[5.0; 4], &[5.0; 4]);
        assert_eq!((s.rmse, s.bias), (0.0, 0.0));
        assert!(s.r2.is_nan());
        // One pair.
        let s = agreement(&[1.0], &[3.0]);
        assert_eq!((s.n, s.rmse, s.bias), (1, 2.0, 2.0));
        assert!(s.r2.is_nan());
        // Nothing usable.
        for s in [agreement(&[], &[]), agreement(&[f64::NAN], &[1.0])] {
            assert_eq!(s.n, 0);
            assert!(s.rmse.is_nan() && s.bias.is_nan() && s.r2.is_nan());
            assert!(s.mean_a.is_nan() && s.mean_b.is_nan());
        }
    }

    #[test]
    fn large_mean_small_spread_keeps_precision() {
        // Brightness temperatures: 300 K + (1, 2, 3, 4) mK style offsets, scaled to keep the
        // hand-computed r² = 121/145 of the first test.
        let a: Vec<f64> = [1.0, 2.0, 3.0, 4.0]
            .iter()
            .map(|v| 300.0 + v * 1e-3)
            .collect();
        let b: Vec<f64> = [1.5, 2.0, 2.5, 5.0]
            .iter()
            .map(|v| 300.0 + v * 1e-3)
            .collect();
        let s = agreement(&a, &b);
        assert!((s.r2 - 121.0 / 145.0).abs() < 1e-6, "{s:?}");
        assert!((s.bias - 0.25e-3).abs() < 1e-12, "{s:?}");
    }
}
