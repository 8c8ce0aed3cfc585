//! The solenoid robot: self-convergence, contact pairing, clutch invariant, energy balance.

use vibrobot_core::clutch::{GRAZE, GRAZE_END, LOCK, RELEASE};
use vibrobot_core::excitation::Waveform;
use vibrobot_core::models::solenoid::{
    BodyInertia, SolenoidParams, SolenoidRobot, CONTACT_CLOSE, CONTACT_OPEN,
};
use vibrobot_core::{run, Method, Options, RecordOptions, Run};

fn simulate(p: SolenoidParams, t_end: f64, method: Method, rtol: f64) -> Run {
    let robot = SolenoidRobot::new(p).unwrap();
    let opts = Options { method, rtol, atol: rtol * 1e-3, ..Options::default() };
    run(&robot, t_end, &opts, &RecordOptions { sample_hz: 2000.0, keep_samples: true, keep_events: true })
        .unwrap()
}

fn variants() -> Vec<(&'static str, SolenoidParams)> {
    let paper = SolenoidParams::default();
    vec![
        ("paper", paper),
        ("physical", SolenoidParams { body_inertia: BodyInertia::Physical, ..paper }),
        ("square", SolenoidParams { waveform: Waveform::Square { duty: 0.4 }, ..paper }),
        ("pulse", SolenoidParams { waveform: Waveform::Pulse { duty: 0.3 }, amplitude_n: 6.0, ..paper }),
        ("damped", SolenoidParams { c2: 2.0, frequency_hz: 4.5, ..paper }),
    ]
}

#[test]
fn self_convergence_of_final_displacement() {
    for (name, p) in variants() {
        for m in [Method::Dop853, Method::Dopri5] {
            let coarse = simulate(p, 3.0, m, 1e-8).summary;
            let fine = simulate(p, 3.0, m, 1e-11).summary;
            let rel = (coarse.final_displacement_m - fine.final_displacement_m).abs()
                / fine.final_displacement_m.abs();
            println!(
                "{name} {m:?}: x(3) = {:.9} m, rel diff {rel:.2e}, steps {} / {}, events {:?}",
                fine.final_displacement_m,
                coarse.stats.accepted_steps,
                fine.stats.accepted_steps,
                fine.stats.events
            );
            assert!(fine.final_displacement_m > 0.0, "{name}: the robot moves forward");
            assert!(rel < 1e-6, "{name} {m:?}: rtol 1e-8 vs 1e-11 differ by {rel:e}");
            assert_eq!(
                coarse.stats.events, fine.stats.events,
                "{name} {m:?}: same events at both tolerances"
            );
        }
    }
}

#[test]
fn contacts_alternate_and_clutch_holds() {
    for (name, p) in variants() {
        let out = simulate(p, 3.0, Method::Dop853, 1e-9);
        let contact: Vec<_> =
            out.events.iter().filter(|e| e.kind == CONTACT_CLOSE || e.kind == CONTACT_OPEN).collect();
        assert!(contact.len() >= 2, "{name}: the plunger hits the buffer");
        for (k, e) in contact.iter().enumerate() {
            let expect = if k % 2 == 0 { CONTACT_CLOSE } else { CONTACT_OPEN };
            assert_eq!(e.kind, expect, "{name}: contact event {k} at t = {}", e.t);
            // At the event the gap is at delta0, to the event-location accuracy.
            let d = e.y[2] - e.y[0] - p.delta0;
            assert!(d.abs() < 1e-9, "{name}: gap residual {d:e} at t = {}", e.t);
        }
        let clutch: Vec<_> = out.events.iter().filter(|e| [LOCK, RELEASE].contains(&e.kind)).collect();
        for (k, e) in clutch.iter().enumerate() {
            assert_eq!(e.kind, if k % 2 == 0 { LOCK } else { RELEASE }, "{name}: clutch event {k}");
        }
        let graze: Vec<_> = out.events.iter().filter(|e| [GRAZE, GRAZE_END].contains(&e.kind)).collect();
        assert!(graze.len() <= 2 * out.summary.stats.event_count(GRAZE) as usize);
        let v1 = out.trajectory.column("v1").unwrap();
        let vmin = v1.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(vmin >= -1e-15, "{name}: v1 min {vmin:e}");
        // Locks hold the body still: every sample between a lock and its release has v1 = 0.
        for pair in clutch.chunks(2) {
            if let [lock, release] = pair {
                for (k, &t) in out.trajectory.t.iter().enumerate() {
                    if t > lock.t && t < release.t {
                        assert_eq!(v1[k], 0.0, "{name}: moving while locked at t = {t}");
                    }
                }
            }
        }
    }
}

/// With an undamped buffer the only forces that work are the solenoid's and the clutch's,
/// and the clutch's does none (`lambda v1 = 0`). With `M_b = m1` (the physical inertia) the
/// power balance is exact over the whole run, locks included:
/// `E(t) - E(0) = int F (v1 - v2) dt`, `E = m1 v1^2/2 + m2 v2^2/2 + k1 d^2/2 + k2 (d - delta0)_+^2/2`.
#[test]
fn energy_balance_of_the_physical_model() {
    let p = SolenoidParams { body_inertia: BodyInertia::Physical, ..SolenoidParams::default() };
    let robot = SolenoidRobot::new(p).unwrap();
    let opts = Options { rtol: 1e-11, atol: 1e-14, ..Options::default() };
    let rec = RecordOptions { sample_hz: 100_000.0, keep_samples: true, keep_events: true };
    let out = run(&robot, 1.0, &opts, &rec).unwrap();
    assert!(out.summary.stats.event_count(LOCK) >= 1 && out.summary.stats.event_count(CONTACT_CLOSE) >= 1);
    let tr = &out.trajectory;
    let (x1, v1, x2, v2) = (
        tr.column("x1").unwrap(),
        tr.column("v1").unwrap(),
        tr.column("x2").unwrap(),
        tr.column("v2").unwrap(),
    );
    let energy = |k: usize| {
        let d = x2[k] - x1[k];
        let pen = (d - p.delta0).max(0.0);
        0.5 * p.m1 * v1[k].powi(2) + 0.5 * p.m2 * v2[k].powi(2) + 0.5 * p.k1 * d * d + 0.5 * p.k2 * pen * pen
    };
    let power =
        |k: usize| p.amplitude_n * (std::f64::consts::TAU * p.frequency_hz * tr.t[k]).cos() * (v1[k] - v2[k]);
    let (mut work, mut worst, mut e_max) = (0.0, 0.0f64, 0.0f64);
    for k in 1..tr.len() {
        work += 0.5 * (power(k - 1) + power(k)) * (tr.t[k] - tr.t[k - 1]);
        worst = worst.max((energy(k) - energy(0) - work).abs());
        e_max = e_max.max(energy(k));
    }
    // The trapezoidal rule at 100 kHz limits this check (the residual measured is 1.0e-8 of e_max).
    assert!(worst < 1e-7 * e_max, "energy residual {worst:e} of {e_max:e} J");
}

#[test]
fn speed_and_acceleration_extrema_are_the_trajectory_s_whatever_the_output_rate() {
    // The summary's extrema come from the dense output of every step and the one-sided limits
    // at events, not from the output samples: 50 Hz and 2 kHz output give the same figures,
    // and 200-kHz samples of v1 and of the RHS's a1 approach them from below (the jumps of a1
    // at the impacts are where the extrema of the square and pulse waveforms sit: the samples
    // are short of them by up to the jerk times the sample spacing).
    for (name, p) in variants() {
        let robot = SolenoidRobot::new(p).unwrap();
        let opts = Options { rtol: 1e-11, atol: 1e-14, ..Options::default() };
        let at = |hz: f64| {
            let rec = RecordOptions { sample_hz: hz, keep_samples: true, keep_events: false };
            run(&robot, 3.0, &opts, &rec).unwrap()
        };
        let (coarse, fine, dense) = (at(50.0), at(2000.0), at(200_000.0));
        let figures = |r: &Run| {
            let s = &r.summary;
            [s.min_speed_m_s, s.max_speed_m_s, s.min_accel_m_s2, s.max_accel_m_s2]
        };
        let (a, b) = (figures(&coarse), figures(&fine));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{name}: {a:?} at 50 Hz, {b:?} at 2 kHz");
        }
        let tr = &dense.trajectory;
        let range =
            |c: &[f64]| c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |r, x| (r.0.min(*x), r.1.max(*x)));
        let (v, acc) = (range(&tr.y[1]), range(&tr.a1));
        let sampled = [v.0, v.1, acc.0, acc.1];
        println!("{name}: extrema {b:?}, 200-kHz samples {sampled:?}");
        for (k, (x, s)) in b.iter().zip(sampled).enumerate() {
            let outward = if k % 2 == 0 { s - x } else { x - s };
            let scale = x.abs().max(1e-3);
            assert!(outward >= -1e-9 * scale, "{name}: figure {k} = {x} inside the samples' {s}");
            assert!(outward <= 2e-3 * scale, "{name}: figure {k} = {x} far beyond the samples' {s}");
        }
    }
}
