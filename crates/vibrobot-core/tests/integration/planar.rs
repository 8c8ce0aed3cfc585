//! The centrifugal robot's planar body (`robot.body = "planar"`): its limits (the point mass,
//! and on both wheels the closed form with the wheels' inertia), its energy balance, its keys
//! and what it refuses.

use std::ops::ControlFlow;

use vibrobot_core::chassis::{FRICTION, WHEEL_MASS, WHEEL_RADIUS};
use vibrobot_core::driver::{Event, Observer, Segment};
use vibrobot_core::energy::{EnergySummary, JumpLoss, Loss};
use vibrobot_core::excitation::SOURCE;
use vibrobot_core::ground::{self, INCLINE, LAW, LIFT_OFF};
use vibrobot_core::model::Model;
use vibrobot_core::model::Robot;
use vibrobot_core::models::centrifugal::motor::{NO_LOAD_SPEED, ROTOR_INERTIA, STALL_TORQUE};
use vibrobot_core::models::centrifugal::planar::{
    PlanarMode, PlanarRobot, PITCH_INERTIA, WHEEL_GRIP, WHEEL_SLIP,
};
use vibrobot_core::sensitivity::Parameter;
use vibrobot_core::spec::{Key, Value, Values, BODY, FREQUENCY, M1, M2, PHASE, R, ROLLING_RESISTANCE};
use vibrobot_core::{reference, registry, simulate, Method, Options, RecordOptions, Run};

/// The centrifugal robot of `body` with `reals` set (the rest at their defaults).
fn robot(body: &'static str, reals: &[(&'static Key, f64)]) -> Model {
    let mut v = Values::new();
    v.set(&BODY, Value::Word(body)).unwrap();
    for (key, x) in reals {
        v.set(key, Value::Real(*x)).unwrap();
    }
    (registry::model("centrifugal").unwrap().build)(&v).map_err(|e| e.to_string()).unwrap().model
}

fn run(model: &Model, t_end: f64, opts: &Options) -> Run {
    let rec = RecordOptions { sample_hz: 1000.0, keep_samples: true, keep_events: true };
    model.run(t_end, opts, &rec).unwrap()
}

fn tight() -> Options {
    Options { method: Method::Dop853, rtol: 1e-11, atol: 1e-14, ..Options::default() }
}

/// The largest difference of columns `name` of `a` and `b` over their common samples.
fn gap(a: &Run, b: &Run, name: &str) -> f64 {
    let (x, y) = (a.trajectory.column(name).unwrap(), b.trajectory.column(name).unwrap());
    assert_eq!(x.len(), y.len());
    x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
}

#[test]
fn massless_wheels_on_a_frame_that_cannot_pitch_are_the_point_mass() {
    // Wheels of 1e-12 kg, a pitch inertia of 1e9 kg m^2 and friction that never lets go: the
    // frame translates only, on the clutches alone, and is the point mass of m1 + m2. Below
    // lift-off (10.1 Hz), with the rotor's phase away from zero too.
    let limit = [(&WHEEL_MASS, 1e-12), (&PITCH_INERTIA, 1e9), (&FRICTION, 1e3)];
    for (f, phase) in [(6.0, 0.0), (9.0, 0.0), (9.0, 2.0), (10.0, 4.0)] {
        let mut reals = vec![(&FREQUENCY, f), (&PHASE, phase)];
        let point = run(&robot("point", &reals), 3.0, &tight());
        reals.extend(limit);
        let planar = run(&robot("planar", &reals), 3.0, &tight());
        let scale = point.summary.final_displacement_m;
        let (dx, dv) =
            (gap(&point, &planar, "x1") / scale, gap(&point, &planar, "v1") / point.summary.max_speed_m_s);
        println!("{f} Hz, phase {phase}: x1 within {dx:.1e}, v1 within {dv:.1e} (relative)");
        assert!(dx < 1e-9 && dv < 1e-9, "{f} Hz, phase {phase}: x1 {dx:e}, v1 {dv:e}");
        assert_eq!(planar.summary.stats.event_count(LIFT_OFF), 0, "below lift-off the body stays down");
    }
}

#[test]
fn on_both_wheels_it_rolls_as_the_point_mass_of_its_rolling_inertia() {
    // At 6 Hz the body stays level on both rolling wheels: a point mass of m1 + m2 + 4 m_w
    // (the wheels' masses) + 4 (2/5) m_w (their spin), whose closed form the run follows.
    let model = robot("planar", &[]);
    let r: &PlanarRobot = model.downcast().unwrap();
    let (cp, mw) = (&r.params.centrifugal, r.params.wheel_mass_kg);
    let out = run(&model, 2.0, &tight());
    let (x, v) = (out.trajectory.column("x1").unwrap(), out.trajectory.column("v1").unwrap());
    let m1 = cp.m1 + 5.6 * mw;
    let x_end = reference::centrifugal(m1, cp.m2, cp.r, cp.frequency_hz, 2.0).0;
    let mut worst = 0.0f64;
    for (k, &t) in out.trajectory.t.iter().enumerate() {
        let (xr, vr) = reference::centrifugal(m1, cp.m2, cp.r, cp.frequency_hz, t);
        worst = worst.max((x[k] - xr).abs() / x_end).max((v[k] - vr).abs() / out.summary.max_speed_m_s);
    }
    println!("closed form with the wheels' inertia: within {worst:.1e}");
    assert!(worst < 1e-8, "{worst:e}");
    let pitch = out.trajectory.column("pitch").unwrap();
    assert!(pitch.iter().all(|p| p.abs() < 1e-15), "level on both axles");
}

/// Checks the balance of a run: residual, no negative jump loss, and the friction booked.
fn balanced(e: &EnergySummary, what: &str) {
    let loss = |name: &str| e.losses.iter().find(|(n, _)| *n == name).unwrap().1;
    println!(
        "{what}: W_in {:.6} J, landings {:.6} J, other resets {:.2e} J, friction {:.6} J, residual {:.1e}",
        e.input_work_j,
        loss(JumpLoss::PlasticLanding.name()),
        loss(JumpLoss::OtherResets.name()),
        loss(Loss::Friction.name()),
        e.relative_residual.unwrap()
    );
    assert!(e.relative_residual.unwrap() < 1e-7, "{what}: {e:?}");
    assert!(loss(JumpLoss::PlasticLanding.name()) >= 0.0, "{what}: a plastic impact cannot gain energy");
    assert!(loss(JumpLoss::OtherResets.name()) > -1e-9 * e.gross_input_work_j, "{what}: {e:?}");
    assert!(loss(Loss::Friction.name()) >= 0.0);
}

#[test]
fn the_energy_balance_closes_through_hops_slips_and_landings() {
    for (f, incline) in [(6.0, 0.0), (11.0, 0.0), (12.0, 0.0), (14.0, 0.0), (12.0, 4.0)] {
        let model = robot("planar", &[(&FREQUENCY, f), (&INCLINE, incline)]);
        let out = run(&model, 3.0, &Options::default());
        let stats = &out.summary.stats;
        balanced(out.summary.energy.as_ref().unwrap(), &format!("{f} Hz, {incline} deg"));
        if f > 10.5 {
            assert!(stats.event_count(LIFT_OFF) > 20, "{f} Hz hops: {:?}", stats.events);
            assert!(stats.event_count(ground::LANDING) > 20);
            let landings = out.summary.energy.as_ref().unwrap().losses[7].1;
            assert!(landings > 0.0, "the landings lose energy");
        }
    }
    // The body skids with its clutches locked (the rotor's pull beyond mu W) at 12 Hz.
    let out = run(&robot("planar", &[(&FREQUENCY, 12.0)]), 3.0, &Options::default());
    assert!(out.summary.stats.event_count(WHEEL_SLIP) > 0);
    let friction = out.summary.energy.as_ref().unwrap().losses[Loss::Friction as usize].1;
    assert!(friction > 0.0, "slipping wheels lose energy to friction");
}

/// Just below lift-off a wheel slips while its load is small, and its rim comes to rest while
/// its clutch overruns (the wheel spinning forward relative to the decelerating frame): it grips
/// again, and neither that clutch's rate nor a lock of a spinning clutch may enter the choice of
/// the next mode. (Before, the overrunning clutch was taken for one about to turn backward, and
/// the body went on with a spinning clutch "locked": at 9.9 Hz it gained 2.2 J from nothing and
/// reached 1.8 m/s.)
#[test]
fn a_wheel_that_stops_slipping_while_its_clutch_overruns_grips() {
    let speed = |out: &Run| out.summary.mean_speed_m_s;
    let slow = run(&robot("planar", &[(&FREQUENCY, 9.8)]), 1.0, &Options::default());
    for f in [9.9, 9.94, 10.0] {
        let out = run(&robot("planar", &[(&FREQUENCY, f)]), 1.0, &Options::default());
        let e = out.summary.energy.as_ref().unwrap();
        // Absolute: the net input work over 1 s is only about 4e-4 J here.
        assert!(e.residual_j.abs() < 1e-9, "{f} Hz: {e:?}");
        // At 9.9 Hz each slip ends in a grip (20 in 1 s); from 9.94 Hz on some in a lift-off.
        let grips = out.summary.stats.event_count(WHEEL_GRIP);
        assert!(f > 9.9 || grips >= 10, "{f} Hz: {:?}", out.summary.stats.events);
        // Measured 0.1299 m/s at 9.8 Hz and 0.1302 … 0.1312 m/s at 9.9 … 10 Hz.
        assert!((speed(&out) / speed(&slow) - 1.0).abs() < 0.02, "{f} Hz: {} m/s", speed(&out));
    }
}

/// Sums, over the landings of a run, the frame's own energy lost: kinetic `1/2 u^T M u` and
/// gravitational `M g y cos(alpha)` just before the jump less just after (the rotor's terms
/// left out, which the drive's impulsive work keeps).
struct FrameLoss<'r> {
    robot: &'r PlanarRobot,
    before: Vec<f64>,
    lost: f64,
}

impl FrameLoss<'_> {
    fn energy(&self, y: &[f64]) -> f64 {
        let f = &self.robot.frame;
        let g = self.robot.params.centrifugal.ground.g;
        f.kinetic(&[y[1], y[3], y[5], y[6], y[7]]) + f.mass * g * y[2]
    }
}

impl Observer<PlanarRobot> for FrameLoss<'_> {
    fn on_step(&mut self, _: &PlanarRobot, _: &PlanarMode, segment: &impl Segment) -> ControlFlow<()> {
        segment.eval(segment.t1(), &mut self.before);
        ControlFlow::Continue(())
    }

    fn on_event(&mut self, event: &Event) {
        if [ground::LANDING, ground::WHEEL_LANDING, ground::WHEEL_TOUCH].contains(&event.kind) {
            self.lost += self.energy(&self.before) - self.energy(&event.y);
        }
        self.before.clone_from(&event.y);
    }
}

#[test]
fn a_landing_loses_the_frames_energy_and_the_drive_keeps_the_rotors() {
    // The energy account books a jump's loss as the stored energy lost plus the drive's
    // impulsive work; with the rotor's work right, that is the frame's own energy lost.
    // At 17 Hz wheels also touch the floor in flight and leave it at once (`wheel_touch`).
    for f in [11.0, 12.0, 14.0, 17.0] {
        let model = robot("planar", &[(&FREQUENCY, f)]);
        let r: &PlanarRobot = model.downcast().unwrap();
        let out = run(&model, 3.0, &Options::default());
        let touches = out.summary.stats.event_count(ground::WHEEL_TOUCH);
        assert!(f < 17.0 || touches > 0, "{f} Hz: {:?}", out.summary.stats.events);
        let booked = out.summary.energy.unwrap();
        let booked = booked.losses.iter().find(|(n, _)| *n == JumpLoss::PlasticLanding.name()).unwrap().1;
        let mut direct = FrameLoss { robot: r, before: r.rest_state(), lost: 0.0 };
        simulate(r, 0.0, &r.rest_state(), 3.0, &Options::default(), &mut direct).unwrap();
        println!("{f} Hz: landings lose {booked:.9} J booked, {:.9} J of the frame's energy", direct.lost);
        assert!((booked - direct.lost).abs() < 1e-9 * booked, "{f} Hz: {booked} vs {}", direct.lost);
    }
}

#[test]
fn parameter_sensitivities_through_slips_and_hops_match_differences() {
    // d y(1 s) / d m1 through every event (the saltation matrices of lift-offs, slips, locks and
    // landings), against Richardson-extrapolated central differences of whole runs.
    let p = 1.05;
    for f in [6.0, 11.0, 12.0, 13.0] {
        let at = |m1: f64| robot("planar", &[(&FREQUENCY, f), (&M1, m1)]);
        let h = 1e-6 * p;
        let (base, plus, minus) = (at(p), at(p + h), at(p - h));
        let sens = base.parameter_sensitivity(
            &[Parameter { plus: &plus, minus: &minus, h }],
            1.0,
            &Options::default(),
        );
        let dy_dp = sens.unwrap().dy_dp.remove(0);
        let end = |m1: f64| run(&at(m1), 1.0, &tight()).summary.final_state;
        let quotient = |step: f64| -> Vec<f64> {
            end(p + step).iter().zip(end(p - step)).map(|(a, b)| (a - b) / (2.0 * step)).collect()
        };
        let (coarse, fine) = (quotient(1e-4 * p), quotient(0.5e-4 * p));
        let fd: Vec<f64> = coarse.iter().zip(&fine).map(|(c, f)| (4.0 * f - c) / 3.0).collect();
        let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = dy_dp.iter().zip(&fd).map(|(a, b)| (a - b).abs() / scale).fold(0.0, f64::max);
        println!("{f} Hz: dx1/dm1 {:.9} (differences {:.9}), worst component {worst:.1e}", dy_dp[0], fd[0]);
        assert!(worst < 1e-6, "{f} Hz: {dy_dp:?} vs {fd:?}");
    }
}

#[test]
fn keys_are_checked_and_unsupported_combinations_refused() {
    let mut v = Values::new();
    let bad = |v: &mut Values, key: &'static Key, x: Value| v.set(key, x).unwrap_err().to_string();
    assert_eq!(
        bad(&mut v, &BODY, Value::Text("tank".into())),
        "robot.body = tank: must be one of point, planar"
    );
    assert_eq!(
        bad(&mut v, &PITCH_INERTIA, Value::Real(-1.0)),
        "robot.pitch_inertia_kg_m2 = -1: must be a finite number > 0"
    );
    assert_eq!(
        bad(&mut v, &WHEEL_RADIUS, Value::Real(0.0)),
        "multibody.wheel_radius_m = 0: must be a finite number > 0"
    );
    let spec = registry::model("centrifugal").unwrap();
    for key in ["robot.body", "robot.pitch_inertia_kg_m2", "multibody.wheelbase_m", "multibody.friction"] {
        assert!(spec.reads(key), "the centrifugal robot reads {key}");
    }
    let build = |kind: &str, body: &'static str, more: &[(&'static Key, Value)]| {
        let mut v = Values::new();
        v.set(&BODY, Value::Word(body)).unwrap();
        for (key, x) in more {
            v.set(key, x.clone()).unwrap();
        }
        (registry::model(kind).unwrap().build)(&v).map(|b| b.notes).map_err(|e| e.to_string())
    };
    let motor = [
        (&SOURCE, Value::Word("motor")),
        (&STALL_TORQUE, Value::Real(0.6)),
        (&NO_LOAD_SPEED, Value::Real(55.0)),
        (&ROTOR_INERTIA, Value::Real(5e-4)),
    ];
    let refusals = [
        ("centrifugal", &motor[..], "excitation.source = motor: must be force"),
        ("centrifugal", &[(&LAW, Value::Word("coulomb"))], "ground.law = coulomb: must be clutch"),
        (
            "centrifugal",
            &[(&ROLLING_RESISTANCE, Value::Real(0.1))],
            "robot.rolling_resistance_n = 0.1: must be 0",
        ),
        ("solenoid", &[], "robot.body = planar: must be point for the solenoid robot"),
    ];
    for (kind, more, message) in refusals {
        let err = build(kind, "planar", more).unwrap_err();
        assert!(err.starts_with(message), "{kind} {more:?}: {err}");
        assert!(err.contains("robot.body") || kind == "solenoid", "{err}");
    }
    // The point-mass body notes the planar body's keys; the planar body the point mass's.
    let notes = build("centrifugal", "point", &[(&PITCH_INERTIA, Value::Real(0.01))]).unwrap();
    assert_eq!(notes, ["robot.pitch_inertia_kg_m2 is ignored by the point-mass body: robot.body = point"]);
    let notes = build("centrifugal", "planar", &[(&ground::FLIGHT, Value::Flag(false))]).unwrap();
    assert!(notes[0].starts_with("ground.flight = false is ignored"), "{notes:?}");
    // The planar body's defaults: the multibody model's frame box, m1 (0.16^2 + 0.04^2) / 12.
    let model = robot("planar", &[(&M1, 1.2), (&M2, 0.1), (&R, 0.028)]);
    let r: &PlanarRobot = model.downcast().unwrap();
    assert!((r.params.pitch_inertia_kg_m2 - 1.2 * (0.0256 + 0.0016) / 12.0).abs() < 1e-15);
    assert!(model.title().contains("planar"));
}
