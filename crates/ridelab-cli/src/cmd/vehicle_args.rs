//! Choosing the vehicle: `--preset NAME` (default `jiao2020`) or `--vehicle FILE`.

use anyhow::Context;
use ridelab_model::presets;
use ridelab_model::VehicleFile;
use ridelab_study::scenario::VehicleSource;
use std::path::PathBuf;

/// Vehicle selection options shared by the run commands.
#[derive(clap::Args, Clone, Debug)]
pub struct VehicleArgs {
    /// Built-in vehicle (see `ridelab preset list`).
    #[arg(long, default_value = "jiao2020", conflicts_with = "vehicle")]
    pub preset: String,
    /// Vehicle description file (TOML; `ridelab preset export jiao2020` shows the format).
    #[arg(long, value_name = "FILE")]
    pub vehicle: Option<PathBuf>,
}

impl VehicleArgs {
    /// The vehicle as a scenario names it.
    pub fn source(&self) -> VehicleSource {
        match &self.vehicle {
            Some(p) => VehicleSource::File(p.clone()),
            None => VehicleSource::Preset(self.preset.clone()),
        }
    }

    /// Loads the vehicle and returns it with the label that names it in errors.
    pub fn load(&self) -> anyhow::Result<(VehicleFile, PathBuf)> {
        match &self.vehicle {
            Some(p) => Ok((VehicleFile::from_path(p)?, p.clone())),
            None => {
                let v =
                    presets::by_name(&self.preset).with_context(|| format!("--preset {}", self.preset))?;
                Ok((v, VehicleFile::preset_label(&self.preset)))
            }
        }
    }
}
