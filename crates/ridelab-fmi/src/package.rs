//! The `.fmu` file: a zip archive of `modelDescription.xml`,
//! `binaries/x86_64-linux/ridelab_fmi.so` (the FMU's shared library, this
//! crate's cdylib) and `resources/` (the vehicle file and the choices,
//! [`crate::resources`]), written atomically.

use crate::description::{instantiation_token, model_description, Description, MODEL_IDENTIFIER};
use crate::resources::{FmuResources, FmuSetup, SETUP_FILE, VEHICLE_FILE};
use crate::variables::Variables;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors writing an FMU.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// The vehicle with the choices is invalid (a bad file, an unknown mount, seat or control).
    #[error("{0}")]
    Scenario(#[from] ridelab_study::scenario::ScenarioError),
    /// The shared library could not be read.
    #[error("cannot read the FMU's shared library `{path}`: {reason}")]
    Library {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Writing failed.
    #[error("cannot write `{path}`: {reason}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// What an FMU written holds.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuSummary {
    /// The variables.
    pub variables: Variables,
    /// The instantiation token.
    pub token: String,
    /// The `modelDescription.xml` text.
    pub model_description: String,
}

/// The variables and model description of the vehicle `vehicle_toml`
/// (a vehicle file's text) with the choices `setup`, made as an instance
/// makes them: from the two files in a temporary `resources/` folder.
pub fn describe(vehicle_toml: &str, setup: &FmuSetup) -> Result<FmuSummary, PackageError> {
    let tmp = tempfile::tempdir()
        .map_err(|e| PackageError::Write { path: "a temporary folder".into(), reason: e.to_string() })?;
    write_resources(tmp.path(), vehicle_toml, setup)?;
    let res = FmuResources::read(tmp.path())
        .map_err(|e| PackageError::Write { path: tmp.path().into(), reason: e.to_string() })?;
    let prepared = res.scenario().prepare()?;
    let variables = Variables::of(&prepared.vehicle, &prepared.assembly);
    let token = instantiation_token(&setup.model_name, &variables);
    let description = format!(
        "ridelab vehicle `{}` ({}): responses, seat floor, mount deflections and valve values as outputs, valve commands (and, with an eccentric, eccentric_on) as inputs; integrated by ridelab's own integrator",
        prepared.vehicle.vehicle.name, setup.model_name
    );
    let text = model_description(
        &Description {
            model_name: &setup.model_name,
            description: &description,
            token: &token,
            stop_time_s: 10.0,
            step_s: 1.0 / ridelab_study::scenario::Scenario::default().sample_rate_hz,
        },
        &variables,
    );
    Ok(FmuSummary { variables, token, model_description: text })
}

/// Writes the vehicle file and the choices into `dir`.
pub fn write_resources(dir: &Path, vehicle_toml: &str, setup: &FmuSetup) -> Result<(), PackageError> {
    let setup_text = toml::to_string(setup).expect("the choices serialise");
    for (name, text) in [(VEHICLE_FILE, vehicle_toml), (SETUP_FILE, setup_text.as_str())] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| PackageError::Write { path, reason: e.to_string() })?;
    }
    Ok(())
}

/// The binary's path inside the FMU.
pub fn binary_path() -> String {
    format!("binaries/x86_64-linux/{MODEL_IDENTIFIER}.so")
}

/// Writes the FMU `out` of the vehicle `vehicle_toml` with the choices
/// `setup` and the shared library at `library`.
pub fn write_fmu(
    vehicle_toml: &str,
    setup: &FmuSetup,
    library: &Path,
    out: &Path,
) -> Result<FmuSummary, PackageError> {
    let summary = describe(vehicle_toml, setup)?;
    let so = std::fs::read(library)
        .map_err(|e| PackageError::Library { path: library.into(), reason: e.to_string() })?;
    let setup_text = toml::to_string(setup).expect("the choices serialise");
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let files: [(String, &[u8]); 4] = [
        ("modelDescription.xml".into(), summary.model_description.as_bytes()),
        (binary_path(), &so),
        (format!("resources/{VEHICLE_FILE}"), vehicle_toml.as_bytes()),
        (format!("resources/{SETUP_FILE}"), setup_text.as_bytes()),
    ];
    let fail = |e: String| PackageError::Write { path: out.into(), reason: e };
    for (name, bytes) in files {
        zip.start_file(name, opts).map_err(|e| fail(e.to_string()))?;
        zip.write_all(bytes).map_err(|e| fail(e.to_string()))?;
    }
    let bytes = zip.finish().map_err(|e| fail(e.to_string()))?.into_inner();
    ridelab_io::write_atomic(out, |w| w.write_all(&bytes))
        .map_err(|e: std::io::Error| fail(e.to_string()))?;
    Ok(summary)
}
