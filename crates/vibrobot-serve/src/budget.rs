//! The work of one request, bounded: a run slot out of [`crate::Limits::concurrent_runs`], a
//! cancellation flag and a wall-clock deadline that the integrator checks before every step.
//!
//! The flag is set when the request's future is dropped (its client went away) or when a newer
//! request of the same client and route replaces it (header [`CLIENT_HEADER`]); the run then
//! stops within one step and its slot is free at once. A request that waits for a slot longer
//! than its time budget is refused with `503`.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::http::{HeaderMap, StatusCode};
use serde_json::{json, Value as JsonValue};
use tokio::sync::Semaphore;
use vibrobot_core::Budget;

use crate::errors::{ApiError, Stopped};
use crate::Limits;

/// The header naming the page instance that sent a request: a newer request of the same
/// client to the same route cancels the older one.
pub const CLIENT_HEADER: &str = "x-vibrobot-client";

/// Counters of the server's work, read by `GET /api/status`.
#[derive(Debug, Default)]
pub struct Counters {
    /// Runs (and sweeps) computing now.
    pub running: AtomicU64,
    /// Requests waiting for a run slot.
    pub waiting: AtomicU64,
    /// Runs stopped because their client went away or a newer request replaced them.
    pub cancelled: AtomicU64,
    /// Runs stopped by their wall-clock deadline.
    pub out_of_time: AtomicU64,
}

impl Counters {
    pub fn json(&self) -> JsonValue {
        let get = |c: &AtomicU64| c.load(Ordering::Relaxed);
        json!({
            "running": get(&self.running),
            "waiting": get(&self.waiting),
            "cancelled": get(&self.cancelled),
            "out_of_time": get(&self.out_of_time),
        })
    }
}

/// The run slots, the cancellation flags of the requests in flight by client, the counters.
pub struct Work {
    slots: Arc<Semaphore>,
    latest: Mutex<HashMap<(String, &'static str), Arc<AtomicBool>>>,
    pub counters: Counters,
}

impl Work {
    pub fn new(limits: &Limits) -> Self {
        Work {
            slots: Arc::new(Semaphore::new(limits.concurrent_runs)),
            latest: Mutex::new(HashMap::new()),
            counters: Counters::default(),
        }
    }
}

/// Sets the request's flag when dropped (the request future of a client that went away is
/// dropped), and forgets it as its client's latest.
struct Ticket {
    work: Arc<Work>,
    cancel: Arc<AtomicBool>,
    client: Option<(String, &'static str)>,
}

impl Drop for Ticket {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        if let Some(client) = self.client.take() {
            let mut latest = self.work.latest.lock().expect("never poisoned: no panics under the lock");
            if latest.get(&client).is_some_and(|c| Arc::ptr_eq(c, &self.cancel)) {
                latest.remove(&client);
            }
        }
    }
}

/// Decrements a counter when dropped.
struct Gauge<'a>(&'a AtomicU64);

impl<'a> Gauge<'a> {
    fn up(c: &'a AtomicU64) -> Self {
        c.fetch_add(1, Ordering::Relaxed);
        Gauge(c)
    }
}

impl Drop for Gauge<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Runs `work` on the blocking pool in `slots` run slots (one a thread it uses), with the
/// request's [`Budget`]: its flag (set if the request is dropped or replaced) and a deadline
/// [`Limits::max_request_s`] after the slots were taken. `route` names the kind of request a
/// newer one of the same client replaces.
pub async fn bounded<T: Send + 'static>(
    work_state: &Arc<Work>,
    limits: &Limits,
    headers: &HeaderMap,
    (route, slots): (&'static str, usize),
    work: impl FnOnce(Budget) -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    let client = headers
        .get(CLIENT_HEADER)
        .and_then(|v| v.to_str().ok())
        .filter(|c| !c.is_empty() && c.len() <= 64)
        .map(|c| (c.to_string(), route));
    if let Some(client) = &client {
        let mut latest = work_state.latest.lock().expect("never poisoned: no panics under the lock");
        if let Some(older) = latest.insert(client.clone(), cancel.clone()) {
            older.store(true, Ordering::Relaxed);
        }
    }
    let _ticket = Ticket { work: work_state.clone(), cancel: cancel.clone(), client };
    let budget_s = Duration::from_secs_f64(limits.max_request_s);
    let permit = {
        let _waiting = Gauge::up(&work_state.counters.waiting);
        let slots = slots.clamp(1, limits.concurrent_runs) as u32;
        tokio::time::timeout(budget_s, work_state.slots.clone().acquire_many_owned(slots)).await
    };
    let Ok(permit) = permit else {
        return Err(ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "every one of the {} run slots stayed busy for {} s; try again",
                limits.concurrent_runs, limits.max_request_s
            ),
        ));
    };
    let permit = permit.expect("the semaphore is never closed");
    if cancel.load(Ordering::Relaxed) {
        // Replaced while it waited: its slots go straight to the next request.
        work_state.counters.cancelled.fetch_add(1, Ordering::Relaxed);
        return Err(ApiError::simulation(
            vibrobot_core::SimError::Cancelled { t: 0.0 },
            0.0,
            limits.max_request_s,
        ));
    }
    let budget = Budget { cancel: Some(cancel.clone()), deadline: Some(Instant::now() + budget_s) };
    let state = work_state.clone();
    tokio::task::spawn_blocking(move || {
        let _permit = permit;
        let _running = Gauge::up(&state.counters.running);
        let out = work(budget);
        if let Err(e) = &out {
            count_stop(&state.counters, e);
        }
        out
    })
    .await
    .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
}

/// Counts a run that its budget stopped.
fn count_stop(c: &Counters, e: &ApiError) {
    match e.stopped {
        Some(Stopped::Cancelled) => c.cancelled.fetch_add(1, Ordering::Relaxed),
        Some(Stopped::OutOfTime) => c.out_of_time.fetch_add(1, Ordering::Relaxed),
        None => 0,
    };
}
