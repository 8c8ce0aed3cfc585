//! The `initial.*` keys in scenario files and `--set`: parsed, refused for a model whose state
//! lacks the component and for bad values (naming the key), and the continuation of a shipped scenario from its `summary.json`'s `final_state_keys`.

use std::path::Path;

use serde_json::Value as Json;
use vibrobot_core::spec::Value;
use vibrobot_scenario::output::summary_json;
use vibrobot_scenario::{keys, Model, Scenario};

fn scenario(text: &str, sets: &[&str]) -> Result<Scenario, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::parse(text, "test", &sets).map_err(|e| e.to_string())
}

fn model(s: &Scenario) -> Result<Model, String> {
    Model::from_scenario(s).map(|(m, _)| m).map_err(|e| e.to_string())
}

const CENTRIFUGAL: &str = "[robot]\nkind = \"centrifugal\"\n";

#[test]
fn the_initial_section_and_overrides_set_the_start() {
    let s = scenario(&format!("{CENTRIFUGAL}[initial]\nt_s = 0.25\nx1_m = 0.5\n"), &["initial.v1_m_s=0.1"])
        .unwrap();
    assert_eq!(s.t_start(), 0.25);
    let start = model(&s).unwrap().start();
    assert_eq!((start.t, start.y), (0.25, vec![0.5, 0.1]));
    assert!(s.to_toml().contains("[initial]\nt_s = 0.25\nx1_m = 0.5\nv1_m_s = 0.1\n"), "{}", s.to_toml());
    // Every initial.* key is in the key table, in its own section.
    let names = keys::names_in("initial");
    assert!(
        names.contains(&"t_s") && names.contains(&"i_a") && names.contains(&"spin_rear_rad_s"),
        "{names:?}"
    );
    assert!(keys::table().contains("| `initial.v1_m_s` | m/s | rest: 0 | finite |"));
    let e = scenario(CENTRIFUGAL, &["initial.v_m_s=1"]).unwrap_err();
    assert!(
        e.starts_with("--set initial.v_m_s=1: no such key `initial.v_m_s` (keys of [initial]: t_s, x1_m"),
        "{e}"
    );
}

#[test]
fn a_key_the_model_lacks_or_a_bad_value_is_refused_naming_it() {
    let s = scenario(CENTRIFUGAL, &["initial.x2_m=0.01"]).unwrap();
    let e = model(&s).unwrap_err();
    assert!(
        e.starts_with("initial.x2_m = 0.01: must be a component of this model's state (centrifugal robot"),
        "{e}"
    );
    let e = scenario(CENTRIFUGAL, &["initial.v1_m_s=nan"]).unwrap_err();
    assert_eq!(e, "initial.v1_m_s = NaN: must be a finite number");
    let e = scenario(CENTRIFUGAL, &["initial.t_s=-1"]).unwrap_err();
    assert_eq!(e, "initial.t_s = -1: must be in [0, 1e6]");
    let e = scenario(&format!("{CENTRIFUGAL}[ground]\nflight = true\n[initial]\ny_m = -0.5\n"), &[])
        .and_then(|s| model(&s))
        .unwrap_err();
    assert!(e.starts_with("initial.y_m = -0.5: must be >= 0"), "{e}");
}

/// A shipped scenario run for `T`, then continued for `T` from its `summary.json`'s
/// `final_state_keys` as overrides, ends where the run of `2T` does: at rtol 1e-11 both are the
/// same solution to well within 1e-7 of the state's scale (the core's continuation test gives
/// the measured differences).
#[test]
fn a_shipped_scenario_continues_from_its_final_state_keys() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig7_solenoid_6hz_3s.toml");
    let tight = ["simulation.rtol=1e-11".to_string(), "simulation.atol=1e-13".to_string()];
    let load = |t_end: f64| {
        let sets = [tight.to_vec(), vec![format!("simulation.t_end_s={t_end}")]].concat();
        Scenario::load(&path, &sets).unwrap()
    };
    let run = |s: &Scenario| {
        let m = model(s).unwrap();
        let run = m.run_scenario(s).unwrap();
        (summary_json(&m, &s.options(), &run), run)
    };
    let (whole, long) = run(&load(1.4));
    let (first, _) = run(&load(0.7));
    let Json::Object(end) = &first["final_state_keys"] else { panic!("{first}") };
    assert_eq!(end["initial.t_s"], 0.7);
    let mut next = load(0.7);
    next.set_all(end.iter().map(|(k, v)| (k.as_str(), Value::Real(v.as_f64().unwrap())))).unwrap();
    let (continued, out) = run(&next);
    // The samples are the longer run's, from the first at or after 0.7 s.
    let later = long.trajectory.t.iter().position(|&t| t >= 0.7).unwrap();
    assert_eq!(out.trajectory.t, long.trajectory.t[later..]);
    assert_eq!(continued["final_state_keys"]["initial.t_s"], 1.4);
    let state = |j: &Json| -> Vec<(String, f64)> {
        j["final_state"].as_object().unwrap().iter().map(|(k, v)| (k.clone(), v.as_f64().unwrap())).collect()
    };
    let scale = state(&whole).iter().fold(1.0f64, |m, (_, y)| m.max(y.abs()));
    for ((name, a), (_, b)) in state(&continued).into_iter().zip(state(&whole)) {
        assert!((a - b).abs() <= 1e-7 * scale, "{name}: continued {a}, whole {b}");
    }
}
