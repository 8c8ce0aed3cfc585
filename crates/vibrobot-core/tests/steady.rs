//! Steady-state detection against known regimes.

use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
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
        assert_eq!(s.events_per_period.get("clutch_lock"), None, "no sticking in steady state");
    }
}

/// The damped solenoid robot (plunger damping 0.5 N s/m, rolling damping 2 N s/m; otherwise
/// the paper's values) has a period-doubling cascade in frequency; these regimes were found
/// with `vibrobot bifurcation` (see `scenarios/solenoid_damped.toml`) and are pinned here.
fn damped(f: f64) -> SolenoidRobot {
    SolenoidRobot::new(SolenoidParams { frequency_hz: f, c1: 0.5, damping_n_s_m: 2.0, ..Default::default() })
        .unwrap()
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
        assert_eq!(two.events_per_period["clutch_lock"], 0.5);
        assert_eq!(two.events_per_period["contact_close"], 1.0);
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
