//! The Python layer's requests (JSON built from keyword arguments) lowered
//! into the library's requests, and the library's errors as the messages
//! a Python user reads: fields spelled as the keyword arguments
//! (`duration`, not `duration_s`).

use ridelab_model::VehicleFile;
use ridelab_study::param_path::Edit;
use ridelab_study::run_options::{self, option_of, respell};
use ridelab_study::scenario::{Scenario, ScenarioError, VehicleSource};
use serde::Deserialize;
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// Why a call failed: bad input (`ValueError`) or the run itself (`ridelab.RunError`).
#[derive(Debug)]
pub enum Failure {
    /// The request is invalid; nothing ran.
    Input(String),
    /// A run failed (diverged, interrupted, ...).
    Run(String),
}

/// An error and its causes, `: `-separated (as the command line prints them).
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    ridelab_study::error_chain(e)
}

/// A request read from the Python layer's JSON.
pub fn parse<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, Failure> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        if path == "." {
            Failure::Input(format!("{what}: {inner}"))
        } else {
            Failure::Input(format!("{what}: {path}: {inner}"))
        }
    })
}

/// The vehicle and its edits, common to every call (flattened into each
/// call's request; unknown keys are refused by the call's own struct).
#[derive(Debug, Default, Deserialize)]
pub struct VehicleCall {
    /// A built-in vehicle's name.
    #[serde(default)]
    pub preset: Option<String>,
    /// A vehicle file's path, or a vehicle as a dict (the file's structure).
    #[serde(default)]
    pub vehicle: Option<Value>,
    /// Parameter paths and their values.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}

impl VehicleCall {
    /// The vehicle source (the preset `jiao2020` when neither is given).
    pub fn source(&self) -> Result<VehicleSource, Failure> {
        match (&self.preset, &self.vehicle) {
            (Some(_), Some(_)) => {
                Err(Failure::Input("preset and vehicle exclude each other; give one".into()))
            }
            (Some(p), None) => Ok(VehicleSource::Preset(p.clone())),
            (None, None) => Ok(VehicleSource::Preset("jiao2020".into())),
            (None, Some(Value::String(path))) => Ok(VehicleSource::File(path.into())),
            (None, Some(v @ Value::Object(_))) => {
                let v: VehicleFile = serde_path_to_error::deserialize(v.clone()).map_err(|e| {
                    let path = e.path().to_string();
                    Failure::Input(format!("vehicle (dict): {path}: {}", e.into_inner()))
                })?;
                Ok(VehicleSource::Inline(std::sync::Arc::new(v)))
            }
            (None, Some(other)) => Err(Failure::Input(format!(
                "vehicle: expected a file path (str) or a vehicle (dict), got {}",
                kind_of(other)
            ))),
        }
    }

    /// The `set` edits, parsed.
    pub fn edits(&self) -> Result<Vec<Edit>, Failure> {
        self.set
            .iter()
            .map(|(path, value)| {
                let path = path.parse().map_err(|e| Failure::Input(format!("set: {e}")))?;
                Ok(Edit { path, value: value.clone() })
            })
            .collect()
    }

    /// The vehicle with its edits, checked, with the label that names it
    /// (no run: `run.` paths are refused).
    pub fn load(&self) -> Result<(VehicleFile, std::path::PathBuf), Failure> {
        let edits = self.edits()?;
        if let Some(e) = edits.iter().find(|e| e.path.is_run()) {
            return Err(Failure::Input(format!(
                "set {}: `run.` paths apply to simulate and compare only",
                e.path
            )));
        }
        let s = Scenario { vehicle: self.source()?, ..Default::default() };
        let s = s.with_edits(&edits).map_err(scenario_failure)?;
        s.load_vehicle().map_err(scenario_failure)
    }
}

/// A run request: the vehicle, its edits and the run options by their
/// command-line long names.
#[derive(Debug, Default, Deserialize)]
pub struct RunCall {
    /// The vehicle.
    #[serde(flatten)]
    pub vehicle: VehicleCall,
    /// Run options (`duration`, `roughness_scale`, ...).
    #[serde(default)]
    pub options: Map<String, Value>,
}

impl RunCall {
    /// The scenario: the options applied, then the edits (so that `run.`
    /// paths see the options).
    pub fn scenario(&self) -> Result<Scenario, Failure> {
        let base = Scenario { vehicle: self.vehicle.source()?, ..Default::default() };
        let s = run_options::apply(&base, &self.options).map_err(|e| Failure::Input(e.to_string()))?;
        s.with_edits(&self.vehicle.edits()?).map_err(scenario_failure)
    }
}

/// A scenario error as the keyword arguments' user reads it.
pub fn scenario_failure(e: ScenarioError) -> Failure {
    Failure::Input(scenario_message(e))
}

/// The message of a scenario error, its fields spelled as keyword arguments.
pub fn scenario_message(e: ScenarioError) -> String {
    let spell = |f: &str| option_of(f).map(str::to_string);
    match e {
        ScenarioError::Field { field, reason } => {
            format!("{}: {}", option_of(field).unwrap_or(field), respell(&reason, spell))
        }
        e @ (ScenarioError::Path(_) | ScenarioError::Edited { .. }) => format!("set: {}", chain(&e)),
        other => respell(&chain(&other), spell),
    }
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "None",
        Value::Bool(_) => "bool",
        Value::Number(_) => "a number",
        Value::String(_) => "str",
        Value::Array(_) => "a list",
        Value::Object(_) => "dict",
    }
}
