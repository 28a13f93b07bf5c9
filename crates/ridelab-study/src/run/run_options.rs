//! Run options by the command line's long names, for front ends other than
//! the command line (the Python package): `duration = 30` sets the
//! scenario's `duration_s`, `roughness_scale = 0.3` its `terrain.scale`.
//!
//! A name is `simulate`'s flag without the leading `--` and with `_` for
//! `-` ([`RUN_OPTIONS`]; `crates/ridelab-cli/tests` hold the command line
//! to the same table). [`apply`] sets them on a [`Scenario`] through its
//! `serde` form, so that a value is read as a file's value would be; an
//! error names the option, not the scenario's key ([`OptionError`]).

use crate::scenario::Scenario;
use serde_json::{Map, Value};

/// `(option, scenario field)`: each run option and the field it sets (a
/// key path of [`Scenario`]'s serde form).
pub const RUN_OPTIONS: &[(&str, &str)] = &[
    ("mount", "mount"),
    ("seat", "seat"),
    ("control", "control"),
    ("duration", "duration_s"),
    ("speed", "speed_m_per_s"),
    ("sample_rate", "sample_rate_hz"),
    ("settle", "settle_s"),
    ("drum_frequency", "excitation.frequency_hz"),
    ("eccentric_moment", "excitation.eccentric_moment_kg_m"),
    ("terrain", "terrain.roughness"),
    ("terrain_band", "terrain.band_cycles_per_m"),
    ("roughness_scale", "terrain.scale"),
    ("track_coherence", "terrain.coherence"),
    ("track_width", "terrain.track_width_m"),
    ("seed", "terrain.seed"),
    ("terrain_spacing", "terrain.spacing_m"),
    ("terrain_csv", "terrain.csv"),
    ("integrator", "solver.integrator"),
    ("step", "solver.max_step_s"),
    ("refine_levels", "solver.refine_levels"),
    ("error_levels", "solver.error_levels"),
    ("scheme", "solver.scheme"),
    ("rtol", "solver.rtol"),
    ("atol", "solver.atol"),
    ("fixed_step", "solver.fixed_step"),
    ("accuracy_check", "accuracy_check"),
    ("max_memory_mb", "max_terrain_memory_mb"),
    ("exposure_hours", "exposure_hours"),
    ("soil_contact", "soil_contact"),
    ("initial_velocity_perturbation", "initial_velocity_perturbation_m_per_s"),
];

/// The option that sets a scenario field, if one does.
pub fn option_of(field: &str) -> Option<&'static str> {
    RUN_OPTIONS.iter().find(|(_, f)| *f == field).map(|(o, _)| *o)
}

/// A run option that cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionError {
    /// No run option has this name.
    #[error("unknown run option `{name}`; nearest: {nearest}")]
    Unknown {
        /// The name given.
        name: String,
        /// The nearest known names, comma-separated.
        nearest: String,
    },
    /// The value is not of the option's type or not valid for it.
    #[error("{name}: {reason}")]
    Value {
        /// The option.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// `scenario` with `options` (name -> value) set; values as in a file
/// (numbers, strings, booleans, `[lo, hi]` for `terrain_band`; `null`
/// leaves the default). Checks types only: [`Scenario::prepare`] makes
/// the other checks.
pub fn apply(scenario: &Scenario, options: &Map<String, Value>) -> Result<Scenario, OptionError> {
    let mut doc = serde_json::to_value(scenario).expect("a scenario serialises");
    for (name, value) in options {
        let Some(field) = RUN_OPTIONS.iter().find(|(o, _)| o == name).map(|(_, f)| *f) else {
            return Err(OptionError::Unknown { name: name.clone(), nearest: nearest(name) });
        };
        if value.is_null() {
            continue;
        }
        set_field(&mut doc, field, value.clone());
        if let Err(e) = serde_path_to_error::deserialize::<_, Scenario>(&doc) {
            return Err(OptionError::Value { name: name.clone(), reason: e.into_inner().to_string() });
        }
    }
    Ok(serde_json::from_value(doc).expect("checked after each option"))
}

/// `reason` with every scenario field it quotes in backticks spelled by
/// `spell` (which returns `None` to keep the field's own name).
pub fn respell(reason: &str, spell: impl Fn(&str) -> Option<String>) -> String {
    let parts: Vec<&str> = reason.split('`').collect();
    let mut out = String::new();
    for (i, part) in parts.iter().enumerate() {
        let quoted = i % 2 == 1;
        let closed = i + 1 < parts.len();
        match (quoted, closed, spell(part)) {
            (true, true, Some(s)) => out.push_str(&s),
            (true, true, None) => {
                out.push('`');
                out.push_str(part);
                out.push('`');
            }
            (true, false, _) => {
                out.push('`');
                out.push_str(part);
            }
            (false, _, _) => out.push_str(part),
        }
    }
    out
}

fn set_field(doc: &mut Value, field: &str, value: Value) {
    let mut at = doc;
    let keys: Vec<&str> = field.split('.').collect();
    for k in &keys[..keys.len() - 1] {
        let map = at.as_object_mut().expect("a scenario's tables are objects");
        at = map.entry(k.to_string()).or_insert_with(|| Value::Object(Map::new()));
    }
    at.as_object_mut().expect("a scenario's tables are objects").insert(keys[keys.len() - 1].into(), value);
}

fn nearest(name: &str) -> String {
    let mut known: Vec<(usize, &str)> =
        RUN_OPTIONS.iter().map(|(o, _)| (strsim::levenshtein(name, o), *o)).collect();
    known.sort();
    known.iter().take(3).map(|(_, o)| *o).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn options_set_their_fields_and_errors_name_the_option() {
        let opts = json!({"duration": 12.5, "roughness_scale": 0.3, "terrain_band": [0.05, 5.0], "mount": "hpi",
                          "accuracy_check": "off", "fixed_step": true});
        let s = apply(&Scenario::default(), opts.as_object().unwrap()).unwrap();
        assert_eq!(s.duration_s, 12.5);
        assert_eq!(s.terrain.scale, Some(0.3));
        assert_eq!(s.terrain.band_cycles_per_m, Some([0.05, 5.0]));
        assert_eq!(s.mount.as_deref(), Some("hpi"));
        assert!(s.solver.fixed_step);
        let bad = json!({"duration": "long"});
        let e = apply(&Scenario::default(), bad.as_object().unwrap()).unwrap_err();
        assert!(matches!(&e, OptionError::Value { name, .. } if name == "duration"), "{e}");
        let unknown = json!({"duraton": 1.0});
        let e = apply(&Scenario::default(), unknown.as_object().unwrap()).unwrap_err().to_string();
        assert!(e.contains("`duraton`") && e.contains("nearest: duration"), "{e}");
    }

    #[test]
    fn every_option_names_a_field_the_scenario_has() {
        // Setting each option to a value of a wrong type must fail at that
        // option with a type error, which shows that the field exists.
        for (name, _) in RUN_OPTIONS {
            let opts = json!({ *name: {"not": "a value"} });
            let e = apply(&Scenario::default(), opts.as_object().unwrap()).unwrap_err();
            assert!(matches!(&e, OptionError::Value { name: n, .. } if n == name), "{name}: {e}");
            // A field the scenario lacks would fail too, as an unknown key.
            assert!(!e.to_string().contains("unknown field"), "{name}: {e}");
        }
    }

    #[test]
    fn respelling_keeps_other_quotes() {
        let spell = |f: &str| option_of(f).map(str::to_string);
        assert_eq!(respell("below `duration_s` (1 s)", spell), "below duration (1 s)");
        assert_eq!(respell("kind `xyz`; use `terrain.csv`", spell), "kind `xyz`; use terrain_csv");
        assert_eq!(respell("odd ` quote", spell), "odd ` quote");
    }
}
