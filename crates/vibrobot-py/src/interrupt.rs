//! Ctrl-C during a long call: the work runs on a thread of its own with the interpreter lock
//! released, while the calling thread wakes every [`POLL`] to let Python look for a signal.
//! A signal sets the work's cancel flag; every run under it stops at its next integrator
//! step ([`vibrobot_core::Budget`]), and a sweep starts no more points.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use vibrobot_core::{Budget, Options};

/// How often the calling thread looks for a signal: a Ctrl-C takes effect within this and
/// one integrator step.
const POLL: Duration = Duration::from_millis(50);

/// Integrator options `o` that stop once `cancel` is set.
pub fn cancellable(o: Options, cancel: &Arc<AtomicBool>) -> Options {
    Options { budget: Budget { cancel: Some(cancel.clone()), ..o.budget }, ..o }
}

/// Runs `work` (given the cancel flag) while this thread watches for Ctrl-C. Returns what
/// the work returned and the interrupt (KeyboardInterrupt), if one came while it ran.
pub fn watched<T, F>(py: Python<'_>, work: F) -> PyResult<(T, Option<PyErr>)>
where
    T: Send,
    F: FnOnce(&Arc<AtomicBool>) -> T + Send,
{
    watched_with(py, &mut |_| Ok(()), work)
}

/// [`watched`], calling `tick` with the interpreter lock at every look for a signal (a
/// progress report); an exception from `tick` stops the work as an interrupt does.
pub fn watched_with<T, F>(
    py: Python<'_>,
    tick: &mut (dyn FnMut(Python<'_>) -> PyResult<()> + Send),
    work: F,
) -> PyResult<(T, Option<PyErr>)>
where
    T: Send,
    F: FnOnce(&Arc<AtomicBool>) -> T + Send,
{
    let cancel = Arc::new(AtomicBool::new(false));
    let caller = std::thread::current();
    py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                let out = work(&cancel);
                caller.unpark();
                out
            });
            let mut interrupt = None;
            while !worker.is_finished() {
                std::thread::park_timeout(POLL);
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals().and_then(|()| tick(py))) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupt = Some(e);
                    }
                }
            }
            match worker.join() {
                Ok(out) => Ok((out, interrupt)),
                Err(_) => Err(PyRuntimeError::new_err("a computation panicked (a bug: please report it)")),
            }
        })
    })
}

/// [`watched`] for work whose result is useless once interrupted: the interrupt is raised.
pub fn watched_or_raise<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Arc<AtomicBool>) -> T + Send,
{
    match watched(py, work)? {
        (_, Some(interrupt)) => Err(interrupt),
        (out, None) => Ok(out),
    }
}
