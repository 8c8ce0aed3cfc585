//! Continuation of the damped solenoid's orbits against the brute-force steady state.

use vibrobot_core::orbit::Stability;
use vibrobot_core::spec::Value;
use vibrobot_core::steady::{Periodicity, SteadyOptions};
use vibrobot_scenario::{Model, Scenario};
use vibrobot_study::continuation::{continue_orbit, Branch, ContinuationOptions, Label};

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
    let st = model.steady(None, &s.options(), &sopts, false).unwrap();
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
    let branches = continue_orbit(&damped(), &opts).unwrap();
    let branch = &branches[0];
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

/// Over 2-12 Hz the period-1 branch doubles at about 5.83 Hz and 11.19 Hz; the switch starts
/// a period-2 branch at each. Each starts at the doubling (its two section states a period
/// apart coincide there, and the next point's are apart), and its stable points have the
/// speeds of period-2 motions from rest.
#[test]
fn doubled_branches_start_at_the_doublings_and_have_the_brute_force_speeds() {
    let s = damped();
    let branches =
        continue_orbit(&s, &ContinuationOptions::new("excitation.frequency_hz", 2.0, 12.0)).unwrap();
    let primary = &branches[0];
    let doublings: Vec<(f64, f64)> = primary
        .points
        .windows(2)
        .filter(|w| w[1].labels.contains(&Label::PeriodDoubling))
        .map(|w| (w[0].parameter, w[1].parameter))
        .collect();
    assert_eq!(doublings.len(), 2, "{doublings:?}");
    let doubled: Vec<&Branch> = branches[1..].iter().filter(|b| b.multiple == 2).collect();
    assert_eq!(doubled.len(), 2, "one period-2 branch from each doubling");
    // The two section states of a period-2 orbit at parameter p: r and P_1(r).
    let gap = |p: f64, r: &[f64]| {
        let mut s = s.clone();
        s.set("excitation.frequency_hz", Value::Real(p)).unwrap();
        let (model, _) = Model::from_scenario(&s).unwrap();
        let image = model.map(r, 1, &s.options()).unwrap();
        r.iter().zip(&image).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    for (b, (lo, hi)) in doubled.iter().zip(&doublings) {
        assert_eq!(b.multiple, 2);
        let pd = &b.points[0];
        assert!(pd.labels.contains(&Label::PeriodDoubling));
        assert!((*lo..=*hi).contains(&pd.parameter), "{} not in {lo}..{hi}", pd.parameter);
        let scale = 1.0 + pd.relative.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(gap(pd.parameter, &pd.relative) <= 1e-8 * scale, "the doubling is a period-1 orbit");
        let next = &b.points[1];
        assert!(gap(next.parameter, &next.relative) > 1e-4 * scale, "the next point is a period-2 orbit");
    }
    // Stable period-2 points between the doublings, against the motion from rest.
    for f in [6.0, 7.5, 9.0] {
        let p = doubled
            .iter()
            .flat_map(|b| &b.points)
            .filter(|p| p.stability == Stability::Stable)
            .min_by(|a, b| (a.parameter - f).abs().total_cmp(&(b.parameter - f).abs()))
            .unwrap();
        assert!((p.parameter - f).abs() < 0.05, "no stable period-2 point near {f} Hz");
        let (period, speed) = brute_force(p.parameter, 1e-9);
        assert_eq!(period, Periodicity::Periodic(2), "at {} Hz", p.parameter);
        assert!(
            (p.mean_speed_m_s - speed).abs() <= 1e-8 * speed,
            "{} vs {speed} at {} Hz",
            p.mean_speed_m_s,
            p.parameter
        );
    }
}

/// The cascade: the period-2 branch from 5.83 Hz doubles again near 6.21 Hz, and the
/// continuation switches onto the period-4 branch there (and on, to period 8, down to the
/// default depth of three doublings). Its stable stretch has the speed of the period-4 motion
/// from rest, which a brute-force simulation finds at 6.25 Hz.
#[test]
fn the_cascade_reaches_period_four_with_the_brute_force_speed() {
    let s = damped();
    let branches =
        continue_orbit(&s, &ContinuationOptions::new("excitation.frequency_hz", 2.0, 12.0)).unwrap();
    let multiples: Vec<usize> = branches.iter().map(|b| b.multiple).collect();
    assert!(multiples.contains(&4) && multiples.contains(&8), "{multiples:?}");
    let p = branches
        .iter()
        .filter(|b| b.multiple == 4)
        .flat_map(|b| &b.points)
        .filter(|p| p.stability == Stability::Stable)
        .min_by(|a, b| (a.parameter - 6.25).abs().total_cmp(&(b.parameter - 6.25).abs()))
        .expect("a stable period-4 point");
    assert!((p.parameter - 6.25).abs() < 0.02, "the nearest stable period-4 point is at {} Hz", p.parameter);
    let (period, speed) = brute_force(p.parameter, 1e-9);
    assert_eq!(period, Periodicity::Periodic(4), "at {} Hz", p.parameter);
    assert!(
        (p.mean_speed_m_s - speed).abs() <= 1e-8 * speed,
        "{} vs {speed} at {} Hz",
        p.mean_speed_m_s,
        p.parameter
    );
    // Depth 1 stops at period 2.
    let shallow =
        ContinuationOptions { depth: 1, ..ContinuationOptions::new("excitation.frequency_hz", 2.0, 12.0) };
    let branches = continue_orbit(&s, &shallow).unwrap();
    assert!(
        branches.iter().all(|b| b.multiple <= 2),
        "{:?}",
        branches.iter().map(|b| &b.name).collect::<Vec<_>>()
    );
}
