//! The DC-motor-driven centrifugal robot (`excitation.source = "motor"`) against closed forms
//! and against the constant-speed robot it contains.

use std::f64::consts::{FRAC_PI_2, TAU};
use vibrobot_core::ground::{self, clutch, coulomb, FLIGHT, INCLINE, LAW, MU_K, MU_K_BACK, MU_S, MU_S_BACK};

use vibrobot_core::events::EventKind;
use vibrobot_core::excitation::SOURCE;
use vibrobot_core::model::Model;
use vibrobot_core::models::centrifugal::motor::{
    BEARING_DAMPING, NO_LOAD_SPEED, ROTOR_INERTIA, STALL_TORQUE, START_SPEED,
};
use vibrobot_core::models::centrifugal::{self, CentrifugalParams, CentrifugalRobot};
use vibrobot_core::spec::{Key, Value, Values, FREQUENCY, M1, PHASE, ROLLING_RESISTANCE};
use vibrobot_core::{error::ModelFault, run, Event, Options, RecordOptions, Run, SimError};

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

fn build(v: &Values) -> Model {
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
/// so heavy (`J_r = 1e9 kg m^2`) that no torque on it changes its speed measurably; on the
/// ground set by `ground`.
fn constant_speed_motor(w: f64, ground: &[(&'static Key, Value)]) -> Model {
    let mut v = motor(&[(&NO_LOAD_SPEED, w), (&START_SPEED, w), (&ROTOR_INERTIA, 1e9)]);
    for (key, x) in ground {
        v.set(key, x.clone()).unwrap();
    }
    build(&v)
}

/// The force-driven robot at `f` on the ground set by `ground`.
fn constant_speed_robot(f: f64, ground: &[(&'static Key, Value)]) -> Model {
    let mut v = Values::new();
    v.set(&FREQUENCY, Value::Real(f)).unwrap();
    for (key, x) in ground {
        v.set(key, x.clone()).unwrap();
    }
    build(&v)
}

fn incline(alpha_deg: f64) -> [(&'static Key, Value); 1] {
    [(&INCLINE, Value::Real(alpha_deg))]
}

/// The largest difference of column `name` between two runs sampled alike, and the largest
/// magnitude in `reference`.
fn column_gap(out: &Run, reference: &Run, name: &str) -> (f64, f64) {
    let (x, x_ref) = (out.trajectory.column(name).unwrap(), reference.trajectory.column(name).unwrap());
    assert_eq!(x.len(), x_ref.len());
    let worst = x.iter().zip(x_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    (worst, x_ref.iter().fold(0.0, |m: f64, a| m.max(a.abs())))
}

fn count(out: &Run, kind: EventKind) -> usize {
    out.events.iter().filter(|e| e.kind == kind).count()
}

/// The events of `out` and `reference` are the same kinds in the same order, each at the same
/// instant to `tol` s; clutch grazes aside (whether a tangential touch of `v1 = 0` dips below
/// zero numerically, and is logged, is round-off).
fn assert_same_events(out: &Run, reference: &Run, tol: f64, case: &str) {
    let real = |r: &'_ Run| -> Vec<Event> {
        let graze = [clutch::GRAZE, clutch::GRAZE_END];
        r.events.iter().filter(|e| !graze.contains(&e.kind)).cloned().collect()
    };
    let (a, b) = (real(out), real(reference));
    assert_eq!(a.len(), b.len(), "{case}: event counts");
    for (a, b) in a.iter().zip(&b) {
        assert_eq!(a.kind, b.kind, "{case}: at {} s", b.t);
        assert!((a.t - b.t).abs() < tol, "{case}: {:?} at {} s, reference {} s", a.kind, a.t, b.t);
    }
}

#[test]
fn motor_on_a_slope_reproduces_the_constant_speed_robot_on_it() {
    for (f, alpha) in [(6.0, 5.0), (9.0, -3.0)] {
        let ideal = constant_speed_robot(f, &incline(alpha));
        let reference = ideal.run(1.0, &tight(), &rec(200.0)).unwrap();
        let out = constant_speed_motor(TAU * f, &incline(alpha)).run(1.0, &tight(), &rec(200.0)).unwrap();
        let (worst, scale) = column_gap(&out, &reference, "x1");
        assert!(scale > 1e-3, "f = {f}, alpha = {alpha}: the robot hardly moves ({scale} m)");
        assert!(worst < 1e-8 * scale, "f = {f}, alpha = {alpha}: x1 differs by {worst:e} m");
    }
}

/// The Coulomb law with the given coefficients, on a slope.
fn dry(mu: [f64; 4], alpha_deg: f64) -> Vec<(&'static Key, Value)> {
    let mut out = vec![(&LAW, Value::Word("coulomb")), (&INCLINE, Value::Real(alpha_deg))];
    out.extend([&MU_S, &MU_K, &MU_S_BACK, &MU_K_BACK].into_iter().zip(mu.map(Value::Real)));
    out
}

#[test]
fn motor_on_dry_friction_reproduces_the_constant_speed_robot_on_it() {
    // The rotor's force m2 r w^2 (4.0 N at 6 Hz, 8.9 N at 9 Hz) against static bands of
    // 2.3-5.6 N: the body sticks, slips forward and backward, and reverses.
    let cases = [
        (6.0, [0.3, 0.25, 0.3, 0.25], 0.0),
        (9.0, [0.2, 0.15, 0.5, 0.4], 5.0),
        (6.0, [0.25, 0.2, 0.3, 0.3], -3.0),
    ];
    let mut kinds = [0; 4];
    for (f, mu, alpha) in cases {
        let case = format!("{f} Hz, mu {mu:?}, {alpha} deg");
        let ground = dry(mu, alpha);
        let reference = constant_speed_robot(f, &ground).run(1.0, &tight(), &rec(200.0)).unwrap();
        let out = constant_speed_motor(TAU * f, &ground).run(1.0, &tight(), &rec(200.0)).unwrap();
        let (worst, scale) = column_gap(&out, &reference, "x1");
        let (v_worst, v_scale) = column_gap(&out, &reference, "v1");
        println!("{case}: x1 off by {worst:.2e} of {scale:.3e} m, v1 by {v_worst:.2e} of {v_scale:.3e} m/s");
        assert!(scale > 5e-4, "{case}: the robot hardly moves ({scale} m)");
        assert!(
            worst < 1e-8 * scale && v_worst < 1e-8 * v_scale,
            "{case}: x1 {worst:e} m, v1 {v_worst:e} m/s"
        );
        assert_same_events(&out, &reference, 1e-9, &case);
        for (n, kind) in kinds.iter_mut().zip([
            coulomb::STICK,
            coulomb::SLIP_FORWARD,
            coulomb::SLIP_BACKWARD,
            coulomb::SLIP_REVERSE,
        ]) {
            *n += count(&out, kind);
        }
    }
    assert!(kinds.iter().all(|n| *n > 0), "sticks, slips both ways and reversals: {kinds:?}");
}

#[test]
fn motor_in_flight_reproduces_the_constant_speed_robot_in_flight() {
    // Above lift-off (m2 r w^2 = 15.9 N at 12 Hz, 21.6 N at 14 Hz, against M g = 11.3 N).
    let flight = (&FLIGHT, Value::Flag(true));
    let cases = [
        (12.0, vec![flight.clone()]),
        (12.0, [dry([0.3, 0.25, 0.3, 0.25], 0.0), vec![flight.clone()]].concat()),
        (14.0, [dry([0.2, 0.15, 0.5, 0.4], 5.0), vec![flight.clone()]].concat()),
        // Off the floor from the start: W(0) = M g - m2 r w^2 < 0 with the unbalance on top.
        (16.0, vec![flight.clone(), (&PHASE, Value::Real(FRAC_PI_2))]),
    ];
    for (f, ground) in cases {
        let case = format!("{f} Hz, {:?}", ground.iter().map(|(k, v)| (k.path, v)).collect::<Vec<_>>());
        let reference = constant_speed_robot(f, &ground).run(1.0, &tight(), &rec(200.0)).unwrap();
        let out = constant_speed_motor(TAU * f, &ground).run(1.0, &tight(), &rec(200.0)).unwrap();
        assert!(count(&out, ground::LIFT_OFF) > 2 && count(&out, ground::LANDING) > 2, "{case}");
        assert_same_events(&out, &reference, 1e-9, &case);
        for name in ["x1", "y"] {
            let (worst, scale) = column_gap(&out, &reference, name);
            println!("{case}: {name} off by {worst:.2e} of {scale:.3e} m");
            assert!(worst < 1e-8 * scale, "{case}: {name} differs by {worst:e} m of {scale:e} m");
        }
        let (a, b) = (&out.summary.ground.unwrap(), &reference.summary.ground.unwrap());
        let (share, share_ref) = (a.airborne_fraction.unwrap(), b.airborne_fraction.unwrap());
        assert!(share > 0.1 && (share - share_ref).abs() < 1e-9, "{case}: airborne {share} vs {share_ref}");
        assert!((a.min_normal_load_n - b.min_normal_load_n).abs() < 1e-6, "{case}: {a:?} vs {b:?}");
    }
}

#[test]
fn motor_on_dry_friction_stops_at_lift_off_without_flight() {
    // W = M g - m2 r w^2 sin(w t) first reaches 0 at sin(w t) = M g / (m2 r w^2).
    let (m, m2, r, f) = (1.15, 0.1, 0.028, 12.0);
    let w = TAU * f;
    let exact = (m * 9.81 / (m2 * r * w * w)).asin() / w;
    match constant_speed_motor(w, &dry([0.3, 0.25, 0.3, 0.25], 0.0)).run(0.5, &tight(), &rec(100.0)) {
        Err(
            e @ SimError::Model { t, fault: ModelFault { name: "lift_off", value: Some(normal_load_n), .. } },
        ) => {
            assert!((t - exact).abs() < 1e-10 && normal_load_n <= 0.0 && normal_load_n > -1e-9, "{e}");
            assert!(e.to_string().contains("ground.flight = true"), "{e}");
        }
        other => panic!("expected a lift-off error, got {:?}", other.map(|r| r.summary)),
    }
}

#[test]
fn motor_on_dry_friction_in_the_clutch_limit_is_the_clutch_motor() {
    // No friction forward and a static band no backward force leaves (mu_s_back = 1e9; the
    // kinetic mu_k_back = 1 is never used): the one-way clutch without rolling resistance. The
    // spin-up from rest makes Omega, and with it P and W, vary.
    let clutch = build(&motor(&[])).run(2.0, &tight(), &rec(500.0)).unwrap();
    let mut v = motor(&[(&MU_S, 0.0), (&MU_K, 0.0), (&MU_S_BACK, 1e9), (&MU_K_BACK, 1.0)]);
    v.set(&LAW, Value::Word("coulomb")).unwrap();
    let dry = build(&v).run(2.0, &tight(), &rec(500.0)).unwrap();
    for name in ["x1", "v1", "phi", "omega"] {
        let (worst, scale) = column_gap(&dry, &clutch, name);
        println!("{name}: off by {worst:.2e} of {scale:.3e}");
        assert!(worst < 1e-8 * scale, "{name} differs by {worst:e} of {scale:e}");
    }
    let locks = count(&clutch, clutch::LOCK);
    assert!(locks > 0, "the clutch never locks: the test shows nothing");
    // Every lock is a stick, and so is every touch the clutch holds for an instant (a graze).
    assert_eq!(locks + count(&clutch, clutch::GRAZE_END), count(&dry, coulomb::STICK));
    assert_eq!(count(&dry, coulomb::SLIP_BACKWARD) + count(&dry, coulomb::SLIP_REVERSE), 0);
}

#[test]
fn motor_normal_load_and_lift_off_are_the_constant_speed_closed_forms() {
    let (m, m2, r, g) = (1.05 + 0.1, 0.1, 0.028, 9.81);
    for (f, alpha) in [(12.0, 0.0), (15.0, 10.0), (5.0, 0.0)] {
        let w = TAU * f;
        let out = constant_speed_motor(w, &incline(alpha)).run(0.5, &tight(), &rec(100.0)).unwrap();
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
    let err = |v: &Values| (centrifugal::SPEC.build)(v).expect_err("an error").to_string();
    let mut v = motor(&[]);
    assert_eq!(
        v.set(&ROTOR_INERTIA, Value::Real(-1e-4)).unwrap_err().to_string(),
        "motor.rotor_inertia_kg_m2 = -0.0001: must be a finite number >= 0"
    );
    assert_eq!(
        v.set(&NO_LOAD_SPEED, Value::Real(0.0)).unwrap_err().to_string(),
        "motor.no_load_speed_rad_s = 0: must be a finite number > 0"
    );
    // Kinetic friction beyond the motor's Painlevé bound (sqrt(K (K - 2)), K = 2 M J_a / (m2 r)^2;
    // 0.458 for this light body under a bare unbalance, K = 2 M / m2 = 2.1) leaves the slip equations unsolvable.
    let mut dry = motor(&[(&M1, 0.005), (&ROTOR_INERTIA, 0.0), (&MU_S, 0.5), (&MU_K, 0.46)]);
    dry.set(&LAW, Value::Word("coulomb")).unwrap();
    assert_eq!(
        err(&dry),
        "ground.mu_k = 0.46: must be < 0.458258 for excitation.source = motor with these masses \
         (sqrt(K (K - 2)), K = 2 (m1 + m2) J_a / (m2 r)^2: at and above it dry friction leaves the \
         slip equations of body and rotor without a unique solution, Painlevé's paradox)"
    );
    dry.set(&MU_K, Value::Real(0.45)).unwrap();
    assert!((centrifugal::SPEC.build)(&dry).is_ok());
    let mut kinetic_above_static = motor(&[(&MU_K, 0.35)]);
    kinetic_above_static.set(&LAW, Value::Word("coulomb")).unwrap();
    assert_eq!(
        err(&kinetic_above_static),
        "ground.mu_k = 0.35: must be <= ground.mu_s = 0.3 (kinetic friction cannot exceed static friction)"
    );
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

#[test]
fn a_landing_conserves_the_rotor_s_momentum_and_loses_kinetic_energy() {
    // scenarios/motor_coulomb.toml: the gearmotor robot hopping on dry friction. The finite
    // motor gives no impulsive torque, so `p_phi = J_a Omega + m2 r (cos(phi) vy - sin(phi) v1)`
    // is the same just before and after each landing and `Omega` jumps with `v1` and `vy`; the
    // landing loses kinetic energy `T = 1/2 M (v1^2 + vy^2) + m2 r Omega (cos(phi) vy -
    // sin(phi) v1) + 1/2 J_a Omega^2`. The state before is taken a nanosecond early (p_phi
    // moves by the drive torque, ~0.45 N m, times that: ~5e-10 N m s).
    let mut v = motor(&[(&STALL_TORQUE, 0.45), (&NO_LOAD_SPEED, 70.0), (&ROTOR_INERTIA, 3e-4)]);
    for (key, x) in dry([0.3, 0.25, 0.3, 0.25], 0.0) {
        v.set(key, x).unwrap();
    }
    v.set(&FLIGHT, Value::Flag(true)).unwrap();
    let model = build(&v);
    let p = CentrifugalParams::default();
    let (m, arm, ja) = (p.m1 + p.m2, p.m2 * p.r, 3e-4 + p.m2 * p.r * p.r);
    let momentum = |y: &[f64]| ja * y[3] + arm * (y[2].cos() * y[5] - y[2].sin() * y[1]);
    let kinetic = |y: &[f64]| {
        0.5 * m * (y[1] * y[1] + y[5] * y[5])
            + arm * y[3] * (y[2].cos() * y[5] - y[2].sin() * y[1])
            + 0.5 * ja * y[3] * y[3]
    };
    let out = model.run(1.0, &tight(), &rec(100.0)).unwrap();
    let landings: Vec<&Event> = out.events.iter().filter(|e| e.kind == ground::LANDING).collect();
    assert!(landings.len() >= 5, "{} landings", landings.len());
    let mut largest_jump: f64 = 0.0;
    for landing in landings {
        let before = model.run(landing.t - 1e-9, &tight(), &rec(100.0)).unwrap().summary.final_state;
        let after = &landing.y;
        let jump = after[3] - before[3];
        let (p0, p1) = (momentum(&before), momentum(after));
        let lost = kinetic(&before) - kinetic(after);
        println!(
            "landing at {:.6} s: vy {:.4} m/s, Omega {:+.4} rad/s, p_phi {p0:.9} -> {p1:.9}, loses {lost:.3e} J",
            landing.t, before[5], jump
        );
        assert!(before[5] < -0.01 && after[5] == 0.0);
        assert!((p1 - p0).abs() < 1e-3 * ja * jump.abs(), "p_phi {p0} -> {p1} (Omega jumps {jump})");
        assert!(lost > 0.0, "a landing gains {lost} J");
        largest_jump = largest_jump.max(jump.abs());
    }
    assert!(largest_jump > 0.05, "Omega jumps at most {largest_jump} rad/s");
}
