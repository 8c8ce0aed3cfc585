//! Randomised checks over valid parameters of both robots.

use proptest::prelude::*;
use vibrobot_core::clutch::{LOCK, RELEASE};
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{BodyInertia, SolenoidParams, SolenoidRobot, CONTACT_CLOSE};
use vibrobot_core::{reference, run, Event, Options, RecordOptions, Run};

fn record(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

/// Invariants of every run: the clutch holds, events are logged once each, the run repeats.
fn invariants(out: &Run, again: &Run) {
    let v1 = out.trajectory.column("v1").unwrap();
    assert!(v1.iter().all(|&v| v >= -1e-15), "v1 below zero: {:e}", v1.iter().copied().fold(0.0, f64::min));
    for w in out.events.windows(2) {
        let same = w[0].kind == w[1].kind && w[0].t == w[1].t;
        assert!(!same, "event fired twice: {:?}", w);
    }
    // Locks and releases alternate (a run that starts held begins with a release).
    let clutch: Vec<&Event> = out.events.iter().filter(|e| e.kind == LOCK || e.kind == RELEASE).collect();
    for w in clutch.windows(2) {
        assert_ne!(w[0].kind, w[1].kind, "two {} in a row at t = {}", w[1].kind, w[1].t);
    }
    assert_eq!(out.trajectory, again.trajectory, "deterministic");
    assert_eq!(out.events, again.events, "deterministic events");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any masses, eccentricity and frequency: the closed form (phase 0).
    #[test]
    fn centrifugal_matches_closed_form(
        m1 in 0.1f64..10.0, m2 in 0.005f64..2.0, r in 0.001f64..0.1, f in 0.5f64..30.0, periods in 1.0f64..25.0,
    ) {
        let p = CentrifugalParams { m1, m2, r, frequency_hz: f, ..Default::default() };
        let robot = CentrifugalRobot::new(p).unwrap();
        let t_end = periods / f;
        let opts = Options { rtol: 1e-10, atol: 1e-13, ..Options::default() };
        let out = run(&robot, t_end, &opts, &record(50.0 * f)).unwrap();
        let again = run(&robot, t_end, &opts, &record(50.0 * f)).unwrap();
        invariants(&out, &again);
        let (x_exact, _) = reference::centrifugal(m1, m2, r, f, t_end);
        let rel = (out.summary.final_displacement_m - x_exact).abs() / x_exact;
        prop_assert!(rel < 1e-8, "x1 rel error {rel:e}");
        let vscale = 2.0 * reference::centrifugal_mean_speed(m1, m2, r, f);
        for (k, &t) in out.trajectory.t.iter().enumerate() {
            let (x, v) = reference::centrifugal(m1, m2, r, f, t);
            prop_assert!((out.trajectory.y[0][k] - x).abs() <= 1e-8 * x_exact.max(1e-12), "x1 at {t}");
            prop_assert!((out.trajectory.y[1][k] - v).abs() <= 1e-8 * vscale, "v1 at {t}");
        }
        // One stick from T/2 to 3T/4 when the run reaches it; grazes only after.
        let locks = out.summary.stats.event_count(LOCK);
        prop_assert_eq!(locks, u64::from(t_end > 0.5 / f));
    }

    /// Any phase: the invariants (the closed form above is for phase 0).
    #[test]
    fn centrifugal_invariants_for_any_phase(phase in -10.0f64..10.0, f in 1.0f64..20.0) {
        let p = CentrifugalParams { phase_rad: phase, frequency_hz: f, ..Default::default() };
        let robot = CentrifugalRobot::new(p).unwrap();
        let out = run(&robot, 8.0 / f, &Options::default(), &record(100.0 * f)).unwrap();
        let again = run(&robot, 8.0 / f, &Options::default(), &record(100.0 * f)).unwrap();
        invariants(&out, &again);
        // Steady mean speed does not depend on the phase.
        let vm = reference::centrifugal_mean_speed(p.m1, p.m2, p.r, f);
        prop_assert!((out.summary.steady_mean_speed_m_s - vm).abs() / vm < 1e-7);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Any solenoid robot on a short run, with or without dampers (the buffer's clamped):
    /// the same impacts and sticks as the brute-force reference, and the same final state.
    ///
    /// Tolerance: RK4 at h = 2 µs is accurate to ~1e-12 between switches; each switch it
    /// detects only at the end of a substep, i.e. up to h / 256 late. A late lock lets v1
    /// undershoot by at most that times max|a1| before the projection; a late contact changes
    /// the plunger's force by at most k2 h |v2 - v1| / 256 (plus the jump c2 |v2 - v1| of the
    /// damped buffer) during one substep. Over the ~30 switches of a 0.6-s run that bounds the
    /// differences by about 1e-7 m in x1 and x2 and 1e-5 m/s in v1 and v2; the test allows ten
    /// times that.
    #[test]
    fn solenoid_matches_brute_force(
        m1 in 0.5f64..3.0, m2 in 0.03f64..0.4, k1 in 5.0f64..60.0, k2 in 300.0f64..3000.0,
        delta0 in 0.002f64..0.02, amplitude in 1.0f64..8.0, f in 3.0f64..12.0, physical in any::<bool>(),
        c1 in prop_oneof![Just(0.0), 0.0f64..1.0], c2 in prop_oneof![Just(0.0), 0.0f64..15.0],
    ) {
        let p = SolenoidParams {
            m1, m2, k1, k2, c1, c2, delta0, amplitude_n: amplitude, frequency_hz: f,
            body_inertia: if physical { BodyInertia::Physical } else { BodyInertia::Paper },
            ..Default::default()
        };
        let t_end = 0.6;
        let robot = SolenoidRobot::new(p).unwrap();
        let opts = Options { rtol: 1e-11, atol: 1e-14, ..Options::default() };
        let out = run(&robot, t_end, &opts, &record(1000.0)).unwrap();
        let again = run(&robot, t_end, &opts, &record(1000.0)).unwrap();
        invariants(&out, &again);
        // Grazes hold the body for well under a microsecond; real locks usually for
        // milliseconds. Both sides count the locks that held longer than `hold`, the same way
        // (a lock shorter than that is one the reference, which sees the state only at its
        // steps, cannot tell from a graze).
        let hold = 1e-4;
        let (y, closings, locks) = reference::solenoid_brute_force(&p, t_end, 2e-6, hold);
        let s = &out.summary;
        prop_assert_eq!(u64::from(closings), s.stats.event_count(CONTACT_CLOSE));
        let long_locks = out
            .events
            .iter()
            .enumerate()
            .filter(|(i, e)| {
                let released = out.events[i + 1..].iter().find(|r| r.kind == RELEASE).map_or(t_end, |r| r.t);
                e.kind == LOCK && released - e.t > hold
            })
            .count();
        prop_assert_eq!(locks as usize, long_locks, "events {:?}", s.stats.events);
        for (i, tol) in [(0, 1e-6), (1, 1e-4), (2, 1e-6), (3, 1e-4)] {
            prop_assert!((s.final_state[i] - y[i]).abs() < tol, "component {i}: {} vs {}", s.final_state[i], y[i]);
        }
    }
}
