//! The Hunt–Crossley buffer law (the user guide's buffer chapter, `docs/src/models/buffer.md`): the force law against hand
//! values, the undamped limit against the linear law, a single impact's restitution, and the
//! errors of its keys.

use std::ops::ControlFlow;

use vibrobot_core::events::EventKind;
use vibrobot_core::models::solenoid::{self, ContactLaw, SolenoidParams, SolenoidRobot};
use vibrobot_core::registry::model;
use vibrobot_core::spec::{Value, Values};
use vibrobot_core::{run, simulate, Event, Observer, Options, RecordOptions, Segment};

fn hunt_crossley(exponent: f64, damping_s_m: f64) -> ContactLaw {
    ContactLaw::HuntCrossley { exponent, damping_s_m }
}

#[test]
fn the_force_law_is_k2_delta_to_the_n_times_one_plus_lambda_rate() {
    let p =
        SolenoidParams { k2: 1e5, delta0: 0.009, contact_law: hunt_crossley(1.5, 0.5), ..Default::default() };
    let robot = SolenoidRobot::new(p).unwrap();
    // delta = 1 mm, delta' = 0.2 m/s: 1e5 * 1e-3^1.5 * (1 + 0.5 * 0.2) = 3.16227766 * 1.1 N.
    let y = [0.001, 0.1, 0.011, 0.3];
    assert!((robot.buffer_law(&y) - 3.478_505_426_185_217).abs() < 1e-12, "{}", robot.buffer_law(&y));
    // Leaving at 3 m/s: 1 + 0.5 * (-3) < 0, the law is negative (the clamp will hold it at 0).
    let leaving = [0.0, 3.0, 0.01, 0.0];
    assert!((robot.buffer_law(&leaving) - 1e5 * 1e-3f64.powf(1.5) * (1.0 - 1.5)).abs() < 1e-12);
    // Open gap: no force, whatever the rate.
    assert_eq!(robot.buffer_law(&[0.0, 0.0, 0.005, 1.0]), 0.0);
}

#[test]
fn undamped_hunt_crossley_with_n_1_is_the_papers_linear_buffer() {
    let opts = Options { rtol: 1e-11, atol: 1e-14, ..Options::default() };
    let rec = RecordOptions { sample_hz: 100.0, keep_samples: false, keep_events: false };
    let linear = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    let hc =
        SolenoidRobot::new(SolenoidParams { contact_law: hunt_crossley(1.0, 0.0), ..Default::default() })
            .unwrap();
    let a = run(&linear, 3.0, &opts, &rec).unwrap().summary;
    let b = run(&hc, 3.0, &opts, &rec).unwrap().summary;
    assert_eq!(a.stats.events, b.stats.events);
    for (u, v) in a.final_state.iter().zip(&b.final_state) {
        assert!(
            (u - v).abs() < 1e-8 * (1.0 + u.abs()),
            "final states {:?} vs {:?}",
            a.final_state,
            b.final_state
        );
    }
    // A 1.5 exponent is another law: the final states differ.
    let c = SolenoidRobot::new(SolenoidParams {
        contact_law: hunt_crossley(1.5, 0.0),
        k2: 1e4,
        ..Default::default()
    })
    .unwrap();
    let c = run(&c, 3.0, &opts, &rec).unwrap().summary;
    assert!((c.final_state[0] - a.final_state[0]).abs() > 1e-4);
}

/// Keeps the contact events of a run.
struct Contacts(Vec<Event>);

impl<S: vibrobot_core::hybrid::HybridSystem> Observer<S> for Contacts {
    fn on_step(&mut self, _: &S, _: &S::Mode, _: &impl Segment) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    fn on_event(&mut self, event: &Event) {
        if matches!(event.kind, solenoid::CONTACT_CLOSE | solenoid::CONTACT_OPEN | solenoid::CONTACT_CLAMP) {
            self.0.push(event.clone());
        }
    }
}

/// Restitution `e = -delta'_out / delta'_in` of one impact of the plunger, arriving at
/// `v_in`, on a Hunt–Crossley buffer (no spring `k1`, a negligible force, the body free to
/// roll: between the gap's closing and opening only the buffer acts on the relative motion).
fn restitution(lambda: f64, v_in: f64) -> (f64, Vec<EventKind>) {
    let p = SolenoidParams {
        k1: 0.0,
        k2: 1e5,
        amplitude_n: 1e-12,
        contact_law: hunt_crossley(1.5, lambda),
        ..Default::default()
    };
    let robot = SolenoidRobot::new(p).unwrap();
    let y0 = [0.0, 0.0, p.delta0 - 1e-4, v_in];
    let mut log = Contacts(Vec::new());
    simulate(&robot, 0.0, &y0, 0.02, &Options::default(), &mut log).unwrap();
    let rate = |e: &Event| e.y[3] - e.y[1];
    let close = log.0.iter().find(|e| e.kind == solenoid::CONTACT_CLOSE).expect("an impact");
    let open = log.0.iter().find(|e| e.kind == solenoid::CONTACT_OPEN).expect("a release");
    (-rate(open) / rate(close), log.0.iter().map(|e| e.kind).collect())
}

#[test]
fn one_impact_restitution_falls_from_one_as_the_damping_grows() {
    let v_in = 0.5;
    let (elastic, kinds) = restitution(0.0, v_in);
    assert_eq!(kinds, [solenoid::CONTACT_CLOSE, solenoid::CONTACT_OPEN]);
    assert!((elastic - 1.0).abs() < 1e-8, "undamped buffer: e = {elastic}");
    let mut last = elastic;
    for lambda in [0.02, 0.05, 0.1, 0.2, 0.4] {
        let (e, kinds) = restitution(lambda, v_in);
        assert_eq!(kinds, [solenoid::CONTACT_CLOSE, solenoid::CONTACT_OPEN], "lambda = {lambda}");
        // Hunt and Crossley's small-damping estimate, e = 1 - 2/3 lambda v_in, is first order
        // in lambda v_in: its error is of second order.
        let estimate = 1.0 - 2.0 / 3.0 * lambda * v_in;
        println!("lambda = {lambda} s/m: e = {e:.6}, 1 - 2/3 lambda v = {estimate:.6}");
        assert!(e < last, "lambda = {lambda}: e = {e} not below {last}");
        assert!(
            (e - estimate).abs() < lambda * v_in * (1.0 - estimate),
            "lambda = {lambda}: e = {e} vs {estimate}"
        );
        last = e;
    }
}

fn build(pairs: &[(&'static vibrobot_core::spec::Key, Value)]) -> Result<Vec<String>, String> {
    let mut v = Values::new();
    for (k, x) in pairs {
        v.set(k, x.clone()).map_err(|e| e.to_string())?;
    }
    (model("solenoid").unwrap().build)(&v).map(|b| b.notes).map_err(|e| e.to_string())
}

#[test]
fn bad_contact_values_name_key_and_value() {
    let hc = (&solenoid::CONTACT_LAW, Value::Word("hunt_crossley"));
    assert_eq!(
        build(&[hc.clone(), (&solenoid::CONTACT_EXPONENT, Value::Real(0.0))]).unwrap_err(),
        "robot.contact_exponent = 0: must be a finite number > 0"
    );
    assert_eq!(
        build(&[hc.clone(), (&solenoid::CONTACT_EXPONENT, Value::Real(f64::INFINITY))]).unwrap_err(),
        "robot.contact_exponent = inf: must be a finite number > 0"
    );
    assert_eq!(
        build(&[hc.clone(), (&solenoid::CONTACT_DAMPING, Value::Real(-0.1))]).unwrap_err(),
        "robot.contact_damping_s_m = -0.1: must be a finite number >= 0"
    );
    assert_eq!(
        build(&[hc.clone(), (&solenoid::C2, Value::Real(2.0))]).unwrap_err(),
        "robot.c2 = 2: must be 0 under robot.contact_law = hunt_crossley (its damping is robot.contact_damping_s_m)"
    );
    assert_eq!(
        build(&[(&solenoid::CONTACT_LAW, Value::Word("hertz"))]).unwrap_err(),
        "robot.contact_law = hertz: must be one of linear, hunt_crossley"
    );
    // Struct-built parameters are checked too.
    let p = SolenoidParams { contact_law: hunt_crossley(f64::NAN, 0.0), ..Default::default() };
    assert_eq!(SolenoidRobot::new(p).unwrap_err().key, "robot.contact_exponent");
    // The law's keys under the linear law are noted as ignored.
    assert_eq!(
        build(&[(&solenoid::CONTACT_DAMPING, Value::Real(0.1))]).unwrap(),
        ["robot.contact_damping_s_m is ignored: robot.contact_law is linear"]
    );
    assert!(build(&[hc, (&solenoid::CONTACT_DAMPING, Value::Real(0.1))]).unwrap().is_empty());
}

/// A restitution at an impact speed sets the damping exactly; it comes with its speed, not
/// beside a damping, and inside (0, 1].
#[test]
fn restitution_input_sets_the_damping_and_its_errors_name_the_keys() {
    let hc = (&solenoid::CONTACT_LAW, Value::Word("hunt_crossley"));
    let (e, v) = (
        (&solenoid::CONTACT_RESTITUTION, Value::Real(0.8)),
        (&solenoid::CONTACT_IMPACT_SPEED, Value::Real(3.2)),
    );
    let mut values = Values::new();
    for (k, x) in [hc.clone(), e.clone(), v.clone()] {
        values.set(k, x).unwrap();
    }
    let model = (model("solenoid").unwrap().build)(&values).unwrap().model;
    let p = model.downcast::<SolenoidRobot>().unwrap().params;
    let ContactLaw::HuntCrossley { damping_s_m, .. } = p.contact_law else { panic!("{p:?}") };
    assert_eq!(damping_s_m, solenoid::restitution::damping_for(0.8, 3.2));
    assert!((damping_s_m - 0.1166).abs() < 5e-5, "{damping_s_m}");
    assert_eq!(
        build(&[hc.clone(), e.clone()]).unwrap_err(),
        "robot.contact_restitution = 0.8: must be given with robot.contact_impact_speed_m_s (the impact speed it holds at)"
    );
    assert_eq!(
        build(&[hc.clone(), v.clone()]).unwrap_err(),
        "robot.contact_impact_speed_m_s = 3.2: must be given with robot.contact_restitution (the impact speed it holds at)"
    );
    assert_eq!(
        build(&[hc.clone(), e.clone(), v.clone(), (&solenoid::CONTACT_DAMPING, Value::Real(0.1))]).unwrap_err(),
        "robot.contact_damping_s_m = 0.1: must be absent when robot.contact_restitution is given (it sets the damping)"
    );
    assert_eq!(
        build(&[hc.clone(), (&solenoid::CONTACT_RESTITUTION, Value::Real(1.5)), v.clone()]).unwrap_err(),
        "robot.contact_restitution = 1.5: must be in (0, 1]"
    );
    let damping = (&solenoid::CONTACT_DAMPING, Value::Real(0.1));
    assert_eq!(build(&[e.clone(), v.clone(), damping]).unwrap().len(), 3, "all ignored under the linear law");
    assert_eq!(
        build(&[e, v]).unwrap(),
        [
            "robot.contact_restitution is ignored: robot.contact_law is linear",
            "robot.contact_impact_speed_m_s is ignored: robot.contact_law is linear"
        ]
    );
}
