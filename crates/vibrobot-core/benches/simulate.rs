//! `cargo bench -p vibrobot-core`: compute time of the paper's 3-s scenarios.
//!
//! Each case is run `REPS` times after `WARMUP` untimed runs; the median and the fastest wall time are
//! printed with the step and right-hand-side counts. "record" runs also sample the dense
//! output at 2000 Hz into memory, as `vibrobot run` does; "bare" runs only track the summary.

use std::hint::black_box;
use std::time::Instant;

use vibrobot_core::ground::{GroundParams, LawKind};
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{BodyInertia, SolenoidParams, SolenoidRobot};
use vibrobot_core::models::Robot;
use vibrobot_core::{run, Method, Options, RecordOptions};

const REPS: usize = 300;
const WARMUP: usize = 50;

fn bench<R: Robot>(name: &str, robot: &R, method: Method, keep_samples: bool) {
    let opts = Options { method, rtol: 1e-9, atol: 1e-12, ..Options::default() };
    let rec = RecordOptions { sample_hz: 2000.0, keep_samples, keep_events: keep_samples };
    let first = run(robot, 3.0, &opts, &rec).expect("benchmark scenario runs");
    for _ in 0..WARMUP {
        black_box(run(black_box(robot), 3.0, &opts, &rec).unwrap());
    }
    let mut times: Vec<f64> = (0..REPS)
        .map(|_| {
            let t0 = Instant::now();
            black_box(run(black_box(robot), 3.0, &opts, &rec).unwrap());
            t0.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let s = &first.summary.stats;
    println!(
        "{name:<34} {:>7} {:>6}  median {:>8.1} us  min {:>8.1} us  steps {:>4}  rhs {:>5}",
        method.name(),
        if keep_samples { "record" } else { "bare" },
        times[REPS / 2] * 1e6,
        times[0] * 1e6,
        s.accepted_steps + s.rejected_steps,
        s.rhs_evals
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument, if any, is ignored.
    let centrifugal = CentrifugalRobot::new(CentrifugalParams::default()).unwrap();
    let solenoid = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    // scenarios/capsule_forward.toml: the capsule robot on dry friction.
    let capsule = SolenoidRobot::new(SolenoidParams {
        m1: 0.1,
        m2: 0.2,
        k1: 40.0,
        c1: 0.2,
        k2: 4000.0,
        delta0: 0.002,
        body_inertia: BodyInertia::Physical,
        amplitude_n: 0.8,
        ground: GroundParams { law: LawKind::Coulomb, mu_s: 0.3, mu_k: 0.25, ..GroundParams::default() },
        ..SolenoidParams::default()
    })
    .unwrap();
    println!("3 s of simulated time, rtol = 1e-9, atol = 1e-12, {REPS} repetitions");
    for keep in [false, true] {
        for m in [Method::Dop853, Method::Dopri5] {
            bench("centrifugal 6 Hz (Fig. 8)", &centrifugal, m, keep);
            bench("solenoid 6 Hz (Fig. 7)", &solenoid, m, keep);
            bench("capsule 6 Hz (capsule_forward)", &capsule, m, keep);
        }
    }
}
