//! Built-in vehicles.

pub mod jiao2020;

use crate::error::VehicleError;
use crate::vehicle::VehicleFile;

/// Names of the built-in presets.
pub const NAMES: &[&str] = &["jiao2020"];

/// A built-in vehicle by name.
pub fn by_name(name: &str) -> Result<VehicleFile, VehicleError> {
    match name {
        "jiao2020" => Ok(jiao2020::vehicle()),
        other => Err(VehicleError::Invalid {
            path: "<presets>".into(),
            field: "preset".into(),
            reason: format!("unknown preset `{other}`; built-in presets: {}", NAMES.join(", ")),
        }),
    }
}
