//! vibrobot against the SciPy peer (`bench/scipy_peer.py`): speed, accuracy, work-precision.
//!
//! `bench/compare.sh` builds and starts this program:
//! `cargo run --release -p vibrobot-cli --example versus_scipy -- OUT_DIR ROUNDS REPS PEER...`,
//! where `PEER...` is the command that starts the peer (`bench/.venv/bin/python
//! bench/scipy_peer.py`). The peer runs as a server, so the two programs' repetitions are
//! interleaved: in each of `ROUNDS` rounds, for every case, method and tolerance, SciPy runs
//! the case `REPS` times and vibrobot right after (or before: the order alternates by round)
//! as many times as fill 0.05 s (at least `REPS`), so both see the same machine load.
//! A round's time is the median of its repetitions, a round's speed-up the ratio of the two,
//! and the table gives the median over rounds with the range; a round whose repetitions
//! spread by more than 10 % (interquartile range over median, either program) is flagged
//! as noisy, and a speed-up whose rounds range over more than 1.5x is marked wide. Errors of
//! the final displacement are against the closed form (centrifugal) or a DOP853 run at
//! `rtol = 1e-13` (solenoid). The program prints the table at `rtol = 1e-9`,
//! writes `versus_scipy.csv` (medians over rounds), `rounds.csv` (every round) and
//! work-precision diagrams. The cost floor is the RHS evaluations times the measured cost of
//! one evaluation, with independent inputs (throughput); the table also gives the ratio to
//! the latency floor, where each evaluation waits for the previous one as the stages of a
//! Runge–Kutta step do.

use std::collections::BTreeMap;
use std::hint::black_box;
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use serde_json::{json, Value};
use vibrobot_core::model::Robot;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
use vibrobot_core::{reference, run, Method, Options, RecordOptions};
use vibrobot_plot::{xy, Curve, Scale, Style};

/// Tolerances of the work-precision diagrams; `atol = rtol * 1e-3`.
const RTOLS: [f64; 10] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12];
/// The tolerance of the table.
const TABLE_RTOL: f64 = 1e-9;
/// Simulated time of every case, s.
const T_END: f64 = 3.0;
/// vibrobot repeats a case until its repetitions fill this much wall time in a round, s.
const OURS_MIN_SECS: f64 = 0.05;
/// A round is noisy when the interquartile range of either program's repetitions exceeds
/// this fraction of their median.
const NOISY_SPREAD: f64 = 0.10;
/// A table row's speed-up is marked unsettled when its largest round exceeds its smallest by
/// more than this factor: whole rounds ran slow (a neighbour's load, not a noisy repetition).
const WIDE_RANGE: f64 = 1.5;

/// Quantile `q` of sorted data, interpolating linearly between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

fn median(v: &[f64]) -> f64 {
    quantile(&sorted(v), 0.5)
}

/// Interquartile range over median: the spread of one round's repetitions.
fn spread(v: &[f64]) -> f64 {
    let s = sorted(v);
    (quantile(&s, 0.75) - quantile(&s, 0.25)) / quantile(&s, 0.5)
}

/// The SciPy peer, running as a server (protocol in `bench/scipy_peer.py`).
struct Peer {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl Peer {
    /// Starts `cmd`; returns the peer and its greeting (versions, cases, methods).
    fn start(cmd: &[String]) -> (Peer, Value) {
        let mut child = Command::new(&cmd[0])
            .args(&cmd[1..])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start the peer {cmd:?}: {e}"));
        let stdin = child.stdin.take().expect("peer stdin");
        let stdout = BufReader::new(child.stdout.take().expect("peer stdout"));
        let mut peer = Peer { child, stdin, stdout };
        let hello = peer.read();
        (peer, hello)
    }

    fn read(&mut self) -> Value {
        let mut line = String::new();
        self.stdout.read_line(&mut line).expect("reading the peer");
        assert!(!line.is_empty(), "the peer exited (its error is above)");
        let v: Value = serde_json::from_str(&line).expect("peer answer is JSON");
        if let Some(e) = v.get("error") {
            panic!("the peer refused a request: {e}");
        }
        v
    }

    /// Ends the peer's input and waits for it to exit.
    fn finish(self) {
        let Peer { mut child, stdin, .. } = self;
        drop(stdin);
        let status = child.wait().expect("waiting for the peer");
        assert!(status.success(), "the peer exited with {status}");
    }

    fn ask(&mut self, request: Value) -> Value {
        writeln!(self.stdin, "{request}").and_then(|()| self.stdin.flush()).expect("writing to the peer");
        self.read()
    }
}

/// Cost of one right-hand-side evaluation in the rolling mode, s: `(throughput, latency)`,
/// each the median over 200 batches of 10 000 evaluations: a batch (0.1–0.7 ms) mostly fits
/// between two preemptions of a loaded machine, as a vibrobot run does, and a preempted batch
/// does not move the median.
/// The batches continue one another's times (0 to 0.2 s, 1.2 periods at 6 Hz), so
/// the `cos` sees the arguments of a run, not only its small-argument fast path.
///
/// Throughput: evaluations with independent inputs, which the processor may overlap.
/// Latency: each evaluation's time and state depend on the previous result, as every stage
/// of a Runge–Kutta step depends on the stages before it.
fn rhs_cost<R: Robot>(robot: &R) -> (f64, f64) {
    let mut y: Vec<f64> = (0..robot.dim()).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let mode = robot.initial_mode(0.0, &robot.rest_state());
    let mut dy = vec![0.0; y.len()];
    let (batches, n) = (200, 10_000);
    let (mut throughput, mut latency) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for b in 0..batches {
        let t0 = Instant::now();
        for k in b * n..(b + 1) * n {
            robot.rhs(&mode, black_box(k as f64 * 1e-7), black_box(&y), &mut dy);
            black_box(&dy);
        }
        throughput.push(t0.elapsed().as_secs_f64() / n as f64);
        // The 1e-30 factors keep the inputs numerically unchanged but make them depend on `dy`.
        let t0 = Instant::now();
        for _ in 0..n {
            robot.rhs(&mode, t, &y, &mut dy);
            t += 1e-7 + 1e-30 * dy[1];
            for (yi, di) in y.iter_mut().zip(&dy) {
                *yi += 1e-30 * di;
            }
        }
        latency.push(t0.elapsed().as_secs_f64() / n as f64);
    }
    black_box((&y, t));
    (median(&throughput), median(&latency))
}

fn options(method: Method, rtol: f64, atol: f64) -> (Options, RecordOptions) {
    let opts = Options { method, rtol, atol, ..Options::default() };
    let rec = RecordOptions { sample_hz: 1.0 / T_END, keep_samples: false, keep_events: false };
    (opts, rec)
}

/// One run, summary only: `(RHS evaluations, final displacement)`.
fn once<R: Robot>(robot: &R, method: Method, rtol: f64, atol: f64) -> (u64, f64) {
    let (opts, rec) = options(method, rtol, atol);
    let s = run(robot, T_END, &opts, &rec).expect("benchmark case runs").summary;
    (s.stats.rhs_evals, s.final_displacement_m)
}

/// Wall times of repeated runs: at least `min_reps`, and as many as fill [`OURS_MIN_SECS`].
fn time_runs<R: Robot>(robot: &R, method: Method, rtol: f64, atol: f64, min_reps: usize) -> Vec<f64> {
    let (opts, rec) = options(method, rtol, atol);
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < min_reps || (start.elapsed().as_secs_f64() < OURS_MIN_SECS && times.len() < 2000) {
        let t0 = Instant::now();
        black_box(run(black_box(robot), T_END, &opts, &rec).unwrap());
        times.push(t0.elapsed().as_secs_f64());
    }
    times
}

enum Case {
    Centrifugal(CentrifugalRobot, f64),
    Solenoid(SolenoidRobot),
}

impl Case {
    fn new(name: &str) -> Case {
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
            other => panic!("the peer offers case = {other:?}, which this program does not know"),
        }
    }

    /// The reference final displacement.
    fn exact(&self) -> f64 {
        match self {
            Case::Centrifugal(r, f) => {
                reference::centrifugal(r.params.m1, r.params.m2, r.params.r, *f, T_END).0
            }
            Case::Solenoid(r) => once(r, Method::Dop853, 1e-13, 1e-16).1,
        }
    }

    fn rhs_cost(&self) -> (f64, f64) {
        match self {
            Case::Centrifugal(r, _) => rhs_cost(r),
            Case::Solenoid(r) => rhs_cost(r),
        }
    }

    fn once(&self, method: Method, rtol: f64, atol: f64) -> (u64, f64) {
        match self {
            Case::Centrifugal(r, _) => once(r, method, rtol, atol),
            Case::Solenoid(r) => once(r, method, rtol, atol),
        }
    }

    fn time_runs(&self, method: Method, rtol: f64, atol: f64, min_reps: usize) -> Vec<f64> {
        match self {
            Case::Centrifugal(r, _) => time_runs(r, method, rtol, atol, min_reps),
            Case::Solenoid(r) => time_runs(r, method, rtol, atol, min_reps),
        }
    }
}

/// One round of one point: the medians of each program's repetitions and their spreads.
struct Round {
    ours: f64,
    scipy: f64,
    ours_spread: f64,
    scipy_spread: f64,
    scipy_first: bool,
}

impl Round {
    fn speedup(&self) -> f64 {
        self.scipy / self.ours
    }

    fn noisy(&self) -> bool {
        self.ours_spread.max(self.scipy_spread) > NOISY_SPREAD
    }
}

/// A case, method and tolerance, with its untimed results and its rounds.
struct Point {
    case: usize,
    method: String,
    rtol: f64,
    atol: f64,
    ours_nfev: u64,
    ours_x: f64,
    scipy_nfev: u64,
    scipy_x: f64,
    rounds: Vec<Round>,
}

impl Point {
    fn request(&self, name: &str, reps: usize) -> Value {
        json!({"case": name, "method": self.method, "rtol": self.rtol, "atol": self.atol,
               "t_end": T_END, "reps": reps})
    }

    fn ours_median(&self) -> f64 {
        median(&self.rounds.iter().map(|r| r.ours).collect::<Vec<_>>())
    }

    fn scipy_median(&self) -> f64 {
        median(&self.rounds.iter().map(|r| r.scipy).collect::<Vec<_>>())
    }

    fn speedups(&self) -> Vec<f64> {
        sorted(&self.rounds.iter().map(Round::speedup).collect::<Vec<_>>())
    }

    fn noisy_rounds(&self) -> usize {
        self.rounds.iter().filter(|r| r.noisy()).count()
    }
}

fn method(name: &str) -> Method {
    if name == "dop853" {
        Method::Dop853
    } else {
        Method::Dopri5
    }
}

/// Parses a positive count argument; the error names the argument and the value.
fn count(key: &str, value: &str) -> usize {
    match value.parse::<usize>() {
        Ok(n) if n >= 1 => n,
        _ => {
            eprintln!("versus_scipy: {key} = {value:?} must be an integer >= 1");
            std::process::exit(2);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: versus_scipy OUT_DIR ROUNDS REPS PEER_COMMAND...");
        std::process::exit(2);
    }
    let out = PathBuf::from(&args[1]);
    let (n_rounds, reps) = (count("ROUNDS", &args[2]), count("REPS", &args[3]));
    let (mut peer, hello) = Peer::start(&args[4..]);
    std::fs::create_dir_all(&out).expect("output directory");
    let names: Vec<String> = hello["cases"]
        .as_array()
        .expect("peer cases")
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect();
    let methods: Vec<String> = hello["methods"]
        .as_array()
        .expect("peer methods")
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    let cases: Vec<Case> = names.iter().map(|n| Case::new(n)).collect();
    let exact: Vec<f64> = cases.iter().map(Case::exact).collect();

    let mut points = Vec::new();
    for (ci, c) in cases.iter().enumerate() {
        for m in &methods {
            for rtol in RTOLS {
                let atol = rtol * 1e-3;
                let (ours_nfev, ours_x) = c.once(method(m), rtol, atol);
                let p = Point {
                    case: ci,
                    method: m.clone(),
                    rtol,
                    atol,
                    ours_nfev,
                    ours_x,
                    scipy_nfev: 0,
                    scipy_x: 0.0,
                    rounds: Vec::new(),
                };
                points.push(p);
            }
        }
    }

    let mut costs: Vec<Vec<(f64, f64)>> = vec![Vec::new(); cases.len()];
    for round in 0..n_rounds {
        for (c, cost) in cases.iter().zip(&mut costs) {
            cost.push(c.rhs_cost());
        }
        let scipy_first = round % 2 == 0;
        for p in &mut points {
            let c = &cases[p.case];
            let request = p.request(&names[p.case], reps);
            let (answer, ours) = if scipy_first {
                let a = peer.ask(request);
                (a, c.time_runs(method(&p.method), p.rtol, p.atol, reps))
            } else {
                let o = c.time_runs(method(&p.method), p.rtol, p.atol, reps);
                (peer.ask(request), o)
            };
            let scipy: Vec<f64> =
                answer["times"].as_array().expect("times").iter().map(|t| t.as_f64().unwrap()).collect();
            p.scipy_nfev = answer["nfev"].as_u64().expect("nfev");
            p.scipy_x = answer["x_end"].as_f64().expect("x_end");
            p.rounds.push(Round {
                ours: median(&ours),
                scipy: median(&scipy),
                ours_spread: spread(&ours),
                scipy_spread: spread(&scipy),
                scipy_first,
            });
        }
        let noisy = points.iter().filter(|p| p.rounds[round].noisy()).count();
        eprintln!("round {}/{n_rounds} done: {noisy} of {} points noisy", round + 1, points.len());
    }
    peer.finish();

    let err = |case: usize, x: f64| ((x - exact[case]) / exact[case]).abs().max(1e-16);
    let mut csv = String::from(
        "case,method,rtol,vibrobot_s,scipy_s,speedup_median,speedup_min,speedup_max,noisy_rounds,rounds,\
         vibrobot_rhs,scipy_rhs,vibrobot_err,scipy_err,floor_s\n",
    );
    let mut rounds_csv = String::from(
        "case,method,rtol,round,first,vibrobot_s,scipy_s,vibrobot_spread,scipy_spread,speedup,noisy\n",
    );
    let mut rows = Vec::new();
    let mut noisy_lines = Vec::new();
    let median_cost: Vec<(f64, f64)> = costs
        .iter()
        .map(|c| {
            let (t, l): (Vec<f64>, Vec<f64>) = c.iter().copied().unzip();
            (median(&t), median(&l))
        })
        .collect();
    for p in &points {
        let name = &names[p.case];
        let (cost, latency) = median_cost[p.case];
        let floor = p.ours_nfev as f64 * cost;
        let (ours, theirs, s) = (p.ours_median(), p.scipy_median(), p.speedups());
        let (e_ours, e_theirs) = (err(p.case, p.ours_x), err(p.case, p.scipy_x));
        let (lo, hi, mid) = (s[0], s[s.len() - 1], quantile(&s, 0.5));
        csv += &format!(
            "{name},{},{:e},{ours:e},{theirs:e},{mid:e},{lo:e},{hi:e},{},{n_rounds},{},{},{e_ours:e},{e_theirs:e},{floor:e}\n",
            p.method,
            p.rtol,
            p.noisy_rounds(),
            p.ours_nfev,
            p.scipy_nfev
        );
        for (i, r) in p.rounds.iter().enumerate() {
            rounds_csv += &format!(
                "{name},{},{:e},{},{},{:e},{:e},{:.4},{:.4},{:.2},{}\n",
                p.method,
                p.rtol,
                i + 1,
                if r.scipy_first { "scipy" } else { "vibrobot" },
                r.ours,
                r.scipy,
                r.ours_spread,
                r.scipy_spread,
                r.speedup(),
                r.noisy()
            );
        }
        if (p.rtol - TABLE_RTOL).abs() < 1e-21 {
            rows.push(format!(
                "| {name} | {} | {:.3} ms | {:.2} ms | {mid:.0}x | {lo:.0}–{hi:.0}x{} | {}/{n_rounds} | {} | {} | {e_ours:.1e} | {e_theirs:.1e} | {:.3} ms | {:.1}x | {:.1}x |",
                p.method,
                ours * 1e3,
                theirs * 1e3,
                if hi > WIDE_RANGE * lo { " (wide)" } else { "" },
                p.noisy_rounds(),
                p.ours_nfev,
                p.scipy_nfev,
                floor * 1e3,
                ours / floor,
                ours / (p.ours_nfev as f64 * latency)
            ));
            for (i, r) in p.rounds.iter().enumerate().filter(|(_, r)| r.noisy()) {
                noisy_lines.push(format!(
                    "noisy round {}: {name} {}: repetitions spread {:.0} % (SciPy), {:.0} % (vibrobot); speed-up {:.0}x",
                    i + 1,
                    p.method,
                    100.0 * r.scipy_spread,
                    100.0 * r.ours_spread,
                    r.speedup()
                ));
            }
        }
    }
    std::fs::write(out.join("versus_scipy.csv"), csv).expect("csv");
    std::fs::write(out.join("rounds.csv"), rounds_csv).expect("rounds csv");

    for (ci, name) in names.iter().enumerate() {
        let mut curves: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
        for p in points.iter().filter(|p| p.case == ci) {
            let e = err(ci, p.ours_x);
            let scipy_label = if p.method == "dop853" { "DOP853" } else { "RK45" };
            for (label, t, e) in [
                (format!("vibrobot {}", p.method), p.ours_median(), e),
                (format!("SciPy {scipy_label}"), p.scipy_median(), err(ci, p.scipy_x)),
                (format!("cost floor, vibrobot {}", p.method), p.ours_nfev as f64 * median_cost[ci].0, e),
            ] {
                let c = curves.entry(label).or_default();
                c.0.push(t);
                c.1.push(e);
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
            &format!("Work-precision: {name}, {T_END} s (rtol 1e-3 … 1e-12, medians of {n_rounds} rounds)"),
            "wall time per simulation, s",
            "relative error of final displacement",
            &list,
            Scale { log_x: true, log_y: true },
        )
        .expect("work-precision figure");
        let (cost, latency) = median_cost[ci];
        println!(
            "{name}: one RHS evaluation costs {:.1} ns (throughput), {:.1} ns (latency), medians of {n_rounds} rounds",
            cost * 1e9,
            latency * 1e9
        );
    }

    println!(
        "\nrtol = {TABLE_RTOL:e}, atol = rtol * 1e-3 (SciPy {}, Python {}); {n_rounds} rounds, SciPy {reps} \
         repetitions per round, vibrobot at least {reps} filling {OURS_MIN_SECS} s, interleaved\n",
        hello["scipy"].as_str().unwrap_or("?"),
        hello["python"].as_str().unwrap_or("?")
    );
    println!("| case | method | vibrobot | SciPy | speed-up | range over rounds | noisy rounds | vibrobot RHS | SciPy RHS | vibrobot error | SciPy error | cost floor | vibrobot / floor | vibrobot / latency floor |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!("{r}");
    }
    println!(
        "\nTimes are medians over rounds of each round's median; a round is noisy when either \
         program's repetitions spread by more than {:.0} % (interquartile range over median).",
        100.0 * NOISY_SPREAD
    );
    println!(
        "A range marked (wide) spans more than {WIDE_RANGE}x: whole rounds ran at different speeds; \
         re-run when the machine is quieter (`uptime`)."
    );
    for l in &noisy_lines {
        println!("{l}");
    }
    let table: Vec<&Point> = points.iter().filter(|p| (p.rtol - TABLE_RTOL).abs() < 1e-21).collect();
    let all_noisy = points.iter().map(Point::noisy_rounds).sum::<usize>();
    println!("all tolerances: {all_noisy} of {} rounds noisy (rounds.csv)", points.len() * n_rounds);
    let min_median = table.iter().map(|p| quantile(&p.speedups(), 0.5)).fold(f64::INFINITY, f64::min);
    let lo = table.iter().map(|p| p.speedups()[0]).fold(f64::INFINITY, f64::min);
    let hi = table.iter().map(|p| *p.speedups().last().unwrap()).fold(0.0, f64::max);
    println!("\nmin speedup vs scipy: {min_median:.0}x (median over rounds; single rounds of all cases {lo:.0}–{hi:.0}x)");
}
