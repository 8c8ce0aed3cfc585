//! The centrifugal robot against its closed-form solution (spec, "Closed-form solution").

use vibrobot_core::analysis::{check_times, run_at, TimesFlaw};
use vibrobot_core::clutch::{GRAZE, GRAZE_END, LOCK, RELEASE};
use vibrobot_core::initial::Start;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::reference;
use vibrobot_core::{run, Method, Options, RecordOptions, SimError};

fn rec(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

fn tight(method: Method) -> Options {
    Options { method, rtol: 1e-10, atol: 1e-13, ..Options::default() }
}

/// Max relative error of x1 and v1 over all samples, relative to the scale of each.
fn check_closed_form(p: CentrifugalParams, t_end: f64, opts: &Options) -> (f64, f64) {
    let robot = CentrifugalRobot::new(p).unwrap();
    let out = run(&robot, t_end, opts, &rec(500.0)).unwrap();
    let tr = &out.trajectory;
    let (x, v) = (tr.column("x1").unwrap(), tr.column("v1").unwrap());
    let x_scale = reference::centrifugal(p.m1, p.m2, p.r, p.frequency_hz, t_end).0;
    let v_scale = 2.0 * reference::centrifugal_mean_speed(p.m1, p.m2, p.r, p.frequency_hz);
    let (mut ex, mut ev) = (0.0f64, 0.0f64);
    for k in 0..tr.len() {
        let (xr, vr) = reference::centrifugal(p.m1, p.m2, p.r, p.frequency_hz, tr.t[k]);
        ex = ex.max((x[k] - xr).abs() / x_scale);
        ev = ev.max((v[k] - vr).abs() / v_scale);
        assert!(v[k] >= -1e-15, "clutch invariant: v1 = {} at t = {}", v[k], tr.t[k]);
    }
    // Final displacement against the closed form, relative.
    let xf = reference::centrifugal(p.m1, p.m2, p.r, p.frequency_hz, t_end).0;
    let ef = (out.summary.final_displacement_m - xf).abs() / xf;
    assert!(ef < 1e-8, "final displacement rel. error {ef:e}");
    // Exactly one lock and one release; grazes afterwards, once per period.
    assert_eq!(out.summary.stats.event_count(LOCK), 1, "{:?}", out.summary.stats.events);
    assert_eq!(out.summary.stats.event_count(RELEASE), 1);
    let periods = (t_end * p.frequency_hz).floor() as u64;
    assert!(out.summary.stats.event_count(GRAZE) <= periods);
    assert!(out.summary.stats.event_count(GRAZE_END) <= out.summary.stats.event_count(GRAZE));
    // Steady mean speed: whole periods of the periodic regime give the closed form exactly.
    let vm = reference::centrifugal_mean_speed(p.m1, p.m2, p.r, p.frequency_hz);
    let es = (out.summary.steady_mean_speed_m_s - vm).abs() / vm;
    assert!(es < 1e-8, "steady mean speed {} vs {vm}: rel {es:e}", out.summary.steady_mean_speed_m_s);
    (ex, ev)
}

/// Samples at given times are those of the same run's uniform samples where the times are the
/// same, and the closed form between them; times out of order or span are refused.
#[test]
fn samples_at_given_times() {
    let p = CentrifugalParams::default();
    let robot = CentrifugalRobot::new(p).unwrap();
    let opts = tight(Method::Dop853);
    let uniform = run(&robot, 1.0, &opts, &rec(500.0)).unwrap().trajectory;
    let picked = [0, 7, 250, 499, 500];
    let times: Vec<f64> = picked.iter().map(|&k| uniform.t[k]).collect();
    let at = run_at(&robot, &Start::rest(&robot), 1.0, &opts, &times).unwrap();
    assert_eq!(at.trajectory.t, times);
    for (j, &k) in picked.iter().enumerate() {
        assert_eq!(at.trajectory.a1[j].to_bits(), uniform.a1[k].to_bits());
        for i in 0..uniform.y.len() {
            assert_eq!(at.trajectory.y[i][j].to_bits(), uniform.y[i][k].to_bits(), "component {i} at {k}");
        }
    }
    let between = [0.0123, 0.3141, 0.777];
    let tr = run_at(&robot, &Start::rest(&robot), 1.0, &opts, &between).unwrap().trajectory;
    let v_scale = 2.0 * reference::centrifugal_mean_speed(p.m1, p.m2, p.r, p.frequency_hz);
    for (k, &t) in between.iter().enumerate() {
        let (_, v) = reference::centrifugal(p.m1, p.m2, p.r, p.frequency_hz, t);
        assert!((tr.column("v1").unwrap()[k] - v).abs() < 1e-8 * v_scale, "v1 at {t}");
    }
    assert_eq!(check_times(&[0.1, 0.1], 0.0, 1.0), Err(TimesFlaw::NotIncreasing(1)));
    assert_eq!(check_times(&[f64::NAN], 0.0, 1.0), Err(TimesFlaw::NotFinite(0)));
    assert_eq!(check_times(&[0.5, 1.5], 0.0, 1.0), Err(TimesFlaw::OutsideSpan(1)));
    let refused = run_at(&robot, &Start::rest(&robot), 1.0, &opts, &[0.5, 0.2]).unwrap_err();
    assert!(matches!(refused, SimError::InvalidOption { option: "times", .. }), "{refused}");
    assert_eq!(
        refused.to_string(),
        "invalid option: times = 0.2 (times[1]): must be greater than the time before it"
    );
}

#[test]
fn paper_frequencies_match_closed_form() {
    for f in [3.0, 6.0, 9.0] {
        for m in [Method::Dop853, Method::Dopri5] {
            let p = CentrifugalParams { frequency_hz: f, ..Default::default() };
            let (ex, ev) = check_closed_form(p, 1.0, &tight(m));
            assert!(ex < 1e-8 && ev < 1e-8, "{f} Hz {m:?}: x {ex:e}, v {ev:e}");
        }
    }
}

#[test]
fn nine_hz_over_ten_seconds() {
    let p = CentrifugalParams { frequency_hz: 9.0, ..Default::default() };
    let (ex, ev) = check_closed_form(p, 10.0, &tight(Method::Dop853));
    assert!(ex < 1e-8 && ev < 1e-8, "x {ex:e}, v {ev:e}");
}

#[test]
fn non_paper_parameters() {
    let p = CentrifugalParams { m1: 3.7, m2: 0.42, r: 0.011, frequency_hz: 17.3, ..Default::default() };
    let (ex, ev) = check_closed_form(p, 4.0, &tight(Method::Dop853));
    assert!(ex < 1e-8 && ev < 1e-8, "x {ex:e}, v {ev:e}");
}

#[test]
fn first_lock_and_release_at_closed_form_times() {
    for f in [3.0, 6.0, 9.0, 13.7] {
        let robot =
            CentrifugalRobot::new(CentrifugalParams { frequency_hz: f, ..Default::default() }).unwrap();
        let out = run(&robot, 1.0, &Options::default(), &rec(100.0)).unwrap();
        let (lock, release) = reference::centrifugal_first_stick(f);
        let ev: Vec<_> = out.events.iter().filter(|e| e.kind != GRAZE && e.kind != GRAZE_END).collect();
        assert_eq!(ev.len(), 2, "{f} Hz: {ev:?}");
        assert_eq!(ev[0].kind, LOCK);
        assert_eq!(ev[1].kind, RELEASE);
        assert!((ev[0].t - lock).abs() < 1e-12, "{f} Hz lock at {} vs {lock}", ev[0].t);
        assert!((ev[1].t - release).abs() < 1e-12, "{f} Hz release at {} vs {release}", ev[1].t);
        assert_eq!(ev[0].y[1], 0.0, "lock resets v1");
    }
}

/// The release guard depends on time only; in `Stuck` the flow is trivial, so an integrator
/// that samples the release guard alone strides over releases (before the drive's maxima were
/// guards, a run with no step bound and no interior guard samples lost 3.4 % of the
/// displacement here). With the maxima located, even that run finds every release.
#[test]
fn time_dependent_release_is_never_stepped_over_at_9_hz() {
    let p = CentrifugalParams { frequency_hz: 9.0, ..Default::default() };
    let robot = CentrifugalRobot::new(p).unwrap();
    let exact = reference::centrifugal(p.m1, p.m2, p.r, 9.0, 10.0).0;
    let guarded = run(&robot, 10.0, &Options::default(), &rec(10.0)).unwrap();
    assert!((guarded.summary.final_displacement_m - exact).abs() / exact < 1e-8);
    let naive = Options { max_step: Some(f64::INFINITY), guard_samples: 0, ..Options::default() };
    let blind = run(&robot, 10.0, &naive, &rec(10.0)).unwrap();
    let err = (blind.summary.final_displacement_m - exact).abs() / exact;
    assert!(err < 1e-8, "unbounded steps with end-point guards only: relative error {err:e}");
    assert_eq!(blind.summary.stats.event_count(RELEASE), 1, "{:?}", blind.summary.stats.events);
}
