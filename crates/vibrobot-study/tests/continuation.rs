//! Continuation of the damped solenoid's orbits against the brute-force steady state.

use vibrobot_core::orbit::Stability;
use vibrobot_core::spec::Value;
use vibrobot_core::steady::{Periodicity, SteadyOptions};
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::continuation::{continue_orbit, ContinuationOptions, Label};

fn damped() -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/solenoid_damped.toml");
    Scenario::load(&path, &["simulation.t_end_s=300".to_string()]).unwrap()
}

/// The steady state a simulation from rest reaches at frequency `f`, decided to `state_tol`.
fn brute_force(f: f64, state_tol: f64) -> (Periodicity, f64) {
    let mut s = damped();
    s.set("excitation.frequency_hz", Value::Real(f)).unwrap();
    let (model, _) = Model::from_scenario(&s).unwrap();
    let sopts = SteadyOptions { t_max: 300.0, state_tol, ..SteadyOptions::default() };
    let st = model.steady(&s, &sopts, None, false).unwrap();
    (st.periodicity, st.steady_mean_speed_m_s)
}

/// Over 5.6-6.0 Hz the period-1 branch loses stability in a period doubling; the stable part
/// has the brute-force speeds, and the doubling sits where the brute-force period changes.
#[test]
fn period_one_branch_doubles_where_the_simulation_does() {
    let opts = ContinuationOptions {
        max_step: 0.05,
        ..ContinuationOptions::new("excitation.frequency_hz", 5.6, 6.0)
    };
    let branch = continue_orbit(&damped(), &opts).unwrap();
    assert_eq!(branch.multiple, 1);
    assert!(branch.stopped.is_none(), "{:?}", branch.stopped);
    assert!(branch.points.last().unwrap().parameter >= 6.0);
    let pd: Vec<_> = branch.points.iter().filter(|p| p.labels.contains(&Label::PeriodDoubling)).collect();
    assert_eq!(pd.len(), 1, "one period doubling");
    let i = branch.points.iter().position(|p| p.labels.contains(&Label::PeriodDoubling)).unwrap();
    let (before, after) = (&branch.points[i - 1], &branch.points[i]);
    assert_eq!((before.stability, after.stability), (Stability::Stable, Stability::Unstable));
    // Where a brute-force diagram of spacing 0.1 Hz changes period: period 1 below, period 2
    // above (nearer, the decay at a multiplier near -1 is too slow for the test to decide).
    assert_eq!(brute_force(before.parameter - 0.1, 1e-6).0, Periodicity::Periodic(1));
    assert_eq!(brute_force(after.parameter + 0.1, 1e-6).0, Periodicity::Periodic(2));
    // A stable point's speed is the simulation's.
    let p = &branch.points[i / 2];
    let (period, speed) = brute_force(p.parameter, 1e-9);
    assert_eq!(period, Periodicity::Periodic(1));
    assert!(
        (p.mean_speed_m_s - speed).abs() <= 1e-8 * speed,
        "{} vs {speed} at {} Hz",
        p.mean_speed_m_s,
        p.parameter
    );
}
