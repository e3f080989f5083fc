//! The render thread of a Python session: it owns the [`Engine`] (renderer and scene cache) for
//! the session's life, runs the jobs it is sent one after another, and turns a panic into an
//! error (the engine is then made afresh: nothing of a panicked run is trusted).
//!
//! The renderer never leaves the thread it was made on, so a backend needs not be `Send`; the
//! Python thread waits without the GIL and polls for signals meanwhile ([`Worker::call`]).

use crate::engine::{Engine, EngineOptions};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;
use sylva_render::Progress;

type Job = Box<dyn FnOnce(&mut Engine) + Send>;

/// How often the waiting Python thread checks for signals (Ctrl-C).
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// A [`Progress`] that only carries the cancel flag.
pub struct Cancel(pub Arc<AtomicBool>);

impl Progress for Cancel {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Why a call gave no value.
pub enum CallError<E> {
    /// The job's own error.
    Job(E),
    /// The job panicked (the message).
    Panic(String),
    /// Python raised while waiting (KeyboardInterrupt): the job was cancelled and has stopped.
    Interrupted(pyo3::PyErr),
}

/// The session's render thread.
pub struct Worker {
    jobs: Mutex<Option<Sender<Job>>>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

impl Worker {
    /// Starts the thread with an engine of `options` (its renderer is made on the first job).
    pub fn start(options: EngineOptions) -> std::io::Result<Worker> {
        let (tx, rx) = channel::<Job>();
        let thread = std::thread::Builder::new()
            .name("sylva-session".into())
            .spawn(move || {
                let mut engine = Engine::new(options);
                while let Ok(job) = rx.recv() {
                    job(&mut engine);
                }
            })?;
        Ok(Worker {
            jobs: Mutex::new(Some(tx)),
            thread: Mutex::new(Some(thread)),
        })
    }

    /// Runs `f` on the render thread with a fresh cancel flag and waits for it without the GIL,
    /// checking for signals every [`SIGNAL_POLL`]: on KeyboardInterrupt (or any exception a
    /// signal handler raises) the flag is set, the job is waited for (renderers stop between
    /// tiles or launches) and the exception is returned.
    pub fn call<R, E>(
        &self,
        py: pyo3::Python<'_>,
        f: impl FnOnce(&mut Engine, &Cancel) -> Result<R, E> + Send + 'static,
    ) -> Result<R, CallError<E>>
    where
        R: Send + 'static,
        E: Send + 'static,
    {
        let flag = Arc::new(AtomicBool::new(false));
        let cancel = Cancel(flag.clone());
        let (tx, rx) = channel();
        let job: Job = Box::new(move |engine: &mut Engine| {
            let r = catch_unwind(AssertUnwindSafe(|| f(engine, &cancel)));
            let r = match r {
                Ok(r) => r.map_err(CallError::Job),
                Err(p) => {
                    *engine = Engine::new(engine.options().clone());
                    Err(CallError::Panic(panic_message(&*p)))
                }
            };
            let _ = tx.send(r);
        });
        let sent = match self.jobs.lock() {
            Ok(g) => g.as_ref().map(|s| s.send(job).is_ok()).unwrap_or(false),
            Err(_) => false,
        };
        if !sent {
            return Err(CallError::Panic(
                "the session's render thread has stopped".into(),
            ));
        }
        let mut rx = rx;
        loop {
            // The receiver goes into the GIL-free closure and back (it is not `Sync`).
            let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
            rx = back;
            match got {
                Ok(r) => return r,
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        flag.store(true, Ordering::Relaxed);
                        // The job stops at its next check; its result is dropped.
                        let _ = py.detach(move || rx.recv());
                        return Err(CallError::Interrupted(e));
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(CallError::Panic(
                        "the session's render thread stopped during the run".into(),
                    ))
                }
            }
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the queue ends the thread after its current job.
        if let Ok(mut g) = self.jobs.lock() {
            g.take();
        }
        if let Ok(mut g) = self.thread.lock() {
            if let Some(t) = g.take() {
                let _ = t.join();
            }
        }
    }
}
