//! # vibrobot-serve
//!
//! `vibrobot serve`: a local HTTP server behind an interactive page. The page's files and the
//! shipped scenarios are compiled in, so the server reads no file at all; every run goes
//! through the same scenario validation as `vibrobot run`.
//!
//! The API (JSON bodies; a scenario is an object of key paths, `{"robot.kind": "solenoid",
//! "excitation.frequency_hz": 6.0, ...}`):
//! - `GET /api/models`: each model's kind and keys (label, unit, default, range, meaning);
//! - `GET /api/scenarios`: the shipped scenarios with their values;
//! - `GET /api/status`: the server's bounds ([`Limits`]) and the work in progress;
//! - `POST /api/keys` `{"scenario": {...}}`: the keys its model does not read with its values
//!   (the coil's under `excitation.source = force`, the friction coefficients under the clutch);
//! - `POST /api/run` `{"scenario": {...}}`: samples, events, summary, unread keys and the
//!   scenario's TOML (the keys given, nothing added);
//! - `POST /api/sweep` `{"scenario": {...}, "key": K, "from": a, "to": b, "points": n}`: the
//!   steady mean speed at `n` values of the real key `K`, one the model reads, as `vibrobot
//!   sweep` finds it (the study crate's [`vibrobot_study::Study`], its default steady-state
//!   settings, the scenario's `simulation.t_end_s` the time limit of each point);
//! - `POST /api/csv` `{"scenario": {...}}`: the run's `timeseries.csv`.
//!
//! What the server guarantees:
//! - every refusal and failure is JSON `{"error": message, "key": key, "value": value}` (the key
//!   or request field the message is about, and the value sent there, or null) with its status
//!   code ([`errors`]); unknown fields are refused;
//! - each request's work is bounded ([`Limits`], defaults in brackets): the run length
//!   (30 s simulated), the samples of a run (100 001) and of a sweep (2 000 000), the sweep's
//!   points (200), `simulation.max_steps` (1e7) and, through it, `simulation.max_step_s`, the
//!   answer's size (20 MB), and a wall-clock budget (10 s, `vibrobot serve --max-request-s`)
//!   that the integrator checks before every step ([`budget`]);
//! - a run stops within one step when its client goes away or a newer request of the same
//!   page replaces it, and frees its slot at once; at most [`Limits::concurrent_runs`] run at
//!   once (a sweep computes on [`Limits::sweep_threads`] and takes as many slots), the others
//!   wait (at most the time budget);
//! - headers and bodies must arrive within [`Limits::read_timeout_s`] (10 s), bodies be at
//!   most [`Limits::max_body_bytes`] (1 MB); at most [`Limits::max_connections`] connections
//!   are served at once.

mod body;
mod bounds;
pub mod budget;
mod controls;
pub mod errors;
mod routes;
mod run;

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde_json::{json, Value as JsonValue};
use tokio::sync::Semaphore;

use budget::Work;

include!(concat!(env!("OUT_DIR"), "/scenarios.rs"));

/// The page's files: path, content, media type.
const FILES: &[(&str, &str, &str)] = &[
    ("/", include_str!("../web/index.html"), "text/html; charset=utf-8"),
    ("/style.css", include_str!("../web/style.css"), "text/css; charset=utf-8"),
    ("/plot.js", include_str!("../web/plot.js"), "text/javascript; charset=utf-8"),
    ("/controls.js", include_str!("../web/controls.js"), "text/javascript; charset=utf-8"),
    ("/robot.js", include_str!("../web/robot.js"), "text/javascript; charset=utf-8"),
    ("/app.js", include_str!("../web/app.js"), "text/javascript; charset=utf-8"),
];

/// What one request may ask for, and how long it may take.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Longest simulated time of a run, s.
    pub max_t_end_s: f64,
    /// Most samples of a run (`t_end_s * sample_hz + 1`).
    pub max_samples: u64,
    /// Most samples computed by a sweep, over all its points.
    pub max_sweep_samples: u64,
    /// Largest `output.max_bytes` a request may give, and the largest time series the page
    /// sends.
    pub max_bytes: u64,
    /// Most points of a sweep.
    pub max_sweep_points: usize,
    /// Most events listed in a run's answer (all are counted in its summary).
    pub max_events: usize,
    /// Largest `simulation.max_steps`: integration steps of one run.
    pub max_steps: u64,
    /// Wall-clock budget of one request's run or sweep, s (and of its wait for a slot).
    pub max_request_s: f64,
    /// Runs computed at once; further requests wait.
    pub concurrent_runs: usize,
    /// Threads of one sweep; it takes as many of the [`Limits::concurrent_runs`] slots.
    pub sweep_threads: usize,
    /// Time a client has to send a request's headers, and then its body, s.
    pub read_timeout_s: f64,
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Connections served at once; further ones wait to be accepted.
    pub max_connections: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_t_end_s: 30.0,
            max_samples: 100_001,
            max_sweep_samples: 2_000_000,
            max_bytes: 20_000_000,
            max_sweep_points: 200,
            max_events: 20_000,
            max_steps: 10_000_000,
            max_request_s: 10.0,
            concurrent_runs: 4,
            sweep_threads: 2,
            read_timeout_s: 10.0,
            max_body_bytes: 1_000_000,
            max_connections: 256,
        }
    }
}

impl Limits {
    /// The bounds a page shows.
    pub fn json(&self) -> JsonValue {
        json!({
            "max_t_end_s": self.max_t_end_s,
            "max_samples": self.max_samples,
            "max_sweep_samples": self.max_sweep_samples,
            "max_sweep_points": self.max_sweep_points,
            "max_steps": self.max_steps,
            "max_request_s": self.max_request_s,
        })
    }
}

/// What every handler shares: the bounds and the run slots.
#[derive(Clone)]
pub struct AppState {
    limits: Limits,
    work: Arc<Work>,
}

/// The server's routes; every answer of an API route is JSON (or the CSV asked for).
pub fn router(limits: Limits) -> Router {
    let state = AppState { limits, work: Arc::new(Work::new(&limits)) };
    let files = FILES.iter().fold(Router::new(), |r, &(path, body, mime)| {
        r.route(path, get(move || async move { page(body, mime) }))
    });
    files
        .route("/api/models", get(routes::models))
        .route("/api/scenarios", get(routes::scenarios))
        .route("/api/status", get(routes::status))
        .route("/api/keys", post(routes::unread_keys))
        .route("/api/run", post(routes::run))
        .route("/api/sweep", post(routes::sweep))
        .route("/api/csv", post(routes::csv))
        .fallback(errors::not_found)
        .method_not_allowed_fallback(errors::wrong_method)
        .with_state(state)
}

/// Serves the page at `addr` within `limits` until the process ends; `on_listen` receives
/// the bound address. Each connection must send its headers within the read timeout.
pub async fn serve(
    addr: SocketAddr,
    limits: Limits,
    on_listen: impl FnOnce(SocketAddr),
) -> std::io::Result<()> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use tower_service::Service;

    let listener = tokio::net::TcpListener::bind(addr).await?;
    on_listen(listener.local_addr()?);
    let app = router(limits);
    let connections = Arc::new(Semaphore::new(limits.max_connections));
    loop {
        let permit = connections.clone().acquire_owned().await.expect("the semaphore is never closed");
        let (stream, _) = match listener.accept().await {
            Ok(c) => c,
            // Out of file descriptors, a connection reset before it was accepted: go on.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(10)).await;
                continue;
            }
        };
        let app = app.clone();
        tokio::spawn(async move {
            let _permit = permit;
            let service = hyper::service::service_fn(move |req: hyper::Request<hyper::body::Incoming>| {
                app.clone().call(req.map(axum::body::Body::new))
            });
            // A connection that fails (reset, header timeout) only ends itself.
            let _ = hyper::server::conn::http1::Builder::new()
                .timer(TokioTimer::new())
                .header_read_timeout(Duration::from_secs_f64(limits.read_timeout_s))
                .serve_connection(TokioIo::new(stream), service)
                .await;
        });
    }
}

fn page(body: &'static str, mime: &'static str) -> Response {
    ([(header::CONTENT_TYPE, mime), (header::CACHE_CONTROL, "no-cache")], body).into_response()
}
