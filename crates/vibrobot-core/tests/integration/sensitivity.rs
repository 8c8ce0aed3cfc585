//! The models' analytic state Jacobians against central differences of their right-hand sides.

use std::collections::BTreeSet;
use std::ops::ControlFlow;

use vibrobot_core::excitation::Waveform;
use vibrobot_core::ground::{GroundParams, LawKind};
use vibrobot_core::hybrid::{difference_jacobian, HybridSystem};
use vibrobot_core::model::Robot;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{BodyInertia, ContactLaw, SolenoidParams, SolenoidRobot};
use vibrobot_core::reference::damped_solenoid_scenario;
use vibrobot_core::{simulate, Observer, Options, Segment};

/// At the middle of every step of a run: `jacobian` against [`difference_jacobian`]; collects
/// the modes seen.
struct Check {
    modes: BTreeSet<String>,
    points: usize,
    /// Which states to check (all, unless the differences cannot be trusted near some).
    trusted: fn(&[f64]) -> bool,
}

impl<S: HybridSystem> Observer<S> for Check {
    fn on_step(&mut self, sys: &S, mode: &S::Mode, seg: &impl Segment) -> ControlFlow<()> {
        let n = sys.dim();
        let t = 0.5 * (seg.t0() + seg.t1());
        let mut y = vec![0.0; n];
        seg.eval(t, &mut y);
        if !(self.trusted)(&y) {
            return ControlFlow::Continue(());
        }
        let (mut analytic, mut fd) = (vec![f64::NAN; n * n], vec![0.0; n * n]);
        sys.jacobian(mode, t, &y, &mut analytic);
        difference_jacobian(sys, mode, t, &y, &mut fd);
        for (k, (a, b)) in analytic.iter().zip(&fd).enumerate() {
            assert!(
                (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                "J[{}][{}] = {a} vs {b} by differences in mode {mode:?} at t = {t}",
                k / n,
                k % n
            );
        }
        self.modes.insert(format!("{mode:?}"));
        self.points += 1;
        ControlFlow::Continue(())
    }
}

/// Runs `robot` from rest for `t_end` and checks its Jacobian at every step; returns the modes.
fn check<R: Robot>(robot: &R, t_end: f64) -> BTreeSet<String> {
    check_where(robot, t_end, |_| true)
}

/// [`check`] at the states where `trusted` holds.
fn check_where<R: Robot>(robot: &R, t_end: f64, trusted: fn(&[f64]) -> bool) -> BTreeSet<String> {
    let mut c = Check { modes: BTreeSet::new(), points: 0, trusted };
    simulate(robot, 0.0, &robot.rest_state(), t_end, &Options::default(), &mut c).unwrap();
    assert!(c.points > 10);
    c.modes
}

fn has(modes: &BTreeSet<String>, part: &str) -> bool {
    modes.iter().any(|m| m.contains(part))
}

#[test]
fn solenoid_jacobian_matches_differences_in_every_mode() {
    // The damped scenario: clutch roll and lock, buffer open and closed.
    let modes = check(&SolenoidRobot::new(damped_solenoid_scenario(6.0)).unwrap(), 2.0);
    assert!(has(&modes, "Roll") && has(&modes, "Stuck") && has(&modes, "Closed"), "{modes:?}");
    // A damped buffer (clamped contact) under a square wave.
    let clamped =
        SolenoidParams { c2: 5.0, waveform: Waveform::Square { duty: 0.5 }, ..damped_solenoid_scenario(6.0) };
    let modes = check(&SolenoidRobot::new(clamped).unwrap(), 2.0);
    assert!(has(&modes, "Clamped"), "{modes:?}");
    // A Hunt-Crossley buffer (closed: its slopes depend on the penetration).
    let hunt_crossley = SolenoidParams {
        k2: 5774.0,
        delta0: 0.009,
        contact_law: ContactLaw::HuntCrossley { exponent: 1.5, damping_s_m: 0.5 },
        ..damped_solenoid_scenario(6.0)
    };
    // Checked where the penetration exceeds 1e-4 m: the differences' step is 1e-7 m, and the
    // central difference of `delta^1.5` is off by about `(h / delta)^2` relative, more than the
    // check's 1e-6 just after the contact closes (the analytic slope is exact there too).
    let penetrating = |y: &[f64]| y[2] - y[0] - 0.009 > 1e-4;
    let modes = check_where(&SolenoidRobot::new(hunt_crossley).unwrap(), 2.0, penetrating);
    assert!(has(&modes, "Closed"), "{modes:?}");
    // The capsule on dry friction: stick and slip both ways.
    let capsule = SolenoidParams {
        m1: 0.1,
        m2: 0.2,
        k1: 40.0,
        c1: 0.2,
        k2: 4000.0,
        delta0: 0.002,
        body_inertia: BodyInertia::Physical,
        amplitude_n: 0.8,
        ground: GroundParams { law: LawKind::Coulomb, ..GroundParams::default() },
        ..SolenoidParams::default()
    };
    let modes = check(&SolenoidRobot::new(capsule).unwrap(), 2.0);
    assert!(has(&modes, "Forward") && has(&modes, "Backward") && has(&modes, "Stick"), "{modes:?}");
    // Flight without gravity: airborne from the start (the height's rows).
    let weightless = SolenoidParams {
        ground: GroundParams { flight: true, g: 0.0, ..GroundParams::default() },
        ..damped_solenoid_scenario(6.0)
    };
    let modes = check(&SolenoidRobot::new(weightless).unwrap(), 1.0);
    assert!(has(&modes, "Airborne"), "{modes:?}");
}

#[test]
fn centrifugal_jacobian_matches_differences_in_every_mode() {
    let damped = CentrifugalParams { damping_n_s_m: 1.0, ..CentrifugalParams::default() };
    let modes = check(&CentrifugalRobot::new(damped).unwrap(), 1.0);
    assert!(has(&modes, "Roll") && has(&modes, "Stuck"), "{modes:?}");
    let coulomb = CentrifugalParams {
        ground: GroundParams { law: LawKind::Coulomb, ..GroundParams::default() },
        ..CentrifugalParams::default()
    };
    let modes = check(&CentrifugalRobot::new(coulomb).unwrap(), 1.0);
    assert!(has(&modes, "Forward") && has(&modes, "Stick"), "{modes:?}");
    let flying = CentrifugalParams {
        frequency_hz: 12.0,
        ground: GroundParams { flight: true, ..GroundParams::default() },
        ..CentrifugalParams::default()
    };
    let modes = check(&CentrifugalRobot::new(flying).unwrap(), 1.0);
    assert!(has(&modes, "Airborne"), "{modes:?}");
}
