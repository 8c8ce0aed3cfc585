//! The planar body (`robot.body = "planar"`) against an independent reference implementation.
//!
//! The reference (`planar_reference/model.rs`) was written from the documentation alone: the
//! user guide's planar chapter and the module documentation of the planar model (its
//! coordinates, mass properties, equations of motion with their rows and multipliers, guards
//! with their offset `d`, switching rules and plastic landing impulses). It has its own
//! sixth-order fixed-step Runge–Kutta integrator (steps of 5e-5 s), event location by
//! bisection to 1e-15 s on re-taken partial steps, mode selection and landing impulse
//! solution, and shares no code with the library's model, integrator or driver. The library
//! runs at DOP853, rtol 1e-12, atol 1e-15.
//!
//! Each comparison requires the same events, kind by kind, and agreement to 1e-9 in absolute
//! terms, SI units: every state component (`x1, v1, y, vy, pitch, pitch_rate, spin_front,
//! spin_rear`, in m, m/s, rad, rad/s) at 20 times and after every event, and every event
//! time (s). The cases:
//! - below lift-off, 6 and 9 Hz over 1 s: both axles stay down and level, one lock and one
//!   release (measured: states to 3e-12, event times to 7e-14 s);
//! - hopping, 11 and 12 Hz over 1 s (68 and 83 events), 12 Hz over 3 s (227 events), 13 and
//!   14 Hz over 0.5 s (51 and 60 events): lift-offs of one wheel and both, landings, slips and
//!   clutch locks and releases (measured: states to 2e-10, event times to 3e-13 s). At 13 and
//!   14 Hz the clutch of the wheel on the floor locks after some landings with its forward speed
//!   nearly tangent to the guard, so that the pitch rate after those locks is ill-conditioned
//!   (event times move by 1e-11 s with the reference's step, the pitch rate then by 1e-9 rad/s):
//!   the comparison stops at 0.5 s, before the first of them (0.526 s; at 14 Hz, 0.560 s);
//!   the states at given times stay within 1e-10 of each other past them;
//! - on slopes of +4 and -4 degrees at 12 Hz over 1 s;
//! - other regimes over 1 s: starts held by the clutches (6 Hz, phase 2.5 rad) and in the air
//!   (12 Hz, phase 2 rad), friction 0.3, the rotor axle 30 mm below the frame's centre,
//!   10.5 Hz (just above lift-off);
//! - near lift-off and far above it: 9.9 and 10 Hz over 1 s and 0.5 s (rims that stop slipping
//!   while their clutches overrun; a grip into the body held on both axles), 15, 16 and 18 Hz
//!   over 0.5 s (wheels that leave the floor at once after landing alone, touches in flight).
//!   These cases found four faults of the library, mended since (the planar chapter of the
//!   user guide lists them); the reference took the documentation's rules as they now read.
//!
//! The reference's own error is measured by halving its step (`reference_step_halved`).
//!
//! Measured with the mended library: states to 7e-10 (15 Hz), event times to 8e-13 s.

mod model;

use model::{Event, Params};
use vibrobot_core::registry;
use vibrobot_core::spec::{Key, Value, Values};
use vibrobot_core::{Method, Options};

/// The reference's step, s.
const STEP: f64 = 5e-5;
/// The agreement required: absolute, SI units.
const TOL: f64 = 1e-9;

/// The library's planar body at `p`, run to `t_end` at DOP853, rtol 1e-12: the states at
/// `times` and the events (time, kind, state after).
fn library(p: &Params, t_end: f64, times: &[f64]) -> Output {
    let spec = registry::model("centrifugal").unwrap();
    let key = |path: &str| -> &'static Key { spec.keys.iter().copied().find(|k| k.path == path).unwrap() };
    let mut v = Values::new();
    v.set(key("robot.body"), Value::Word("planar")).unwrap();
    for (path, x) in [
        ("robot.m1", p.m1),
        ("robot.m2", p.m2),
        ("robot.r", p.r),
        ("excitation.frequency_hz", p.frequency_hz),
        ("excitation.phase_rad", p.phase_rad),
        ("robot.pitch_inertia_kg_m2", p.pitch_inertia),
        ("multibody.wheel_mass_kg", p.wheel_mass),
        ("multibody.wheel_radius_m", p.wheel_radius),
        ("multibody.wheelbase_m", p.wheelbase),
        ("multibody.exciter_height_m", p.exciter_height),
        ("multibody.friction", p.friction),
        ("ground.incline_deg", p.incline_deg),
        ("ground.g", p.g),
    ] {
        v.set(key(path), Value::Real(x)).unwrap();
    }
    let model = registry::build(spec, &v).unwrap().model;
    assert_eq!(
        model.state_names(),
        ["x1", "v1", "y", "vy", "pitch", "pitch_rate", "spin_front", "spin_rear"]
    );
    let opts = Options { method: Method::Dop853, rtol: 1e-12, atol: 1e-15, ..Options::default() };
    let run = model.run_at(t_end, &opts, times).unwrap();
    let tr = &run.trajectory;
    let samples = (0..tr.len()).map(|k| std::array::from_fn(|c| tr.y[c][k])).collect();
    let events = run
        .events
        .iter()
        .map(|e| Event { t: e.t, kind: e.kind.name(), y: std::array::from_fn(|c| e.y[c]) })
        .collect();
    (samples, events)
}

/// The largest differences between two runs: the state components at the sample times and
/// after each event (absolute, SI units), the event times (s); the number of events.
#[derive(Debug, Clone, Copy)]
struct Agreement {
    samples: f64,
    after_events: f64,
    event_times: f64,
    events: usize,
}

fn agreement(a: &Output, b: &Output) -> Agreement {
    let kinds = |e: &[Event]| e.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&a.1), kinds(&b.1), "the event kinds differ");
    assert_eq!(a.0.len(), b.0.len());
    let max_diff = |x: &[f64; 8], y: &[f64; 8]| (0..8).map(|c| (x[c] - y[c]).abs()).fold(0.0, f64::max);
    Agreement {
        samples: a.0.iter().zip(&b.0).map(|(x, y)| max_diff(x, y)).fold(0.0, f64::max),
        after_events: a.1.iter().zip(&b.1).map(|(x, y)| max_diff(&x.y, &y.y)).fold(0.0, f64::max),
        event_times: a.1.iter().zip(&b.1).map(|(x, y)| (x.t - y.t).abs()).fold(0.0, f64::max),
        events: a.1.len(),
    }
}

/// A run's samples at `times` and its events.
type Output = (Vec<[f64; 8]>, Vec<Event>);

fn reference(p: &Params, t_end: f64, times: &[f64], step: f64) -> Output {
    let run = model::run(p, t_end, times, step);
    (run.samples, run.events)
}

/// The library and the reference at `p` over `t_end`, sampled at 20 times: their agreement,
/// checked to [`TOL`], and the library's samples and events.
fn compare(label: &str, p: &Params, t_end: f64) -> (Agreement, Output) {
    let times: Vec<f64> = (1..=20).map(|k| t_end * k as f64 / 20.0).collect();
    let lib = library(p, t_end, &times);
    let a = agreement(&lib, &reference(p, t_end, &times, STEP));
    eprintln!("{label}: {a:?}");
    assert!(
        a.samples < TOL && a.after_events < TOL && a.event_times < TOL,
        "{label}: the library and the reference differ: {a:?}"
    );
    (a, lib)
}

fn count(events: &[Event], kind: &str) -> usize {
    events.iter().filter(|e| e.kind == kind).count()
}

#[test]
fn below_lift_off_both_axles_stay_down() {
    for f in [6.0, 9.0] {
        let (_, (samples, events)) = compare(&format!("{f} Hz"), &Params::paper(f), 1.0);
        let kinds: Vec<_> = events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, ["clutch_lock", "clutch_release"], "{f} Hz");
        for y in &samples {
            assert!(
                [y[2], y[3], y[4], y[5]].iter().all(|c| c.abs() < 1e-12),
                "{f} Hz: level on the floor: {y:?}"
            );
        }
    }
}

#[test]
fn hopping_at_11_to_14_hz() {
    for (f, t_end) in [(11.0, 1.0), (12.0, 1.0), (13.0, 0.5), (14.0, 0.5)] {
        let (a, (_, events)) = compare(&format!("{f} Hz"), &Params::paper(f), t_end);
        assert!(a.events > 35, "{f} Hz: {} events", a.events);
        for kind in ["lift_off", "landing", "wheel_lift_off", "wheel_landing", "wheel_slip", "clutch_lock"] {
            assert!(count(&events, kind) > 0, "{f} Hz: no {kind}");
        }
    }
}

/// At 12 Hz the motion settles into a pattern that repeats each period: the comparison holds
/// over 3 s.
#[test]
fn hopping_at_12_hz_over_three_seconds() {
    let (a, _) = compare("12 Hz, 3 s", &Params::paper(12.0), 3.0);
    assert!(a.events > 200, "{} events", a.events);
}

#[test]
fn on_slopes() {
    for incline_deg in [4.0, -4.0] {
        let p = Params { incline_deg, ..Params::paper(12.0) };
        let (_, (_, events)) = compare(&format!("12 Hz, {incline_deg} degrees"), &p, 1.0);
        assert!(count(&events, "landing") > 5);
    }
}

#[test]
fn other_regimes() {
    let held = Params { phase_rad: 2.5, ..Params::paper(6.0) };
    let (_, (_, events)) = compare("6 Hz, phase 2.5 rad", &held, 1.0);
    assert_eq!(events[0].kind, "clutch_release", "the start is held by the clutches");
    let airborne = Params { phase_rad: 2.0, ..Params::paper(12.0) };
    let (_, (_, events)) = compare("12 Hz, phase 2 rad", &airborne, 1.0);
    assert!(events[0].y[2] > 0.0, "the start is in the air");
    let (_, (_, events)) =
        compare("12 Hz, friction 0.3", &Params { friction: 0.3, ..Params::paper(12.0) }, 1.0);
    assert!(count(&events, "wheel_grip") > 0);
    compare("12 Hz, rotor axle 30 mm below", &Params { exciter_height: -0.03, ..Params::paper(12.0) }, 1.0);
    compare("10.5 Hz", &Params::paper(10.5), 1.0);
}

/// The reference's own error: halving its step moves its states and event times by less than
/// a tenth of the agreement required (round-off grows with the number of steps: 4.6e-11 here).
#[test]
fn reference_step_halved() {
    let p = Params::paper(12.0);
    let times: Vec<f64> = (1..=20).map(|k| k as f64 / 20.0).collect();
    let a = agreement(&reference(&p, 1.0, &times, STEP), &reference(&p, 1.0, &times, STEP / 2.0));
    eprintln!("the reference's step halved: {a:?}");
    assert!(a.samples < 0.1 * TOL && a.after_events < 0.1 * TOL && a.event_times < 1e-12, "{a:?}");
}

/// At 10 Hz the held body skids on its rear wheel (its clutch locked) after a lock at 0.05 s;
/// the front clutch releases at 0.0519397 s and the rear wheel grips 2.3e-6 s later, leaving
/// both wheels rolling with one clutch locked: the pair settles held on both clutches, the body
/// at rest (the library once kept the grip's `v1` = 9.9e-10 m/s off the held rows).
#[test]
fn grip_into_the_held_body_at_10_hz() {
    compare("10 Hz", &Params::paper(10.0), 0.5);
}

/// Just below lift-off a wheel's rim stops slipping while its clutch overruns (9.9 Hz), and
/// above 14 Hz wheels leave the floor soon after landing alone (15–18 Hz).
#[test]
fn slips_near_lift_off_and_hops_above_14_hz() {
    compare("9.9 Hz", &Params::paper(9.9), 1.0);
    for f in [15.0, 16.0, 18.0] {
        compare(&format!("{f} Hz"), &Params::paper(f), 0.5);
    }
}
