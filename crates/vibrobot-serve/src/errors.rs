//! Refused and failed requests: every one is answered with a JSON body
//! `{"error": message, "key": key or null, "value": value or null}` and its status code.
//!
//! - `400` the request is wrong: malformed JSON, an unknown field, a value of the wrong type or
//!   out of its key's range, a value beyond the server's bounds ([`crate::Limits`]);
//! - `404` no such route, `405` a route that takes another method;
//! - `408` the body did not arrive within the read timeout;
//! - `413` the body is larger than [`crate::Limits::max_body_bytes`];
//! - `415` the body is not declared `application/json`;
//! - `410` (never seen: its client is gone) a run cancelled;
//! - `422` a valid scenario whose simulation failed, or ran out of its time budget;
//! - `503` every run slot stayed busy for the whole time budget.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::{json, Value as JsonValue};
use vibrobot_core::SimError;
use vibrobot_scenario::ScenarioError;

/// A refused or failed request.
#[derive(Debug)]
pub struct ApiError {
    pub status: StatusCode,
    pub message: String,
    /// The key (or request field) the message is about.
    pub key: Option<String>,
    /// The value given for `key`, as the request sent it.
    pub value: JsonValue,
    /// What of the request's budget stopped its run, if that is why it failed.
    pub stopped: Option<Stopped>,
}

/// What of a request's budget stopped its run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    /// The client went away, or a newer request replaced this one.
    Cancelled,
    /// The wall-clock deadline passed.
    OutOfTime,
}

impl ApiError {
    pub fn new(status: StatusCode, message: impl Into<String>) -> Self {
        ApiError { status, message: message.into(), key: None, value: JsonValue::Null, stopped: None }
    }

    /// A `400` about `key`, whose value was `value`.
    pub fn bad(key: &str, value: JsonValue, message: impl Into<String>) -> Self {
        ApiError { key: Some(key.into()), value, ..ApiError::new(StatusCode::BAD_REQUEST, message) }
    }

    /// Names the key and value the error is about.
    pub fn at(mut self, key: &str, value: JsonValue) -> Self {
        self.key = Some(key.into());
        self.value = value;
        self
    }

    fn stopped_by(mut self, s: Stopped) -> Self {
        self.stopped = Some(s);
        self
    }

    /// A scenario refused by its validation: `400` at the key it names, with the value the
    /// request gave there (`given` looks a key up in the request; null for a key not given,
    /// such as a required one).
    pub fn scenario(e: ScenarioError, given: impl Fn(&str) -> Option<JsonValue>) -> Self {
        let mut out = ApiError::new(StatusCode::BAD_REQUEST, e.to_string());
        if let Some(key) = e.key() {
            out = out.at(key, given(key).unwrap_or(JsonValue::Null));
        }
        out
    }

    /// A run that failed: `422`. Running out of the wall-clock budget names the run length,
    /// the key that sets how much there is to compute.
    pub fn simulation(e: SimError, t_end: f64, max_request_s: f64) -> Self {
        let status = StatusCode::UNPROCESSABLE_ENTITY;
        match e {
            SimError::Cancelled { t } => ApiError {
                stopped: Some(Stopped::Cancelled),
                ..ApiError::new(
                    StatusCode::GONE,
                    format!("cancelled at t = {t} s: the client went away or a newer request replaced it"),
                )
            },
            SimError::OutOfTime { t } => ApiError::new(
                status,
                format!(
                    "the run was stopped at t = {t:.4} s of {t_end} s: the page computes at most \
                     {max_request_s} s per request (vibrobot serve --max-request-s); shorten \
                     simulation.t_end_s, loosen simulation.rtol or raise simulation.max_step_s"
                ),
            )
            .at(vibrobot_scenario::keys::T_END.path, json!(t_end))
            .stopped_by(Stopped::OutOfTime),
            SimError::TooManySteps { max_steps, .. } => ApiError::new(status, e.to_string())
                .at(vibrobot_scenario::keys::MAX_STEPS.path, json!(max_steps)),
            e => ApiError::new(status, e.to_string()),
        }
    }
}

impl From<ScenarioError> for ApiError {
    fn from(e: ScenarioError) -> Self {
        ApiError::scenario(e, |_| None)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = json!({ "error": self.message, "key": self.key, "value": self.value });
        (self.status, Json(body)).into_response()
    }
}

/// `404` for a path the server does not serve.
pub async fn not_found(uri: axum::http::Uri) -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, format!("{}: no such page or API route", uri.path()))
}

/// `405` for a route asked with a method it does not take.
pub async fn wrong_method(method: axum::http::Method, uri: axum::http::Uri) -> ApiError {
    ApiError::new(
        StatusCode::METHOD_NOT_ALLOWED,
        format!("{method} {}: not a method of this route", uri.path()),
    )
}
