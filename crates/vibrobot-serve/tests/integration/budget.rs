//! Each request's work is bounded: a client that goes away, or a newer request of the same
//! page, stops its run within a step and frees its slot; a run past its wall-clock budget is
//! stopped; slow headers and bodies are cut off. Over a real loopback socket.
//!
//! No assertion here is a wall-clock pass mark: the times are printed, and the ceilings only
//! catch a hang (a run that was not stopped would compute for tens of seconds).

use std::time::{Duration, Instant};

use crate::common;
use crate::common::{http, request_head, shipped, spawn_server, wait_for_status, with};
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use vibrobot_serve::Limits;

/// A run that takes about 1e7 steps (many seconds): 30 s in steps of at most 3.1 us.
async fn heavy() -> Value {
    let mut v = shipped("fig7_solenoid_6hz_3s").await;
    v.insert("simulation.t_end_s".into(), json!(30.0));
    v.insert("simulation.max_step_s".into(), json!(3.1e-6));
    v.insert("output.sample_hz".into(), json!(0.04));
    json!({ "scenario": v })
}

/// Opens a connection and sends `body` to `path`, leaving the answer unread.
async fn send(
    addr: std::net::SocketAddr,
    path: &str,
    headers: &[(&str, &str)],
    body: &str,
) -> tokio::net::TcpStream {
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    s.write_all(request_head(path, headers, body.len()).as_bytes()).await.unwrap();
    s.write_all(body.as_bytes()).await.unwrap();
    s
}

fn count(status: &Value, name: &str) -> u64 {
    status["work"][name].as_u64().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn four_abandoned_runs_stop_at_once_and_an_ordinary_run_follows() {
    let addr = spawn_server(Limits::default()).await;
    let body = heavy().await.to_string();
    let mut clients = Vec::new();
    for _ in 0..4 {
        clients.push(send(addr, "/api/run", &[], &body).await);
    }
    wait_for_status(addr, 10.0, "four heavy runs computing", |s| count(s, "running") == 4).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let s = common::status(addr).await;
    assert_eq!(count(&s, "running"), 4, "the heavy runs were still computing when abandoned: {s}");
    let dropped = Instant::now();
    drop(clients);
    let s = wait_for_status(addr, 5.0, "the abandoned runs stopped", |s| count(s, "running") == 0).await;
    let stop_ms = dropped.elapsed().as_secs_f64() * 1e3;
    assert_eq!(count(&s, "cancelled"), 4, "each abandoned run was stopped by its flag: {s}");
    let ordinary =
        with(shipped("fig7_solenoid_6hz_3s").await, "excitation.frequency_hz", json!(6.5)).to_string();
    let start = Instant::now();
    let (code, answer) = http(addr, "/api/run", &[], &ordinary).await;
    let run_ms = start.elapsed().as_secs_f64() * 1e3;
    assert_eq!(code, 200, "{answer}");
    println!("four abandoned runs stopped {stop_ms:.0} ms after their clients left; an ordinary fig. 7 run then took {run_ms:.0} ms");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_newer_request_of_the_same_page_replaces_the_older() {
    let addr = spawn_server(Limits::default()).await;
    let page = [("x-vibrobot-client", "page-1")];
    let mut older = send(addr, "/api/run", &page, &heavy().await.to_string()).await;
    wait_for_status(addr, 10.0, "the heavy run computing", |s| count(s, "running") == 1).await;
    let newer =
        with(shipped("fig7_solenoid_6hz_3s").await, "excitation.frequency_hz", json!(7.0)).to_string();
    let (code, answer) = http(addr, "/api/run", &page, &newer).await;
    assert_eq!(code, 200, "{answer}");
    let mut out = String::new();
    tokio::time::timeout(Duration::from_secs(5), older.read_to_string(&mut out))
        .await
        .expect("the older answered")
        .unwrap();
    let (code, answer) = common::parse_response(&out);
    assert_eq!(code, 410, "the older run was cancelled: {answer}");
    let s = common::status(addr).await;
    assert_eq!((count(&s, "cancelled"), count(&s, "running")), (1, 0), "{s}");
    // Another page's request replaces nothing.
    let other = [("x-vibrobot-client", "page-2")];
    let (code, _) = http(addr, "/api/run", &other, &newer).await;
    assert_eq!(code, 200);
    assert_eq!(count(&common::status(addr).await, "cancelled"), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_past_its_time_budget_is_stopped_naming_the_run_length() {
    let addr = spawn_server(Limits { max_request_s: 0.3, ..Limits::default() }).await;
    let start = Instant::now();
    let (code, answer) = http(addr, "/api/run", &[], &heavy().await.to_string()).await;
    println!("a run with a 0.3-s budget was answered after {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
    assert_eq!(code, 422, "{answer}");
    let out: Value = serde_json::from_str(&answer).unwrap();
    assert_eq!(out["key"], "simulation.t_end_s", "{out}");
    assert!(out["error"].as_str().unwrap().contains("at most 0.3 s per request"), "{out}");
    assert_eq!(count(&common::status(addr).await, "out_of_time"), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_headers_and_bodies_are_cut_off() {
    let addr = spawn_server(Limits { read_timeout_s: 0.3, ..Limits::default() }).await;
    // A body declared as 1000 bytes of which 11 are sent: 408 once the read timeout passes.
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    s.write_all(request_head("/api/run", &[], 1000).as_bytes()).await.unwrap();
    s.write_all(b"{\"scenario\"").await.unwrap();
    let mut out = String::new();
    tokio::time::timeout(Duration::from_secs(5), s.read_to_string(&mut out))
        .await
        .expect("an answer")
        .unwrap();
    let (code, body) = common::parse_response(&out);
    assert_eq!(code, 408, "{out}");
    assert!(
        serde_json::from_str::<Value>(&body).unwrap()["error"].as_str().unwrap().contains("0.3 s"),
        "{body}"
    );
    // Headers never finished: the connection is closed.
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    s.write_all(b"POST /api/run HTTP/1.1\r\nhost: x\r\n").await.unwrap();
    let mut buf = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(5), s.read_to_end(&mut buf)).await;
    assert!(read.is_ok(), "the connection of unfinished headers was closed");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_idle_connection_is_closed() {
    let addr = spawn_server(Limits { read_timeout_s: 0.3, ..Limits::default() }).await;
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    let mut buf = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(5), s.read_to_end(&mut buf)).await;
    assert!(read.is_ok(), "a connection that sends nothing is closed after the read timeout");
}
