//! Progress of a long call for Python: the work counts what it finished, and the watching
//! thread ([`crate::interrupt::watched_with`]) hands the count to the caller's
//! `progress(done, total)` when it changed.

use std::sync::atomic::{AtomicUsize, Ordering};

use pyo3::prelude::*;

/// Reports `done` of `total` to `callback`, if there is one.
pub struct Reporter<'a> {
    done: &'a AtomicUsize,
    callback: Option<Py<PyAny>>,
    total: usize,
    reported: Option<usize>,
}

impl<'a> Reporter<'a> {
    pub fn new(done: &'a AtomicUsize, callback: Option<Py<PyAny>>, total: usize) -> Self {
        Reporter { done, callback, total, reported: None }
    }

    /// Calls back with the count, where it changed since the last call.
    pub fn tick(&mut self, py: Python<'_>) -> PyResult<()> {
        let n = self.done.load(Ordering::Relaxed);
        if let Some(f) = self.callback.as_ref().filter(|_| self.reported != Some(n)) {
            self.reported = Some(n);
            f.call1(py, (n, self.total))?;
        }
        Ok(())
    }
}

/// One more unit of work finished (called from the worker threads).
pub fn count(done: &AtomicUsize) {
    done.fetch_add(1, Ordering::Relaxed);
}
