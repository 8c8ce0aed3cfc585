//! Periodic orbits of the stroboscopic map against simulations, finite differences and an
//! independent solution.

use vibrobot_core::driver::NoObserver;
use vibrobot_core::ground::clutch;
use vibrobot_core::model::Robot;
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
use vibrobot_core::orbit::{periodic_orbit, OrbitError, OrbitOptions, Stability};
use vibrobot_core::reference::damped_solenoid_scenario;
use vibrobot_core::steady::{steady_state, SteadyOptions};
use vibrobot_core::{simulate, Options};

fn damped(f: f64) -> SolenoidRobot {
    SolenoidRobot::new(damped_solenoid_scenario(f)).unwrap()
}

/// The attractor reached from rest: a full state at a section `t = kT`, and its steady speed
/// (decided on a tight state tolerance, so the speed is good to about 1e-10).
fn attractor(robot: &SolenoidRobot) -> (Vec<f64>, f64) {
    let sopts = SteadyOptions { t_max: 400.0, state_tol: 1e-11, ..Default::default() };
    let s = steady_state(robot, None, &Options::default(), &sopts, false).unwrap();
    (s.strobe_state, s.steady_mean_speed_m_s)
}

fn modulus(z: &(f64, f64)) -> f64 {
    z.0.hypot(z.1)
}

/// Period 1 at 5 Hz: the orbit is the attractor (same mean speed), stable, with the multiplier
/// 0 of the clutch lock; the multipliers are those of a finite-difference Jacobian of the map.
#[test]
fn period_one_orbit_matches_the_attractor_and_finite_differences() {
    let robot = damped(5.0);
    let (guess, speed) = attractor(&robot);
    let opts = Options::default();
    let orbit = periodic_orbit(&robot, &guess, &opts, &OrbitOptions::default()).unwrap();
    assert!(
        (orbit.mean_speed_m_s - speed).abs() <= 1e-8 * speed.abs(),
        "{} vs {speed}",
        orbit.mean_speed_m_s
    );
    assert_eq!(orbit.stability, Stability::Stable);
    assert!(orbit.events.iter().any(|e| e.1 == clutch::LOCK));
    // Zero to the accuracy of the difference quotients inside the saltation matrices.
    assert!(modulus(orbit.multipliers.last().unwrap()) < 1e-7, "{:?}", orbit.multipliers);
    // Central differences of the map on the relative state (v1, d, v2), positions shifted
    // with d as the orbit's section state is.
    let period = 1.0 / 5.0;
    let map = |rel: [f64; 3]| {
        let y0 = [-0.5 * rel[1], rel[0], 0.5 * rel[1], rel[2]];
        let y1 = simulate(&robot, 0.0, &y0, period, &opts, &mut NoObserver).unwrap().y;
        robot.relative_state(&y1)
    };
    let r = [orbit.relative[0], orbit.relative[1], orbit.relative[2]];
    let mut jac = nalgebra::DMatrix::<f64>::zeros(3, 3);
    for j in 0..3 {
        let h = 1e-6 * r[j].abs().max(1e-3);
        let (mut p, mut m) = (r, r);
        p[j] += h;
        m[j] -= h;
        let (fp, fm) = (map(p), map(m));
        for i in 0..3 {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut fd: Vec<f64> = jac.complex_eigenvalues().iter().map(|z| z.norm()).collect();
    fd.sort_by(|a, b| b.total_cmp(a));
    for (a, b) in orbit.multipliers.iter().map(modulus).zip(&fd) {
        assert!((a - b).abs() <= 1e-5, "multipliers {:?} vs finite differences {fd:?}", orbit.multipliers);
    }
}

/// Period 3 at 10 Hz, an independent Newton solution of the 3-period map
/// gives mean speed 0.0837004 m/s and multipliers of modulus 0.730, 0.730 and 0.
#[test]
fn period_three_orbit_at_10_hz_matches_the_independent_solution() {
    let robot = damped(10.0);
    let (guess, _) = attractor(&robot);
    let oopts = OrbitOptions { multiple: 3, ..Default::default() };
    let orbit = periodic_orbit(&robot, &guess, &Options::default(), &oopts).unwrap();
    assert!((orbit.mean_speed_m_s - 0.0837004).abs() < 1e-7, "{}", orbit.mean_speed_m_s);
    let moduli: Vec<f64> = orbit.multipliers.iter().map(modulus).collect();
    assert!(
        (moduli[0] - 0.730).abs() < 5e-4 && (moduli[1] - 0.730).abs() < 5e-4 && moduli[2] < 1e-7,
        "{moduli:?}"
    );
    assert!(orbit.multipliers[0].1 != 0.0, "a complex pair");
    assert_eq!(orbit.stability, Stability::Stable);
}

/// An orbit reported stable attracts at the rate of its largest multiplier: a start a little
/// off it comes back by about |mu|^k after k periods.
#[test]
fn departures_decay_at_the_rate_of_the_largest_multiplier() {
    let robot = damped(5.0);
    let (guess, _) = attractor(&robot);
    let opts = Options::default();
    let orbit = periodic_orbit(&robot, &guess, &opts, &OrbitOptions::default()).unwrap();
    let mu = modulus(&orbit.multipliers[0]);
    let mut y = orbit.state.clone();
    y[1] += 1e-6;
    y[3] -= 1e-6;
    let period = 0.2;
    let distance = |y: &[f64]| {
        let (a, b) = (robot.relative_state(y), &orbit.relative);
        a.iter().zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let d0 = distance(&y);
    let k = 6;
    for _ in 0..k {
        y = simulate(&robot, 0.0, &y, period, &opts, &mut NoObserver).unwrap().y;
    }
    let rate = (distance(&y) / d0).powf(1.0 / k as f64);
    assert!(rate <= 1.5 * mu && rate >= 0.5 * mu, "rate {rate} vs |mu| {mu}");
}

/// Degenerate cases are said, not hidden: the undamped solenoid has no isolated attracting
/// orbit (its plunger never forgets its free oscillation).
#[test]
fn undamped_solenoid_is_not_reported_stable() {
    let robot = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    let sopts = SteadyOptions { t_max: 20.0, ..Default::default() };
    let s = steady_state(&robot, None, &Options::default(), &sopts, false).unwrap();
    match periodic_orbit(&robot, &s.strobe_state, &Options::default(), &OrbitOptions::default()) {
        Ok(o) => assert_ne!(o.stability, Stability::Stable, "{:?}", o.multipliers),
        Err(OrbitError::NoConvergence { .. } | OrbitError::Singular) => {}
        Err(e) => panic!("{e}"),
    }
}
