//! `cargo bench -p vibrobot-core`: compute time of the paper's 3-s scenarios, and of the coil-
//! and motor-driven robots of `scenarios/solenoid_coil_12v.toml`,
//! `scenarios/centrifugal_motor_12v_gearmotor.toml`, `scenarios/motor_slope.toml` and
//! `scenarios/motor_coulomb.toml` (their values repeated below; each run 3 s), and of the
//! centrifugal robot's planar body below lift-off (6 Hz) and hopping (12 Hz).
//!
//! Each case is run `REPS` times after `WARMUP` untimed runs; the median and the fastest wall time are
//! printed with the step and right-hand-side counts. "record" runs also sample the dense
//! output at 2000 Hz into memory, as `vibrobot run` does; "bare" runs only track the summary.
//!
//! The exact solver beside DOP853 (rtol 1e-9) on Fig. 7 and `scenarios/solenoid_damped.toml`:
//! the engine alone (no observer), the two runs interleaved in pairs so that the load of a
//! shared machine falls on both alike; per simulated second and per event.

use std::hint::black_box;
use std::time::Instant;

use vibrobot_core::driver::NoObserver;
use vibrobot_core::excitation::{DUTY, SOURCE, WAVEFORM};
use vibrobot_core::ground::{GroundParams, LawKind, FLIGHT, INCLINE, LAW};
use vibrobot_core::model::Model;
use vibrobot_core::models::centrifugal::{self, CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::SolenoidRobot as Solenoid;
use vibrobot_core::models::solenoid::{
    self, BodyInertia, SolenoidParams, SolenoidRobot, BODY_INERTIA, C1, DELTA0, K1,
};
use vibrobot_core::models::{centrifugal::motor, solenoid::coil};
use vibrobot_core::spec::{Key, Value, Values, BODY, FREQUENCY, M2};
use vibrobot_core::{simulate, Method, Options, RecordOptions};

const REPS: usize = 300;
const WARMUP: usize = 50;

fn bench(name: &str, robot: &Model, method: Method, keep_samples: bool) {
    let opts = Options { method, rtol: 1e-9, atol: 1e-12, ..Options::default() };
    let rec = RecordOptions { sample_hz: 2000.0, keep_samples, keep_events: keep_samples };
    let first = robot.run(3.0, &opts, &rec).expect("benchmark scenario runs");
    for _ in 0..WARMUP {
        black_box(black_box(robot).run(3.0, &opts, &rec).unwrap());
    }
    let mut times: Vec<f64> = (0..REPS)
        .map(|_| {
            let t0 = Instant::now();
            black_box(black_box(robot).run(3.0, &opts, &rec).unwrap());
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

/// Pairs of runs of `robot` over `t_end` with DOP853 and the exact solver, interleaved:
/// medians per simulated second, their ratio, and the exact solver's cost per event.
fn versus(name: &str, robot: &Solenoid, t_end: f64) {
    let dop = Options { method: Method::Dop853, rtol: 1e-9, atol: 1e-12, ..Options::default() };
    let exact = Options { method: Method::Exact, ..dop.clone() };
    let y0 = [0.0; 4];
    let once = |opts: &Options| {
        let t0 = Instant::now();
        let out = black_box(simulate(black_box(robot), 0.0, &y0, t_end, opts, &mut NoObserver).unwrap());
        (t0.elapsed().as_secs_f64(), out.stats)
    };
    for _ in 0..WARMUP {
        once(&dop);
        once(&exact);
    }
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let (mut sa, mut sb) = (None, None);
    for _ in 0..REPS {
        let (ta, stats_a) = once(&dop);
        let (tb, stats_b) = once(&exact);
        a.push(ta);
        b.push(tb);
        (sa, sb) = (Some(stats_a), Some(stats_b));
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (ma, mb) = (a[REPS / 2] / t_end, b[REPS / 2] / t_end);
    let (sa, sb) = (sa.unwrap(), sb.unwrap());
    let events: u64 = sb.events.values().sum();
    println!(
        "{name:<28} per simulated s: DOP853 {:>7.1} us ({} steps), exact {:>6.1} us ({} substeps), ratio {:>5.1}x; \
         exact per event {:>5.0} ns ({events} events)",
        ma * 1e6,
        sa.accepted_steps + sa.rejected_steps,
        mb * 1e6,
        sb.accepted_steps,
        ma / mb,
        b[REPS / 2] / events as f64 * 1e9,
    );
}

/// A model built through the registry from `words`, `reals` and the `flags` set true.
fn built(
    spec: &vibrobot_core::registry::ModelSpec,
    words: &[(&'static Key, &'static str)],
    reals: &[(&'static Key, f64)],
    flags: &[&'static Key],
) -> Model {
    let mut v = Values::new();
    for (key, w) in words {
        v.set(key, Value::Word(w)).unwrap();
    }
    for key in flags {
        v.set(key, Value::Flag(true)).unwrap();
    }
    for (key, x) in reals {
        v.set(key, Value::Real(*x)).unwrap();
    }
    (spec.build)(&v).map_err(|e| e.to_string()).unwrap().model
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument, if any, is ignored.
    let centrifugal = CentrifugalRobot::new(CentrifugalParams::default()).unwrap();
    let solenoid = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    let coil = built(
        &solenoid::SPEC,
        &[(&SOURCE, "coil"), (&WAVEFORM, "pulse"), (&BODY_INERTIA, "physical")],
        &[
            (&M2, 0.02),
            (&K1, 150.0),
            (&C1, 0.2),
            (&DELTA0, 0.002),
            (&FREQUENCY, 12.0),
            (&DUTY, 0.25),
            (&coil::VOLTAGE, 12.0),
            (&coil::RESISTANCE, 40.0),
            (&coil::L_INF, 0.03),
            (&coil::L0, 0.2),
            (&coil::A, 0.0015),
            (&coil::GAP0, 0.01),
        ],
        &[],
    );
    let motor = built(
        &centrifugal::SPEC,
        &[(&SOURCE, "motor")],
        &[(&motor::STALL_TORQUE, 0.6), (&motor::NO_LOAD_SPEED, 55.0), (&motor::ROTOR_INERTIA, 5e-4)],
        &[],
    );
    // scenarios/motor_slope.toml: that robot climbing 5 degrees.
    let motor_slope = built(
        &centrifugal::SPEC,
        &[(&SOURCE, "motor")],
        &[
            (&motor::STALL_TORQUE, 0.6),
            (&motor::NO_LOAD_SPEED, 55.0),
            (&motor::ROTOR_INERTIA, 5e-4),
            (&INCLINE, 5.0),
        ],
        &[],
    );
    // scenarios/motor_coulomb.toml: a faster gearmotor on dry friction, hopping once spun up.
    let motor_coulomb_flight = built(
        &centrifugal::SPEC,
        &[(&SOURCE, "motor"), (&LAW, "coulomb")],
        &[(&motor::STALL_TORQUE, 0.45), (&motor::NO_LOAD_SPEED, 70.0), (&motor::ROTOR_INERTIA, 3e-4)],
        &[&FLIGHT],
    );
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
    // scenarios/solenoid_damped.toml: Fig. 7's robot with plunger damping and rolling damping.
    let damped =
        Solenoid::new(SolenoidParams { c1: 0.5, damping_n_s_m: 2.0, ..SolenoidParams::default() }).unwrap();
    let planar_6 = built(&centrifugal::SPEC, &[(&BODY, "planar")], &[], &[]);
    let planar_12 = built(&centrifugal::SPEC, &[(&BODY, "planar")], &[(&FREQUENCY, 12.0)], &[]);
    println!("exact solver beside DOP853 at rtol = 1e-9, no observer, {REPS} interleaved pairs");
    versus("solenoid 6 Hz (Fig. 7), 3 s", &solenoid, 3.0);
    versus("solenoid_damped, 10 s", &damped, 10.0);
    let (centrifugal, solenoid, capsule) =
        (Model::new(centrifugal), Model::new(solenoid), Model::new(capsule));
    println!("3 s of simulated time, rtol = 1e-9, atol = 1e-12, {REPS} repetitions");
    for keep in [false, true] {
        for m in [Method::Dop853, Method::Dopri5] {
            bench("centrifugal 6 Hz (Fig. 8)", &centrifugal, m, keep);
            bench("solenoid 6 Hz (Fig. 7)", &solenoid, m, keep);
            bench("solenoid, 12 V coil, 12 Hz", &coil, m, keep);
            bench("centrifugal, 12 V gearmotor", &motor, m, keep);
            bench("gearmotor, 5 deg slope", &motor_slope, m, keep);
            bench("gearmotor 70 rad/s, dry, flight", &motor_coulomb_flight, m, keep);
            bench("capsule 6 Hz (capsule_forward)", &capsule, m, keep);
            bench("centrifugal planar body 6 Hz", &planar_6, m, keep);
            bench("centrifugal planar body 12 Hz", &planar_12, m, keep);
        }
    }
}
