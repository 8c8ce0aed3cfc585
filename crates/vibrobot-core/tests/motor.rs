//! The DC-motor-driven centrifugal robot (`excitation.source = "motor"`) against closed forms
//! and against the constant-speed robot it contains.

use std::f64::consts::TAU;

use vibrobot_core::excitation::SOURCE;
use vibrobot_core::ground::{GroundParams, FLIGHT, INCLINE, LAW};
use vibrobot_core::models::centrifugal::{self, CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::motor_rotor::{
    BEARING_DAMPING, NO_LOAD_SPEED, ROTOR_INERTIA, STALL_TORQUE, START_SPEED,
};
use vibrobot_core::registry::LumpedModel;
use vibrobot_core::spec::{Key, Value, Values, ROLLING_RESISTANCE};
use vibrobot_core::{run, Options, RecordOptions};

fn rec(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

fn tight() -> Options {
    Options { rtol: 1e-11, atol: 1e-13, ..Options::default() }
}

/// A motor scenario's values: the paper's robot with the given motor keys.
fn motor(extra: &[(&'static Key, f64)]) -> Values {
    let mut v = Values::new();
    v.set(&SOURCE, Value::Word("motor")).unwrap();
    for (key, x) in [(&STALL_TORQUE, 0.6), (&NO_LOAD_SPEED, 55.0), (&ROTOR_INERTIA, 5e-4)].iter().chain(extra)
    {
        v.set(key, Value::Real(*x)).unwrap();
    }
    v
}

fn build(v: &Values) -> Box<dyn LumpedModel> {
    (centrifugal::SPEC.build)(v).unwrap().model
}

#[test]
fn held_body_without_weight_spins_up_on_the_first_order_closed_form() {
    // A rolling resistance far above any rotor force keeps the clutch locked: x1'' = 0, and with
    // g = 0 the shaft equation is J_a Omega' = T_s (1 - Omega / Omega_0) - b Omega.
    let (ts, w0, jr, b, w_start) = (0.6, 55.0, 5e-4, 2e-3, 3.0);
    let v = motor(&[
        (&BEARING_DAMPING, b),
        (&START_SPEED, w_start),
        (&vibrobot_core::ground::G, 0.0),
        (&ROLLING_RESISTANCE, 1e9),
    ]);
    let model = build(&v);
    let out = model.run(0.5, &tight(), &rec(1000.0)).unwrap();
    let tr = &out.trajectory;
    let ja = jr + 0.1 * 0.028 * 0.028;
    let slope = ts / w0 + b;
    let (w_inf, tau) = (ts / slope, ja / slope);
    let (x, omega) = (tr.column("x1").unwrap(), tr.column("omega").unwrap());
    let mut worst = 0.0f64;
    for k in 0..tr.len() {
        let exact = w_inf + (w_start - w_inf) * (-tr.t[k] / tau).exp();
        worst = worst.max((omega[k] - exact).abs() / w_inf);
        assert_eq!(x[k], 0.0);
    }
    assert!(worst < 1e-10, "Omega off the closed form by {worst:e} of Omega_inf");
    assert!(out.summary.stats.events.is_empty(), "{:?}", out.summary.stats.events);
}

#[test]
fn stiff_motor_at_the_rotor_speed_reproduces_the_constant_speed_robot() {
    // T_s huge, Omega_0 = w, started at w: the speed stays at w up to (disturbing torque) /
    // (T_s / w), so the motor robot's x1 approaches eq. (6)'s as 1 / T_s.
    let f = 6.0;
    let w = TAU * f;
    let ideal = CentrifugalRobot::new(CentrifugalParams { frequency_hz: f, ..Default::default() }).unwrap();
    let reference = run(&ideal, 1.0, &tight(), &rec(200.0)).unwrap();
    let x_ref = reference.trajectory.column("x1").unwrap();
    let gap = |ts: f64| {
        let v = motor(&[(&STALL_TORQUE, ts), (&NO_LOAD_SPEED, w), (&START_SPEED, w)]);
        let out = build(&v).run(1.0, &tight(), &rec(200.0)).unwrap();
        let x = out.trajectory.column("x1").unwrap();
        assert_eq!(x.len(), x_ref.len());
        let worst = x.iter().zip(x_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        worst / reference.summary.final_displacement_m
    };
    let (coarse, fine) = (gap(30.0), gap(300.0));
    assert!(fine < 5e-6, "x1 differs by {fine:e} of the displacement at T_s = 300 N m");
    // At least first order in 1 / T_s: ten times the torque, at most a tenth of the gap
    // (measured: 5.8e-5, 3.0e-6, and 2.7e-7 at 3000 N m).
    assert!(coarse > 8.0 * fine, "gap {coarse:e} -> {fine:e}");
}

/// The motor in the constant-speed limit at `w`: `Omega_0 = w`, started at `w`, and a rotor
/// so heavy (`J_r = 1e9 kg m^2`) that no torque on it changes its speed measurably.
fn constant_speed_motor(w: f64, alpha_deg: f64) -> Box<dyn LumpedModel> {
    let mut v = motor(&[(&NO_LOAD_SPEED, w), (&START_SPEED, w), (&ROTOR_INERTIA, 1e9)]);
    v.set(&INCLINE, Value::Real(alpha_deg)).unwrap();
    build(&v)
}

#[test]
fn motor_on_a_slope_reproduces_the_constant_speed_robot_on_it() {
    for (f, alpha) in [(6.0, 5.0), (9.0, -3.0)] {
        let ground = GroundParams { incline_deg: alpha, ..GroundParams::default() };
        let ideal =
            CentrifugalRobot::new(CentrifugalParams { frequency_hz: f, ground, ..Default::default() })
                .unwrap();
        let reference = run(&ideal, 1.0, &tight(), &rec(200.0)).unwrap();
        let out = constant_speed_motor(TAU * f, alpha).run(1.0, &tight(), &rec(200.0)).unwrap();
        let (x, x_ref) = (out.trajectory.column("x1").unwrap(), reference.trajectory.column("x1").unwrap());
        assert_eq!(x.len(), x_ref.len());
        let worst = x.iter().zip(x_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let scale = x_ref.iter().fold(0.0, |m: f64, a| m.max(a.abs()));
        assert!(scale > 1e-3, "f = {f}, alpha = {alpha}: the robot hardly moves ({scale} m)");
        assert!(worst < 1e-8 * scale, "f = {f}, alpha = {alpha}: x1 differs by {worst:e} m");
    }
}

#[test]
fn motor_normal_load_and_lift_off_are_the_constant_speed_closed_forms() {
    let (m, m2, r, g) = (1.05 + 0.1, 0.1, 0.028, 9.81);
    for (f, alpha) in [(12.0, 0.0), (15.0, 10.0), (5.0, 0.0)] {
        let w = TAU * f;
        let out = constant_speed_motor(w, alpha).run(0.5, &tight(), &rec(100.0)).unwrap();
        let ground = out.summary.ground.as_ref().unwrap();
        let (weight, lift) = (m * g * f64::to_radians(alpha).cos(), m2 * r * w * w);
        let min = weight - lift;
        assert!(
            (ground.min_normal_load_n - min).abs() < 1e-9 * weight,
            "f = {f}: min W {} N, closed form {min} N",
            ground.min_normal_load_n
        );
        match ground.first_lift_off_s {
            Some(t) => {
                let exact = (weight / lift).asin() / w;
                assert!((t - exact).abs() < 1e-10, "f = {f}: lift-off at {t} s, closed form {exact} s");
            }
            None => assert!(min > 0.0, "f = {f}: W falls to {min} N, no lift-off reported"),
        }
    }
}

#[test]
fn spin_up_from_rest_reaches_the_loaded_speed_and_moves_forward() {
    let model = build(&motor(&[]));
    let out = model.run(3.0, &Options::default(), &rec(1000.0)).unwrap();
    let omega = out.trajectory.column("omega").unwrap();
    assert_eq!(omega[0], 0.0);
    // The last second: close to, and below, the no-load speed on average.
    let tail = &omega[omega.len() - 1000..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(mean > 50.0 && mean < 55.0, "mean speed {mean} rad/s");
    assert!(out.summary.final_displacement_m > 0.1, "{}", out.summary.final_displacement_m);
    let v1 = out.trajectory.column("v1").unwrap();
    assert!(v1.iter().all(|v| *v >= -1e-15));
}

#[test]
fn weak_motor_rocks_the_rotor_without_turning_it_over() {
    // m2 g r = 0.0275 N m: a stall torque of 0.02 N m cannot lift the unbalance over the top
    // (phi = pi/2, or -3 pi/2 backwards); from phi = 0 its weight swings it down and back.
    let model = build(&motor(&[(&STALL_TORQUE, 0.02)]));
    let out = model.run(3.0, &Options::default(), &rec(500.0)).unwrap();
    let phi = out.trajectory.column("phi").unwrap();
    let (lo, hi) = phi.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(*p), b.max(*p)));
    let half = std::f64::consts::FRAC_PI_2;
    assert!(hi < half && lo > -3.0 * half, "phi in [{lo}, {hi}]");
    assert!(hi - lo > 0.5, "the rotor rocks: phi in [{lo}, {hi}]");
}

#[test]
fn bad_motor_values_name_key_and_value() {
    let err = |v: &Values| (centrifugal::SPEC.build)(v).err().expect("an error").to_string();
    let mut v = motor(&[]);
    assert_eq!(
        v.set(&ROTOR_INERTIA, Value::Real(-1e-4)).unwrap_err().to_string(),
        "motor.rotor_inertia_kg_m2 = -0.0001: must be a finite number >= 0"
    );
    assert_eq!(
        v.set(&NO_LOAD_SPEED, Value::Real(0.0)).unwrap_err().to_string(),
        "motor.no_load_speed_rad_s = 0: must be a finite number > 0"
    );
    let mut dry = motor(&[]);
    dry.set(&LAW, Value::Word("coulomb")).unwrap();
    assert_eq!(
        err(&dry),
        "ground.law = coulomb: must be clutch for excitation.source = motor (that model has only the clutch law so far)"
    );
    let mut flying = motor(&[]);
    flying.set(&FLIGHT, Value::Flag(true)).unwrap();
    assert!(err(&flying).starts_with("ground.flight = true: must be false"), "{}", err(&flying));
    assert_eq!(
        motor(&[]).set(&INCLINE, Value::Real(-91.0)).unwrap_err().to_string(),
        "ground.incline_deg = -91: must be in (-90, 90)"
    );
    let mut missing = Values::new();
    missing.set(&SOURCE, Value::Word("motor")).unwrap();
    assert_eq!(
        err(&missing),
        "motor.stall_torque_nm = (missing): must be given when excitation.source = motor"
    );
    v.set(&SOURCE, Value::Word("coil")).unwrap();
    assert_eq!(err(&v), "excitation.source = coil: must be force or motor for the centrifugal robot");
    // Motor keys under the prescribed rotor speed are reported, not silently dropped.
    v.set(&SOURCE, Value::Word("force")).unwrap();
    let notes = (centrifugal::SPEC.build)(&v).unwrap().notes;
    assert_eq!(notes[0], "motor.stall_torque_nm is ignored: excitation.source = force");
}
