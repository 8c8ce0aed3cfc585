//! Ground laws (the user guide's ground chapter, `docs/src/models/ground.md`): the Coulomb law against the clutch in its limit,
//! the static band's threshold, the climbing limit on a slope, lift-off times, and randomised
//! stick-slip runs against a brute-force reference.

use std::f64::consts::TAU;
use vibrobot_core::ground::{self, clutch, coulomb, GroundParams, LawKind};

use proptest::prelude::*;
use vibrobot_core::events::EventKind;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
use vibrobot_core::{error::ModelFault, run, Event, Options, RecordOptions, Run, SimError};

fn record(sample_hz: f64) -> RecordOptions {
    RecordOptions { sample_hz, keep_samples: true, keep_events: true }
}

fn tight() -> Options {
    Options { rtol: 1e-11, atol: 1e-14, ..Options::default() }
}

fn coulomb(mu_s: f64, mu_k: f64, mu_s_back: f64, mu_k_back: f64) -> GroundParams {
    GroundParams { law: LawKind::Coulomb, mu_s, mu_k, mu_s_back, mu_k_back, ..GroundParams::default() }
}

const G: f64 = 9.81;

/// The block: the centrifugal robot with a harmonic internal force of amplitude `a`, N, at
/// 6 Hz (its eccentricity chosen to give it), on `ground`.
fn block(a: f64, ground: GroundParams) -> CentrifugalRobot {
    let p = CentrifugalParams::default();
    let w = TAU * p.frequency_hz;
    CentrifugalRobot::new(CentrifugalParams { r: a / (p.m2 * w * w), ground, ..p }).unwrap()
}

fn count(out: &Run, kind: EventKind) -> usize {
    out.events.iter().filter(|e| e.kind == kind).count()
}

#[test]
fn coulomb_in_the_clutch_limit_reproduces_the_clutch_with_rolling_resistance() {
    for (f_r, physical) in [(0.4, false), (1.2, true), (0.05, false)] {
        let inertia = if physical {
            vibrobot_core::models::solenoid::BodyInertia::Physical
        } else {
            vibrobot_core::models::solenoid::BodyInertia::Paper
        };
        let clutch = SolenoidParams { resistance_n: f_r, body_inertia: inertia, ..Default::default() };
        let w = (clutch.m1 + clutch.m2) * G;
        let mu = f_r / w;
        let dry = SolenoidParams { resistance_n: 0.0, ground: coulomb(mu, mu, 1e9, 1e9), ..clutch };
        let a = run(&SolenoidRobot::new(clutch).unwrap(), 3.0, &tight(), &record(500.0)).unwrap();
        let b = run(&SolenoidRobot::new(dry).unwrap(), 3.0, &tight(), &record(500.0)).unwrap();
        let mut worst: f64 = 0.0;
        for (ya, yb) in a.trajectory.y.iter().zip(&b.trajectory.y) {
            for (u, v) in ya.iter().zip(yb) {
                worst = worst.max((u - v).abs());
            }
        }
        assert!(worst < 1e-8, "F_r = {f_r}: largest difference {worst:e}");
        // The same sticks: clutch locks are Coulomb sticks (grazes aside).
        let locks = count(&a, clutch::LOCK);
        assert!(locks > 0, "F_r = {f_r}: the clutch never locks, the test shows nothing");
        assert_eq!(locks, count(&b, coulomb::STICK), "F_r = {f_r}");
        assert_eq!(count(&b, coulomb::SLIP_BACKWARD), 0);
    }
}

#[test]
fn harmonic_force_below_the_static_band_never_moves_and_just_above_it_does() {
    // P = A cos(wt), W = M g - A sin(wt): P leaves the band where A (cos + mu sin) > mu M g,
    // i.e. above A* = mu M g / sqrt(1 + mu^2), forward and (same coefficients) backward.
    let m = 1.15;
    for (mu_s, back) in [(0.3, false), (0.12, true)] {
        let ground = if back { coulomb(2.0, 1.5, mu_s, 0.8 * mu_s) } else { coulomb(mu_s, 0.2, 2.0, 1.5) };
        let a_star = mu_s * m * G / (1.0 + mu_s * mu_s).sqrt();
        let below = run(&block(0.999 * a_star, ground), 2.0, &tight(), &record(1000.0)).unwrap();
        assert!(below.events.is_empty(), "{:?}", below.events);
        assert_eq!(below.summary.final_state, vec![0.0, 0.0]);
        let above = run(&block(1.001 * a_star, ground), 2.0, &tight(), &record(1000.0)).unwrap();
        let (kind, sign) = if back { (coulomb::SLIP_BACKWARD, -1.0) } else { (coulomb::SLIP_FORWARD, 1.0) };
        assert!(count(&above, kind) >= 1, "{:?}", above.summary.stats.events);
        assert!(sign * above.summary.final_displacement_m > 0.0);
        // It leaves where the edge is crossed: at the maximum of A (cos + mu sin), to first order.
        let w = TAU * 6.0;
        let peak = if back { (std::f64::consts::PI - mu_s.atan()) / w } else { mu_s.atan() / w };
        let first = above.events.iter().find(|e| e.kind == kind).unwrap();
        assert!((first.t - peak).abs() < 0.05 / w, "slip at {} vs peak {peak}", first.t);
    }
}

#[test]
fn the_clutch_robot_climbs_only_above_its_closed_form_limit() {
    // No advance when m2 r w^2 <= (m1 + m2) g sin(alpha).
    let p = CentrifugalParams::default();
    let w = TAU * p.frequency_hz;
    let amplitude = p.m2 * p.r * w * w;
    let limit = (amplitude / ((p.m1 + p.m2) * G)).asin().to_degrees();
    let at = |deg: f64| {
        let ground = GroundParams { incline_deg: deg, ..GroundParams::default() };
        let robot = CentrifugalRobot::new(CentrifugalParams { ground, ..p }).unwrap();
        run(&robot, 3.0, &tight(), &record(500.0)).unwrap()
    };
    let steep = at(limit * 1.001);
    assert_eq!(steep.summary.final_displacement_m, 0.0);
    assert_eq!(steep.summary.stats.event_count(clutch::RELEASE), 0);
    let climbable = at(limit * 0.999);
    assert!(climbable.summary.final_displacement_m > 0.0);
    assert!(climbable.summary.stats.event_count(clutch::RELEASE) >= 3);
    // A gentler slope: slower than on the flat, still forward.
    let flat = at(0.0).summary.mean_speed_m_s;
    let five = at(5.0).summary.mean_speed_m_s;
    assert!(five > 0.0 && five < flat, "{five} vs {flat}");
}

/// First lift-off of the centrifugal robot: `sin(w t) = M g cos(alpha) / (m2 r w^2)`.
fn lift_off_time(f: f64, alpha_deg: f64) -> f64 {
    let p = CentrifugalParams::default();
    let w = TAU * f;
    ((p.m1 + p.m2) * G * alpha_deg.to_radians().cos() / (p.m2 * p.r * w * w)).asin() / w
}

fn lifting(f: f64, ground: GroundParams) -> CentrifugalRobot {
    CentrifugalRobot::new(CentrifugalParams { frequency_hz: f, ground, ..Default::default() }).unwrap()
}

/// A robot off the floor at t = 0 (W(0) < 0: the unbalance on top at 16 Hz) left it at 0, with
/// flight (its first event is a landing) as without.
#[test]
fn a_robot_airborne_from_the_start_lifted_off_at_zero() {
    let top = |flight| {
        let ground = GroundParams { flight, ..GroundParams::default() };
        let p = CentrifugalParams {
            frequency_hz: 16.0,
            phase_rad: std::f64::consts::FRAC_PI_2,
            ground,
            ..Default::default()
        };
        run(&CentrifugalRobot::new(p).unwrap(), 0.5, &tight(), &record(100.0)).unwrap()
    };
    let (flying, kept) = (top(true), top(false));
    assert_eq!(flying.events[0].kind, ground::LANDING, "the first event is a landing");
    for out in [&flying, &kept] {
        assert_eq!(out.summary.ground.as_ref().unwrap().first_lift_off_s, Some(0.0));
    }
}

#[test]
fn lift_off_times_are_the_closed_form_on_every_law() {
    for (f, alpha) in [(12.0, 0.0), (15.0, 10.0), (11.0, -4.0)] {
        let exact = lift_off_time(f, alpha);
        let flat = GroundParams { incline_deg: alpha, ..GroundParams::default() };
        // Clutch law kept on the floor: reported from the closed form of W.
        let kept = run(&lifting(f, flat), 0.5, &tight(), &record(100.0)).unwrap();
        let g = kept.summary.ground.as_ref().unwrap();
        assert!(
            (g.first_lift_off_s.unwrap() - exact).abs() < 1e-10,
            "{f} Hz: {:?} vs {exact}",
            g.first_lift_off_s
        );
        assert!(g.min_normal_load_n < 0.0 && g.airborne_fraction.is_none());
        // In flight: located as an event, on both laws.
        for law in [LawKind::Clutch, LawKind::Coulomb] {
            let ground = GroundParams { law, flight: true, ..flat };
            let out = run(&lifting(f, ground), 0.5, &tight(), &record(100.0)).unwrap();
            let first = out.events.iter().find(|e| e.kind == ground::LIFT_OFF).unwrap();
            assert!((first.t - exact).abs() < 1e-10, "{f} Hz, {law:?}: {} vs {exact}", first.t);
            let g = out.summary.ground.as_ref().unwrap();
            assert_eq!(g.first_lift_off_s, Some(first.t));
            let share = g.airborne_fraction.unwrap();
            assert!(share > 0.0 && share < 1.0, "airborne fraction {share}");
            // Every flight begins with a lift-off and ends with at most one landing.
            let (lifts, lands) = (count(&out, ground::LIFT_OFF), count(&out, ground::LANDING));
            assert!(lands == lifts || lands + 1 == lifts, "{lifts} lift-offs, {lands} landings");
        }
        // Dry friction kept on the floor: an error naming the time and the way out.
        let ground = GroundParams { law: LawKind::Coulomb, ..flat };
        match run(&lifting(f, ground), 0.5, &tight(), &record(100.0)) {
            Err(
                e @ SimError::Model {
                    t,
                    fault: ModelFault { name: "lift_off", value: Some(normal_load_n), .. },
                },
            ) => {
                assert!((t - exact).abs() < 1e-10 && normal_load_n <= 0.0 && normal_load_n > -1e-9);
                assert!(e.to_string().contains("ground.flight = true"), "{e}");
            }
            other => panic!("{f} Hz: expected a lift-off error, got {:?}", other.map(|r| r.summary)),
        }
    }
    // Below the threshold nobody leaves the floor.
    let calm = run(&lifting(6.0, GroundParams::default()), 1.0, &tight(), &record(100.0)).unwrap();
    let g = calm.summary.ground.unwrap();
    let p = CentrifugalParams::default();
    let expect = (p.m1 + p.m2) * G - p.m2 * p.r * (TAU * 6.0f64).powi(2);
    assert!((g.min_normal_load_n - expect).abs() < 1e-12 && g.first_lift_off_s.is_none());
}

/// Brute-force reference for the block on dry friction: classical RK4 at a fixed step, the
/// mode rules applied with exact projection (a stop sets `v := 0` where `v` changes sign and
/// decides stick or reversal by the band there; a stuck block slips where `P` passes an edge).
/// A step across which the mode changes is retaken as `REFINE` substeps, and in the substep of
/// the switch the instant is found by linear interpolation of `v` (or of the crossed edge),
/// the rest of the substep taken in the new mode. Returns `(x, v)` at the end and the sticks
/// that held longer than `hold`.
fn brute_force(
    robot: &CentrifugalRobot,
    g: &GroundParams,
    t_end: f64,
    h: f64,
    hold: f64,
) -> (f64, f64, usize) {
    const REFINE: usize = 256;
    #[derive(Clone, Copy, PartialEq)]
    enum M {
        Stick,
        Fwd,
        Back,
    }
    let m = robot.total_mass;
    let p = |t: f64| robot.active_force(t);
    let w = |t: f64| robot.ground.load.at(t);
    let accel = |mode: M, t: f64| match mode {
        M::Fwd => (p(t) - g.mu_k * w(t)) / m,
        M::Back => (p(t) + g.mu_k_back * w(t)) / m,
        M::Stick => 0.0,
    };
    let at_rest = |t: f64| {
        if p(t) > g.mu_s * w(t) {
            M::Fwd
        } else if p(t) < -g.mu_s_back * w(t) {
            M::Back
        } else {
            M::Stick
        }
    };
    // v' depends on t only in each mode: RK4 in v is Simpson's rule, x follows.
    let flow = |mode: M, t: f64, x: f64, v: f64, h: f64| {
        let (a0, a1, a2) = (accel(mode, t), accel(mode, t + 0.5 * h), accel(mode, t + h));
        (x + h * v + h * h / 6.0 * (a0 + 2.0 * a1), v + h / 6.0 * (a0 + 4.0 * a1 + a2))
    };
    // The rest of a step from the switch at fraction `theta`, at rest there.
    let finish = |t: f64, h: f64, theta: f64, x: f64| {
        let tc = t + theta * h;
        let next = at_rest(tc);
        let (x2, v2) = flow(next, tc, x, 0.0, (1.0 - theta) * h);
        (t + h, x2, v2, next, true)
    };
    let step = |(t, x, v, mode): (f64, f64, f64, M), h: f64| {
        let (x1, v1) = flow(mode, t, x, v, h);
        let t1 = t + h;
        match mode {
            M::Fwd | M::Back if (mode == M::Fwd && v1 <= 0.0) || (mode == M::Back && v1 >= 0.0) => {
                let theta = v / (v - v1);
                let (xc, _) = flow(mode, t, x, v, theta * h);
                finish(t, h, theta, xc)
            }
            M::Stick if at_rest(t1) != M::Stick => {
                let edge = |tt: f64| match at_rest(t1) {
                    M::Fwd => p(tt) - g.mu_s * w(tt),
                    _ => p(tt) + g.mu_s_back * w(tt),
                };
                let (e0, e1) = (edge(t), edge(t1));
                finish(t, h, e0 / (e0 - e1), x)
            }
            _ => (t1, x1, v1, mode, false),
        }
    };
    let mut s = (0.0, 0.0, 0.0, at_rest(0.0));
    let (mut sticks, mut stick_t) = (0usize, 0.0);
    for _ in 0..(t_end / h).round() as usize {
        let before = s;
        let (t, x, v, mode, switched) = step(s, h);
        s = (t, x, v, mode);
        if switched {
            s = before;
            for _ in 0..REFINE {
                let (t, x, v, mode, _) = step(s, h / REFINE as f64);
                if mode != s.3 && s.3 == M::Stick && t - stick_t > hold {
                    sticks += 1;
                }
                if mode == M::Stick && s.3 != M::Stick {
                    stick_t = t;
                }
                s = (t, x, v, mode);
            }
        }
    }
    if s.3 == M::Stick && s.0 - stick_t > hold {
        sticks += 1;
    }
    (s.1, s.2, sticks)
}

/// Sticks that held longer than `hold`, from the event log (a run that ends stuck counts too).
fn long_sticks(events: &[Event], t_end: f64, hold: f64, start_stuck: bool) -> usize {
    let mut since = start_stuck.then_some(0.0);
    let mut n = 0;
    for e in events {
        match e.kind {
            coulomb::STICK => since = Some(e.t),
            coulomb::SLIP_FORWARD | coulomb::SLIP_BACKWARD => {
                n += usize::from(since.take().is_some_and(|t0| e.t - t0 > hold));
            }
            _ => {}
        }
    }
    n + usize::from(since.is_some_and(|t0| t_end - t0 > hold))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Any block on dry friction, below lift-off: the same long sticks as the brute-force
    /// reference and the same final state; no event logged twice, `v1` of the sign of its mode,
    /// and the same output twice.
    ///
    /// Tolerance: the reference's Simpson steps are accurate to ~1e-13 between switches, and it
    /// places each switch by linear interpolation inside a substep of h / 256 (h = T / 2000),
    /// an error of order a' (h / 256)^2 in v. Measured on a case (only reversals, 3 Hz) where
    /// the reference without the interpolation was off by 3.2e-6 m and converged to the
    /// event-driven value as h fell (4.7e-6, 3.2e-6, 1.6e-6, 3.7e-7 m at T/1000 ... T/8000);
    /// with it the two agree to 2e-12 m there. The test allows 1e-8 m and 1e-7 m/s.
    #[test]
    fn stick_slip_matches_brute_force(
        mu_s in 0.05f64..0.8, kinetic in 0.3f64..1.0, mu_s_back in 0.05f64..0.8, kinetic_back in 0.3f64..1.0,
        load in 0.2f64..0.95, f in 3.0f64..12.0, incline in -10.0f64..10.0,
    ) {
        let ground = GroundParams {
            incline_deg: incline,
            ..coulomb(mu_s, kinetic * mu_s, mu_s_back, kinetic_back * mu_s_back)
        };
        // Amplitude below lift-off: a share `load` of M g cos(alpha).
        let p = CentrifugalParams { frequency_hz: f, ground, ..Default::default() };
        let m = p.m1 + p.m2;
        let w = TAU * f;
        let a = load * m * G * incline.to_radians().cos();
        let robot = CentrifugalRobot::new(CentrifugalParams { r: a / (p.m2 * w * w), ..p }).unwrap();
        let t_end = 6.0 / f;
        let out = run(&robot, t_end, &tight(), &record(200.0 * f)).unwrap();
        let again = run(&robot, t_end, &tight(), &record(200.0 * f)).unwrap();
        prop_assert_eq!(&out.trajectory, &again.trajectory, "deterministic");
        prop_assert_eq!(&out.events, &again.events, "deterministic events");
        for pair in out.events.windows(2) {
            prop_assert!(!(pair[0].kind == pair[1].kind && pair[0].t == pair[1].t), "fired twice: {:?}", pair);
        }
        // Sticks and slips alternate.
        let rest: Vec<&Event> = out.events.iter().filter(|e| e.kind != coulomb::SLIP_REVERSE).collect();
        for pair in rest.windows(2) {
            prop_assert!((pair[0].kind == coulomb::STICK) != (pair[1].kind == coulomb::STICK), "{:?}", pair);
        }
        let hold = 1e-4;
        let (x, v, sticks) = brute_force(&robot, &ground, t_end, 1.0 / (2000.0 * f), hold);
        let (p0, w0) = (robot.active_force(0.0), robot.ground.load.at(0.0));
        let start_stuck = -ground.mu_s_back * w0 <= p0 && p0 <= ground.mu_s * w0;
        prop_assert_eq!(long_sticks(&out.events, t_end, hold, start_stuck), sticks, "events {:?}", out.summary.stats.events);
        let s = &out.summary;
        prop_assert!((s.final_state[0] - x).abs() < 1e-8, "x1 {} vs {x}", s.final_state[0]);
        prop_assert!((s.final_state[1] - v).abs() < 1e-7, "v1 {} vs {v}", s.final_state[1]);
    }

    /// In flight, over any lift: the floor carries a load `W >= 0` whenever the body is on it.
    #[test]
    fn the_floor_never_pulls(f in 9.0f64..20.0, clutch in any::<bool>(), incline in -10.0f64..10.0) {
        let law = if clutch { LawKind::Clutch } else { LawKind::Coulomb };
        let ground = GroundParams { law, flight: true, incline_deg: incline, ..GroundParams::default() };
        let robot = lifting(f, ground);
        let out = run(&robot, 10.0 / f, &tight(), &record(500.0 * f)).unwrap();
        let (t, y) = (&out.trajectory.t, out.trajectory.column("y").unwrap());
        for (k, &tk) in t.iter().enumerate() {
            prop_assert!(y[k] >= 0.0, "y = {} at {tk}", y[k]);
            if y[k] == 0.0 {
                let w = robot.ground.load.at(tk);
                prop_assert!(w >= -1e-9 || out.events.iter().any(|e| (e.t - tk).abs() < 1e-9), "W = {w} on the floor at {tk}");
            }
        }
    }
}
