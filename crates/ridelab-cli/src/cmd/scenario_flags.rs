//! The scenario's fields spelled as this command line's flags: a
//! [`ScenarioError`] (which names a field by its key path, e.g.
//! `terrain.scale`) becomes the error a user of the flags reads
//! (`--roughness-scale: ...`), with the exit code of bad input. A reason
//! that names another field quotes its key in backticks; it is spelled as
//! the flag too ([`with_flags`]).

use super::UsageError;
use ridelab_study::scenario::ScenarioError;
use ridelab_study::simulate::SimulateError;

/// The flag that sets a scenario field (the field's own name where no flag does).
pub fn flag_of(field: &str) -> &str {
    match field {
        "mount" => "--mount",
        "mounts" => "--mounts",
        "seat" => "--seat",
        "control" => "--control",
        "controls" => "--controls",
        "baseline" => "--baseline",
        "seeds" => "--seeds",
        "duration_s" => "--duration",
        "speed_m_per_s" => "--speed",
        "sample_rate_hz" => "--sample-rate",
        "settle_s" => "--settle",
        "excitation" => "--drum-frequency/--eccentric-moment",
        "excitation.frequency_hz" => "--drum-frequency",
        "excitation.eccentric_moment_kg_m" => "--eccentric-moment",
        "soil_contact" => "--soil-contact",
        "terrain.roughness" => "--terrain",
        "terrain.band_cycles_per_m" => "--terrain-band",
        "terrain.scale" => "--roughness-scale",
        "terrain.coherence" => "--track-coherence",
        "terrain.track_width_m" => "--track-width",
        "terrain.seed" => "--seed",
        "terrain.spacing_m" => "--terrain-spacing",
        "terrain.csv" => "--terrain-csv",
        "solver.integrator" => "--integrator",
        "solver.max_step_s" => "--step",
        "solver.refine_levels" => "--refine-levels",
        "solver.error_levels" => "--error-levels",
        "solver.scheme" => "--scheme",
        "solver.rtol" => "--rtol",
        "solver.atol" => "--atol",
        "solver.fixed_step" => "--fixed-step",
        "max_terrain_memory_mb" => "--max-memory-mb",
        "accuracy_check" => "--accuracy-check",
        "exposure_hours" => "--exposure-hours",
        "initial_velocity_perturbation_m_per_s" => "--initial-velocity-perturbation",
        other => other,
    }
}

/// `reason` with every field it quotes in backticks (`` `duration_s` ``)
/// spelled as its flag (`--duration`); other quoted text is kept.
pub fn with_flags(reason: &str) -> String {
    ridelab_study::run_options::respell(reason, |field| {
        let flag = flag_of(field);
        (flag != field).then(|| flag.to_string())
    })
}

/// A scenario error as the flags' user reads it.
pub fn lift(e: ScenarioError) -> anyhow::Error {
    match e {
        ScenarioError::Field { field, reason } => {
            anyhow::Error::new(UsageError(format!("{}: {}", flag_of(field), with_flags(&reason))))
        }
        ScenarioError::Preset { name, source } => anyhow::Error::new(source).context(format!("--preset {name}")),
        ScenarioError::Vehicle(v) => v.into(),
        ScenarioError::Terrain(t) => t.into(),
        ScenarioError::TerrainCsv { path, source } => {
            anyhow::Error::new(source).context(format!("--terrain-csv {}", path.display()))
        }
        e @ (ScenarioError::Path(_) | ScenarioError::Edited { .. }) => {
            anyhow::Error::new(UsageError(format!("--set: {e}")))
        }
        ScenarioError::RunMemory { needed_mb, terrain_mb, compaction_mb, limit_mb } => {
            anyhow::Error::new(UsageError(format!(
                "the run needs about {needed_mb:.1} MB (terrain window {terrain_mb:.1} MB, the drum's compaction meter {compaction_mb:.1} MB); the limit is --max-memory-mb {limit_mb} MB. Raise --max-memory-mb"
            )))
        }
        ScenarioError::TerrainMemory { kernel_samples, spacing_m, needed_mb, limit_mb } => {
            anyhow::Error::new(UsageError(format!(
                "terrain: its shaping filter of {kernel_samples} samples (at {spacing_m} m spacing) is generated in blocks of as many samples and needs about {needed_mb:.0} MB, whatever the run's length; the limit is --max-memory-mb {limit_mb} MB. Raise N_MIN of --terrain-band, coarsen --terrain-spacing, or raise --max-memory-mb"
            )))
        }
    }
}

/// A run's error as the flags' user reads it (the cause itself in the
/// chain, so that the exit code sees it).
pub fn lift_run(e: SimulateError) -> anyhow::Error {
    match e {
        SimulateError::Scenario(s) => lift(s),
        SimulateError::Run(r) => r.into(),
        SimulateError::Evaluation(v) => v.into(),
        SimulateError::Levels(l) => l.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_become_flags_and_other_quotes_stay() {
        assert_eq!(with_flags("below `duration_s` (1 s)"), "below --duration (1 s)");
        assert_eq!(
            with_flags("unknown kind `xyz`; use `terrain.csv`"),
            "unknown kind `xyz`; use --terrain-csv"
        );
        assert_eq!(with_flags("no quotes"), "no quotes");
        // An unmatched backtick is kept.
        assert_eq!(with_flags("odd ` quote"), "odd ` quote");
    }

    #[test]
    fn the_library_run_options_are_these_flags() {
        // `ridelab_study::run_options` spells the flags for other front ends
        // (`duration` for `--duration`); it must name the same fields.
        for (option, field) in ridelab_study::run_options::RUN_OPTIONS {
            assert_eq!(flag_of(field), format!("--{}", option.replace('_', "-")), "{field}");
        }
    }
}
