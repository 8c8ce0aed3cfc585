//! The exact solver on every shipped scenario: where it applies, the same event sequence and
//! final state as DOP853 at `rtol = 1e-12`; where it does not, a refusal that names the setting.

use vibrobot_core::SimError;
use vibrobot_scenario::{Model, Scenario};

use crate::common::shipped;

/// Largest relative difference in event times and the final state against DOP853 at
/// `rtol = 1e-12` (that run's own error is about 1e-12).
const AGREE: f64 = 1e-10;

#[test]
fn exact_agrees_with_dop853_or_refuses_by_name() {
    let mut compared = Vec::new();
    for path in shipped() {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let reference =
            Scenario::load(&path, &["simulation.rtol=1e-12".into(), "simulation.atol=1e-15".into()]).unwrap();
        if reference.is_multibody() {
            continue;
        }
        let exact = Scenario::load(&path, &["simulation.method=exact".into()]).unwrap();
        let (model, _) = Model::from_scenario(&exact).unwrap();
        let got = match model.run_scenario(&exact) {
            Ok(run) => run,
            Err(SimError::Unsupported { option, value, reason }) => {
                let message = SimError::Unsupported { option, value, reason: reason.clone() }.to_string();
                println!("{name}: {message}");
                assert!(message.starts_with("simulation.method = exact: not available with "), "{message}");
                assert!(reason.contains(" = "), "{name}: the refusal names no setting: {message}");
                continue;
            }
            Err(e) => panic!("{name}: {e}"),
        };
        let want = model.run_scenario(&reference).unwrap();
        // A touch of v1 = 0 that is tangent in exact arithmetic (the centrifugal robot's steady
        // motion touches zero once a period with N = 0 there) is a graze or nothing by
        // round-off, in either solver; grazes leave the state as it is up to that round-off.
        // They are left out of the comparison, and counted.
        let decided = |e: &[vibrobot_core::Event]| -> Vec<vibrobot_core::Event> {
            e.iter().filter(|e| !e.kind.name().starts_with("clutch_graze")).cloned().collect()
        };
        let (a, b) = (&decided(&got.events), &decided(&want.events));
        let grazes = (got.events.len() - a.len(), want.events.len() - b.len());
        let kinds = |e: &[vibrobot_core::Event]| e.iter().map(|e| e.kind.name()).collect::<Vec<_>>();
        if kinds(a) != kinds(b) {
            for e in a {
                println!("exact  {:.15} {} {:?}", e.t, e.kind.name(), e.y);
            }
            for e in b {
                println!("dop853 {:.15} {} {:?}", e.t, e.kind.name(), e.y);
            }
        }
        assert_eq!(kinds(a), kinds(b), "{name}: event sequences differ");
        let t_end = exact.t_end();
        for (x, y) in a.iter().zip(b) {
            assert!((x.t - y.t).abs() <= AGREE * t_end, "{name}: {} at {} vs {}", x.kind.name(), x.t, y.t);
        }
        let (ya, yb) = (&got.summary.final_state, &want.summary.final_state);
        let size = yb.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (p, q)) in ya.iter().zip(yb).enumerate() {
            assert!((p - q).abs() <= AGREE * size, "{name}: final state {i}: {p} vs {q}");
        }
        println!("{name}: {} events agree (grazes: exact {}, dop853 {})", a.len(), grazes.0, grazes.1);
        compared.push(name);
    }
    for must in ["fig7_solenoid_6hz_3s.toml", "solenoid_damped.toml", "fig6_centrifugal_6hz_1s.toml"] {
        assert!(compared.iter().any(|n| n == must), "{must} was not compared");
    }
}
