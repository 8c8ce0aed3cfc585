//! Regression guard for cost: the work the integrator does on the paper's 3-s cases
//! (Figs. 7 and 8, 6 Hz, default options), pinned exactly.
//!
//! A change to the driver, the stepper or a model that alters these counts changes the
//! work of every run. When that is intended (a better controller, a new guard), update the
//! pinned numbers deliberately and say why in the commit; when it is not, it is a
//! regression (more steps or evaluations) or a change of behaviour (other events).

use vibrobot_core::driver::NoObserver;
use vibrobot_core::model::Robot;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{SolenoidParams, SolenoidRobot};
use vibrobot_core::{simulate, Method, Options, Stats};

/// Work counters of one run: accepted and rejected steps, right-hand-side evaluations, and
/// the events by kind.
type Cost = (u64, u64, u64, Vec<(&'static str, u64)>);

fn cost<R: Robot>(robot: &R, method: Method) -> Cost {
    let opts = Options { method, ..Options::default() };
    let out = simulate(robot, 0.0, &robot.rest_state(), 3.0, &opts, &mut NoObserver).unwrap();
    let events = out.stats.events_by_name().into_iter().collect();
    let Stats { accepted_steps, rejected_steps, rhs_evals, .. } = out.stats;
    (accepted_steps, rejected_steps, rhs_evals, events)
}

fn check(case: &str, got: Cost, pinned: Cost) {
    assert_eq!(
        got, pinned,
        "{case}: (accepted steps, rejected steps, RHS evaluations, events) changed from the pinned \
         values. If the integrator's work changed on purpose, update the pinned numbers in \
         tests/cost.rs deliberately and give the reason in the commit message; otherwise this is a \
         cost regression or a change of behaviour."
    );
}

#[test]
fn centrifugal_6hz_3s() {
    let robot = CentrifugalRobot::new(CentrifugalParams::default()).unwrap();
    let events =
        vec![("clutch_graze", 17), ("clutch_graze_end", 17), ("clutch_lock", 1), ("clutch_release", 1)];
    check("centrifugal 6 Hz, 3 s, DOP853", cost(&robot, Method::Dop853), (256, 18, 4094, events));
    // DOPRI5 reports no graze of the clutch on this run.
    let events = vec![("clutch_lock", 1), ("clutch_release", 1)];
    check("centrifugal 6 Hz, 3 s, DOPRI5", cost(&robot, Method::Dopri5), (824, 6, 5001, events));
}

#[test]
fn solenoid_6hz_3s() {
    let robot = SolenoidRobot::new(SolenoidParams::default()).unwrap();
    // Both methods find the same impacts and clutch transitions.
    let events = vec![("clutch_lock", 4), ("clutch_release", 4), ("contact_close", 13), ("contact_open", 12)];
    check("solenoid 6 Hz, 3 s, DOP853", cost(&robot, Method::Dop853), (346, 30, 5601, events.clone()));
    check("solenoid 6 Hz, 3 s, DOPRI5", cost(&robot, Method::Dopri5), (1586, 66, 9963, events));
}
