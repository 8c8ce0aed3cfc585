//! Multiple shooting against single shooting: the stable period-3 orbit at 10 Hz from the
//! run's section states, the unstable period-1 orbit at 9 Hz (beyond the first period
//! doubling, 5.8306 Hz) from a 10 % perturbation, and the same orbits where both converge.

use vibrobot_core::model::Robot;
use vibrobot_core::models::solenoid::SolenoidRobot;
use vibrobot_core::orbit::{
    multiple_shooting, periodic_orbit, sections, Orbit, OrbitError, OrbitOptions, Shooting, Stability,
    MAX_SECTIONS,
};
use vibrobot_core::reference::damped_solenoid_scenario;
use vibrobot_core::steady::{steady_state, SteadyOptions};
use vibrobot_core::Options;

fn damped(f: f64) -> SolenoidRobot {
    SolenoidRobot::new(damped_solenoid_scenario(f)).unwrap()
}

/// The state at the last section of the run from rest (`scenarios/solenoid_damped.toml`'s
/// steady search over 60 s, as `vibrobot orbit` runs it at 10 Hz).
fn end_of_run(robot: &SolenoidRobot) -> Vec<f64> {
    let sopts = SteadyOptions { t_max: 60.0, ..Default::default() };
    steady_state(robot, None, &Options::default(), &sopts, false).unwrap().strobe_state
}

fn shooting(multiple: usize, shooting: Shooting) -> OrbitOptions {
    OrbitOptions { multiple, shooting, ..Default::default() }
}

/// `y` with each component moved by 10 %, alternately up and down.
fn perturbed(y: &[f64]) -> Vec<f64> {
    y.iter().enumerate().map(|(i, v)| v * if i % 2 == 0 { 1.1 } else { 0.9 }).collect()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

fn moduli(o: &Orbit) -> Vec<f64> {
    o.multipliers.iter().map(|z| z.0.hypot(z.1)).collect()
}

/// The unstable period-1 orbit at 9 Hz: single shooting from the period-2 attractor's section
/// state finds it (one multiplier near -5).
fn unstable_period_one(robot: &SolenoidRobot) -> Orbit {
    let sopts = SteadyOptions::default();
    let guess = steady_state(robot, None, &Options::default(), &sopts, false).unwrap().strobe_state;
    let orbit = periodic_orbit(robot, &guess, &Options::default(), &OrbitOptions::default()).unwrap();
    assert_eq!(orbit.stability, Stability::Unstable, "{:?}", orbit.multipliers);
    assert!(orbit.multipliers[0].0 < -4.0, "{:?}", orbit.multipliers);
    orbit
}

/// The period-3 orbit at 10 Hz from the three section states of the run from rest after its
/// transient (mean speed 0.0837004 m/s, multipliers of modulus 0.730, 0.730, 0).
#[test]
fn period_three_orbit_at_10_hz_from_the_runs_section_states() {
    let robot = damped(10.0);
    let opts = Options::default();
    let samples = sections(&robot, &end_of_run(&robot), 3, &opts).unwrap();
    assert_eq!(samples.len(), 3);
    let orbit = multiple_shooting(&robot, &samples, &opts, &shooting(3, Shooting::Multiple)).unwrap();
    assert_eq!(orbit.shooting, Shooting::Multiple);
    assert!((orbit.mean_speed_m_s - 0.0837004).abs() < 1e-7, "{}", orbit.mean_speed_m_s);
    let m = moduli(&orbit);
    assert!((m[0] - 0.730).abs() < 5e-4 && (m[1] - 0.730).abs() < 5e-4 && m[2] < 1e-7, "{m:?}");
    assert_eq!(orbit.stability, Stability::Stable);
    // One orbit's events: three periods' worth, in order, within 3 T.
    assert!(orbit.events.windows(2).all(|w| w[0].0 <= w[1].0));
    assert!(orbit.events.last().unwrap().0 <= 0.3 + 1e-12);
}

/// The unstable period-1 orbit at 9 Hz from a 10 % perturbation: as a period-1 orbit
/// (multiple shooting is single shooting's iteration there, to the bit), and as a period-3
/// one, where the three sections each carried one period keep Newton's basin while `P^3`
/// stretches the perturbation by `|mu|^3 ~ 124`.
#[test]
fn unstable_period_one_orbit_from_a_ten_percent_perturbation() {
    let robot = damped(9.0);
    let opts = Options::default();
    let orbit = unstable_period_one(&robot);
    let guess = perturbed(&orbit.state);
    let single = periodic_orbit(&robot, &guess, &opts, &shooting(1, Shooting::Single)).unwrap();
    let multiple = periodic_orbit(&robot, &guess, &opts, &shooting(1, Shooting::Multiple)).unwrap();
    assert_eq!(single.relative, multiple.relative);
    assert_eq!(single.iterations, multiple.iterations);
    assert!(distance(&multiple.relative, &orbit.relative) < 1e-10);
    let three = periodic_orbit(&robot, &guess, &opts, &shooting(3, Shooting::Multiple)).unwrap();
    assert!(
        distance(&three.relative, &orbit.relative) < 1e-9,
        "{:?} vs {:?}",
        three.relative,
        orbit.relative
    );
    let (mu, mu3) = (moduli(&orbit)[0], moduli(&three)[0]);
    assert!((mu3 / mu.powi(3) - 1.0).abs() < 1e-6, "{mu3} vs {mu}^3");
    assert_eq!(three.stability, Stability::Unstable);
    // From the orbit's own sections, each moved by 10 %.
    let moved: Vec<Vec<f64>> = vec![guess.clone(); 3];
    let through = multiple_shooting(&robot, &moved, &opts, &shooting(3, Shooting::Multiple)).unwrap();
    assert!(distance(&through.relative, &orbit.relative) < 1e-9);
}

/// Where both converge they find the same orbit, to 1e-10 with the integrator and Newton
/// tightened (for period 1 the two are one iteration, checked bit for bit in the test above;
/// for periods 2 and 3 they solve `P^n` integrated in one run against `n` runs of `P`
/// restarted at each section, which differ by the integrator's error, about `rtol` at the
/// default 1e-9).
#[test]
fn multiple_and_single_shooting_find_the_same_orbit() {
    let opts = Options { rtol: 1e-12, atol: 1e-15, ..Options::default() };
    let tight = |n, s| OrbitOptions { tol: 1e-13, ..shooting(n, s) };
    let cases = [(damped(10.0), 3usize), (damped(9.0), 2), (damped(9.0), 1), (damped(5.0), 1)];
    for (robot, n) in &cases {
        let guess = end_of_run(robot);
        let single = periodic_orbit(robot, &guess, &opts, &tight(*n, Shooting::Single)).unwrap();
        let multiple = periodic_orbit(robot, &guess, &opts, &tight(*n, Shooting::Multiple)).unwrap();
        let d = distance(&single.relative, &multiple.relative);
        assert!(d <= 1e-10, "period {n}: {:?} vs {:?}", single.relative, multiple.relative);
        assert!((single.mean_speed_m_s - multiple.mean_speed_m_s).abs() <= 1e-10);
        for (a, b) in moduli(&single).iter().zip(moduli(&multiple)) {
            assert!(
                (a - b).abs() <= 1e-8 * (1.0 + a),
                "{:?} vs {:?}",
                single.multipliers,
                multiple.multipliers
            );
        }
        assert_eq!(single.events.len(), multiple.events.len());
    }
}

/// A guess of the wrong number of sections is refused, naming both numbers, and so is a
/// period beyond what the dense Newton matrix takes.
#[test]
fn a_guess_needs_one_section_per_period() {
    let robot = damped(10.0);
    let y = robot.rest_state();
    let e = multiple_shooting(&robot, &[y.clone(), y], &Options::default(), &shooting(3, Shooting::Multiple))
        .unwrap_err();
    assert_eq!(e, OrbitError::Sections { given: 2, multiple: 3 });
    assert!(e.to_string().contains("2 section states for a period-3 orbit"), "{e}");
    let many = shooting(MAX_SECTIONS + 1, Shooting::Multiple);
    let e = periodic_orbit(&robot, &robot.rest_state(), &Options::default(), &many).unwrap_err();
    assert_eq!(e, OrbitError::TooManySections { multiple: 257 });
    assert!(
        e.to_string().contains("period multiple 257: multiple shooting takes at most 256 periods"),
        "{e}"
    );
}
