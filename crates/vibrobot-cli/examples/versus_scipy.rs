//! vibrobot against the SciPy peer (`bench/scipy_peer.py`): speed, accuracy, work-precision.
//!
//! `bench/compare.sh` runs the peer and then this program:
//! `cargo run --release -p vibrobot-cli --example versus_scipy -- SCIPY.json OUT_DIR`.
//! For every case, method and tolerance of the peer's JSON it times vibrobot on the same
//! problem (median over repeated runs, summary only), takes the error of the final
//! displacement against the closed form (centrifugal) or a DOP853 run at `rtol = 1e-13`
//! (solenoid), prints the table at `rtol = 1e-9`, and draws work-precision diagrams. The cost
//! floor is the RHS evaluations times the measured cost of one evaluation, with independent
//! inputs (throughput); the table also gives the ratio to the latency floor, where each
//! evaluation waits for the previous one as the stages of a Runge–Kutta step do.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use serde_json::Value;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
use vibrobot_core::models::Robot;
use vibrobot_core::{reference, run, Method, Options, RecordOptions};
use vibrobot_plot::{xy, Curve, Scale, Style};

/// Median wall time of `f` over enough runs to fill 0.2 s (at least 5).
fn median_time(mut f: impl FnMut()) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 5 || (start.elapsed().as_secs_f64() < 0.2 && times.len() < 2000) {
        let t0 = Instant::now();
        f();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Cost of one right-hand-side evaluation in the rolling mode, s: `(throughput, latency)`.
///
/// Throughput: evaluations with independent inputs, which the processor may overlap.
/// Latency: each evaluation's time and state depend on the previous result, as every stage
/// of a Runge–Kutta step depends on the stages before it.
fn rhs_cost<R: Robot>(robot: &R) -> (f64, f64) {
    let mut y: Vec<f64> = (0..robot.dim()).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let mode = robot.initial_mode(0.0, &robot.rest_state());
    let mut dy = vec![0.0; y.len()];
    let n = 2_000_000;
    let t0 = Instant::now();
    for k in 0..n {
        robot.rhs(&mode, black_box(k as f64 * 1e-7), black_box(&y), &mut dy);
        black_box(&dy);
    }
    let throughput = t0.elapsed().as_secs_f64() / n as f64;
    // The 1e-30 factors keep the inputs numerically unchanged but make them depend on `dy`.
    let mut t = 0.0;
    let t0 = Instant::now();
    for _ in 0..n {
        robot.rhs(&mode, t, &y, &mut dy);
        t += 1e-7 + 1e-30 * dy[1];
        for (yi, di) in y.iter_mut().zip(&dy) {
            *yi += 1e-30 * di;
        }
    }
    let latency = t0.elapsed().as_secs_f64() / n as f64;
    black_box((&y, t));
    (throughput, latency)
}

struct Point {
    time: f64,
    nfev: u64,
    x_end: f64,
}

fn measure<R: Robot>(robot: &R, t_end: f64, method: Method, rtol: f64, atol: f64) -> Point {
    let opts = Options { method, rtol, atol, ..Options::default() };
    let rec = RecordOptions { sample_hz: 1.0 / t_end, keep_samples: false, keep_events: false };
    let first = run(robot, t_end, &opts, &rec).expect("benchmark case runs");
    let time = median_time(|| {
        black_box(run(black_box(robot), t_end, &opts, &rec).unwrap());
    });
    Point { time, nfev: first.summary.stats.rhs_evals, x_end: first.summary.final_displacement_m }
}

enum Case {
    Centrifugal(CentrifugalRobot, f64),
    Solenoid(SolenoidRobot),
}

fn case(name: &str) -> Case {
    match name {
        "centrifugal 6 Hz" | "centrifugal 9 Hz" => {
            let f = if name.contains('6') { 6.0 } else { 9.0 };
            let p = CentrifugalParams { frequency_hz: f, ..Default::default() };
            Case::Centrifugal(CentrifugalRobot::new(p).unwrap(), f)
        }
        // The peer's force amplitude, as in the paper scenario (3.979 N, rounded m2 r w^2).
        "solenoid 6 Hz" => {
            let p = SolenoidParams { amplitude_n: 3.979, ..Default::default() };
            Case::Solenoid(SolenoidRobot::new(p).unwrap())
        }
        other => panic!("unknown case {other}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (json_path, out) = match args.as_slice() {
        [_, j, o] => (PathBuf::from(j), PathBuf::from(o)),
        _ => {
            eprintln!("usage: versus_scipy SCIPY.json OUT_DIR");
            std::process::exit(2);
        }
    };
    let peer: Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).expect("peer JSON")).expect("JSON");
    std::fs::create_dir_all(&out).expect("output directory");
    let results = peer["results"].as_array().expect("results");
    let mut names: Vec<String> = results.iter().map(|r| r["case"].as_str().unwrap().to_string()).collect();
    names.dedup();

    let mut rows = Vec::new();
    let mut min_ratio = f64::INFINITY;
    let mut csv = String::from(
        "case,method,rtol,vibrobot_s,scipy_s,vibrobot_rhs,scipy_rhs,vibrobot_err,scipy_err,floor_s\n",
    );
    for name in &names {
        let c = case(name);
        let t_end = results.iter().find(|r| r["case"] == name.as_str()).unwrap()["t_end"].as_f64().unwrap();
        let (exact, (cost, latency)) = match &c {
            Case::Centrifugal(r, f) => {
                let p = &r.params;
                (reference::centrifugal(p.m1, p.m2, p.r, *f, t_end).0, rhs_cost(r))
            }
            Case::Solenoid(r) => (measure(r, t_end, Method::Dop853, 1e-13, 1e-16).x_end, rhs_cost(r)),
        };
        let mut curves: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
        for r in results.iter().filter(|r| r["case"] == name.as_str()) {
            let method = r["method"].as_str().unwrap();
            let m = if method == "dop853" { Method::Dop853 } else { Method::Dopri5 };
            let (rtol, atol) = (r["rtol"].as_f64().unwrap(), r["atol"].as_f64().unwrap());
            let ours = match &c {
                Case::Centrifugal(robot, _) => measure(robot, t_end, m, rtol, atol),
                Case::Solenoid(robot) => measure(robot, t_end, m, rtol, atol),
            };
            let theirs_t = r["time_s"].as_f64().unwrap();
            let theirs_x = r["x_end"].as_f64().unwrap();
            let err = |x: f64| ((x - exact) / exact).abs().max(1e-16);
            let floor = ours.nfev as f64 * cost;
            let latency_floor = ours.nfev as f64 * latency;
            csv += &format!(
                "{name},{method},{rtol:e},{:e},{theirs_t:e},{},{},{:e},{:e},{floor:e}\n",
                ours.time,
                ours.nfev,
                r["nfev"],
                err(ours.x_end),
                err(theirs_x)
            );
            for (label, t, e) in [
                (format!("vibrobot {method}"), ours.time, err(ours.x_end)),
                (
                    format!("SciPy {}", if method == "dop853" { "DOP853" } else { "RK45" }),
                    theirs_t,
                    err(theirs_x),
                ),
                (format!("cost floor, vibrobot {method}"), floor, err(ours.x_end)),
            ] {
                let e2 = curves.entry(label).or_default();
                e2.0.push(t);
                e2.1.push(e);
            }
            if (rtol - 1e-9).abs() < 1e-21 {
                let ratio = theirs_t / ours.time;
                min_ratio = min_ratio.min(ratio);
                rows.push(format!(
                    "| {name} | {method} | {:.3} ms | {:.2} ms | {ratio:.0}x | {} | {} | {:.1e} | {:.1e} | {:.3} ms | {:.1}x | {:.1}x |",
                    ours.time * 1e3,
                    theirs_t * 1e3,
                    ours.nfev,
                    r["nfev"],
                    err(ours.x_end),
                    err(theirs_x),
                    floor * 1e3,
                    ours.time / floor,
                    ours.time / latency_floor
                ));
            }
        }
        let list: Vec<Curve> = curves
            .iter()
            .map(|(label, (x, y))| Curve {
                label: label.clone(),
                x,
                y,
                style: if label.starts_with("cost floor") { Style::Reference } else { Style::Line },
            })
            .collect();
        let stem = out.join(format!("work_precision_{}", name.replace(' ', "_").to_lowercase()));
        xy(
            &stem,
            &format!("Work-precision: {name}, {t_end} s (rtol 1e-3 … 1e-12)"),
            "wall time per simulation, s",
            "relative error of final displacement",
            &list,
            Scale { log_x: true, log_y: true },
        )
        .expect("work-precision figure");
        println!(
            "{name}: one RHS evaluation costs {:.1} ns (throughput), {:.1} ns (latency)",
            cost * 1e9,
            latency * 1e9
        );
    }
    std::fs::write(out.join("versus_scipy.csv"), csv).expect("csv");
    println!("\nrtol = 1e-9, atol = 1e-12 (SciPy {}, Python {})\n", peer["scipy"], peer["python"]);
    println!("| case | method | vibrobot | SciPy | speed-up | vibrobot RHS | SciPy RHS | vibrobot error | SciPy error | cost floor | vibrobot / floor | vibrobot / latency floor |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        println!("{r}");
    }
    println!("\nmin speedup vs scipy: {min_ratio:.0}x");
}
