//! Parameter sensitivities of whole runs against central differences, on every shipped
//! scenario.

use std::path::Path;

use vibrobot_core::spec::Value;
use vibrobot_scenario::keys;
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::{Model, Scenario};

use crate::common::shipped;

/// The scenario cut to `t_end` seconds, at its own tolerances.
fn load(path: &Path, t_end: f64) -> Scenario {
    Scenario::load(path, &[format!("simulation.t_end_s={t_end}")]).unwrap()
}

fn value(s: &Scenario, key: &str) -> f64 {
    let k = keys::find(key).unwrap();
    match s.values.real_opt(k).map(Value::Real).or_else(|| k.default_value()) {
        Some(Value::Real(v)) => v,
        other => panic!("{key}: {other:?}"),
    }
}

/// The final state of the run at `key = v`, at tight tolerances (so that the difference
/// quotients of whole runs resolve 1e-6).
fn final_state(s: &Scenario, key: &str, v: f64) -> Vec<f64> {
    let mut t = s.clone();
    t.set(key, Value::Real(v)).unwrap();
    t.set("simulation.rtol", Value::Real(1e-12)).unwrap();
    t.set("simulation.atol", Value::Real(1e-15)).unwrap();
    let (model, _) = Model::from_scenario(&t).unwrap();
    model.run_scenario(&t).unwrap().summary.final_state
}

/// `dy(t_end)/dp` against central differences of whole runs (`H = 1e-4 |p|` and `H / 2`,
/// extrapolated), to `tol` relative to the largest component; returns the worst relative
/// difference.
fn check(s: &Scenario, key: &str, tol: f64) -> f64 {
    let p = value(s, key);
    let (model, _) = Model::from_scenario(s).unwrap();
    let sens = model
        .parameter_sensitivity(
            &Neighbours::parameters(&[Neighbours::of(s, key, p).unwrap()]),
            s.t_end(),
            &s.options(),
        )
        .unwrap();
    let dy_dp = &sens.dy_dp[0];
    let quotient = |step: f64| -> Vec<f64> {
        let (yp, ym) = (final_state(s, key, p + step), final_state(s, key, p - step));
        yp.iter().zip(&ym).map(|(a, b)| (a - b) / (2.0 * step)).collect()
    };
    // Richardson's extrapolation of two central differences (error of order H^4: over a run
    // of many periods the frequency's H^2 term alone is ~ (H w t)^2, 1e-5).
    let big = 1e-4 * p.abs();
    let (coarse, fine) = (quotient(big), quotient(0.5 * big));
    let fd: Vec<f64> = coarse.iter().zip(&fine).map(|(c, f)| (4.0 * f - c) / 3.0).collect();
    let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = dy_dp.iter().zip(&fd).map(|(a, b)| (a - b).abs() / scale).fold(0.0, f64::max);
    assert!(worst <= tol, "{key}: dy/dp {dy_dp:?} vs differences {fd:?} ({worst:e})");
    assert_eq!(sens.tangential_events, 0, "{key}");
    worst
}

#[test]
fn parameter_sensitivities_match_differences_on_every_shipped_scenario() {
    for path in &shipped() {
        let source = load(path, 1.0).values.word(keys::find("excitation.source").unwrap());
        let s = load(path, 1.0);
        let square = s.values.word(keys::find("excitation.waveform").unwrap()) != "harmonic";
        let params: &[&str] = match (s.kind(), source) {
            ("solenoid", "coil") => &["coil.voltage_v", "robot.k1"],
            // The square wave's edges move with the frequency: the jump of the forcing across
            // a moving breakpoint is not carried, and the result says so.
            ("solenoid", _) if square => {
                let (model, _) = Model::from_scenario(&s).unwrap();
                let f = value(&s, "excitation.frequency_hz");
                let near = Neighbours::of(&s, "excitation.frequency_hz", f).unwrap();
                assert!(
                    model
                        .parameter_sensitivity(&Neighbours::parameters(&[near]), s.t_end(), &s.options())
                        .unwrap()
                        .moved_breakpoints[0]
                        > 0
                );
                &["robot.k1", "robot.m2"]
            }
            ("solenoid", _) => &["robot.k1", "robot.m2", "excitation.frequency_hz"],
            ("centrifugal", "motor") => &["motor.stall_torque_nm", "robot.m1"],
            _ => &["robot.m1", "robot.r", "excitation.frequency_hz"],
        };
        for key in params {
            let started = std::time::Instant::now();
            let worst = check(&s, key, 1e-6);
            let name = path.file_name().unwrap().to_string_lossy();
            println!("{name}: {key}: {worst:e} ({:.2} s)", started.elapsed().as_secs_f64());
        }
    }
}
