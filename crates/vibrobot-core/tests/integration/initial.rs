//! Runs from a given state (the `initial.*` keys): a closed form from a moving start at a
//! time other than 0, the continuation property (a run of `2T` equals a run of `T` continued
//! for `T` from its final time and state) on every robot type, and the refusals.

use std::f64::consts::TAU;

use vibrobot_core::excitation::{DUTY, SOURCE, WAVEFORM};
use vibrobot_core::ground::FLIGHT;
use vibrobot_core::initial::{self, Start};
use vibrobot_core::models::centrifugal::motor::{NO_LOAD_SPEED, ROTOR_INERTIA, STALL_TORQUE};
use vibrobot_core::models::solenoid::coil::{A, GAP0, L0, L_INF, RESISTANCE, VOLTAGE};
use vibrobot_core::models::solenoid::{BODY_INERTIA, C1, DELTA0, K1};
use vibrobot_core::registry::{build, model};
use vibrobot_core::spec::{Key, Value, Values, BODY, FREQUENCY, M1, M2, PHASE, R};
use vibrobot_core::{Model, Options, RecordOptions, Run};

fn tight() -> Options {
    Options { rtol: 1e-11, atol: 1e-13, ..Options::default() }
}

fn rec() -> RecordOptions {
    RecordOptions { sample_hz: 100.0, keep_samples: true, keep_events: true }
}

fn values(words: &[(&'static Key, &'static str)], reals: &[(&'static Key, f64)]) -> Values {
    let mut v = Values::new();
    for (key, w) in words {
        v.set(key, Value::Word(w)).unwrap();
    }
    for (key, x) in reals {
        v.set(key, Value::Real(*x)).unwrap();
    }
    v
}

fn built(kind: &str, v: &Values) -> Model {
    build(model(kind).unwrap(), v).map_err(|e| e.to_string()).unwrap().model
}

fn run(m: &Model, t_end: f64) -> Run {
    m.run(t_end, &tight(), &rec()).unwrap()
}

/// `v` with the `initial.*` keys of `keys` set.
fn from(v: &Values, keys: &[(&'static str, f64)]) -> Values {
    let mut v = v.clone();
    for (path, x) in keys {
        let key = initial::KEYS.iter().find(|k| k.path == *path).unwrap();
        v.set(key, Value::Real(*x)).unwrap();
    }
    v
}

/// The robots of every type: (what, kind, values, whether the forcing is a function of time).
fn robots() -> Vec<(&'static str, &'static str, Values, bool)> {
    let motor = [(&STALL_TORQUE, 0.6), (&NO_LOAD_SPEED, 55.0), (&ROTOR_INERTIA, 5e-4)];
    // The shipped scenario solenoid_coil_12v's robot.
    let coil = [
        (&VOLTAGE, 12.0),
        (&RESISTANCE, 40.0),
        (&L_INF, 0.03),
        (&L0, 0.2),
        (&A, 0.0015),
        (&GAP0, 0.01),
        (&M2, 0.02),
        (&K1, 150.0),
        (&C1, 0.2),
        (&DELTA0, 0.002),
        (&FREQUENCY, 12.0),
        (&DUTY, 0.25),
    ];
    vec![
        ("centrifugal", "centrifugal", Values::new(), true),
        (
            "centrifugal in flight",
            "centrifugal",
            flying(values(&[], &[(&FREQUENCY, 12.0), (&PHASE, 1.0)])),
            true,
        ),
        ("motor", "centrifugal", values(&[(&SOURCE, "motor")], &motor), false),
        ("planar", "centrifugal", values(&[(&BODY, "planar")], &[]), true),
        ("solenoid, square wave", "solenoid", values(&[(&WAVEFORM, "square")], &[(&DUTY, 0.3)]), true),
        (
            "coil",
            "solenoid",
            values(&[(&SOURCE, "coil"), (&WAVEFORM, "pulse"), (&BODY_INERTIA, "physical")], &coil),
            true,
        ),
    ]
}

/// `v` with `ground.flight = true`.
fn flying(mut v: Values) -> Values {
    v.set(&FLIGHT, Value::Flag(true)).unwrap();
    v
}

/// A run of `2T` equals a run of `T` continued for `T` from its final time and state: both are
/// the same solution, integrated to within their tolerance (rtol 1e-11) by different steps
/// after `T`. The bound, 1e-7 of the state's scale, leaves room for the global error of runs of
/// 1.1 s at that tolerance (the differences measured: 1.1e-10 for the square-wave solenoid with
/// its impacts, 4e-12 and less for the others). A continuation that lost
/// the excitation's phase (started at `t = 0` instead of `T`) misses by far more, which the
/// test checks too, for every robot whose forcing is a function of time.
#[test]
fn a_run_continued_from_its_final_state_is_the_longer_run() {
    let t = 0.55; // 3.3 periods at 6 Hz: not a whole number of them
    for (what, kind, v, timed) in robots() {
        let long = run(&built(kind, &v), 2.0 * t);
        let whole = &long.summary;
        let first = run(&built(kind, &v), t);
        let names = &first.trajectory.names;
        let end = Start { t, y: first.summary.final_state.clone() };
        assert_eq!(end.keys(names)[0], ("initial.t_s", t), "{what}");
        let continued = run(&built(kind, &from(&v, &end.keys(names))), t);
        let later = long.trajectory.t.iter().position(|&s| s >= t).unwrap();
        assert_eq!(
            continued.trajectory.t,
            long.trajectory.t[later..],
            "{what}: the longer run's sample times"
        );
        let scale = whole.final_state.iter().fold(1.0f64, |m, y| m.max(y.abs()));
        for (i, (a, b)) in continued.summary.final_state.iter().zip(&whole.final_state).enumerate() {
            assert!((a - b).abs() <= 1e-7 * scale, "{what}: {} is {a}, the whole run's {b}", names[i]);
        }
        if timed {
            let phase_lost = run(&built(kind, &from(&v, &end.keys(names)[1..])), t).summary.final_state;
            let miss =
                phase_lost.iter().zip(&whole.final_state).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(miss > 1e-4 * scale, "{what}: the start time matters (missed by {miss})");
        }
    }
}

/// The constant-speed centrifugal robot started at `t0` with `v1 = v0` above the rotor's swing
/// `2 F0 / (M w)` rolls on for ever: `v1(t) = v0 + F0 / (M w) (sin(w t + phi) - sin(w t0 + phi))`,
/// integrated once more for `x1`.
#[test]
fn a_moving_start_at_a_later_time_follows_the_closed_form() {
    let (m1, m2, r, f, phi) = (1.05, 0.1, 0.028, 6.0, 0.4);
    let (t0, x0) = (0.3, 0.02);
    let (m, w) = (m1 + m2, TAU * f);
    let swing = m2 * r * w * w / (m * w);
    let v0 = 2.5 * swing;
    let v = values(&[], &[(&M1, m1), (&M2, m2), (&R, r), (&FREQUENCY, f), (&PHASE, phi)]);
    let model =
        built("centrifugal", &from(&v, &[("initial.t_s", t0), ("initial.x1_m", x0), ("initial.v1_m_s", v0)]));
    let out = run(&model, 1.0);
    assert!(out.events.is_empty(), "it never stops: {:?}", out.events.first());
    let tr = &out.trajectory;
    assert_eq!(tr.t[0], t0);
    for (k, &t) in tr.t.iter().enumerate() {
        let s0 = (w * t0 + phi).sin();
        let v_exact = v0 + swing * ((w * t + phi).sin() - s0);
        let x_exact =
            x0 + (v0 - swing * s0) * (t - t0) - swing / w * ((w * t + phi).cos() - (w * t0 + phi).cos());
        assert!((tr.y[1][k] - v_exact).abs() < 1e-9 * v0, "v1 at {t}: {} vs {v_exact}", tr.y[1][k]);
        assert!((tr.y[0][k] - x_exact).abs() < 1e-9 * v0, "x1 at {t}: {} vs {x_exact}", tr.y[0][k]);
    }
    assert_eq!(out.summary.t_end_s, 1.0);
    let mean = (out.summary.final_state[0] - x0) / 1.0;
    assert_eq!(out.summary.mean_speed_m_s, mean, "the mean speed is over the run's own span");
}

fn refusal(kind: &str, v: &Values) -> String {
    build(model(kind).unwrap(), v).expect_err("a refusal").to_string()
}

#[test]
fn keys_of_components_the_model_lacks_are_refused_naming_them() {
    let e = refusal("centrifugal", &from(&Values::new(), &[("initial.x2_m", 0.01)]));
    assert!(e.starts_with("initial.x2_m = 0.01: must be a component of this model's state"), "{e}");
    assert!(e.contains("initial.x1_m, initial.v1_m_s"), "{e}");
    // The coil current under the prescribed force, the height without flight.
    let e = refusal("solenoid", &from(&Values::new(), &[("initial.i_a", 0.1)]));
    assert!(e.starts_with("initial.i_a = 0.1: "), "{e}");
    let e = refusal("solenoid", &from(&Values::new(), &[("initial.y_m", 0.1)]));
    assert!(e.starts_with("initial.y_m = 0.1: "), "{e}");
    // With flight the height is a component.
    let flying = from(&flying(Values::new()), &[("initial.y_m", 0.1)]);
    assert_eq!(built("solenoid", &flying).start().y[4], 0.1);
}

#[test]
fn states_the_equations_do_not_cover_are_refused_naming_the_key_and_value() {
    let key = |path| initial::KEYS.iter().copied().find(|k| k.path == path).unwrap();
    let mut v = Values::new();
    let e = v.set(key("initial.v1_m_s"), Value::Real(f64::NAN)).unwrap_err().to_string();
    assert_eq!(e, "initial.v1_m_s = NaN: must be a finite number");
    let e = v.set(key("initial.i_a"), Value::Real(-0.1)).unwrap_err().to_string();
    assert_eq!(e, "initial.i_a = -0.1: must be a finite number >= 0");
    // Below the floor in flight, and the planar body's wheels in it.
    let e = refusal("centrifugal", &from(&flying(Values::new()), &[("initial.y_m", -1e-3)]));
    assert!(e.starts_with("initial.y_m = -0.001: must be >= 0"), "{e}");
    let planar = values(&[(&BODY, "planar")], &[]);
    let e = refusal("centrifugal", &from(&planar, &[("initial.pitch_rad", 0.1)]));
    assert!(e.starts_with("initial.y_m = 0: must be a height at which both axles' wheels"), "{e}");
    assert!(built("centrifugal", &from(&planar, &[("initial.y_m", 0.02)])).start().y[2] == 0.02);
    // The coil's magnetic gap closed (the plunger through the pole piece).
    let coil = values(
        &[(&SOURCE, "coil")],
        &[(&VOLTAGE, 12.0), (&RESISTANCE, 40.0), (&L_INF, 0.03), (&L0, 0.2), (&A, 0.0015), (&GAP0, 0.01)],
    );
    let e = refusal("solenoid", &from(&coil, &[("initial.x2_m", -0.01)]));
    assert!(e.starts_with("initial.x2_m = -0.01: must be > x1 - coil.gap0_m = -0.01"), "{e}");
    // Inside the buffer is a state of either buffer law: allowed, and the contact is closed.
    let inside = built("solenoid", &from(&Values::new(), &[("initial.x2_m", 0.012)]));
    let out = run(&inside, 0.01);
    assert_eq!(out.events.first().map(|e| e.kind.name()), Some("contact_open"), "{:?}", out.events.first());
}

#[test]
fn without_initial_keys_a_run_starts_at_rest_at_zero() {
    for (what, kind, v, _) in robots() {
        let m = built(kind, &v);
        assert!(m.given_start().is_none(), "{what}");
        assert_eq!(m.start(), Start { t: 0.0, y: m.rest_state() }, "{what}");
        // A key at its rest value starts the same run.
        let given = built(kind, &from(&v, &[("initial.x1_m", 0.0)]));
        assert_eq!(run(&given, 0.2).summary, run(&m, 0.2).summary, "{what}");
    }
    // The motor's rotor angle at rest is excitation.phase_rad.
    let motor = values(
        &[(&SOURCE, "motor")],
        &[(&STALL_TORQUE, 0.6), (&NO_LOAD_SPEED, 55.0), (&ROTOR_INERTIA, 5e-4), (&PHASE, 0.7)],
    );
    assert_eq!(built("centrifugal", &motor).start().y[2], 0.7);
}

#[test]
fn steady_state_studies_start_from_the_state_and_refuse_a_later_start() {
    use vibrobot_core::steady::SteadyOptions;
    let sopts = SteadyOptions::default();
    let rest = built("centrifugal", &Values::new());
    let moving = built("centrifugal", &from(&Values::new(), &[("initial.v1_m_s", 0.3)]));
    let a = rest.steady(None, &tight(), &sopts, false).unwrap();
    let b = moving.steady(None, &tight(), &sopts, false).unwrap();
    let c = rest.steady(Some(&[0.0, 0.3]), &tight(), &sopts, false).unwrap();
    assert_eq!(b.strobe_state, c.strobe_state, "None is the initial.* state");
    assert_ne!(a.stats, b.stats, "a different start");
    let later = built("centrifugal", &from(&Values::new(), &[("initial.t_s", 0.5)]));
    let e = later.steady(None, &tight(), &sopts, false).unwrap_err().to_string();
    assert!(e.starts_with("invalid option: initial.t_s = 0.5: must be 0 for a steady-state study"), "{e}");
}
