//! The scenario parser on arbitrary input: it parses or returns an error, and never panics.

use proptest::prelude::*;
use vibrobot_scenario::keys;
use vibrobot_scenario::{Model, Scenario};

/// A TOML value of any type, including the awkward ones.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-1e6f64..1e6).prop_map(|v| format!("{v:?}")),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("true".to_string()),
        "[a-z_]{0,12}".prop_map(|s| format!("\"{s}\"")),
        Just("\"centrifugal\"".to_string()),
        Just("\"solenoid\"".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ a = 1 }".to_string()),
    ]
}

/// Scenario-shaped text: known and unknown keys in known and unknown sections.
fn scenario_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        (0..keys::all().len()).prop_map(|i| keys::all()[i].path.to_string()),
        "[a-z]{1,8}\\.[a-z_]{1,10}",
    ];
    prop::collection::vec((key, value()), 0..12).prop_map(|pairs| {
        let mut text = String::new();
        for (k, v) in pairs {
            let (section, name) = k.split_once('.').unwrap();
            text += &format!("[{section}]\n{name} = {v}\n");
        }
        text
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        if let Err(e) = Scenario::parse(&text, "fuzz", &[]) {
            prop_assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn scenario_shaped_input_parses_or_says_why(
        text in scenario_text(),
        sets in prop::collection::vec("[a-z.=0-9]{0,20}", 0..3),
    ) {
        match Scenario::parse(&text, "fuzz", &sets) {
            Ok(s) => {
                // A scenario that parses either builds a model or names the bad key.
                if let Err(e) = Model::from_scenario(&s) {
                    let msg = e.to_string();
                    prop_assert!(keys::all().iter().any(|k| msg.starts_with(k.path)), "{msg}");
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
