//! Choosing the vehicle: `--preset NAME` (default `jiao2020`) or `--vehicle FILE`.

use ridelab_model::VehicleFile;
use ridelab_study::param_path::Edit;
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
    /// Set a value of the vehicle file, or of the run with `run.` (repeatable):
    /// PATH is its TOML keys, an element of a list by its name, keys with spaces
    /// quoted, `*` for every key at one level, e.g.
    /// `connection."seat suspension".element.stiffness_n_per_m=12000`,
    /// `mounts.variants.hpi.elements.*.orifice_damping_n_s2_per_m2=800`,
    /// `run.terrain.scale=0.5` (docs/library.md). The result is checked like a file.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = parse_edit)]
    pub set: Vec<Edit>,
}

fn parse_edit(s: &str) -> Result<Edit, String> {
    s.parse::<Edit>().map_err(|e| e.to_string())
}

impl VehicleArgs {
    /// The vehicle as a scenario names it.
    pub fn source(&self) -> VehicleSource {
        match &self.vehicle {
            Some(p) => VehicleSource::File(p.clone()),
            None => VehicleSource::Preset(self.preset.clone()),
        }
    }

    /// Loads the vehicle with the `--set` edits applied (`run.` paths are
    /// refused: no run is made) and returns it with the label that names it
    /// in errors.
    pub fn load(&self) -> anyhow::Result<(VehicleFile, PathBuf)> {
        if let Some(e) = self.set.iter().find(|e| e.path.is_run()) {
            crate::usage!("--set {}: `run.` paths apply to simulate and compare only", e.path);
        }
        let s = ridelab_study::scenario::Scenario { vehicle: self.source(), ..Default::default() };
        let s = s.with_edits(&self.set).map_err(super::scenario_flags::lift)?;
        s.load_vehicle().map_err(super::scenario_flags::lift)
    }
}
