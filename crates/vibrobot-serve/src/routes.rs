//! The API's handlers: each takes its fields from the JSON body, checks them and runs the
//! work within its budget ([`crate::budget::bounded`]).

use axum::extract::State;
use axum::http::{header, HeaderMap};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::{json, Map, Value as JsonValue};
use vibrobot_core::registry::MODELS;
use vibrobot_core::spec::Domain;
use vibrobot_scenario::output::TimeseriesWriter;
use vibrobot_scenario::registry::json_of;
use vibrobot_scenario::{keys, Scenario};

use crate::body::Fields;
use crate::bounds::{scenario_of, RunSize};
use crate::budget::bounded;
use crate::controls::{key_json, unit_text, unread};
use crate::errors::ApiError;
use crate::run::{run_scenario, sweep_speeds, Done};
use crate::{AppState, SCENARIOS};
use vibrobot_core::initial;

/// The page's controls of each model: its own keys, the initial state's (those of components
/// the model's state lacks are among the unread keys), then the run length.
pub async fn models(State(state): State<AppState>) -> Json<JsonValue> {
    let list: Vec<JsonValue> = MODELS
        .iter()
        .map(|m| {
            let ks: Vec<JsonValue> = m
                .keys
                .iter()
                .copied()
                .chain(initial::KEYS)
                .chain([&keys::T_END])
                .map(|k| key_json(k, m.kind, &state.limits))
                .collect();
            json!({ "kind": m.kind, "keys": ks })
        })
        .collect();
    Json(JsonValue::Array(list))
}

/// A scenario's values as the API's object of key paths.
fn scenario_values(s: &Scenario) -> Map<String, JsonValue> {
    let mut m = Map::new();
    m.insert(keys::KIND.path.into(), json!(s.kind()));
    for (path, v) in s.values.iter() {
        m.insert(path.into(), json_of(&Some(v.clone())));
    }
    m
}

pub async fn scenarios() -> Json<JsonValue> {
    let list: Vec<JsonValue> = SCENARIOS
        .iter()
        .filter_map(|(name, text)| {
            let s = Scenario::parse(text, name, &[]).expect("shipped scenarios are valid");
            let title = s.title().map(str::to_string);
            (!s.is_multibody()).then(
                || json!({ "name": name, "kind": s.kind(), "title": title, "values": scenario_values(&s) }),
            )
        })
        .collect();
    Json(JsonValue::Array(list))
}

/// The server's bounds and the work in progress.
pub async fn status(State(state): State<AppState>) -> Json<JsonValue> {
    Json(json!({ "limits": state.limits.json(), "work": state.work.counters.json() }))
}

/// The scenario of a body `{"scenario": {...}}` and nothing else.
fn scenario_request(mut f: Fields, state: &AppState) -> Result<Scenario, ApiError> {
    let values = f.object("scenario")?;
    f.finish(&["scenario"])?;
    scenario_of(&values, &state.limits)
}

/// `POST /api/keys`: the keys the scenario's model does not read with its values.
pub async fn unread_keys(State(state): State<AppState>, f: Fields) -> Result<Json<JsonValue>, ApiError> {
    let s = scenario_request(f, &state)?;
    Ok(Json(json!({ "kind": s.kind(), "unread": unread(&s) })))
}

async fn run_request(
    state: &AppState,
    headers: &HeaderMap,
    f: Fields,
    route: &'static str,
) -> Result<Done, ApiError> {
    let s = scenario_request(f, state)?;
    let limits = state.limits;
    bounded(&state.work, &limits, headers, (route, 1), move |budget| run_scenario(s, &limits, &budget)).await
}

pub async fn run(
    State(state): State<AppState>,
    headers: HeaderMap,
    f: Fields,
) -> Result<Json<JsonValue>, ApiError> {
    let done = run_request(&state, &headers, f, "run").await?;
    let c = &done.samples;
    let mut series = Map::new();
    series.insert("t".into(), json!(c.t));
    for (name, col) in done.model.state_names().iter().zip(&c.y) {
        series.insert(name.to_string(), json!(col));
    }
    series.insert("a1".into(), json!(c.a1));
    let events: Vec<JsonValue> =
        c.events.iter().map(|e| json!({ "t": e.t, "kind": e.kind.to_string(), "guard": e.guard })).collect();
    Ok(Json(json!({
        "kind": done.model.kind(),
        "states": done.model.state_names(),
        "series": series,
        "events": events,
        "summary": done.summary,
        "notes": done.notes,
        "unread": unread(&done.scenario),
        "toml": done.scenario.to_toml(),
    })))
}

pub async fn csv(State(state): State<AppState>, headers: HeaderMap, f: Fields) -> Result<Response, ApiError> {
    let done = run_request(&state, &headers, f, "csv").await?;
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

pub async fn sweep(
    State(state): State<AppState>,
    headers: HeaderMap,
    mut f: Fields,
) -> Result<Json<JsonValue>, ApiError> {
    let limits = state.limits;
    let values = f.object("scenario")?;
    let key_name = f.string("key")?;
    let (from, to) = (f.number("from")?, f.number("to")?);
    let points = f.count("points")?;
    f.finish(&["scenario", "key", "from", "to", "points"])?;
    let s = scenario_of(&values, &limits)?;
    let unread = unread(&s);
    let key = keys::find(&key_name)
        .filter(|k| matches!(k.domain, Domain::Real(_)) && s.model.reads(k.path) && !unread.contains(&k.path))
        .ok_or_else(|| {
            ApiError::bad(
                "key",
                json!(key_name),
                format!(
                    "key = {key_name}: not a real key that the {} model reads with these values",
                    s.kind()
                ),
            )
        })?;
    if !(2..=limits.max_sweep_points as u64).contains(&points) {
        let m = format!("points = {points}: must be in [2, {}]", limits.max_sweep_points);
        return Err(ApiError::bad("points", json!(points), m));
    }
    if from == to {
        return Err(ApiError::bad(
            "to",
            json!(to),
            format!("from = to = {to}: nothing to sweep; give two different ends"),
        ));
    }
    // Each end must be a valid value within the bounds (they grow monotonically with it).
    let mut total_samples = 0.0;
    for (end, x) in [("from", from), ("to", to)] {
        let mut p = s.clone();
        p.set(key.path, vibrobot_core::spec::Value::Real(x)).map_err(|e| ApiError {
            key: Some(end.into()),
            value: json!(x),
            ..ApiError::from(e)
        })?;
        let size = RunSize::of(&p);
        size.check(&limits).map_err(|e| ApiError { key: Some(end.into()), value: json!(x), ..e })?;
        total_samples += size.samples() * points as f64 / 2.0;
    }
    if total_samples > limits.max_sweep_samples as f64 {
        let m = format!(
            "points = {points}: the sweep would compute about {total_samples:.0} samples; the page computes \
             at most {} a sweep: fewer points, a shorter {} or a lower {}",
            limits.max_sweep_samples,
            keys::T_END.path,
            keys::SAMPLE_HZ.path
        );
        return Err(ApiError::bad("points", json!(points), m));
    }
    let n = points as usize;
    let xs: Vec<f64> = (0..n).map(|i| from + (to - from) * i as f64 / (n - 1) as f64).collect();
    let threads = limits.sweep_threads.min(n);
    let speeds = bounded(&state.work, &limits, &headers, ("sweep", threads), move |budget| {
        sweep_speeds(&s, key, &xs, threads, &limits, &budget)
    })
    .await?;
    Ok(Json(json!({ "key": key.path, "unit": key.unit, "unit_text": unit_text(key.unit), "points": speeds })))
}
