//! The multibody robots against the lumped closed form, lift-off, time-step convergence,
//! the clutches' one-way behaviour and determinism.

use vibrobot_core::models::solenoid::SolenoidParams;
use vibrobot_core::reference;
use vibrobot_multibody::animation::side_view_svg;
use vibrobot_multibody::{simulate, Exciter, MultibodyParams, MultibodyRun, RotorModel};

/// Backward slip a clutch may let through in one step, rad, while the robot stays on the
/// ground: 2e-5 rad (0.4 µm at a 20-mm wheel's rim). Measured: 8.7e-6 rad (solenoid impacts),
/// 1.5e-7 rad (centrifugal).
const SLIP_TOLERANCE: f64 = 2e-5;
/// The same when the robot hops: landing impacts load the clutches hardest. Measured:
/// 1.2e-4 rad at 1.25 times the lift-off frequency; tolerance 5e-4 rad (10 µm at the rim).
const SLIP_TOLERANCE_HOPPING: f64 = 5e-4;

fn centrifugal(rotor: RotorModel, f: f64) -> MultibodyParams {
    MultibodyParams::new(Exciter::Centrifugal { m2: 0.1, r: 0.028, rotor }, f)
}

/// The paper's solenoid robot at 6 Hz, with the paper scenario's force amplitude 3.979 N.
fn solenoid() -> MultibodyParams {
    MultibodyParams::new(Exciter::solenoid(&SolenoidParams { amplitude_n: 3.979, ..Default::default() }), 6.0)
}

fn run(p: &MultibodyParams) -> MultibodyRun {
    let r = simulate(p, 3.0, 2000.0, 25.0).unwrap();
    let tolerance = if r.airborne_fraction > 0.0 { SLIP_TOLERANCE_HOPPING } else { SLIP_TOLERANCE };
    assert!(r.max_backward_slip_rad < tolerance, "clutch slip {:e} rad", r.max_backward_slip_rad);
    r
}

/// Vertical force off, light wheels: the closed form of the lumped model. What remains is the
/// wheels' inertia, `(m1 + m2) / (m1 + m2 + 4 m_w 7/5)`, which the multibody model has and the
/// lumped one does not: with it the agreement is 0.04–0.10 % (measured at 9 and 6 Hz), without
/// it 2.3 %.
#[test]
fn light_wheels_approach_the_closed_form() {
    for f in [6.0, 9.0] {
        let mut p = centrifugal(RotorModel::HorizontalForce, f);
        p.wheel_mass_kg = 0.005;
        let r = run(&p);
        let closed = reference::centrifugal_mean_speed(1.05, 0.1, 0.028, f);
        let v = r.run.summary.steady_mean_speed_m_s;
        assert!((v / closed - 1.0).abs() < 0.03, "{f} Hz: {v} against {closed}");
        let corrected = closed * p.wheel_inertia_factor();
        assert!((v / corrected - 1.0).abs() < 0.005, "{f} Hz: {v} against {corrected} (wheel inertia)");
        assert!(r.airborne_fraction < 0.01, "airborne {}", r.airborne_fraction);
    }
}

/// The robot leaves the ground once the rotor's vertical force `m2 r w^2` exceeds the weight of
/// everything it lifts, `(m1 + m2 + 4 m_w) g`: at 10.4 Hz here.
#[test]
fn lift_off_above_the_weight_and_not_well_below() {
    let p = centrifugal(RotorModel::Full, 1.0);
    let weight = (p.m1 + p.m2() + 4.0 * p.wheel_mass_kg) * 9.81;
    let f_lift = (weight / (0.1 * 0.028)).sqrt() / std::f64::consts::TAU;
    let below = run(&centrifugal(RotorModel::Full, 0.8 * f_lift));
    assert_eq!(below.airborne_fraction, 0.0, "no lift-off at 0.8 of the threshold");
    let above = run(&centrifugal(RotorModel::Full, 1.25 * f_lift));
    assert!(above.airborne_fraction > 0.1, "airborne {}", above.airborne_fraction);
    // Without the vertical component there is no lift-off at the same frequency.
    let flat = run(&centrifugal(RotorModel::HorizontalForce, 1.25 * f_lift));
    assert!(flat.airborne_fraction < 0.01);
}

/// Halving the time step: the centrifugal robot's 3-s displacement changes by 3.5e-5 m
/// (measured; bound 1e-4 m); the solenoid robot's, whose spring and buffer forces are applied
/// once per step, converges at first order: 3.0e-3 m, then 1.5e-3 m (measured; bound 5e-3 m,
/// and the second difference must be about half the first).
#[test]
fn time_step_convergence() {
    let x = |mut p: MultibodyParams, dt: f64| {
        p.time_step_s = dt;
        run(&p).run.summary.final_displacement_m
    };
    let c = centrifugal(RotorModel::Full, 6.0);
    assert!((x(c, 1e-4) - x(c, 5e-5)).abs() < 1e-4);
    let s = solenoid();
    let (a, b, c) = (x(s, 1e-4), x(s, 5e-5), x(s, 2.5e-5));
    assert!((a - b).abs() < 5e-3, "{a} {b}");
    let ratio = (a - b) / (b - c);
    assert!((1.6..2.4).contains(&ratio), "first-order convergence: ratio {ratio}");
}

#[test]
fn runs_are_deterministic_and_drawable() {
    for p in [centrifugal(RotorModel::Full, 6.0), solenoid()] {
        let (a, b) = (run(&p), run(&p));
        assert_eq!(a.run.trajectory, b.run.trajectory);
        assert_eq!(a.frames, b.frames);
        let svg = side_view_svg(&p, &a.frames, "test", 1.0);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.matches("<animateTransform").count() >= 4);
        // Wheel loads carry the weight on average.
        let tr = &a.run.trajectory;
        let total: f64 = ["load_fl", "load_fr", "load_rl", "load_rr"]
            .iter()
            .map(|n| tr.column(n).unwrap().iter().sum::<f64>() / tr.len() as f64)
            .sum();
        let weight = (p.m1 + p.m2() + 4.0 * p.wheel_mass_kg) * 9.81;
        assert!((total / weight - 1.0).abs() < 0.02, "mean load {total} N, weight {weight} N");
    }
}

#[test]
fn bad_parameters_are_named() {
    let mut p = solenoid();
    p.time_step_s = 0.0;
    assert_eq!(
        simulate(&p, 1.0, 100.0, 10.0).unwrap_err().to_string(),
        "multibody.time_step_s = 0: must be in (0, 0.01]"
    );
    let mut p = centrifugal(RotorModel::Full, 6.0);
    p.wheel_radius_m = f64::NAN;
    assert_eq!(
        simulate(&p, 1.0, 100.0, 10.0).unwrap_err().to_string(),
        "multibody.wheel_radius_m = NaN: must be a finite number > 0"
    );
}
