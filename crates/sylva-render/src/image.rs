//! What a render returns: per-view, per-band radiance images with standard errors.

use crate::View;

/// One band of one view: per-pixel mean radiance and its standard error.
///
/// Radiance is per unit horizontal irradiance in reflective bands (BRF = π L) and band-mean
/// spectral radiance (W m⁻² sr⁻¹ µm⁻¹) in thermal bands. No-data pixels are NaN.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BandImage {
    /// Mean radiance per pixel, row-major, row 0 north.
    pub mean: Vec<f32>,
    /// Standard error of that mean per pixel.
    pub stderr: Vec<f32>,
}

impl BandImage {
    /// Mean and standard error from per-pixel sums of `n` samples and of their squares; pixels
    /// flagged in `nodata` become NaN. With one sample (`n` = 1) the standard error cannot be
    /// estimated and is NaN (not 0), as is every error derived from it.
    pub fn from_sums(sum: &[f64], sum_sq: &[f64], n: u32, nodata: &[bool]) -> BandImage {
        let nf = n as f64;
        let mut mean = Vec::with_capacity(sum.len());
        let mut stderr = Vec::with_capacity(sum.len());
        for i in 0..sum.len() {
            if nodata.get(i).copied().unwrap_or(false) {
                mean.push(f32::NAN);
                stderr.push(f32::NAN);
                continue;
            }
            let m = sum[i] / nf;
            let var = if n > 1 {
                ((sum_sq[i] - nf * m * m) / (nf - 1.0)).max(0.0)
            } else {
                f64::NAN
            };
            mean.push(m as f32);
            stderr.push((var / nf).sqrt() as f32);
        }
        BandImage { mean, stderr }
    }

    /// The image mean over valid pixels and its standard error, sqrt(Σ σ_p²) / N, treating
    /// pixels as independent estimates. Returns (NaN, NaN) when no pixel is valid; the error is
    /// NaN when a valid pixel's is (one sample per pixel).
    pub fn image_mean(&self) -> (f64, f64) {
        let mut s = 0.0f64;
        let mut v = 0.0f64;
        let mut k = 0usize;
        for (m, e) in self.mean.iter().zip(&self.stderr) {
            if m.is_finite() {
                s += *m as f64;
                v += (*e as f64) * (*e as f64);
                k += 1;
            }
        }
        if k == 0 {
            return (f64::NAN, f64::NAN);
        }
        (s / k as f64, v.sqrt() / k as f64)
    }
}

/// One rendered image of one sensor view, all bands.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewImage {
    /// Sensor name.
    pub sensor: String,
    /// The view.
    pub view: View,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Samples per pixel used.
    pub spp: u32,
    /// One image per band of the pass, in spec order.
    pub bands: Vec<BandImage>,
    /// Pixels whose primary rays saw the sky (NaN in the images).
    pub nodata: u64,
    /// Fisheye sensors only: per pixel, the fraction of samples whose ray escaped to the sky
    /// (the gap fraction) and its standard error; NaN outside the image circle.
    pub gap: Option<BandImage>,
}

/// The top-level stages of a run, in order, whose sum is the run's wall time up to `run.json`:
/// the process's start before any work, loading the experiment, reading or generating the
/// scene, setting the backend up (Vulkan: `vulkan_instance_device` and `pipeline`; the rest
/// of it `backend_setup`), or waiting for that setup (`backend_wait`) where it ran on another
/// thread while the scene was made, checking the spec against the scene, the render, hashing
/// the scene (which `sylva_exp::execute` does alongside the render, listed `during` it;
/// run.json files of earlier versions list it on its own) and writing the outputs. Every other
/// stage (`trace`, `blas_build`, ...) lies inside one.
pub const TOP_LEVEL_STAGES: [&str; 12] = [
    "process_start",
    "load",
    "read_scene",
    "generate",
    "vulkan_instance_device",
    "pipeline",
    "backend_setup",
    "backend_wait",
    "check_render",
    "render",
    "scene_hash",
    "write_outputs",
];

/// Whether a recorded stage counts in the run's total (`run.json`'s `stages_seconds`): a
/// top-level stage that did not run alongside another one. `during` names the stage it ran
/// alongside, on another thread (the backend's setup while the scene was generated), if any.
pub fn counts_in_total(stage: &str, during: Option<&str>) -> bool {
    during.is_none() && TOP_LEVEL_STAGES.contains(&stage)
}

/// A named stage's wall-clock time.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    /// Stage name (`bvh_build`, `trace`, `blas_build`, ...).
    pub stage: String,
    /// Seconds.
    pub seconds: f64,
}

/// The result of [`crate::Renderer::render`].
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// `cpu` or `vulkan`.
    pub backend: String,
    /// Device description.
    pub device: String,
    /// Every view of every sensor, in spec order.
    pub views: Vec<ViewImage>,
    /// Stage timings.
    pub timings: Vec<Timing>,
    /// Rays traced (primary, continuation and shadow), where the backend counts them.
    pub rays: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stderr_from_sums_matches_hand_computation() {
        // Samples 1, 2, 3, 6: mean 3, sample variance 14/3, stderr sqrt(14/3/4).
        let img = BandImage::from_sums(&[12.0], &[50.0], 4, &[false]);
        assert_eq!(img.mean[0], 3.0);
        assert!((img.stderr[0] as f64 - (14.0f64 / 12.0).sqrt()).abs() < 1e-6);
        let (m, e) = BandImage {
            mean: vec![1.0, 3.0, f32::NAN],
            stderr: vec![0.3, 0.4, 1.0],
        }
        .image_mean();
        assert_eq!(m, 2.0);
        assert!((e - 0.25).abs() < 1e-7);
    }

    /// One sample per pixel gives a mean but no variance: the error is NaN, never 0, and so is
    /// the image mean's; no-data pixels stay out of both.
    #[test]
    fn one_sample_has_no_standard_error() {
        let img = BandImage::from_sums(
            &[0.25, 0.5, 9.0],
            &[0.0625, 0.25, 81.0],
            1,
            &[false, false, true],
        );
        assert_eq!(&img.mean[..2], &[0.25, 0.5]);
        assert!(img.stderr.iter().all(|e| e.is_nan()), "{:?}", img.stderr);
        let (m, e) = img.image_mean();
        assert_eq!(m, 0.375);
        assert!(e.is_nan(), "{e}");
    }
}
