//! One sweep on several devices at once: one worker thread per device, each taking contiguous
//! chunks of points from a shared queue, so that a worker keeps its scene and acceleration
//! structures across the points of a chunk that change no geometry.
//!
//! The table is the one a one-device run writes: rows are put back in point order, and every
//! point renders with the experiment's seed whichever device draws it. A worker whose device
//! fails (a lost device, exhausted device memory: a backend error) puts the points of its chunk
//! that it had not finished back at the front of the queue and stops; the others take them. A
//! point that is itself bad (its experiment, scene or outputs) fails the run, as it would on one
//! device. When every device has failed, the run fails and names each failure.

use crate::error::{Error, Result};
use crate::run::{PointFailure, PointRunner, Prepared, RunStats, SweepOptions, SweepReport};
use crate::sweep::Sweep;
use crate::table::Row;
use std::collections::VecDeque;
use std::ops::Range;
use std::sync::mpsc;
use std::sync::{Condvar, Mutex};
use sylva_render::{NoProgress, Renderer};

/// Makes a worker's renderer, on the worker's own thread (a Vulkan device is created and used
/// by one thread).
pub type MakeRenderer = Box<dyn FnOnce() -> std::result::Result<Box<dyn Renderer>, String> + Send>;

/// One device of a multi-device sweep.
pub struct Worker {
    /// What messages call it, e.g. `device 1 (NVIDIA H100 80GB HBM3)`.
    pub label: String,
    /// Its renderer's constructor.
    pub make: MakeRenderer,
}

/// The chunk size of `points` points on `workers` devices when none is given: about eight
/// chunks per device, so that the last chunks even out the devices' finishing times, and at
/// most 64 points, so that a lost device gives back little work.
pub fn default_chunk(points: usize, workers: usize) -> usize {
    (points / (8 * workers.max(1))).clamp(1, 64)
}

/// The queue of chunks and who is still working.
struct Queue {
    chunks: VecDeque<Range<usize>>,
    /// Chunks taken and not yet finished or given back.
    in_flight: usize,
    /// Set when a point failed: nobody takes another chunk.
    stop: bool,
}

/// What a worker tells the run.
enum Message {
    /// One more point is done.
    Point,
    /// The rows of `points` (contiguous, in order).
    Rows {
        points: Range<usize>,
        rows: Vec<Row>,
    },
    /// A point failed for a reason no other device would fix.
    Failed { point: usize, error: Error },
    /// The worker stopped: `lost` says why when its device failed; `stats` is what it did.
    Stopped {
        label: String,
        lost: Option<String>,
        stats: Box<RunStats>,
    },
}

/// Runs every point of `sweep` (or of `opts.shard`) on `workers`, one thread each, in chunks of
/// `chunk` contiguous points (default [`default_chunk`]), and writes the same table, done file
/// and report as [`crate::run_sweep`]. Renders report no per-render progress here;
/// `opts.progress` receives points as they finish, from the calling thread.
///
/// # Errors
/// As [`crate::run_sweep`]; a point that fails for a reason of its own fails the run with the
/// lowest such point's error. When every device failed before the points were done,
/// [`Error::Devices`] lists each device's failure.
pub fn run_sweep_on(
    sweep: &Sweep,
    workers: Vec<Worker>,
    opts: &SweepOptions<'_>,
    chunk: Option<usize>,
) -> Result<SweepReport> {
    assert!(!workers.is_empty(), "a sweep needs at least one worker");
    let run = match Prepared::new(sweep, opts)? {
        Ok(run) => run,
        Err(skipped) => return Ok(skipped),
    };
    let n = run.points.len();
    let size = chunk
        .unwrap_or_else(|| default_chunk(n, workers.len()))
        .max(1);
    let chunks: VecDeque<Range<usize>> = run
        .points
        .clone()
        .step_by(size)
        .map(|a| a..(a + size).min(run.points.end))
        .collect();
    let queue = Mutex::new(Queue {
        chunks,
        in_flight: 0,
        stop: false,
    });
    let changed = Condvar::new();
    let (tx, rx) = mpsc::channel::<Message>();
    let settings = &run.settings;

    opts.progress.start(n);
    let mut parts: Vec<(Range<usize>, Vec<Row>)> = Vec::new();
    let mut failures: Vec<(usize, Error)> = Vec::new();
    let mut lost: Vec<String> = Vec::new();
    let mut stats = RunStats::default();
    let mut done = 0usize;
    std::thread::scope(|scope| {
        let count = workers.len();
        for w in workers {
            let tx = tx.clone();
            let (queue, changed) = (&queue, &changed);
            scope.spawn(move || {
                work(sweep, w, settings, queue, changed, &tx);
            });
        }
        drop(tx);
        let mut stopped = 0;
        while stopped < count {
            let Ok(msg) = rx.recv() else { break };
            match msg {
                Message::Point => {
                    done += 1;
                    opts.progress.point_done(done, n, run.started.elapsed());
                }
                Message::Rows { points, rows } => parts.push((points, rows)),
                Message::Failed { point, error } => failures.push((point, error)),
                Message::Stopped {
                    label,
                    lost: why,
                    stats: s,
                } => {
                    stopped += 1;
                    stats.merge(&s);
                    if let Some(why) = why {
                        lost.push(format!("{label}: {why}"));
                    }
                }
            }
        }
    });
    opts.progress.finish();

    if let Some((_, error)) = failures.into_iter().min_by_key(|(k, _)| *k) {
        return Err(error);
    }
    parts.sort_by_key(|(r, _)| r.start);
    let covered: usize = parts.iter().map(|(r, _)| r.len()).sum();
    if covered != n {
        return Err(Error::Devices {
            unfinished: n - covered,
            failures: lost,
        });
    }
    let rows: Vec<Row> = parts.into_iter().flat_map(|(_, rows)| rows).collect();
    let notes = lost
        .iter()
        .map(|l| format!("{l}; its unfinished points went back to the queue for the other devices"))
        .collect();
    run.finish(sweep, rows, stats, notes)
}

/// One worker: makes its renderer, then takes chunks until none is left (or the run stops),
/// waiting while other workers still hold chunks that they might give back.
fn work(
    sweep: &Sweep,
    w: Worker,
    settings: &crate::run::PointSettings,
    queue: &Mutex<Queue>,
    changed: &Condvar,
    tx: &mpsc::Sender<Message>,
) {
    let stop = |lost: Option<String>, stats: RunStats| {
        let _ = tx.send(Message::Stopped {
            label: w.label.clone(),
            lost,
            stats: Box::new(stats),
        });
    };
    let mut renderer = match (w.make)() {
        Ok(r) => r,
        Err(e) => {
            changed.notify_all();
            return stop(Some(format!("could not start: {e}")), RunStats::default());
        }
    };
    let mut runner = PointRunner::default();
    loop {
        let taken = {
            let mut q = queue.lock().expect("no worker panics holding the queue");
            loop {
                if q.stop {
                    break None;
                }
                if let Some(c) = q.chunks.pop_front() {
                    q.in_flight += 1;
                    break Some(c);
                }
                if q.in_flight == 0 {
                    break None;
                }
                q = changed.wait(q).expect("no worker panics holding the queue");
            }
        };
        let Some(range) = taken else { break };
        let mut rows = Vec::new();
        let mut failed = None;
        for k in range.clone() {
            match runner.run_point(sweep, k, renderer.as_mut(), settings, &NoProgress) {
                Ok(r) => {
                    rows.extend(r);
                    let _ = tx.send(Message::Point);
                }
                Err(f) => {
                    failed = Some((k, f));
                    break;
                }
            }
        }
        match failed {
            None => {
                let _ = tx.send(Message::Rows {
                    points: range,
                    rows,
                });
                let mut q = queue.lock().expect("no worker panics holding the queue");
                q.in_flight -= 1;
                changed.notify_all();
            }
            Some((k, PointFailure::Device(e))) => {
                // Keep what was finished; give the rest back, first in line.
                if k > range.start {
                    let _ = tx.send(Message::Rows {
                        points: range.start..k,
                        rows,
                    });
                }
                {
                    let mut q = queue.lock().expect("no worker panics holding the queue");
                    q.chunks.push_front(k..range.end);
                    q.in_flight -= 1;
                    changed.notify_all();
                }
                let mut stats = runner.stats;
                if stats.device.is_empty() {
                    stats.device = renderer.device();
                }
                return stop(
                    Some(format!(
                        "failed at point {k} ({e}); points {k}..{}",
                        range.end
                    )),
                    stats,
                );
            }
            Some((k, PointFailure::Point(e))) => {
                let _ = tx.send(Message::Failed { point: k, error: e });
                let mut q = queue.lock().expect("no worker panics holding the queue");
                q.stop = true;
                q.in_flight -= 1;
                changed.notify_all();
                break;
            }
        }
    }
    if runner.stats.backend.is_empty() {
        runner.stats.backend = renderer.backend().to_string();
    }
    stop(None, runner.stats);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_chunks_are_about_eight_per_device_and_at_most_64_points() {
        assert_eq!(default_chunk(1000, 4), 31);
        assert_eq!(default_chunk(10, 4), 1);
        assert_eq!(default_chunk(0, 1), 1);
        assert_eq!(default_chunk(1_000_000, 8), 64);
    }
}
