//! Progress of a sweep: points done, rate and ETA.

use std::time::Duration;
use sylva_render::Progress;

/// Receives the progress of a sweep, one call per point; implementations must be cheap.
pub trait SweepProgress {
    /// The run begins: `total` points to render (a skipped shard starts nothing).
    fn start(&self, total: usize) {
        let _ = total;
    }
    /// `done` of `total` points are rendered, `elapsed` after the start.
    fn point_done(&self, done: usize, total: usize, elapsed: Duration);
    /// The run is done.
    fn finish(&self) {}
}

/// A [`SweepProgress`] that reports nothing.
pub struct NoSweepProgress;

impl SweepProgress for NoSweepProgress {
    fn point_done(&self, _: usize, _: usize, _: Duration) {}
}

/// Points per second after `done` points in `elapsed` (0 before the first point).
pub fn rate(done: usize, elapsed: Duration) -> f64 {
    let s = elapsed.as_secs_f64();
    if done == 0 || s <= 0.0 {
        0.0
    } else {
        done as f64 / s
    }
}

/// The expected time left at the mean rate so far; `None` before the first point.
pub fn eta(done: usize, total: usize, elapsed: Duration) -> Option<Duration> {
    if done == 0 {
        return None;
    }
    let per_point = elapsed.as_secs_f64() / done as f64;
    Some(Duration::from_secs_f64(
        per_point * total.saturating_sub(done) as f64,
    ))
}

/// The time left as progress lines show it: `ETA 24 s`, `ETA 1m00s`, `ETA 2h03m`, or
/// `ETA unknown` (`None`).
pub fn format_eta(eta: Option<Duration>) -> String {
    match eta {
        None => "ETA unknown".to_string(),
        Some(d) => {
            let s = d.as_secs_f64().round() as u64;
            if s >= 3600 {
                format!("ETA {}h{:02}m", s / 3600, (s % 3600) / 60)
            } else if s >= 60 {
                format!("ETA {}m{:02}s", s / 60, s % 60)
            } else {
                format!("ETA {s} s")
            }
        }
    }
}

/// One line of progress: `17/100 points, 3.40 points/s, ETA 24 s`.
pub fn format_progress(done: usize, total: usize, elapsed: Duration) -> String {
    let r = rate(done, elapsed);
    let eta = format_eta(eta(done, total, elapsed));
    format!("{done}/{total} points, {r:.2} points/s, {eta}")
}

/// Drives a [`sylva_render::Progress`] (e.g. the CLI's progress bar) with points as units:
/// `start("sweep", total)`, `advance(1)` per point, `finish()`. The bar's own rate and ETA are
/// then points per second and the sweep's time left.
pub struct PointsAsProgress<'a>(pub &'a dyn Progress);

impl SweepProgress for PointsAsProgress<'_> {
    fn start(&self, total: usize) {
        self.0.start("sweep", total as u64);
    }
    fn point_done(&self, _: usize, _: usize, _: Duration) {
        self.0.advance(1);
    }
    fn finish(&self) {
        self.0.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_and_eta_follow_the_mean_time_per_point() {
        let e = Duration::from_secs(10);
        assert_eq!(rate(0, e), 0.0);
        assert_eq!(rate(5, e), 0.5);
        assert_eq!(eta(0, 10, e), None);
        assert_eq!(eta(5, 10, e), Some(Duration::from_secs(10)));
        assert_eq!(eta(10, 10, e), Some(Duration::ZERO));
        assert_eq!(
            format_progress(5, 10, e),
            "5/10 points, 0.50 points/s, ETA 10 s"
        );
        assert_eq!(
            format_progress(1, 100, Duration::from_secs(75)),
            "1/100 points, 0.01 points/s, ETA 2h03m"
        );
        assert_eq!(
            format_progress(30, 50, Duration::from_secs(90)),
            "30/50 points, 0.33 points/s, ETA 1m00s"
        );
    }
}
