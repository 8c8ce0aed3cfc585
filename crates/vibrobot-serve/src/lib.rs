//! # vibrobot-serve
//!
//! `vibrobot serve`: a local HTTP server behind an interactive page. The page's files and the
//! shipped scenarios are compiled in, so the server reads no file at all; every run goes
//! through the same scenario validation as `vibrobot run`.
//!
//! The API (JSON bodies; a scenario is an object of key paths, `{"robot.kind": "solenoid",
//! "excitation.frequency_hz": 6.0, ...}`):
//! - `GET /api/models`: each model's kind and keys (unit, default, range, meaning);
//! - `GET /api/scenarios`: the shipped scenarios with their values;
//! - `POST /api/run` `{"scenario": {...}}`: samples, events, summary and the scenario's TOML;
//! - `POST /api/sweep` `{"scenario": {...}, "key": K, "from": a, "to": b, "points": n}`: the
//!   steady mean speed at `n` values of the real key `K`;
//! - `POST /api/csv` `{"scenario": {...}}`: the run's `timeseries.csv`.
//!
//! Bad input is answered `400` with `{"error": message, "key": key}`, the key where the
//! message is about one. Requests are bounded ([`Limits`]); a request whose client goes away
//! stops its run at the next sample.

use std::net::SocketAddr;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::Deserialize;
use serde_json::{json, Map, Value as Json_};
use tokio::sync::Semaphore;
use vibrobot_core::analysis::Sink;
use vibrobot_core::registry::MODELS;
use vibrobot_core::spec::{DefaultValue, Domain, Key, Range, Value};
use vibrobot_core::Event;
use vibrobot_scenario::output::{summary_json, TimeseriesWriter};
use vibrobot_scenario::registry::json_of;
use vibrobot_scenario::{keys, Model, Scenario, ScenarioError};

include!(concat!(env!("OUT_DIR"), "/scenarios.rs"));

const INDEX_HTML: &str = include_str!("../web/index.html");
const APP_JS: &str = include_str!("../web/app.js");
const STYLE_CSS: &str = include_str!("../web/style.css");

/// What one request may ask for.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Longest simulated time of a run, s.
    pub max_t_end_s: f64,
    /// Largest `output.max_bytes` a request may give (and the value of those that give none).
    pub max_bytes: u64,
    /// Most points of a sweep.
    pub max_sweep_points: usize,
    /// Most events listed in a run's answer (all are counted in its summary).
    pub max_events: usize,
    /// Runs computed at once; further requests wait.
    pub concurrent_runs: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_t_end_s: 30.0,
            max_bytes: 20_000_000,
            max_sweep_points: 200,
            max_events: 20_000,
            concurrent_runs: 4,
        }
    }
}

#[derive(Clone)]
struct AppState {
    limits: Limits,
    runs: Arc<Semaphore>,
}

/// The server's routes.
pub fn router(limits: Limits) -> Router {
    let state = AppState { limits, runs: Arc::new(Semaphore::new(limits.concurrent_runs)) };
    Router::new()
        .route("/", get(|| async { page(INDEX_HTML, "text/html; charset=utf-8") }))
        .route("/app.js", get(|| async { page(APP_JS, "text/javascript; charset=utf-8") }))
        .route("/style.css", get(|| async { page(STYLE_CSS, "text/css; charset=utf-8") }))
        .route("/api/models", get(models))
        .route("/api/scenarios", get(scenarios))
        .route("/api/run", post(run))
        .route("/api/sweep", post(sweep))
        .route("/api/csv", post(csv))
        .with_state(state)
}

/// Serves the page at `addr` until the process ends; `on_listen` receives the bound address.
pub async fn serve(addr: SocketAddr, on_listen: impl FnOnce(SocketAddr)) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(addr).await?;
    on_listen(listener.local_addr()?);
    axum::serve(listener, router(Limits::default())).await
}

fn page(body: &'static str, mime: &'static str) -> Response {
    ([(header::CONTENT_TYPE, mime), (header::CACHE_CONTROL, "no-cache")], body).into_response()
}

/// A refused request.
#[derive(Debug)]
struct ApiError {
    status: StatusCode,
    message: String,
    key: Option<String>,
}

impl ApiError {
    fn bad(message: impl Into<String>, key: Option<&str>) -> Self {
        ApiError { status: StatusCode::BAD_REQUEST, message: message.into(), key: key.map(str::to_string) }
    }
}

impl From<ScenarioError> for ApiError {
    fn from(e: ScenarioError) -> Self {
        ApiError::bad(e.to_string(), e.key())
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, Json(json!({ "error": self.message, "key": self.key }))).into_response()
    }
}

/// The JSON of a key's valid values, for a control.
fn domain_json(d: &Domain) -> Json_ {
    match *d {
        Domain::Real(r) => {
            let (lo, lo_open, hi, hi_open) = match r {
                Range::Finite => (None, false, None, false),
                Range::Positive => (Some(0.0), true, None, false),
                Range::NonNegative => (Some(0.0), false, None, false),
                Range::Interval { lo, lo_open, hi, hi_open } => (Some(lo), lo_open, Some(hi), hi_open),
            };
            json!({ "type": "real", "lo": lo, "lo_open": lo_open, "hi": hi, "hi_open": hi_open })
        }
        Domain::Count { min, max } => json!({ "type": "count", "lo": min, "hi": max }),
        Domain::Flag => json!({ "type": "flag" }),
        Domain::Choice(words) => json!({ "type": "choice", "choices": words }),
        Domain::Text => json!({ "type": "text" }),
    }
}

fn key_json(k: &Key) -> Json_ {
    let default = match k.default {
        DefaultValue::Derived(_) | DefaultValue::Required => Json_::Null,
        _ => json_of(&k.default_value()),
    };
    json!({
        "path": k.path,
        "unit": k.unit,
        "meaning": k.meaning,
        "default": default,
        "default_text": k.default_text(),
        "range": k.domain.describe(),
        "domain": domain_json(&k.domain),
    })
}

/// The page's controls of each model: its own keys, then the run length.
async fn models() -> Json<Json_> {
    let list: Vec<Json_> = MODELS
        .iter()
        .map(|m| {
            let mut ks: Vec<Json_> = m.keys.iter().map(|k| key_json(k)).collect();
            ks.push(key_json(&keys::T_END));
            json!({ "kind": m.kind, "keys": ks })
        })
        .collect();
    Json(Json_::Array(list))
}

/// A scenario's values as the API's object of key paths.
fn scenario_values(s: &Scenario) -> Map<String, Json_> {
    let mut m = Map::new();
    m.insert(keys::KIND.path.into(), json!(s.kind()));
    for (path, v) in s.values.iter() {
        m.insert(path.into(), json_of(&Some(v.clone())));
    }
    m
}

async fn scenarios() -> Json<Json_> {
    let list: Vec<Json_> = SCENARIOS
        .iter()
        .filter_map(|(name, text)| {
            let s = Scenario::parse(text, name, &[]).expect("shipped scenarios are valid");
            (!s.is_multibody())
                .then(|| json!({ "name": name, "kind": s.kind(), "values": scenario_values(&s) }))
        })
        .collect();
    Json(Json_::Array(list))
}

/// A scenario as the API sends it: key paths to values.
#[derive(Deserialize)]
struct RunRequest {
    scenario: Map<String, Json_>,
}

#[derive(Deserialize)]
struct SweepRequest {
    scenario: Map<String, Json_>,
    key: String,
    from: f64,
    to: f64,
    points: usize,
}

/// Builds and checks the scenario of a request, within `limits`.
fn scenario_of(values: &Map<String, Json_>, limits: &Limits) -> Result<Scenario, ApiError> {
    let mut table = toml::Table::new();
    for (path, v) in values {
        let Some((section, name)) = path.split_once('.') else {
            return Err(ApiError::bad(
                format!("{path} = {v}: not a key (keys are section.name)"),
                Some(path),
            ));
        };
        let value = match v {
            Json_::Bool(b) => toml::Value::Boolean(*b),
            Json_::String(t) => toml::Value::String(t.clone()),
            Json_::Number(n) => match n.as_i64() {
                Some(i) => toml::Value::Integer(i),
                None => toml::Value::Float(n.as_f64().expect("a JSON number is an f64")),
            },
            other => {
                return Err(ApiError::bad(
                    format!("{path} = {other}: expected a number, a string or a boolean"),
                    Some(path),
                ))
            }
        };
        let entry = table.entry(section).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(t) = entry {
            t.insert(name.to_string(), value);
        }
    }
    let mut s = Scenario::from_table(table, "request", &[])?;
    if s.is_multibody() {
        return Err(ApiError::bad(
            "robot.model = multibody: the page runs the lumped model only",
            Some(keys::MODEL.path),
        ));
    }
    if s.t_end() > limits.max_t_end_s {
        return Err(ApiError::bad(
            format!("{} = {}: the page runs at most {} s", keys::T_END.path, s.t_end(), limits.max_t_end_s),
            Some(keys::T_END.path),
        ));
    }
    match s.values.given(&keys::MAX_BYTES) {
        Some(Value::Count(n)) if *n > limits.max_bytes => {
            return Err(ApiError::bad(
                format!("{} = {n}: the page writes at most {} bytes", keys::MAX_BYTES.path, limits.max_bytes),
                Some(keys::MAX_BYTES.path),
            ))
        }
        Some(_) => {}
        None => s.set(keys::MAX_BYTES.path, Value::Count(limits.max_bytes))?,
    }
    Ok(s)
}

/// Sets a flag when dropped: the request future of a client that went away is dropped, and
/// its run sees the flag at its next sample.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Keeps the samples and events of a run (or nothing, for a sweep point) and stops the run
/// once cancelled.
struct Collect {
    keep: bool,
    max_events: usize,
    t: Vec<f64>,
    y: Vec<Vec<f64>>,
    a1: Vec<f64>,
    events: Vec<Event>,
    cancel: Arc<AtomicBool>,
}

impl Collect {
    fn new(columns: usize, keep: bool, limits: &Limits, cancel: Arc<AtomicBool>) -> Self {
        Collect {
            keep,
            max_events: limits.max_events,
            t: Vec::new(),
            y: vec![Vec::new(); columns],
            a1: Vec::new(),
            events: Vec::new(),
            cancel,
        }
    }
}

impl Sink for Collect {
    fn sample(&mut self, t: f64, y: &[f64], a1: f64) -> ControlFlow<()> {
        if self.cancel.load(Ordering::Relaxed) {
            return ControlFlow::Break(());
        }
        if self.keep {
            self.t.push(t);
            for (col, v) in self.y.iter_mut().zip(y) {
                col.push(*v);
            }
            self.a1.push(a1);
        }
        ControlFlow::Continue(())
    }

    fn event(&mut self, event: &Event) {
        if self.keep && self.events.len() < self.max_events {
            self.events.push(event.clone());
        }
    }
}

/// A finished run of a request.
struct Done {
    scenario: Scenario,
    model: Model,
    notes: Vec<String>,
    summary: Json_,
    samples: Collect,
}

/// Runs `s` to its end, keeping the samples; `None` when cancelled.
fn run_scenario(s: Scenario, limits: &Limits, cancel: Arc<AtomicBool>) -> Result<Option<Done>, ApiError> {
    let (model, notes) = Model::from_scenario(&s)?;
    s.check_output_size(model.state_names().len() + 2)?;
    let mut sink = Collect::new(model.state_names().len(), true, limits, cancel.clone());
    let run = model.run_scenario_into(&s, &mut sink).map_err(|e| ApiError::bad(e.to_string(), None))?;
    if cancel.load(Ordering::Relaxed) {
        return Ok(None);
    }
    let summary = summary_json(&model, &s.options(), &run);
    Ok(Some(Done { scenario: s, model, notes, summary, samples: sink }))
}

/// Runs `work` on the blocking pool, at most [`Limits::concurrent_runs`] at once; `work`
/// receives the flag that the request's cancellation sets.
async fn blocking<T: Send + 'static>(
    state: &AppState,
    work: impl FnOnce(Arc<AtomicBool>) -> Result<Option<T>, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    let _guard = CancelOnDrop(cancel.clone());
    let permit = state.runs.clone().acquire_owned().await.expect("the semaphore is never closed");
    let out = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        work(cancel)
    })
    .await
    .map_err(|e| ApiError {
        status: StatusCode::INTERNAL_SERVER_ERROR,
        message: e.to_string(),
        key: None,
    })??;
    out.ok_or_else(|| ApiError::bad("cancelled", None))
}

async fn run(State(state): State<AppState>, Json(req): Json<RunRequest>) -> Result<Json<Json_>, ApiError> {
    let limits = state.limits;
    let s = scenario_of(&req.scenario, &limits)?;
    let done = blocking(&state, move |cancel| run_scenario(s, &limits, cancel)).await?;
    let c = &done.samples;
    let mut series = Map::new();
    series.insert("t".into(), json!(c.t));
    for (name, col) in done.model.state_names().iter().zip(&c.y) {
        series.insert(name.to_string(), json!(col));
    }
    series.insert("a1".into(), json!(c.a1));
    let events: Vec<Json_> =
        c.events.iter().map(|e| json!({ "t": e.t, "kind": e.kind.to_string(), "guard": e.guard })).collect();
    Ok(Json(json!({
        "kind": done.model.kind(),
        "states": done.model.state_names(),
        "series": series,
        "events": events,
        "summary": done.summary,
        "notes": done.notes,
        "toml": done.scenario.to_toml(),
    })))
}

async fn csv(State(state): State<AppState>, Json(req): Json<RunRequest>) -> Result<Response, ApiError> {
    let limits = state.limits;
    let s = scenario_of(&req.scenario, &limits)?;
    let done = blocking(&state, move |cancel| run_scenario(s, &limits, cancel)).await?;
    let c = &done.samples;
    let mut w = TimeseriesWriter::new(Vec::new(), done.model.state_names()).expect("writing to memory");
    let mut y = vec![0.0; c.y.len()];
    for k in 0..c.t.len() {
        for (yi, col) in y.iter_mut().zip(&c.y) {
            *yi = col[k];
        }
        w.row(c.t[k], &y, c.a1[k]).expect("writing to memory");
    }
    let body = w.finish().expect("writing to memory");
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv"),
            (header::CONTENT_DISPOSITION, "attachment; filename=\"timeseries.csv\""),
        ],
        body,
    )
        .into_response())
}

async fn sweep(
    State(state): State<AppState>,
    Json(req): Json<SweepRequest>,
) -> Result<Json<Json_>, ApiError> {
    let limits = state.limits;
    let s = scenario_of(&req.scenario, &limits)?;
    let key = keys::find(&req.key)
        .filter(|k| matches!(k.domain, Domain::Real(_)) && s.model.reads(k.path))
        .ok_or_else(|| {
        ApiError::bad(format!("key = {}: not a real key of the {} model", req.key, s.kind()), Some("key"))
    })?;
    if !(2..=limits.max_sweep_points).contains(&req.points) {
        return Err(ApiError::bad(
            format!("points = {}: must be in [2, {}]", req.points, limits.max_sweep_points),
            Some("points"),
        ));
    }
    let (from, to, n) = (req.from, req.to, req.points);
    let speeds = blocking(&state, move |cancel| {
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let x = from + (to - from) * i as f64 / (n - 1) as f64;
            let mut p = s.clone();
            p.set(key.path, Value::Real(x))?;
            let (model, _) = Model::from_scenario(&p)?;
            let mut sink = Collect::new(0, false, &limits, cancel.clone());
            let run =
                model.run_scenario_into(&p, &mut sink).map_err(|e| ApiError::bad(e.to_string(), None))?;
            if cancel.load(Ordering::Relaxed) {
                return Ok(None);
            }
            out.push(json!({ "x": x, "steady_mean_speed_m_s": run.summary.steady_mean_speed_m_s }));
        }
        Ok(Some(out))
    })
    .await?;
    Ok(Json(json!({ "key": key.path, "unit": key.unit, "points": speeds })))
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    fn state(concurrent_runs: usize) -> AppState {
        AppState {
            limits: Limits { concurrent_runs, ..Limits::default() },
            runs: Arc::new(Semaphore::new(concurrent_runs)),
        }
    }

    #[tokio::test]
    async fn dropping_a_request_cancels_its_work_and_frees_its_slot() {
        let state = state(1);
        let (tx, rx) = std::sync::mpsc::channel();
        let work = blocking(&state, move |cancel| {
            while !cancel.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(1));
            }
            tx.send(()).unwrap();
            Ok(Some(()))
        });
        assert!(tokio::time::timeout(Duration::from_millis(50), work).await.is_err(), "the work waits");
        rx.recv_timeout(Duration::from_secs(5)).expect("the work saw its cancellation");
        let next = blocking(&state, |_| Ok(Some(7)));
        assert_eq!(tokio::time::timeout(Duration::from_secs(5), next).await.unwrap().unwrap(), 7);
    }

    #[test]
    fn a_cancelled_run_stops_at_its_first_sample() {
        let (_, text) = SCENARIOS.iter().find(|(n, _)| *n == "fig7_solenoid_6hz_3s").unwrap();
        let s = Scenario::parse(text, "fig7", &[]).unwrap();
        assert!(run_scenario(s.clone(), &Limits::default(), Arc::new(AtomicBool::new(false)))
            .unwrap()
            .is_some());
        assert!(run_scenario(s, &Limits::default(), Arc::new(AtomicBool::new(true))).unwrap().is_none());
    }
}
