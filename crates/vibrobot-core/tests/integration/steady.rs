//! Steady-state detection against known regimes.

use vibrobot_core::ground::clutch;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{self, SolenoidParams, SolenoidRobot};
use vibrobot_core::reference;
use vibrobot_core::steady::{steady_state, Periodicity, SteadyOptions};
use vibrobot_core::Options;

#[test]
fn centrifugal_motion_is_period_one_after_about_a_period() {
    for f in [3.0, 6.0, 9.0, 17.0] {
        let p = CentrifugalParams { frequency_hz: f, ..Default::default() };
        let s = steady_state(
            &CentrifugalRobot::new(p).unwrap(),
            None,
            &Options::default(),
            &SteadyOptions::default(),
            false,
        )
        .unwrap();
        assert_eq!(s.periodicity, Periodicity::Periodic(1), "{f} Hz");
        // The closed form is periodic from 3T/4 on; the first strobe sample after that is T.
        let period = 1.0 / f;
        assert!(
            s.transient_s >= 0.5 * period && s.transient_s <= 2.0 * period,
            "{f} Hz: transient {}",
            s.transient_s
        );
        let exact = reference::centrifugal_mean_speed(p.m1, p.m2, p.r, f);
        assert!((s.steady_mean_speed_m_s - exact).abs() / exact < 1e-9, "{f} Hz");
        // Extrema are sampled at 2000 Hz: near the graze v1 = (A/w)(1 + sin wt) is quadratic,
        // so the smallest sample lies within (A/w) (w dt)^2 / 2 of zero; likewise the peak.
        // Non-negative to round-off (1e-15 m/s, as in the clutch-invariant tests): at the graze
        // the interpolated speed can land a few 1e-31 m/s below zero.
        let sampling = 0.5 * (std::f64::consts::TAU * f / 2000.0).powi(2);
        assert!(
            s.min_speed_m_s >= -1e-15 && s.min_speed_m_s <= exact * sampling,
            "{f} Hz: {}",
            s.min_speed_m_s
        );
        assert!(
            (s.max_speed_m_s - 2.0 * exact).abs() <= 2.0 * exact * sampling,
            "{f} Hz: {}",
            s.max_speed_m_s
        );
        assert_eq!(s.events_per_period.get(&clutch::LOCK), None, "no sticking in steady state");
    }
}

/// The damped solenoid robot of the reference catalogue ([`reference::damped_solenoid`]) has a
/// period-doubling cascade in frequency; these regimes were found with `vibrobot bifurcation`
/// (see `scenarios/solenoid_damped.toml`) and are pinned here.
fn damped(f: f64) -> SolenoidRobot {
    SolenoidRobot::new(reference::damped_solenoid(f)).unwrap()
}

#[test]
fn damped_solenoid_regimes() {
    let sopts = SteadyOptions { t_max: 60.0, ..Default::default() };
    for rtol in [1e-9, 1e-11] {
        let opts = Options { rtol, atol: rtol * 1e-3, ..Options::default() };
        let one = steady_state(&damped(5.0), None, &opts, &sopts, false).unwrap();
        assert_eq!(one.periodicity, Periodicity::Periodic(1), "5 Hz, rtol {rtol}");
        let two = steady_state(&damped(6.0), None, &opts, &sopts, false).unwrap();
        assert_eq!(two.periodicity, Periodicity::Periodic(2), "6 Hz, rtol {rtol}");
        // Period 2: one lock every other period, one impact every period.
        assert_eq!(two.events_per_period[&clutch::LOCK], 0.5);
        assert_eq!(two.events_per_period[&solenoid::CONTACT_CLOSE], 1.0);
        // At 10.5 Hz the motion stays aperiodic (checked to 200 s at rtol 1e-9 ... 1e-12).
        let chaotic = steady_state(&damped(10.5), None, &opts, &sopts, false).unwrap();
        assert_eq!(chaotic.periodicity, Periodicity::Undecided, "10.5 Hz, rtol {rtol}");
        assert!(!chaotic.converged);
        assert!((chaotic.t_end_s - 60.0).abs() < 1e-9, "ran to the time limit");
    }
}

#[test]
fn undamped_solenoid_never_settles() {
    // No dissipation: the plunger's free oscillation persists and the motion stays aperiodic.
    let r = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    let s = steady_state(
        &r,
        None,
        &Options::default(),
        &SteadyOptions { t_max: 20.0, ..Default::default() },
        false,
    )
    .unwrap();
    assert_eq!(s.periodicity, Periodicity::Undecided);
}

/// `scenarios/solenoid_damped.toml` at frequency `f` (its amplitude is fixed at 3.979 N).
fn damped_scenario(f: f64) -> SolenoidRobot {
    SolenoidRobot::new(reference::damped_solenoid_scenario(f)).unwrap()
}

/// The reported period is the minimal one. At 10 Hz the attractor is period 3
/// (an independent Newton solution of the 3-period map: multipliers of modulus 0.730, 0.730
/// and 0); its rotating transient makes the 6-period residual pass first (1.35e-6 against
/// 8.2e-7 at that sample), which was reported as period 6.
#[test]
fn damped_solenoid_reports_the_minimal_period() {
    let sopts = SteadyOptions { t_max: 200.0, ..Default::default() };
    let opts = Options::default();
    for (f, n) in [(3.0, 1), (4.0, 1), (5.0, 1), (6.0, 2), (7.0, 2), (8.0, 2), (9.0, 2), (10.0, 3), (11.0, 3)]
    {
        let s = steady_state(&damped_scenario(f), None, &opts, &sopts, false).unwrap();
        assert_eq!(s.periodicity, Periodicity::Periodic(n), "{f} Hz");
    }
    let s = steady_state(&damped_scenario(10.0), None, &opts, &sopts, false).unwrap();
    assert!((s.steady_mean_speed_m_s - 0.0837004).abs() < 1e-7, "{}", s.steady_mean_speed_m_s);
}

/// A genuine period-6 attractor (the doubling of the period-3 orbit, found by a sweep over
/// 10.3-10.6 Hz) still reports 6: its samples three periods apart stay distinct.
#[test]
fn damped_solenoid_genuine_period_six() {
    let sopts = SteadyOptions { t_max: 200.0, ..Default::default() };
    let s = steady_state(&damped_scenario(10.3), None, &Options::default(), &sopts, true).unwrap();
    assert_eq!(s.periodicity, Periodicity::Periodic(6));
    let strobe: Vec<&Vec<f64>> = s.strobe.iter().map(|(_, y)| y).collect();
    let k = strobe.len() - 1;
    let gap = |n: usize| strobe[k].iter().zip(strobe[k - n]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(gap(6) < 1e-6 && gap(3) > 1e-4, "6-residual {:e}, 3-residual {:e}", gap(6), gap(3));
}
