//! Short release windows while the clutch holds: a rolling resistance just
//! below the force amplitude opens a window of `N - F_r > 0` once per period, arbitrarily short
//! as `F_r / F0 -> 1`. Every window must be found, whatever its length, on both robots,
//! against the piecewise closed form [`reference::release_windows`].

use proptest::prelude::*;
use vibrobot_core::clutch::{LOCK, RELEASE};
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{self, BodyInertia, SolenoidParams, SolenoidRobot};
use vibrobot_core::{reference, run, Options, RecordOptions, Run};

const RECORD: RecordOptions = RecordOptions { sample_hz: 100.0, keep_samples: false, keep_events: true };

fn check(out: &Run, m: f64, f0: f64, f: f64, ratio: f64, t_end: f64) -> Result<(), TestCaseError> {
    let (x, locks, releases) = reference::release_windows(m, f0, f, ratio, t_end);
    let s = &out.summary;
    prop_assert_eq!(s.stats.event_count(RELEASE), releases, "releases; events {:?}", s.stats.events);
    prop_assert_eq!(s.stats.event_count(LOCK), locks, "locks; events {:?}", s.stats.events);
    let err = (s.final_displacement_m - x).abs();
    // The absolute part: the steps of 20 windows, each allowed an error of about atol (1e-16 m)
    // in x1. A missed window costs about a twentieth of x1, and changes the event counts.
    prop_assert!(err <= 1e-7 * x + 2e-14, "x1 = {:e}, closed form {x:e}", s.final_displacement_m);
    Ok(())
}

fn opts() -> Options {
    Options { rtol: 1e-10, atol: 1e-16, ..Options::default() }
}

/// The case of the issue: the 3-s paper scenario at 6 Hz with `F_r = 3.97 N`
/// (`F_r / F0 = 0.99766`): 18 windows, 18 locks, x1 = 1.0725332e-6 m.
#[test]
fn paper_centrifugal_with_resistance_just_below_the_amplitude() {
    let p = CentrifugalParams { resistance_n: 3.97, ..Default::default() };
    let robot = CentrifugalRobot::new(p).unwrap();
    let out = run(&robot, 3.0, &Options::default(), &RECORD).unwrap();
    let s = &out.summary;
    assert_eq!((s.stats.event_count(LOCK), s.stats.event_count(RELEASE)), (18, 18), "{:?}", s.stats.events);
    assert!((s.final_displacement_m - 1.0725332e-6).abs() < 1e-12, "x1 = {:e}", s.final_displacement_m);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn centrifugal_finds_every_window(
        log_gap in (1e-6f64).ln()..(0.02f64).ln(), f in 2.0f64..15.0, m1 in 0.3f64..3.0, m2 in 0.02f64..0.5,
    ) {
        let ratio = 1.0 - log_gap.exp();
        let w = std::f64::consts::TAU * f;
        let f0 = m2 * 0.028 * w * w;
        let p = CentrifugalParams { m1, m2, frequency_hz: f, resistance_n: ratio * f0, ..Default::default() };
        let t_end = 20.0 / f;
        let out = run(&CentrifugalRobot::new(p).unwrap(), t_end, &opts(), &RECORD).unwrap();
        check(&out, m1 + m2, f0, f, ratio, t_end)?;
    }

    /// The solenoid robot with no return spring and a gap the plunger never closes: its body
    /// feels `N = F0 cos(w t)` exactly, while its plunger keeps moving (so the driver's steps
    /// and guards are the solenoid's own).
    #[test]
    fn solenoid_finds_every_window(
        log_gap in (1e-6f64).ln()..(0.02f64).ln(), f in 2.0f64..15.0, f0 in 0.5f64..8.0, physical in any::<bool>(),
    ) {
        let ratio = 1.0 - log_gap.exp();
        let p = SolenoidParams {
            k1: 0.0, delta0: 0.05, amplitude_n: f0, frequency_hz: f, resistance_n: ratio * f0,
            body_inertia: if physical { BodyInertia::Physical } else { BodyInertia::Paper },
            ..Default::default()
        };
        let robot = SolenoidRobot::new(p).unwrap();
        let t_end = 20.0 / f;
        let out = run(&robot, t_end, &opts(), &RECORD).unwrap();
        prop_assert_eq!(out.summary.stats.event_count(solenoid::CONTACT_CLOSE), 0);
        check(&out, robot.body_mass, f0, f, ratio, t_end)?;
    }
}
