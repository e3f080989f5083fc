//! The per-cell sums a directional-BRF sensor keeps for each direction, and the control-variate
//! estimate built from them (docs/PHYSICS_CHOICES.md, "Directional BRF"), shared by both
//! backends so that their results differ only by the sums.
//!
//! A sample gives direction k the weight w_k (the balance heuristic over the directions' hit
//! densities times the direction count) and the radiance L_b it shares; A_b = w_k · L_b
//! estimates the direction's tile-mean radiance, and B = w_k − 1 has expectation 0 exactly
//! (each direction's hit density integrates to 1 over the tile). The estimate is the
//! regression (control-variate) estimator mean(A_b) − c · mean(B) with the c that minimises its
//! stratified variance, c = Σ_cells cov(A_b, B) / Σ_cells var(B).

use crate::BandImage;

/// Sums per direction for `n_bands` bands: Σ B and Σ B², then per band Σ A, Σ A² and Σ A·B.
pub const fn moments(n_bands: usize) -> usize {
    2 + 3 * n_bands
}

/// Index of Σ B in a direction's sums.
pub const SUM_B: usize = 0;
/// Index of Σ B².
pub const SUM_BB: usize = 1;

/// Index of Σ A_b in a direction's sums (Σ A_b² and Σ A_b·B follow it).
pub const fn sum_a(b: usize) -> usize {
    2 + 3 * b
}

/// The 1 × 1 band images (estimate and standard error) of one direction from its sums over
/// `cells` cells of `spp` samples each; `get(cell, q)` returns sum `q` of that cell. With one
/// sample per cell the within-cell variances, hence the error, cannot be estimated: it is NaN
/// (the estimate is then the plain mean of A), as in [`BandImage::from_sums`].
pub fn direction_bands(
    n_bands: usize,
    cells: usize,
    spp: u32,
    get: impl Fn(usize, usize) -> f64,
) -> Vec<BandImage> {
    let s = spp as f64;
    // Sample (co)variance within a cell from sums; 0 with a single sample (c = 0 then, and the
    // error is NaN below).
    let cov = |sxy: f64, sx: f64, sy: f64| {
        if spp > 1 {
            (sxy - sx * sy / s) / (s - 1.0)
        } else {
            0.0
        }
    };
    (0..n_bands)
        .map(|b| {
            let qa = sum_a(b);
            let (mut sum_cov, mut sum_var_b) = (0.0f64, 0.0f64);
            for c in 0..cells {
                let (sb, sa) = (get(c, SUM_B), get(c, qa));
                sum_cov += cov(get(c, qa + 2), sa, sb);
                sum_var_b += cov(get(c, SUM_BB), sb, sb).max(0.0);
            }
            let k = if sum_var_b > 0.0 {
                sum_cov / sum_var_b
            } else {
                0.0
            };
            let (mut total, mut var) = (0.0f64, 0.0f64);
            for c in 0..cells {
                let (sb, sa) = (get(c, SUM_B), get(c, qa));
                total += sa - k * sb;
                let var_a = cov(get(c, qa + 1), sa, sa);
                let var_b = cov(get(c, SUM_BB), sb, sb);
                let cov_ab = cov(get(c, qa + 2), sa, sb);
                var += (var_a - 2.0 * k * cov_ab + k * k * var_b).max(0.0) / s;
            }
            let n = cells as f64;
            let stderr = if spp > 1 { var.sqrt() / n } else { f64::NAN };
            BandImage {
                mean: vec![(total / (n * s)) as f32],
                stderr: vec![stderr as f32],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without a correlated control the estimate is the plain mean of A with BandImage's error.
    #[test]
    fn an_uncorrelated_control_leaves_the_plain_mean() {
        // Two cells of 4 samples: A = 1, 2, 3, 4 and 2, 2, 2, 2; B = 0 throughout.
        let a = [[1.0, 2.0, 3.0, 4.0], [2.0, 2.0, 2.0, 2.0]];
        let sums: Vec<[f64; 5]> = a
            .iter()
            .map(|x| {
                let sa: f64 = x.iter().sum();
                let saa: f64 = x.iter().map(|v| v * v).sum();
                [0.0, 0.0, sa, saa, 0.0]
            })
            .collect();
        let img = &direction_bands(1, 2, 4, |c, q| sums[c][q])[0];
        let plain = BandImage::from_sums(&[10.0, 8.0], &[30.0, 16.0], 4, &[]).image_mean();
        assert!((img.mean[0] as f64 - plain.0).abs() < 1e-6);
        assert!((img.stderr[0] as f64 - plain.1).abs() < 1e-6);
    }

    /// A = μ + B exactly (the radiance is uniform and the weight carries all the noise): the
    /// control removes the noise entirely, leaving μ with zero error.
    #[test]
    fn a_perfect_control_removes_the_weight_noise() {
        let b = [[-1.0, 0.5, 1.5, -0.25], [2.0, -1.0, -1.0, 0.5]];
        let mu = 3.0;
        let sums: Vec<[f64; 5]> = b
            .iter()
            .map(|x| {
                let (mut s, mut sbb, mut sa, mut saa, mut sab) = (0.0, 0.0, 0.0, 0.0, 0.0);
                for &bv in x {
                    let av = (1.0 + bv) * mu; // w · L with w = 1 + B and L = μ
                    s += bv;
                    sbb += bv * bv;
                    sa += av;
                    saa += av * av;
                    sab += av * bv;
                }
                [s, sbb, sa, saa, sab]
            })
            .collect();
        let img = &direction_bands(1, 2, 4, |c, q| sums[c][q])[0];
        // mean(A) − μ · mean(B) = μ whatever the B drawn.
        assert!((img.mean[0] as f64 - mu).abs() < 1e-6, "{:?}", img);
        assert!(img.stderr[0] < 1e-6, "{:?}", img);
    }

    /// One sample per cell: the plain mean of A (no control coefficient can be estimated) and a
    /// NaN error, never 0.
    #[test]
    fn one_sample_per_cell_has_no_error() {
        // Cells with the single samples (A, B) = (2, 0.5) and (4, −0.5).
        let sums = [[0.5, 0.25, 2.0, 4.0, 1.0], [-0.5, 0.25, 4.0, 16.0, -2.0]];
        let img = &direction_bands(1, 2, 1, |c, q| sums[c][q])[0];
        assert_eq!(img.mean[0], 3.0);
        assert!(img.stderr[0].is_nan(), "{:?}", img);
    }
}
