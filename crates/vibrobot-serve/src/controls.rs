//! The page's controls, from the key registry: a label a person reads ("body mass m1 [kg]"),
//! the key's meaning, unit, default and valid values; and which keys a scenario's model reads
//! with its chosen source, ground law, contact law and waveform.

use serde_json::{json, Value as JsonValue};
use vibrobot_core::initial;
use vibrobot_core::spec::{DefaultValue, Domain, Key, Range, Value};
use vibrobot_scenario::registry::json_of;
use vibrobot_scenario::{keys, Model, Scenario};

use crate::Limits;

/// The label of `key` on the controls of the `kind` robot. The registry has no short label,
/// so it is derived from the meaning and the unit here, and only here.
pub fn label(key: &Key, kind: &str) -> String {
    let name = key.path.split_once('.').map_or(key.path, |(_, n)| n);
    let words = match key.domain {
        // A choice's meaning lists its choices; its name says what is chosen.
        Domain::Choice(_) | Domain::Flag | Domain::Text => name.replace('_', " "),
        _ => short_meaning(key.meaning, kind, name),
    };
    let words = powers(&words);
    match unit_text(key.unit) {
        Some(u) => format!("{words} [{u}]"),
        None => words,
    }
}

/// Squares and cubes as superscripts (`w^2` as `w²`).
fn powers(text: &str) -> String {
    text.replace("^2", "²").replace("^3", "³")
}

/// The unit as read (`m/s^2` as `m/s²`, `ohm` as `Ω`); `None` for a pure number.
pub fn unit_text(unit: &str) -> Option<String> {
    (unit != "-").then(|| powers(unit).replace("ohm", "Ω"))
}

/// The first clause of `meaning` that concerns the `kind` robot, without parentheses, and the
/// key's symbol when its name is one (`m1`, `k2`, `g`).
fn short_meaning(meaning: &str, kind: &str, name: &str) -> String {
    // "rotor unbalanced mass (centrifugal) or plunger mass (solenoid)": the clause of `kind`.
    let clauses: Vec<&str> = meaning.split("; ").flat_map(|c| c.split(") or ")).collect();
    let mine = clauses
        .iter()
        .find(|c| c.contains(&format!("({kind}")) || c.starts_with(&format!("{kind}:")))
        .unwrap_or(&clauses[0]);
    let mine = mine.strip_prefix(&format!("{kind}: ")).unwrap_or(mine);
    let mut text = String::new();
    let mut depth = 0;
    for ch in mine.chars() {
        match ch {
            '(' => depth += 1,
            ')' => depth = (depth - 1_i32).max(0),
            _ if depth == 0 => text.push(ch),
            _ => {}
        }
    }
    let mut text =
        text.split([',', ';', ':']).next().unwrap_or("").split_whitespace().collect::<Vec<_>>().join(" ");
    // "gap length scale a of L = L_inf + L0 a / ...": a formula ends the label.
    if let Some((head, tail)) = text.split_once(" = ") {
        if tail.split_whitespace().count() > 1 {
            text = head.to_string();
        }
    }
    // A clause that says what the key does ("sets the default amplitude"): the symbol first.
    if text.starts_with("sets ") {
        return format!("{name}: {text}");
    }
    let symbol = name.len() <= 3 && !name.contains('_');
    if symbol && !text.split_whitespace().any(|w| w == name) {
        text = format!("{text} {name}");
    }
    text
}

/// The JSON of a key's valid values, for a control.
fn domain_json(d: &Domain) -> JsonValue {
    match *d {
        Domain::Real(r) => {
            let (lo, lo_open, hi, hi_open) = match r {
                Range::Finite => (None, false, None, false),
                Range::Positive => (Some(0.0), true, None, false),
                Range::NonNegative => (Some(0.0), false, None, false),
                Range::Interval { lo, lo_open, hi, hi_open } => (Some(lo), lo_open, Some(hi), hi_open),
            };
            json!({ "type": "real", "lo": lo, "lo_open": lo_open, "hi": hi, "hi_open": hi_open })
        }
        Domain::Count { min, max } => json!({ "type": "count", "lo": min, "hi": max }),
        Domain::Flag => json!({ "type": "flag" }),
        Domain::Choice(words) => json!({ "type": "choice", "choices": words }),
        Domain::Text => json!({ "type": "text" }),
    }
}

/// A key as the page's control shows it; the run length carries the page's bound.
pub fn key_json(k: &Key, kind: &str, limits: &Limits) -> JsonValue {
    let default = match k.default {
        DefaultValue::Derived(_) | DefaultValue::Required => JsonValue::Null,
        _ => json_of(&k.default_value()),
    };
    let mut domain = domain_json(&k.domain);
    let mut range = k.domain.describe();
    if k.path == keys::T_END.path {
        domain["hi"] = json!(limits.max_t_end_s);
        range = format!("> 0, at most {} on the page", limits.max_t_end_s);
    }
    json!({
        "path": k.path,
        "label": label(k, kind),
        "unit": k.unit,
        "meaning": k.meaning,
        "default": default,
        "default_text": k.default_text(),
        "range": range,
        "domain": domain,
    })
}

/// Valid values of `key` standing in for one not given, to learn whether the model reads it:
/// several, since a cross-key rule (`mu_k_back <= mu_s_back`) may refuse one of them.
fn probes(key: &Key) -> Vec<Value> {
    match key.domain {
        Domain::Real(Range::Interval { lo, hi, .. }) => vec![Value::Real(0.5 * (lo + hi))],
        Domain::Real(_) => [1.0, 1e-3, 1e3].map(Value::Real).to_vec(),
        Domain::Count { min, .. } => vec![Value::Count(min.max(1))],
        Domain::Flag => vec![Value::Flag(false)],
        Domain::Choice(words) => vec![Value::Word(words[0])],
        Domain::Text => vec![Value::Text("probe".into())],
    }
}

/// The keys of `s`'s model that it does not read with `s`'s values (the coil's keys under
/// `excitation.source = force`, the friction coefficients under the clutch law...): the keys
/// the model's build notes as ignored once every key is given, and the `initial.*` keys of
/// components its state lacks. Empty when that build fails.
pub fn unread(s: &Scenario) -> Vec<&'static str> {
    let ignored =
        |p: &Scenario| -> Option<Vec<String>> { Model::from_scenario(p).ok().map(|(_, notes)| notes) };
    let noted =
        |notes: &[String], path: &str| notes.iter().any(|n| n.starts_with(&format!("{path} is ignored")));
    // Every key given: at its default where it has one (which changes nothing), else at a
    // probe value where it is required.
    let mut full = s.clone();
    let mut derived = Vec::new();
    for key in s.model.keys.iter().filter(|k| !s.values.has(k)) {
        let value = match key.default {
            DefaultValue::Derived(_) => {
                derived.push(*key);
                continue;
            }
            DefaultValue::Required => probes(key).into_iter().next(),
            _ => key.default_value(),
        };
        if let Some(v) = value {
            if full.set(key.path, v).is_err() {
                return Vec::new();
            }
        }
    }
    let Some(notes) = ignored(&full) else { return Vec::new() };
    let mut out: Vec<&'static str> =
        s.model.keys.iter().map(|k| k.path).filter(|p| noted(&notes, p)).collect();
    // A derived default would change the run if given, so each is probed on its own.
    for key in derived {
        let notes = probes(key).into_iter().find_map(|v| {
            let mut p = full.clone();
            p.set(key.path, v).ok()?;
            ignored(&p)
        });
        if notes.is_some_and(|n| noted(&n, key.path)) {
            out.push(key.path);
        }
    }
    if let Ok((model, _)) = Model::from_scenario(&full) {
        let own: Vec<&str> = model.state_names().iter().map(|n| initial::key_of(n).path).collect();
        out.extend(initial::STATE_KEYS.iter().map(|(_, k)| k.path).filter(|p| !own.contains(p)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use vibrobot_core::spec::{FREQUENCY, M1, M2, PHASE, R};

    #[test]
    fn labels_read_as_words_with_units() {
        assert_eq!(label(&M1, "solenoid"), "body mass m1 [kg]");
        assert_eq!(label(&M2, "solenoid"), "plunger mass m2 [kg]");
        assert_eq!(label(&M2, "centrifugal"), "rotor unbalanced mass m2 [kg]");
        assert_eq!(label(&FREQUENCY, "solenoid"), "excitation frequency f [Hz]");
        assert_eq!(label(&PHASE, "solenoid"), "phase phi0 of the force at t = 0 [rad]");
        assert_eq!(label(&keys::T_END, "solenoid"), "simulated time [s]");
        assert_eq!(label(&vibrobot_core::ground::G, "solenoid"), "gravity g [m/s²]");
        assert_eq!(label(&vibrobot_core::ground::LAW, "solenoid"), "law");
        assert_eq!(label(&R, "solenoid"), "r: sets the default amplitude m2 r w² [m]");
        assert_eq!(label(&R, "centrifugal"), "rotor eccentricity r [m]");
        let coil = |p| {
            *vibrobot_core::registry::model("solenoid").unwrap().keys.iter().find(|k| k.path == p).unwrap()
        };
        assert_eq!(label(coil("coil.a_m"), "solenoid"), "gap length scale a of L [m]");
        assert_eq!(label(coil("coil.resistance_ohm"), "solenoid"), "coil resistance R [Ω]");
    }

    #[test]
    fn initial_keys_of_components_the_state_lacks_are_unread() {
        let unread_of = |kind: &str| {
            unread(&Scenario::parse(&format!("[robot]\nkind = \"{kind}\"\n"), "test", &[]).unwrap())
        };
        let centrifugal = unread_of("centrifugal");
        for path in ["initial.x2_m", "initial.i_a", "initial.y_m", "initial.pitch_rad"] {
            assert!(centrifugal.contains(&path), "{path}: {centrifugal:?}");
        }
        for path in ["initial.t_s", "initial.x1_m", "initial.v1_m_s"] {
            assert!(!centrifugal.contains(&path), "{path}");
        }
        let solenoid = unread_of("solenoid");
        assert!(!solenoid.contains(&"initial.x2_m") && solenoid.contains(&"initial.i_a"), "{solenoid:?}");
    }
}
