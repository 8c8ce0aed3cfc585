//! A request's JSON body, read within the server's bounds, and its fields taken one by one
//! so that each refusal names the field and the value.

use std::time::Duration;

use axum::body::Body;
use axum::extract::{FromRequest, Request};
use axum::http::{header, StatusCode};
use serde_json::{Map, Value as JsonValue};

use crate::errors::ApiError;
use crate::AppState;

/// The top-level fields of a request body, each taken at most once; [`Fields::finish`]
/// refuses the ones left (unknown fields).
pub struct Fields(Map<String, JsonValue>);

impl<S: Send + Sync> FromRequest<S> for Fields
where
    AppState: axum::extract::FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, ApiError> {
        let state = <AppState as axum::extract::FromRef<S>>::from_ref(state);
        let limits = state.limits;
        let json = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).is_some_and(|v| {
            v.split(';').next().is_some_and(|m| m.trim().eq_ignore_ascii_case("application/json"))
        });
        if !json {
            let given =
                req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("none");
            return Err(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                format!("content-type {given}: the API takes application/json"),
            ));
        }
        let read = axum::body::to_bytes(Body::new(req.into_body()), limits.max_body_bytes);
        let bytes = match tokio::time::timeout(Duration::from_secs_f64(limits.read_timeout_s), read).await {
            Err(_) => {
                return Err(ApiError::new(
                    StatusCode::REQUEST_TIMEOUT,
                    format!("the body did not arrive within {} s", limits.read_timeout_s),
                ))
            }
            Ok(Err(_)) => {
                return Err(ApiError::new(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    format!("the body is larger than {} bytes (or was cut off)", limits.max_body_bytes),
                ))
            }
            Ok(Ok(b)) => b,
        };
        match serde_json::from_slice::<JsonValue>(&bytes) {
            Ok(JsonValue::Object(m)) => Ok(Fields(m)),
            Ok(other) => Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                format!("the body is {}: expected a JSON object", kind_of(&other)),
            )),
            Err(e) => Err(ApiError::new(StatusCode::BAD_REQUEST, format!("the body is not valid JSON: {e}"))),
        }
    }
}

/// What a JSON value is, for messages.
pub fn kind_of(v: &JsonValue) -> &'static str {
    match v {
        JsonValue::Null => "null",
        JsonValue::Bool(_) => "a boolean",
        JsonValue::Number(_) => "a number",
        JsonValue::String(_) => "a string",
        JsonValue::Array(_) => "an array",
        JsonValue::Object(_) => "an object",
    }
}

impl Fields {
    fn take(&mut self, name: &str) -> Result<JsonValue, ApiError> {
        self.0
            .remove(name)
            .ok_or_else(|| ApiError::bad(name, JsonValue::Null, format!("{name}: missing field")))
    }

    /// The object field `name`.
    pub fn object(&mut self, name: &str) -> Result<Map<String, JsonValue>, ApiError> {
        match self.take(name)? {
            JsonValue::Object(m) => Ok(m),
            v => {
                Err(ApiError::bad(name, v.clone(), format!("{name} = {v}: expected an object of key paths")))
            }
        }
    }

    /// The string field `name`.
    pub fn string(&mut self, name: &str) -> Result<String, ApiError> {
        match self.take(name)? {
            JsonValue::String(s) => Ok(s),
            v => Err(ApiError::bad(name, v.clone(), format!("{name} = {v}: expected a string"))),
        }
    }

    /// The number field `name`.
    pub fn number(&mut self, name: &str) -> Result<f64, ApiError> {
        match self.take(name)? {
            JsonValue::Number(n) => Ok(n.as_f64().expect("a JSON number is an f64")),
            v => Err(ApiError::bad(name, v.clone(), format!("{name} = {v}: expected a number"))),
        }
    }

    /// The whole-number field `name`.
    pub fn count(&mut self, name: &str) -> Result<u64, ApiError> {
        match self.take(name)? {
            JsonValue::Number(n) if n.as_u64().is_some() => Ok(n.as_u64().expect("checked")),
            v => Err(ApiError::bad(name, v.clone(), format!("{name} = {v}: expected a whole number"))),
        }
    }

    /// Refuses the fields not taken.
    pub fn finish(self, known: &[&str]) -> Result<(), ApiError> {
        match self.0.into_iter().next() {
            None => Ok(()),
            Some((name, v)) => Err(ApiError::bad(
                &name,
                v,
                format!("{name}: unknown field; the request takes {}", known.join(", ")),
            )),
        }
    }
}
