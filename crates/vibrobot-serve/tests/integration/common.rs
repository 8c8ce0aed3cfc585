//! Helpers of the API tests: requests through the router (no socket) and over a loopback
//! socket to a served instance.

use std::net::SocketAddr;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use tower::ServiceExt;
use vibrobot_serve::{router, Limits};

/// A request through the router of `limits`, with a JSON body `body` (sent as text).
pub async fn call_raw(
    limits: Limits,
    method: &str,
    uri: &str,
    mime: &str,
    body: String,
) -> (StatusCode, Vec<u8>) {
    let req = Request::builder().method(method).uri(uri).header("content-type", mime);
    let resp = router(limits).oneshot(req.body(Body::from(body)).unwrap()).await.unwrap();
    let status = resp.status();
    (status, resp.into_body().collect().await.unwrap().to_bytes().to_vec())
}

pub async fn call(method: &str, uri: &str, body: Option<Value>) -> (StatusCode, Vec<u8>) {
    let text = body.map_or_else(String::new, |b| b.to_string());
    call_raw(Limits::default(), method, uri, "application/json", text).await
}

pub async fn call_json(method: &str, uri: &str, body: Option<Value>) -> (StatusCode, Value) {
    let (status, bytes) = call(method, uri, body).await;
    (status, serde_json::from_slice(&bytes).unwrap())
}

/// A refusal's status and JSON body, checked to have the error's shape.
pub async fn refused(limits: Limits, uri: &str, mime: &str, body: String) -> (StatusCode, Value) {
    let (status, bytes) = call_raw(limits, "POST", uri, mime, body).await;
    let out: Value = serde_json::from_slice(&bytes)
        .unwrap_or_else(|e| panic!("{status}: not JSON ({e}): {}", String::from_utf8_lossy(&bytes)));
    let keys: Vec<&String> = out.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["error", "key", "value"], "{out}");
    assert!(out["error"].is_string(), "{out}");
    (status, out)
}

/// The values of the shipped scenario `name`, as `GET /api/scenarios` lists them.
pub async fn shipped(name: &str) -> serde_json::Map<String, Value> {
    let (status, list) = call_json("GET", "/api/scenarios", None).await;
    assert_eq!(status, StatusCode::OK);
    let s = list.as_array().unwrap().iter().find(|s| s["name"] == name).unwrap();
    s["values"].as_object().unwrap().clone()
}

pub fn with(mut values: serde_json::Map<String, Value>, key: &str, v: Value) -> Value {
    values.insert(key.into(), v);
    json!({ "scenario": values })
}

/// Serves `limits` on a free loopback port, as `vibrobot serve` does; returns its address.
pub async fn spawn_server(limits: Limits) -> SocketAddr {
    let (tx, rx) = tokio::sync::oneshot::channel();
    let addr: SocketAddr = "127.0.0.1:0".parse().unwrap();
    tokio::spawn(async move {
        vibrobot_serve::serve(addr, limits, |bound| tx.send(bound).unwrap()).await.unwrap();
    });
    rx.await.unwrap()
}

/// A minimal HTTP/1.1 POST of `body` with `headers` over a socket; the status and the body.
pub async fn http(addr: SocketAddr, path: &str, headers: &[(&str, &str)], body: &str) -> (u16, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    s.write_all(request_head(path, headers, body.len()).as_bytes()).await.unwrap();
    s.write_all(body.as_bytes()).await.unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).await.unwrap();
    parse_response(&out)
}

/// The head of a POST of a JSON body of `len` bytes.
pub fn request_head(path: &str, headers: &[(&str, &str)], len: usize) -> String {
    let extra: String = headers.iter().map(|(k, v)| format!("{k}: {v}\r\n")).collect();
    format!(
        "POST {path} HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {len}\r\n{extra}connection: close\r\n\r\n"
    )
}

/// The status and body of a whole HTTP/1.1 response.
pub fn parse_response(out: &str) -> (u16, String) {
    let (head, body) = out.split_once("\r\n\r\n").unwrap_or((out, ""));
    let status = head.split_whitespace().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    (status, body.to_string())
}

/// `GET /api/status` of a served instance: its limits and work counters.
pub async fn status(addr: SocketAddr) -> Value {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    s.write_all(b"GET /api/status HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n").await.unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).await.unwrap();
    let (code, body) = parse_response(&out);
    assert_eq!(code, 200, "{body}");
    serde_json::from_str(&body).unwrap()
}

/// Polls `check` on the status every 20 ms until it holds; panics after `ceiling_s` (a hang).
pub async fn wait_for_status(
    addr: SocketAddr,
    ceiling_s: f64,
    what: &str,
    check: impl Fn(&Value) -> bool,
) -> Value {
    let start = std::time::Instant::now();
    loop {
        let s = status(addr).await;
        if check(&s) {
            return s;
        }
        assert!(start.elapsed().as_secs_f64() < ceiling_s, "{what}: not within {ceiling_s} s: {s}");
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
}
