//! Progress of long renders and sweeps on standard error: an indicatif bar on a terminal, plain
//! lines at a modest rate elsewhere (a Slurm log, a pipe), or nothing (`--progress`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};
use sylva_sweep::{format_eta, format_progress, SweepProgress};

/// How progress is shown (`--progress`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar when standard error is a terminal, lines otherwise.
    Auto,
    /// A bar (drawn only on a terminal, as indicatif does).
    Bar,
    /// Plain lines: the first and the last of each stage, and between them one per new tenth
    /// done at least [`LINE_INTERVAL`] after the previous line, or one after [`MAX_SILENCE`].
    Lines,
    /// Nothing.
    None,
}

impl ProgressMode {
    /// The mode that applies: `quiet` (`-q`) means none, and auto is a bar on a terminal.
    pub fn resolve(self, quiet: bool) -> ProgressMode {
        match self {
            _ if quiet => ProgressMode::None,
            ProgressMode::Auto if std::io::stderr().is_terminal() => ProgressMode::Bar,
            ProgressMode::Auto => ProgressMode::Lines,
            m => m,
        }
    }
}

/// Shortest time between two progress lines, other than a stage's first and last.
pub const LINE_INTERVAL: Duration = Duration::from_secs(10);

/// Longest time without a progress line while a stage runs.
pub const MAX_SILENCE: Duration = Duration::from_secs(300);

/// When a progress line is due: the first unit done and the last; between them, a new tenth of
/// the total at least [`LINE_INTERVAL`] after the previous line, or [`MAX_SILENCE`] after it
/// whatever the progress. So a short stage prints two lines and a long one about a dozen. The
/// one rule of render lines and sweep lines.
#[derive(Debug, Default)]
struct Throttle {
    /// When the last line was printed.
    last: Option<Instant>,
    /// Tenths of the total done at the last line.
    tenths: u64,
}

impl Throttle {
    /// Whether a line is due now that `done` of `total` are done (and records it if so).
    fn due(&mut self, done: u64, total: u64, now: Instant) -> bool {
        if done == 0 {
            return false;
        }
        let tenths = done.saturating_mul(10) / total.max(1);
        let due = match self.last {
            None => true,
            Some(t) => {
                let quiet_for = now - t;
                done >= total
                    || (tenths > self.tenths && quiet_for >= LINE_INTERVAL)
                    || quiet_for >= MAX_SILENCE
            }
        };
        if due {
            self.last = Some(now);
            self.tenths = tenths;
        }
        due
    }
}

/// Progress of one stage shown as lines.
struct Lines {
    what: String,
    total: u64,
    done: u64,
    printed: u64,
    started: Instant,
    throttle: Throttle,
}

impl Lines {
    fn new(what: &str, total: u64) -> Lines {
        Lines {
            what: what.to_string(),
            total: total.max(1),
            done: 0,
            printed: 0,
            started: Instant::now(),
            throttle: Throttle::default(),
        }
    }

    /// `render nadir: 40% (400000/1000000 samples), 12 s, ETA 18 s`.
    fn line(&self) -> String {
        let elapsed = self.started.elapsed();
        let done = self.done.min(self.total);
        let eta = (done > 0).then(|| elapsed.mul_f64((self.total - done) as f64 / done as f64));
        format!(
            "{}: {}% ({done}/{} samples), {:.0} s, {}",
            self.what,
            done * 100 / self.total,
            self.total,
            elapsed.as_secs_f64(),
            format_eta(eta)
        )
    }
}

/// What a [`Reporter`] draws.
enum Draw {
    Bar(ProgressBar),
    Lines(Mutex<Option<Lines>>),
    None,
}

/// A [`sylva_render::Progress`] in one of the [`ProgressMode`]s.
pub struct Reporter {
    draw: Draw,
}

impl Reporter {
    /// A reporter for `mode` (resolved with [`ProgressMode::resolve`]).
    pub fn new(mode: ProgressMode, quiet: bool) -> Reporter {
        let draw = match mode.resolve(quiet) {
            ProgressMode::Bar | ProgressMode::Auto => {
                let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template(
                        "{msg:24} [{bar:30}] {percent:>3}% {elapsed_precise} eta {eta}",
                    )
                    .expect("valid template")
                    .progress_chars("=> "),
                );
                Draw::Bar(bar)
            }
            ProgressMode::Lines => Draw::Lines(Mutex::new(None)),
            ProgressMode::None => Draw::None,
        };
        Reporter { draw }
    }

    /// The sweep's progress through this reporter: the bar counts points; lines are
    /// `17/100 points, 3.40 points/s, ETA 24 s` (docs/SWEEPS.md).
    pub fn sweep(&self) -> SweepReporter<'_> {
        SweepReporter {
            reporter: self,
            lines: Mutex::new(Throttle::default()),
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl sylva_render::Progress for Reporter {
    fn start(&self, what: &str, total: u64) {
        match &self.draw {
            Draw::Bar(bar) => {
                bar.reset();
                bar.set_length(total.max(1));
                bar.set_position(0);
                bar.set_message(what.to_string());
            }
            Draw::Lines(l) => *lock(l) = Some(Lines::new(what, total)),
            Draw::None => {}
        }
    }
    fn advance(&self, n: u64) {
        match &self.draw {
            Draw::Bar(bar) => bar.inc(n),
            Draw::Lines(l) => {
                let mut g = lock(l);
                if let Some(s) = g.as_mut() {
                    s.done = s.done.saturating_add(n);
                    if s.throttle.due(s.done, s.total, Instant::now()) {
                        s.printed = s.done;
                        eprintln!("{}", s.line());
                    }
                }
            }
            Draw::None => {}
        }
    }
    fn finish(&self) {
        match &self.draw {
            Draw::Bar(bar) => bar.finish_and_clear(),
            Draw::Lines(l) => {
                // The last line always appears, even when a stage ends short of its total.
                if let Some(s) = lock(l).take() {
                    if s.printed != s.done || s.done == 0 {
                        eprintln!("{}", s.line());
                    }
                }
            }
            Draw::None => {}
        }
    }
}

/// A sweep's progress drawn by a [`Reporter`] ([`Reporter::sweep`]).
pub struct SweepReporter<'a> {
    reporter: &'a Reporter,
    lines: Mutex<Throttle>,
}

impl SweepProgress for SweepReporter<'_> {
    fn start(&self, total: usize) {
        if let Draw::Bar(_) = self.reporter.draw {
            sylva_render::Progress::start(self.reporter, "sweep", total as u64);
        }
    }
    fn point_done(&self, done: usize, total: usize, elapsed: Duration) {
        match self.reporter.draw {
            Draw::Bar(_) => sylva_render::Progress::advance(self.reporter, 1),
            Draw::Lines(_) => {
                if lock(&self.lines).due(done as u64, total as u64, Instant::now()) {
                    eprintln!("{}", format_progress(done, total, elapsed));
                }
            }
            Draw::None => {}
        }
    }
    fn finish(&self) {
        if let Draw::Bar(_) = self.reporter.draw {
            sylva_render::Progress::finish(self.reporter);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 100 units done within a second: the first and the last line only.
    #[test]
    fn a_short_stage_prints_its_first_and_last_lines() {
        let mut t = Throttle::default();
        let now = Instant::now();
        let due: Vec<u64> = (0..=100).filter(|&d| t.due(d, 100, now)).collect();
        assert_eq!(due, vec![1, 100]);
    }

    /// One unit per second over 100 s: the first line, then each tenth's first unit at least
    /// 10 s after the previous line, and the last.
    #[test]
    fn a_long_stage_prints_a_line_per_tenth() {
        let mut t = Throttle::default();
        let t0 = Instant::now();
        let due: Vec<u64> = (0..=100)
            .filter(|&d| t.due(d, 100, t0 + Duration::from_secs(d)))
            .collect();
        assert_eq!(due, vec![1, 11, 21, 31, 41, 51, 61, 71, 81, 91, 100]);
    }

    /// A new tenth within the interval waits for the next one; a stalled stage still gets a
    /// line after the longest silence; a total of 0 or 1 still gives one line.
    #[test]
    fn lines_keep_their_interval_and_break_long_silences() {
        let mut t = Throttle::default();
        let t0 = Instant::now();
        assert!(t.due(1, 1000, t0));
        // A new tenth, but too soon; then that tenth once the interval has passed.
        assert!(!t.due(100, 1000, t0 + Duration::from_secs(9)));
        let t1 = t0 + LINE_INTERVAL;
        assert!(t.due(150, 1000, t1));
        // The interval has passed but no new tenth: silent until the longest silence.
        assert!(!t.due(160, 1000, t1 + 2 * LINE_INTERVAL));
        assert!(!t.due(190, 1000, t1 + MAX_SILENCE - Duration::from_secs(1)));
        assert!(t.due(195, 1000, t1 + MAX_SILENCE));
        let mut one = Throttle::default();
        assert!(!one.due(0, 1, t0));
        assert!(one.due(1, 1, t0));
        let mut zero = Throttle::default();
        assert!(zero.due(1, 0, t0));
    }

    #[test]
    fn quiet_and_auto_resolve() {
        assert_eq!(ProgressMode::Lines.resolve(true), ProgressMode::None);
        assert_eq!(ProgressMode::Lines.resolve(false), ProgressMode::Lines);
        assert_ne!(ProgressMode::Auto.resolve(false), ProgressMode::Auto);
    }
}
