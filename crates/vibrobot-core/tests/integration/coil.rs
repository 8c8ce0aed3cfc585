//! The coil-driven solenoid robot (`excitation.source = "coil"`) against the RL closed form,
//! its freewheeling diode and its gap fault.

use vibrobot_core::excitation::{DUTY, SOURCE, WAVEFORM};
use vibrobot_core::ground::{clutch, coulomb, FLIGHT, INCLINE, LAW, MU_K, MU_K_BACK, MU_S, MU_S_BACK};
use vibrobot_core::model::Model;
use vibrobot_core::models::solenoid::coil::{A, GAP0, L0, L_INF, RESISTANCE, VOLTAGE};
use vibrobot_core::models::solenoid::{self, BODY_INERTIA, K1};
use vibrobot_core::spec::{Key, Value, Values, FREQUENCY, M1, M2, ROLLING_RESISTANCE};
use vibrobot_core::{Options, RecordOptions, SimError};

const U0: f64 = 12.0;
const R_OHM: f64 = 40.0;
const L_INF_H: f64 = 0.03;
const L0_H: f64 = 0.2;
const A_M: f64 = 1.5e-3;
const S0_M: f64 = 6e-3;

fn rec(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

fn tight() -> Options {
    Options { rtol: 1e-11, atol: 1e-13, ..Options::default() }
}

/// The paper's solenoid robot driven by a 12 V, 40 ohm coil, with `extra` keys.
fn coil(extra: &[(&'static Key, Value)]) -> Values {
    let mut v = Values::new();
    v.set(&SOURCE, Value::Word("coil")).unwrap();
    let coil =
        [(&VOLTAGE, U0), (&RESISTANCE, R_OHM), (&L_INF, L_INF_H), (&L0, L0_H), (&A, A_M), (&GAP0, S0_M)];
    for (key, x) in coil {
        v.set(key, Value::Real(x)).unwrap();
    }
    for (key, x) in extra {
        v.set(key, x.clone()).unwrap();
    }
    v
}

/// Plunger and body so heavy that the gap stays at `s0`: the coil is a plain RL circuit.
fn held(extra: &[(&'static Key, Value)]) -> Model {
    let mut keys = vec![
        (&M1, Value::Real(1e12)),
        (&M2, Value::Real(1e12)),
        (&BODY_INERTIA, Value::Word("physical")),
        (&FREQUENCY, Value::Real(10.0)),
    ];
    keys.extend_from_slice(extra);
    (solenoid::SPEC.build)(&coil(&keys)).map_err(|e| e.to_string()).unwrap().model
}

fn tau() -> f64 {
    (L_INF_H + L0_H * A_M / (A_M + S0_M)) / R_OHM
}

#[test]
fn held_plunger_current_under_a_voltage_step_is_the_rl_closed_form() {
    // A pulse of duty 1 is a step of U0 at t = 0.
    let model = held(&[(&WAVEFORM, Value::Word("pulse")), (&DUTY, Value::Real(1.0))]);
    let out = model.run(0.02, &tight(), &rec(20_000.0)).unwrap();
    let tr = &out.trajectory;
    let i = tr.column("i").unwrap();
    let i_inf = U0 / R_OHM;
    let mut worst = 0.0f64;
    for (t, i) in tr.t.iter().zip(i) {
        let exact = i_inf * (1.0 - (-t / tau()).exp());
        worst = worst.max((i - exact).abs() / i_inf);
    }
    assert!(worst < 1e-9, "i off the RL closed form by {worst:e} of U0/R");
}

#[test]
fn freewheeling_diode_idles_the_coil_at_zero_current_until_the_voltage_returns() {
    // Square wave +-U0 at 10 Hz: on for 50 ms (i reaches U0/R to 1e-6), then -U0 drives the
    // current to zero at 50 ms + tau ln(1 + i_on R / U0) = 50 ms + tau ln 2; idle until 100 ms.
    let model = held(&[(&WAVEFORM, Value::Word("square")), (&DUTY, Value::Real(0.5))]);
    let out = model.run(0.3, &tight(), &rec(10_000.0)).unwrap();
    let i_on = U0 / R_OHM * (1.0 - (-0.05 / tau()).exp());
    let t_idle = 0.05 + tau() * (1.0 + i_on * R_OHM / U0).ln();
    let idles: Vec<f64> =
        out.events.iter().filter(|e| e.kind == solenoid::coil::COIL_IDLE).map(|e| e.t).collect();
    let conducts: Vec<f64> =
        out.events.iter().filter(|e| e.kind == solenoid::coil::COIL_CONDUCT).map(|e| e.t).collect();
    assert_eq!(idles.len(), 3, "{idles:?}");
    assert!((idles[0] - t_idle).abs() < 1e-10, "idle at {} vs {t_idle}", idles[0]);
    assert_eq!(conducts.len(), 2, "{conducts:?}");
    assert!((conducts[0] - 0.1).abs() < 1e-12 && (conducts[1] - 0.2).abs() < 1e-12, "{conducts:?}");
    let tr = &out.trajectory;
    let i = tr.column("i").unwrap();
    for (&t, &i) in tr.t.iter().zip(i) {
        assert!(i >= 0.0, "i = {i} at t = {t}");
        let phase = (t * 10.0).fract();
        if phase > (t_idle - 0.05) * 10.0 + 0.5 + 1e-6 && t > 0.05 {
            assert_eq!(i, 0.0, "idle coil carries i = {i} at t = {t}");
        }
    }
}

#[test]
fn coil_drives_the_robot_forward() {
    // scenarios/solenoid_coil_12v.toml: a 20-g plunger on a 150 N/m spring, 10 mm from the pole.
    let v = coil(&[
        (&M2, Value::Real(0.02)),
        (&K1, Value::Real(150.0)),
        (&GAP0, Value::Real(0.01)),
        (&FREQUENCY, Value::Real(12.0)),
        (&WAVEFORM, Value::Word("pulse")),
        (&DUTY, Value::Real(0.25)),
    ]);
    let model = (solenoid::SPEC.build)(&v).map_err(|e| e.to_string()).unwrap().model;
    let out = model.run(1.0, &Options::default(), &rec(2000.0)).unwrap();
    assert!(out.summary.final_displacement_m > 0.0, "{}", out.summary.final_displacement_m);
    assert!(out.trajectory.column("v1").unwrap().iter().all(|v| *v >= -1e-15));
}

/// The robot of scenarios/solenoid_coil_12v.toml (a 20-g plunger on a 150 N/m spring, 10 mm
/// from the pole, 12 V pulses at 12 Hz), with `extra` keys.
fn walking(extra: &[(&'static Key, Value)]) -> Model {
    let mut keys = vec![
        (&M2, Value::Real(0.02)),
        (&K1, Value::Real(150.0)),
        (&GAP0, Value::Real(0.01)),
        (&FREQUENCY, Value::Real(12.0)),
        (&WAVEFORM, Value::Word("pulse")),
        (&DUTY, Value::Real(0.25)),
        (&BODY_INERTIA, Value::Word("physical")),
    ];
    keys.extend_from_slice(extra);
    (solenoid::SPEC.build)(&coil(&keys)).map_err(|e| e.to_string()).unwrap().model
}

#[test]
fn coil_on_coulomb_in_the_clutch_limit_reproduces_the_clutch_with_rolling_resistance() {
    let count = |out: &vibrobot_core::Run, kind| out.events.iter().filter(|e| e.kind == kind).count();
    for f_r in [0.02, 0.1] {
        let clutch = walking(&[(&ROLLING_RESISTANCE, Value::Real(f_r))]);
        // The paper's body (1.05 kg) and the 20-g plunger on the floor, g = 9.81.
        let mu = f_r / ((1.05 + 0.02) * 9.81);
        let dry = walking(&[
            (&LAW, Value::Word("coulomb")),
            (&MU_S, Value::Real(mu)),
            (&MU_K, Value::Real(mu)),
            (&MU_S_BACK, Value::Real(1e9)),
            (&MU_K_BACK, Value::Real(1e9)),
        ]);
        let a = clutch.run(1.0, &tight(), &rec(500.0)).unwrap();
        let b = dry.run(1.0, &tight(), &rec(500.0)).unwrap();
        assert_eq!(a.trajectory.y.len(), b.trajectory.y.len());
        let mut worst: f64 = 0.0;
        for (ya, yb) in a.trajectory.y.iter().zip(&b.trajectory.y) {
            for (u, v) in ya.iter().zip(yb) {
                worst = worst.max((u - v).abs());
            }
        }
        assert!(worst < 1e-8, "F_r = {f_r}: largest difference {worst:e}");
        assert!(a.summary.final_displacement_m > 1e-3, "F_r = {f_r}: the robot does not move");
        let locks = count(&a, clutch::LOCK);
        assert!(locks > 0, "F_r = {f_r}: the clutch never locks, the test shows nothing");
        assert_eq!(locks, count(&b, coulomb::STICK), "F_r = {f_r}");
        assert_eq!(count(&b, coulomb::SLIP_BACKWARD), 0);
    }
}

#[test]
fn coil_robot_on_a_slope_and_in_flight() {
    // Uphill the body's and the plunger's weight along the slope slow the robot down.
    let flat = walking(&[]).run(1.0, &Options::default(), &rec(100.0)).unwrap();
    let uphill = walking(&[(&INCLINE, Value::Real(3.0))]).run(1.0, &Options::default(), &rec(100.0)).unwrap();
    let (x_flat, x_up) = (flat.summary.final_displacement_m, uphill.summary.final_displacement_m);
    assert!(x_up < x_flat, "uphill {x_up} m, flat {x_flat} m");
    // The coil's vertical force is 0: the normal load stays (m1 + m2) g cos(alpha), the robot
    // never flies and the run is the one without flight (the height and its rate stay 0; the
    // steps differ, the error norm has two more components).
    let flying = walking(&[(&FLIGHT, Value::Flag(true))]);
    assert_eq!(flying.state_names(), ["x1", "v1", "x2", "v2", "y", "vy", "i"]);
    let f = flying.run(1.0, &Options::default(), &rec(100.0)).unwrap();
    let g = f.summary.ground.as_ref().unwrap();
    assert_eq!(g.min_normal_load_n, (1.05 + 0.02) * 9.81);
    for name in ["y", "vy"] {
        let column = f.trajectory.column(name).unwrap();
        assert!(
            column.iter().all(|x| *x == 0.0),
            "{name} leaves 0: {:?}",
            column.iter().find(|x| **x != 0.0)
        );
    }
    let gap = (f.summary.final_displacement_m - x_flat).abs();
    assert!(gap < 1e-6 * x_flat, "with flight {} m, without {x_flat} m", f.summary.final_displacement_m);
}

#[test]
fn closing_gap_stops_the_run_naming_the_time() {
    // The paper's 22 N/m spring cannot hold the plunger off the pole piece under 12 V.
    let v = coil(&[(&WAVEFORM, Value::Word("pulse")), (&DUTY, Value::Real(1.0))]);
    let model = (solenoid::SPEC.build)(&v).map_err(|e| e.to_string()).unwrap().model;
    let err = model.run(1.0, &Options::default(), &rec(100.0)).unwrap_err();
    let SimError::Model { t, fault } = &err else { panic!("{err}") };
    let t = *t;
    assert_eq!(fault.name, solenoid::coil::MAGNETIC_GAP_CLOSED.name());
    assert!(t > 0.0 && t < 1.0, "t = {t}");
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("run stopped at t = {t} s: the coil's magnetic gap reached zero")),
        "{text}"
    );
}

#[test]
fn bad_coil_values_name_key_and_value() {
    let mut v = coil(&[]);
    let set = |v: &mut Values, key: &'static Key, x: f64| v.set(key, Value::Real(x)).unwrap_err().to_string();
    assert_eq!(set(&mut v, &L_INF, 0.0), "coil.l_inf_h = 0: must be a finite number > 0");
    assert_eq!(set(&mut v, &L0, -0.1), "coil.l0_h = -0.1: must be a finite number > 0");
    assert_eq!(set(&mut v, &RESISTANCE, -4.0), "coil.resistance_ohm = -4: must be a finite number > 0");
    assert_eq!(set(&mut v, &GAP0, f64::NAN), "coil.gap0_m = NaN: must be a finite number > 0");
    let mut missing = Values::new();
    missing.set(&SOURCE, Value::Word("coil")).unwrap();
    let err = |v: &Values| (solenoid::SPEC.build)(v).expect_err("an error").to_string();
    assert_eq!(err(&missing), "coil.voltage_v = (missing): must be given when excitation.source = coil");
    v.set(&SOURCE, Value::Word("motor")).unwrap();
    assert_eq!(err(&v), "excitation.source = motor: must be force or coil for the solenoid robot");
    v.set(&SOURCE, Value::Word("force")).unwrap();
    let notes = (solenoid::SPEC.build)(&v).map_err(|e| e.to_string()).unwrap().notes;
    assert_eq!(notes[0], "coil.voltage_v is ignored: excitation.source = force");
}
