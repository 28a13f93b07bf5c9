//! A run request as data: the vehicle, mount, terrain, excitation and
//! solver options of one simulation ([`Scenario`], `serde` both ways), and
//! its lowering to what the engine runs ([`Scenario::prepare`] ->
//! [`Prepared`]).
//!
//! Every command-line face of a run (`ridelab simulate`, `compare`, a study
//! runner, a Python binding) builds a [`Scenario`] and hands it here; the
//! checks of the options live in this module alone. Errors name the
//! scenario's field by its key path ([`ScenarioError::Field`]:
//! `settle_s`, `terrain.scale`, `solver.rtol`, ...), so a front end can map
//! them to its own spelling (the CLI maps them to its flags).
//!
//! Keys (units in the names; every key has a default, `Scenario::default()`):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `vehicle` | `{ preset = "NAME" }`, `{ file = "PATH" }` or `{ inline = { ...vehicle file... } }` | `{ preset = "jiao2020" }` |
//! | `mount` | mount variant (None: the vehicle's default) | None |
//! | `seat` | seat variant (`[seats]`, on top of the mount; None: the vehicle's default seat) | None |
//! | `control` | control variant (`[controls]`, on top of mount and seat; None: the vehicle's default, `passive`: no controller) | None |
//! | `duration_s` | simulated time, s | 60 |
//! | `speed_m_per_s` | travel speed, m/s | 0.83 |
//! | `sample_rate_hz` | output sample rate, Hz | 512 |
//! | `settle_s` | statistics start, s | 5 |
//! | `excitation.frequency_hz` | every rotating eccentric's frequency, Hz | the vehicle's |
//! | `excitation.eccentric_moment_kg_m` | every rotating eccentric's `m_e*e`, kg m | the vehicle's |
//! | `soil_contact` | `bilateral` or `unilateral` (drum lift-off) for every `elastoplastic_soil` element | the vehicle's (jiao2020: bilateral) |
//! | `terrain.*` | overrides of the vehicle's default terrain ([`TerrainRequest`]) | none |
//! | `solver.*` | integrator and tolerances ([`SolverRequest`]) | exponential, its defaults |
//! | `accuracy_check` | `auto`, `always` or `off` ([`crate::accuracy`]) | `auto` |
//! | `max_terrain_memory_mb` | largest memory a run may keep, MB (10^6 bytes): the generated terrain and the analyses' buffers that depend on the run ([`Prepared::memory_estimate`]) | 2000 |
//! | `exposure_hours` | the operator's daily exposure the judgements assume, h ([`crate::operator`]) | 8 |
//! | `initial_velocity_perturbation_m_per_s` | added to every DOF's velocity at the start, m/s or rad/s: the members of an ensemble of a chaotic regime ([`RunConfig::initial_velocity_perturbation`]); within +-1 | 0 |

use crate::accuracy::AccuracyCheck;
use ridelab_model::plausible::Plausible;
use ridelab_model::solver::exprk::{ExpRkOptions, Scheme};
use ridelab_model::solver::{
    Dopri5Options, Integrator, Stepping, Tolerance, DEFAULT_DOPRI5_TOLERANCE, DEFAULT_EXPONENTIAL_STEP_S,
    DEFAULT_TOLERANCE,
};
use ridelab_model::vehicle::LoadLaw;
use ridelab_model::{Assembly, RunConfig, VehicleError, VehicleFile};
use ridelab_terrain::spec::Roughness;
use ridelab_terrain::spec_parse::{parse_coherence, parse_roughness};
use ridelab_terrain::{Band, Coherence, Profile, Terrain, TerrainError, TerrainSpec};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

/// Most halvings of a step (`solver.refine_levels`, `solver.error_levels`):
/// 1/256 s halved 20 times is 3.7 ns.
pub const MAX_REFINE_LEVELS: u32 = 20;

/// One run request. See the [module](self) docs for the keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: VehicleSource,
    /// Mount variant (None: the vehicle's default variant or its own elements).
    pub mount: Option<String>,
    /// Seat variant (the vehicle's `[seats]`; None: its default seat).
    pub seat: Option<String>,
    /// Control variant (the vehicle's `[controls]`; None: its default,
    /// `passive`: no controller; docs/control.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<String>,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Travel speed, m/s.
    pub speed_m_per_s: f64,
    /// Output sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Statistics start at this time, s (the start-up transient before it is ignored).
    pub settle_s: f64,
    /// Overrides of the rotating eccentrics.
    pub excitation: Excitation,
    /// Overrides of the vehicle's default terrain, or a profile file.
    pub terrain: TerrainRequest,
    /// Integrator and tolerances.
    pub solver: SolverRequest,
    /// When a global error estimate of the statistics is made ([`crate::accuracy`]).
    pub accuracy_check: AccuracyCheck,
    /// Largest memory a run may keep, MB (10^6 bytes): the generated
    /// terrain and the analyses' buffers ([`Prepared::memory_estimate`]).
    pub max_terrain_memory_mb: f64,
    /// The operator's daily exposure the comfort, health and 2002/44/EC
    /// judgements of the run assume, h ([`crate::operator`]).
    pub exposure_hours: f64,
    /// Whether every elastoplastic soil element can pull the drum down
    /// (`bilateral`, the paper's) or lets it lift off (`unilateral`); None:
    /// each element's own `unilateral` key.
    pub soil_contact: Option<SoilContact>,
    /// Added to every DOF's velocity at the start, m/s or rad/s (default
    /// 0, at rest in the static equilibrium): an ensemble of a chaotic
    /// regime varies it by a tiny amount ([`crate::accuracy`]).
    pub initial_velocity_perturbation_m_per_s: f64,
}

/// The plausible range of each physical run option
/// ([`ridelab_model::plausible`]: outside it a run warns, naming the field,
/// its value, the range and why). The drum's frequency and eccentric moment
/// (`excitation`) are checked on the loads they set
/// ([`ridelab_model::loads::RotatingEccentric::PLAUSIBLE`]).
/// The fewest samples a run's statistics window may hold (its PSD needs a
/// segment of two or more).
pub const MIN_WINDOW_SAMPLES: usize = 4;

impl Scenario {
    /// The ranges, one per physical run option.
    pub const PLAUSIBLE: &'static [Plausible<Scenario>] = &[
        Plausible {
            field: "speed_m_per_s",
            unit: "m/s",
            min: 0.0,
            max: 70.0,
            why: "a roller works at 0.5 to 3 m/s, a road vehicle drives below 70 m/s or 250 km/h",
            value: |s| Some(s.speed_m_per_s),
        },
        Plausible {
            field: "sample_rate_hz",
            unit: "Hz",
            min: 160.0,
            max: 1e5,
            why: "at least twice the top of ISO 2631-1's band (80 Hz); above 1e5 Hz is a unit slip",
            value: |s| Some(s.sample_rate_hz),
        },
        Plausible {
            field: "duration_s",
            unit: "s",
            min: 0.0,
            max: 86400.0,
            why: "a working day or less",
            value: |s| Some(s.duration_s),
        },
        Plausible {
            field: "terrain.scale",
            unit: "",
            min: 0.0,
            max: 10.0,
            why: "a multiple of the vehicle's own roughness",
            value: |s| s.terrain.scale,
        },
        Plausible {
            field: "terrain.track_width_m",
            unit: "m",
            min: 0.3,
            max: 5.0,
            why: "a vehicle's track width",
            value: |s| s.terrain.track_width_m,
        },
        Plausible {
            field: "terrain.spacing_m",
            unit: "m",
            min: 1e-4,
            max: 1.0,
            why: "a terrain's sample spacing, finer than a tyre's contact patch",
            value: |s| s.terrain.spacing_m,
        },
    ];

    /// A warning for each run option outside its plausible range
    /// ([`Self::PLAUSIBLE`]).
    pub fn implausible(&self) -> Vec<String> {
        ridelab_model::plausible::outside(Self::PLAUSIBLE, self, "run")
    }
}

/// How a drum's soil carries load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SoilContact {
    /// The soil pulls as well as pushes (Jiao et al. 2020).
    Bilateral,
    /// The soil only pushes: the drum lifts off when the force would pull.
    Unilateral,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            vehicle: VehicleSource::default(),
            mount: None,
            seat: None,
            control: None,
            duration_s: 60.0,
            speed_m_per_s: 0.83,
            sample_rate_hz: 512.0,
            settle_s: 5.0,
            excitation: Excitation::default(),
            terrain: TerrainRequest::default(),
            solver: SolverRequest::default(),
            accuracy_check: AccuracyCheck::Auto,
            max_terrain_memory_mb: 2000.0,
            exposure_hours: 8.0,
            soil_contact: None,
            initial_velocity_perturbation_m_per_s: 0.0,
        }
    }
}

/// Where the vehicle comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleSource {
    /// A built-in vehicle by name (`ridelab preset list`).
    Preset(String),
    /// A vehicle file (TOML), by path.
    File(PathBuf),
    /// A vehicle given in full (the vehicle-file structure), shared: a copy
    /// of the request shares it.
    Inline(Arc<VehicleFile>),
}

impl Default for VehicleSource {
    fn default() -> Self {
        Self::Preset("jiao2020".into())
    }
}

/// Overrides of every rotating eccentric load of the vehicle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Excitation {
    /// Frequency, Hz (None: the vehicle's; jiao2020: 35).
    pub frequency_hz: Option<f64>,
    /// Eccentric moment `m_e*e`, kg m (None: the vehicle's; jiao2020: 3.93).
    pub eccentric_moment_kg_m: Option<f64>,
}

/// Overrides of the vehicle's default terrain (unset keys keep it), or a
/// profile file (`csv`) in place of generation. Keys as in a vehicle file's
/// `[terrain.default]` table (`ridelab_terrain::spec`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TerrainRequest {
    /// Roughness: `flat`, `iso8608:CLASS` (A..H, w = 2) or `psd:gd=G,w=W`
    /// (G = G_d(n0) in m^3 at n0 = 0.1 cycle/m, W = waviness).
    pub roughness: Option<String>,
    /// Spatial band of generated roughness, `[n_min, n_max]`, cycles/m.
    pub band_cycles_per_m: Option<[f64; 2]>,
    /// Roughness scale: multiplies every elevation (generated or read), dimensionless.
    pub scale: Option<f64>,
    /// Coherence of the two tracks: `independent`, `identical` or `isotropic`
    /// (needs `track_width_m`, or the vehicle's).
    pub coherence: Option<String>,
    /// Lateral distance between the tracks, m (isotropic coherence only).
    pub track_width_m: Option<f64>,
    /// Seed of the terrain's random stream.
    pub seed: Option<u64>,
    /// Sample spacing of generated terrain, m.
    pub spacing_m: Option<f64>,
    /// A profile file (`x_m,left_m,right_m`, metres) read instead of
    /// generating; only `scale` applies to it.
    pub csv: Option<PathBuf>,
}

impl TerrainRequest {
    /// True when nothing overrides the vehicle's default terrain's
    /// roughness, band, scale or coherence, and no file replaces it (the seed,
    /// spacing and track width may differ).
    pub fn is_default_roughness(&self) -> bool {
        self.roughness.is_none()
            && self.csv.is_none()
            && self.band_cycles_per_m.is_none()
            && self.scale.is_none()
            && self.coherence.is_none()
    }

    /// The terrain specification: `default` (the vehicle's default terrain)
    /// with these overrides applied. `Ok(None)` when a CSV file replaces it.
    pub fn spec(&self, default: &TerrainSpec) -> Result<Option<TerrainSpec>, ScenarioError> {
        if self.csv.is_some() {
            let generated_only = [
                ("terrain.roughness", self.roughness.is_some()),
                ("terrain.band_cycles_per_m", self.band_cycles_per_m.is_some()),
                ("terrain.coherence", self.coherence.is_some()),
                ("terrain.track_width_m", self.track_width_m.is_some()),
                ("terrain.seed", self.seed.is_some()),
                ("terrain.spacing_m", self.spacing_m.is_some()),
            ];
            if let Some((field, _)) = generated_only.iter().find(|(_, set)| *set) {
                return Err(ScenarioError::field(
                    field,
                    "applies to generated terrain only, not to a profile file (`terrain.csv`)",
                ));
            }
            check_scale(self.scale)?;
            return Ok(None);
        }
        let mut s = *default;
        if let Some(t) = &self.roughness {
            s.roughness = parse_roughness(t).map_err(|e| ScenarioError::from_spec("terrain.roughness", e))?;
        }
        if let Some([n_min, n_max]) = self.band_cycles_per_m {
            s.band = Band::new(n_min, n_max)
                .map_err(|e| ScenarioError::from_spec("terrain.band_cycles_per_m", e))?;
        }
        if let Some(k) = check_scale(self.scale)? {
            s.scale = k;
        }
        s.coherence = self.coherence(default)?;
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(dx) = self.spacing_m {
            s.spacing_m = dx;
        }
        s.validate()?;
        Ok(Some(s))
    }

    fn coherence(&self, default: &TerrainSpec) -> Result<Coherence, ScenarioError> {
        let inherited = match default.coherence {
            Coherence::Isotropic { track_width_m } => Some(track_width_m),
            _ => None,
        };
        let c = match &self.coherence {
            Some(c) => parse_coherence(c, self.track_width_m.or(inherited))
                .map_err(|e| ScenarioError::from_spec("terrain.coherence", e))?,
            None => match (default.coherence, self.track_width_m) {
                (Coherence::Isotropic { .. }, Some(w)) => Coherence::Isotropic { track_width_m: w },
                (c, _) => c,
            },
        };
        if self.track_width_m.is_some() && !matches!(c, Coherence::Isotropic { .. }) {
            return Err(ScenarioError::field(
                "terrain.track_width_m",
                "only used with `terrain.coherence` isotropic",
            ));
        }
        c.validate().map_err(|e| ScenarioError::from_spec("terrain.track_width_m", e))?;
        Ok(c)
    }
}

fn check_scale(scale: Option<f64>) -> Result<Option<f64>, ScenarioError> {
    match scale {
        Some(k) if !(k.is_finite() && k >= 0.0) => {
            Err(ScenarioError::field("terrain.scale", format!("must be a finite number >= 0, got {k}")))
        }
        other => Ok(other),
    }
}

/// The time integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// ETDRK4 on the linearisation at the static equilibrium, local error
    /// control, steps up to `max_step_s`.
    #[default]
    Exponential,
    /// Explicit Dormand-Prince 5(4), adaptive (stability-limited on stiff soil; for references).
    Dopri5,
}

/// The exponential integrator's scheme.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SchemeKind {
    /// Cox-Matthews ETDRK4, order 4.
    #[default]
    Etdrk4,
    /// Hochbruck-Ostermann, stiff order 4 (5 stages).
    HochbruckOstermann,
    /// Cox-Matthews ETD2RK, order 2.
    Etd2rk,
}

/// Integrator and tolerances. Unset values take the chosen integrator's defaults.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverRequest {
    /// The integrator.
    pub integrator: IntegratorKind,
    /// Largest step, s. Exponential: the sample interval times the largest
    /// power of two up to 8, or divided by the smallest integer, that brings
    /// the step to or below this (default 1/256 s); dopri5: a cap on its
    /// adaptive step (default none).
    pub max_step_s: Option<f64>,
    /// Exponential only: halvings of a step across which a unilateral contact
    /// is made or lost (default 2, at most 20).
    pub refine_levels: Option<u32>,
    /// Exponential only: most halvings by the local error control (default 12, at most 20).
    pub error_levels: Option<u32>,
    /// Exponential only: the scheme (default etdrk4).
    pub scheme: Option<SchemeKind>,
    /// Relative local tolerance (default 1e-2 exponential, 1e-6 dopri5).
    pub rtol: Option<f64>,
    /// Absolute local tolerance, in each state's unit (default 1e-5 exponential, 1e-9 dopri5).
    pub atol: Option<f64>,
    /// Exponential only: fixed steps (no local error control), for convergence studies.
    pub fixed_step: bool,
}

impl SolverRequest {
    /// Checks the values (errors name the field).
    pub fn check(&self) -> Result<(), ScenarioError> {
        if let Some(step) = self.max_step_s {
            if !(step.is_finite() && step > 0.0) {
                return Err(ScenarioError::field(
                    "solver.max_step_s",
                    format!("must be a finite number of seconds > 0, got {step}"),
                ));
            }
        }
        for (field, levels) in
            [("solver.refine_levels", self.refine_levels), ("solver.error_levels", self.error_levels)]
        {
            if let Some(l) = levels.filter(|&l| l > MAX_REFINE_LEVELS) {
                return Err(ScenarioError::field(
                    field,
                    format!("must be at most {MAX_REFINE_LEVELS} (a step halved {MAX_REFINE_LEVELS} times), got {l}"),
                ));
            }
        }
        if self.integrator == IntegratorKind::Dopri5 {
            let exponential_only = [
                ("solver.refine_levels", self.refine_levels.is_some()),
                ("solver.error_levels", self.error_levels.is_some()),
                ("solver.scheme", self.scheme.is_some()),
                ("solver.fixed_step", self.fixed_step),
            ];
            if let Some((field, _)) = exponential_only.iter().find(|(_, set)| *set) {
                return Err(ScenarioError::field(
                    field,
                    "applies to `solver.integrator` exponential only, not dopri5",
                ));
            }
        }
        let t = self.tolerance();
        for (field, tol) in [("solver.rtol", t.rtol), ("solver.atol", t.atol)] {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(ScenarioError::field(field, format!("must be a finite number > 0, got {tol}")));
            }
        }
        Ok(())
    }

    /// The tolerance, each part defaulting to the chosen integrator's default.
    pub fn tolerance(&self) -> Tolerance {
        let d = match self.integrator {
            IntegratorKind::Exponential => DEFAULT_TOLERANCE,
            IntegratorKind::Dopri5 => DEFAULT_DOPRI5_TOLERANCE,
        };
        Tolerance { rtol: self.rtol.unwrap_or(d.rtol), atol: self.atol.unwrap_or(d.atol) }
    }

    /// The engine's integrator with its options.
    pub fn integrator(&self) -> Integrator {
        let tolerance = self.tolerance();
        match self.integrator {
            IntegratorKind::Exponential => {
                let d = ExpRkOptions::default();
                Integrator::Exponential(ExpRkOptions {
                    scheme: match self.scheme.unwrap_or_default() {
                        SchemeKind::Etdrk4 => Scheme::Etdrk4,
                        SchemeKind::HochbruckOstermann => Scheme::HochbruckOstermann,
                        SchemeKind::Etd2rk => Scheme::Etd2rk,
                    },
                    max_step_s: self.max_step_s.unwrap_or(DEFAULT_EXPONENTIAL_STEP_S),
                    refine_levels: self.refine_levels.unwrap_or(d.refine_levels),
                    error_levels: self.error_levels.unwrap_or(d.error_levels),
                    tolerance: (!self.fixed_step).then_some(tolerance),
                    ..d
                })
            }
            IntegratorKind::Dopri5 => Integrator::Dopri5(Dopri5Options {
                stepping: Stepping::Adaptive { rtol: tolerance.rtol, atol: tolerance.atol },
                max_step_s: self.max_step_s.unwrap_or(f64::INFINITY),
                ..Default::default()
            }),
        }
    }

    /// The integrator's name as reported (`exponential`, `dopri5`).
    pub fn name(&self) -> &'static str {
        match self.integrator {
            IntegratorKind::Exponential => "exponential",
            IntegratorKind::Dopri5 => "dopri5",
        }
    }
}

/// Errors of a scenario: every one is bad input.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A field's value is invalid or does not fit the others.
    #[error("{field}: {reason}")]
    Field {
        /// The field's key path (`settle_s`, `terrain.scale`, ...).
        field: &'static str,
        /// What is wrong and what is expected.
        reason: String,
    },
    /// The preset name is unknown.
    #[error("vehicle.preset {name}: {source}")]
    Preset {
        /// The name given.
        name: String,
        /// Cause.
        source: VehicleError,
    },
    /// The vehicle or the mount is invalid.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// The terrain specification is invalid.
    #[error(transparent)]
    Terrain(#[from] TerrainError),
    /// The terrain profile file cannot be read or does not cover the run.
    #[error("terrain.csv {path}: {source}")]
    TerrainCsv {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: TerrainError,
    },
    /// A parameter path does not apply ([`crate::param_path`]).
    #[error("{0}")]
    Path(#[from] crate::param_path::PathError),
    /// An edited request or vehicle does not read back (a value of the wrong
    /// kind for its field).
    #[error("{what} after {edits}: {reason}")]
    Edited {
        /// `the run request` or the vehicle's label.
        what: String,
        /// The edits, `PATH=VALUE, ...`.
        edits: String,
        /// The field and the reason.
        reason: String,
    },
    /// The run's terrain and analysis buffers together would need more
    /// memory than allowed ([`Prepared::memory_estimate`]).
    #[error("the run needs about {needed_mb:.1} MB (terrain window {terrain_mb:.1} MB, the drum's compaction meter {compaction_mb:.1} MB); the limit is max_terrain_memory_mb = {limit_mb} MB. Raise the limit")]
    RunMemory {
        /// Everything counted, MB.
        needed_mb: f64,
        /// The terrain window's part, MB.
        terrain_mb: f64,
        /// The compaction meter's part, MB.
        compaction_mb: f64,
        /// The limit, MB.
        limit_mb: f64,
    },
    /// The generated terrain's window would need more memory than allowed.
    #[error("terrain: its shaping filter of {kernel_samples} samples (at {spacing_m} m spacing) is generated in blocks of as many samples and needs about {needed_mb:.0} MB, whatever the run's length; the limit is max_terrain_memory_mb = {limit_mb} MB. Raise n_min of terrain.band_cycles_per_m, coarsen the terrain spacing, or raise the limit")]
    TerrainMemory {
        /// Kernel length `M`, samples (the block length).
        kernel_samples: usize,
        /// Sample spacing, m.
        spacing_m: f64,
        /// Memory it would need, MB.
        needed_mb: f64,
        /// The limit, MB.
        limit_mb: f64,
    },
}

impl ScenarioError {
    /// A [`ScenarioError::Field`].
    pub fn field(field: &'static str, reason: impl Into<String>) -> Self {
        Self::Field { field, reason: reason.into() }
    }

    /// A terrain specification error renamed to `field` (its reason kept).
    fn from_spec(field: &'static str, e: TerrainError) -> Self {
        match e {
            TerrainError::Spec { reason, .. } => Self::Field { field, reason },
            other => Self::Terrain(other),
        }
    }
}

impl Scenario {
    /// Checks the run options that need no vehicle (errors name the field).
    pub fn check_run(&self) -> Result<(), ScenarioError> {
        let f = ScenarioError::field;
        let (duration, speed, rate, settle) =
            (self.duration_s, self.speed_m_per_s, self.sample_rate_hz, self.settle_s);
        if !(duration.is_finite() && duration > 0.0) {
            return Err(f("duration_s", format!("must be a finite number of seconds > 0, got {duration}")));
        }
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(f("speed_m_per_s", format!("must be a finite number of m/s >= 0, got {speed}")));
        }
        if !(rate.is_finite() && rate > 0.0) {
            return Err(f("sample_rate_hz", format!("must be a finite number of Hz > 0, got {rate}")));
        }
        self.solver.check()?;
        if !(settle >= 0.0 && settle < duration) {
            return Err(f(
                "settle_s",
                format!("must be >= 0 and below `duration_s` ({duration} s), got {settle} s"),
            ));
        }
        // The samples at k / rate within [settle, duration] (a nanosecond's
        // grace for times written in decimal).
        let window_samples =
            ((duration * rate + 1e-9).floor() - (settle * rate - 1e-9).ceil() + 1.0).max(0.0);
        if window_samples < MIN_WINDOW_SAMPLES as f64 {
            return Err(f(
                "settle_s",
                format!(
                    "the statistics window from {settle} s to `duration_s` ({duration} s) holds {window_samples} samples at {rate} Hz; the statistics need at least {MIN_WINDOW_SAMPLES}: start them earlier or run longer"
                ),
            ));
        }
        let limit = self.max_terrain_memory_mb;
        if !(limit.is_finite() && limit > 0.0) {
            return Err(f(
                "max_terrain_memory_mb",
                format!("must be a finite number of MB > 0, got {limit}"),
            ));
        }
        let hours = self.exposure_hours;
        if let Err(reason) = ridelab_comfort::judgement::check_exposure_hours(hours) {
            return Err(f("exposure_hours", reason));
        }
        let dv = self.initial_velocity_perturbation_m_per_s;
        if !(dv.is_finite() && dv.abs() <= 1.0) {
            return Err(f(
                "initial_velocity_perturbation_m_per_s",
                format!("must be a finite number of m/s (rad/s) within +-1, got {dv}"),
            ));
        }
        Ok(())
    }

    /// The vehicle, with the excitation overrides applied, and the label
    /// that names it in errors (the file, or `<preset NAME>`).
    pub fn load_vehicle(&self) -> Result<(VehicleFile, PathBuf), ScenarioError> {
        let (v, label) = self.load_vehicle_unmodified()?;
        if let VehicleSource::Inline(_) = &self.vehicle {
            v.validate(&label)?;
        }
        let v = self.apply_overrides(v, &label)?;
        Ok((v, label))
    }

    /// The request's seat, excitation and soil-contact overrides applied to
    /// the vehicle `v` (named `label` in errors).
    fn apply_overrides(
        &self,
        mut v: VehicleFile,
        label: &std::path::Path,
    ) -> Result<VehicleFile, ScenarioError> {
        if let Some(seat) = &self.seat {
            v = v.with_seat(seat, label)?;
        }
        if let Some(control) = &self.control {
            v = v.with_control(control, label)?;
        }
        self.apply_excitation(&mut v)?;
        self.apply_soil_contact(&mut v)?;
        Ok(v)
    }

    /// This request with `edits` applied ([`crate::param_path`]): `run.`
    /// paths edit the request, the others the vehicle (which becomes an
    /// inline vehicle, validated like a file read from disk).
    pub fn with_edits(&self, edits: &[crate::param_path::Edit]) -> Result<Scenario, ScenarioError> {
        Ok(self.edited(edits)?.0)
    }

    /// [`Scenario::with_edits`] and then [`Scenario::prepare`], the same
    /// result (a test holds them equal) with the edited vehicle validated
    /// once and not copied again: a design study's point.
    pub fn prepare_with_edits(&self, edits: &[crate::param_path::Edit]) -> Result<Prepared, ScenarioError> {
        let (scenario, edited) = self.edited(edits)?;
        let Some(vehicle) = edited else { return scenario.prepare() };
        scenario.check_run()?;
        let label = scenario.inline_label(&vehicle);
        let vehicle = scenario.apply_overrides(vehicle, &label)?;
        scenario.prepare_loaded(vehicle, label)
    }

    /// The request with `edits` applied, and the edited vehicle (validated;
    /// the same as the request's inline vehicle) where a vehicle path was
    /// edited.
    fn edited(
        &self,
        edits: &[crate::param_path::Edit],
    ) -> Result<(Scenario, Option<VehicleFile>), ScenarioError> {
        use crate::param_path::set;
        if edits.is_empty() {
            return Ok((self.clone(), None));
        }
        let shown = |list: &[&crate::param_path::Edit]| {
            list.iter().map(|e| format!("{}={}", e.path, e.value)).collect::<Vec<_>>().join(", ")
        };
        let (run, vehicle): (Vec<_>, Vec<_>) = edits.iter().partition(|e| e.path.is_run());
        let mut out = self.clone();
        if !run.is_empty() {
            let mut doc = serde_json::to_value(&out).expect("a scenario serialises");
            for e in &run {
                set(&mut doc, &e.path.tail(), &e.value).map_err(|err| err.under("run"))?;
            }
            out = from_value(&doc).map_err(|reason| ScenarioError::Edited {
                what: "the run request".into(),
                edits: shown(&run),
                reason,
            })?;
        }
        if vehicle.is_empty() {
            return Ok((out, None));
        }
        let loaded;
        let (v, label) = match &out.vehicle {
            VehicleSource::Inline(v) => (&**v, self.inline_label(v)),
            _ => {
                loaded = out.load_vehicle_unmodified()?;
                (&loaded.0, loaded.1.clone())
            }
        };
        let what = label.display().to_string();
        let edited = crate::vehicle_edit::edited_vehicle(v, &vehicle).map_err(|failure| match failure {
            crate::vehicle_edit::EditFailure::Path(e) => ScenarioError::from(e),
            crate::vehicle_edit::EditFailure::Read(reason) => {
                ScenarioError::Edited { what: what.clone(), edits: shown(&vehicle), reason }
            }
        })?;
        let described = PathBuf::from(format!("{what} with {}", shown(&vehicle)));
        edited.validate(&described)?;
        out.vehicle = VehicleSource::Inline(Arc::new(edited.clone()));
        Ok((out, Some(edited)))
    }

    /// The label of an inline vehicle in errors.
    fn inline_label(&self, v: &VehicleFile) -> PathBuf {
        PathBuf::from(format!("<inline vehicle {}>", v.vehicle.name))
    }

    /// The vehicle as its source gives it (no excitation overrides, an inline
    /// one not yet validated), and its label.
    pub fn load_vehicle_unmodified(&self) -> Result<(VehicleFile, PathBuf), ScenarioError> {
        Ok(match &self.vehicle {
            VehicleSource::Preset(name) => {
                let v = ridelab_model::presets::by_name(name)
                    .map_err(|source| ScenarioError::Preset { name: name.clone(), source })?;
                (v, VehicleFile::preset_label(name))
            }
            VehicleSource::File(path) => (VehicleFile::from_path(path)?, path.clone()),
            VehicleSource::Inline(v) => ((**v).clone(), self.inline_label(v)),
        })
    }

    fn apply_soil_contact(&self, v: &mut VehicleFile) -> Result<(), ScenarioError> {
        let Some(contact) = self.soil_contact else { return Ok(()) };
        let unilateral = contact == SoilContact::Unilateral;
        let mut found = 0;
        let variants =
            v.mounts.iter_mut().flat_map(|m| m.variants.values_mut()).flat_map(|mv| mv.elements.values_mut());
        for e in v.connections.iter_mut().map(|c| &mut c.element).chain(variants) {
            if let ridelab_model::elements::Element::ElastoplasticSoil(soil) = e {
                soil.unilateral = unilateral;
                found += 1;
            }
        }
        if found == 0 {
            return Err(ScenarioError::field(
                "soil_contact",
                "this vehicle has no elastoplastic_soil element",
            ));
        }
        Ok(())
    }

    fn apply_excitation(&self, v: &mut VehicleFile) -> Result<(), ScenarioError> {
        let Excitation { frequency_hz, eccentric_moment_kg_m } = self.excitation;
        if (frequency_hz.is_some() || eccentric_moment_kg_m.is_some()) && v.loads.is_empty() {
            return Err(ScenarioError::field("excitation", "this vehicle has no rotating eccentric load"));
        }
        for (field, val) in [
            ("excitation.frequency_hz", frequency_hz),
            ("excitation.eccentric_moment_kg_m", eccentric_moment_kg_m),
        ] {
            if let Some(x) = val.filter(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(ScenarioError::field(field, format!("must be finite and >= 0, got {x}")));
            }
        }
        for l in &mut v.loads {
            let LoadLaw::RotatingEccentric(e) = &mut l.law;
            if let Some(f) = frequency_hz {
                e.frequency_hz = f;
            }
            if let Some(m) = eccentric_moment_kg_m {
                e.eccentric_moment_kg_m = m;
            }
        }
        Ok(())
    }

    /// The engine's run configuration.
    pub fn run_config(&self) -> RunConfig {
        RunConfig {
            duration_s: self.duration_s,
            speed_m_per_s: self.speed_m_per_s,
            sample_rate_hz: self.sample_rate_hz,
            integrator: self.solver.integrator(),
            initial_velocity_perturbation: self.initial_velocity_perturbation_m_per_s,
            ..Default::default()
        }
    }

    /// Every check before work starts: the run options, the vehicle (loaded,
    /// excitation applied), the mount (assembled), the terrain options and
    /// the terrain's memory. Cheap and bounded: it generates no terrain,
    /// reads no terrain file and integrates nothing.
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        self.check_run()?;
        let (vehicle, label) = self.load_vehicle()?;
        self.prepare_loaded(vehicle, label)
    }

    /// The rest of [`Scenario::prepare`] for a vehicle already loaded by
    /// [`Scenario::load_vehicle`] (the run options already checked).
    pub fn prepare_loaded(&self, vehicle: VehicleFile, label: PathBuf) -> Result<Prepared, ScenarioError> {
        let assembly = Assembly::new(&vehicle, self.mount.as_deref(), &label)?;
        let terrain = self.terrain.spec(&vehicle.default_terrain())?;
        let mut warnings = self.implausible();
        warnings.extend(assembly.implausible());
        let prepared = Prepared { scenario: self.clone(), vehicle, label, assembly, terrain, warnings };
        prepared.check_memory()?;
        Ok(prepared)
    }
}

/// A generated terrain's window ([`RunMemory`]): its bound does not depend
/// on the run's length ([`ridelab_terrain::window::bytes_for`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainMemory {
    /// Kernel length `M`, samples (the block length).
    pub kernel_samples: usize,
    /// Sample spacing, m.
    pub spacing_m: f64,
    /// The window's peak, bytes.
    pub bytes: f64,
}

/// What a run keeps in memory, estimated before it starts
/// ([`Prepared::memory_estimate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunMemory {
    /// The generated terrain (None: flat, or a profile file).
    pub terrain: Option<TerrainMemory>,
    /// The drum's compaction meter at most, bytes (0 without one).
    pub compaction_bytes: f64,
}

impl RunMemory {
    /// The terrain window's peak, bytes.
    pub fn terrain_bytes(&self) -> f64 {
        self.terrain.map_or(0.0, |t| t.bytes)
    }

    /// Everything counted, bytes.
    pub fn total_bytes(&self) -> f64 {
        self.terrain_bytes() + self.compaction_bytes
    }
}

/// A checked scenario with its vehicle and assembly: what a run needs.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The request.
    pub scenario: Scenario,
    /// The vehicle, excitation overrides applied.
    pub vehicle: VehicleFile,
    /// The label that names the vehicle in errors.
    pub label: PathBuf,
    /// The vehicle assembled with the scenario's mount.
    pub assembly: Assembly,
    /// The generated terrain's specification (None: a profile file).
    pub terrain: Option<TerrainSpec>,
    /// Warnings about the request: run options and the assembled vehicle's
    /// parameters outside their plausible ranges ([`Scenario::implausible`],
    /// [`Assembly::implausible`]).
    pub warnings: Vec<String>,
}

impl Prepared {
    /// The track range the run needs, m (None: nothing touches the ground).
    pub fn terrain_range_m(&self) -> Option<(f64, f64)> {
        self.assembly.terrain_range_m(self.scenario.speed_m_per_s, self.scenario.duration_s)
    }

    /// How far apart along the track the vehicle's ground contacts are, m
    /// (its wheelbase; 0 without contacts).
    pub fn contact_spread_m(&self) -> f64 {
        self.assembly.terrain_range_m(0.0, 0.0).map_or(0.0, |(lo, hi)| hi - lo)
    }

    /// What the run will keep in memory, estimated before it starts: the
    /// generated terrain's window ([`ridelab_terrain::window::bytes_for`],
    /// independent of the run's length; none for a flat terrain or a profile
    /// file, read whole as given) and the bound of the drum's compaction meter
    /// ([`crate::compaction::CompactionMeter::max_bytes`]; for a vehicle with soil and an
    /// eccentric). The other analyses keep buffers independent of the run's
    /// length (a Welch segment and a filter block per response), not counted.
    pub fn memory_estimate(&self) -> RunMemory {
        let terrain = match (self.terrain, self.terrain_range_m()) {
            (Some(spec), Some(_)) => spec.psd().and_then(|psd| {
                // A kernel the generator would refuse fails in `profile` with its reason.
                let m = ridelab_terrain::synthesis::kernel_len(&psd, spec.spacing_m).ok()?;
                let bytes = ridelab_terrain::window::bytes_for_spec(&spec).ok()??;
                Some(TerrainMemory { kernel_samples: m, spacing_m: spec.spacing_m, bytes: bytes as f64 })
            }),
            _ => None,
        };
        let s = &self.scenario;
        let compaction_bytes = crate::compaction::CompactionMeter::new(
            &self.assembly,
            &self.vehicle.loads,
            None,
            s.speed_m_per_s,
            s.settle_s,
            s.sample_rate_hz,
        )
        .map_or(0.0, |m| m.max_bytes());
        RunMemory { terrain, compaction_bytes }
    }

    /// Refuses a run whose memory estimate ([`Prepared::memory_estimate`])
    /// exceeds `max_terrain_memory_mb`: the terrain alone
    /// ([`ScenarioError::TerrainMemory`]), or with the analyses' buffers
    /// ([`ScenarioError::RunMemory`]).
    pub fn check_memory(&self) -> Result<(), ScenarioError> {
        let limit_mb = self.scenario.max_terrain_memory_mb;
        let m = self.memory_estimate();
        if let Some(t) = m.terrain {
            if t.bytes > limit_mb * 1e6 {
                return Err(ScenarioError::TerrainMemory {
                    kernel_samples: t.kernel_samples,
                    spacing_m: t.spacing_m,
                    needed_mb: t.bytes / 1e6,
                    limit_mb,
                });
            }
        }
        if m.total_bytes() > limit_mb * 1e6 {
            return Err(ScenarioError::RunMemory {
                needed_mb: m.total_bytes() / 1e6,
                terrain_mb: m.terrain_bytes() / 1e6,
                compaction_mb: m.compaction_bytes / 1e6,
                limit_mb,
            });
        }
        Ok(())
    }

    /// The terrain the run drives on: the profile file (checked to cover the
    /// run, then scaled; held whole) or the generated terrain, read window by
    /// window as the run advances ([`Terrain::generated`]; the same numbers
    /// as the whole generated profile, in memory independent of the run's
    /// length). None: nothing touches the ground. `scale` multiplies the
    /// scenario's scale (calibration).
    pub fn profile(&self, seed_offset: u64, scale: f64) -> Result<Option<Terrain>, ScenarioError> {
        let Some((lo, hi)) = self.terrain_range_m() else { return Ok(None) };
        let p = match (&self.terrain, &self.scenario.terrain.csv) {
            (Some(spec), _) => {
                let mut s = *spec;
                s.seed = s.seed.wrapping_add(seed_offset);
                s.scale *= scale;
                Terrain::generated(&s, lo, hi, self.contact_spread_m())?
            }
            (None, Some(path)) => {
                read_profile(path, lo, hi, self.scenario.terrain.scale.unwrap_or(1.0) * scale)?.into()
            }
            (None, None) => unreachable!("a scenario without a terrain spec has a profile file"),
        };
        Ok(Some(p))
    }

    /// The terrain as reported (`config.terrain` of a run summary), with
    /// `scale` applied as in [`Prepared::profile`] and the seed offset.
    pub fn terrain_report(&self, seed_offset: u64, scale: f64) -> TerrainReport {
        match (&self.terrain, &self.scenario.terrain.csv) {
            (Some(spec), _) => {
                let mut s = *spec;
                s.seed = s.seed.wrapping_add(seed_offset);
                s.scale *= scale;
                TerrainReport { summary: terrain_summary(&s), spec: Some(s), csv: None, scale: None }
            }
            (None, csv) => {
                let path = csv.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
                let k = self.scenario.terrain.scale.unwrap_or(1.0) * scale;
                TerrainReport {
                    summary: format!("CSV profile {path} (scale {k})"),
                    spec: None,
                    csv: Some(path),
                    scale: Some(k),
                }
            }
        }
    }

    /// The vehicle's rotating eccentric loads as reported.
    pub fn loads_report(&self) -> Vec<LoadReport> {
        self.vehicle
            .loads
            .iter()
            .map(|l| {
                let LoadLaw::RotatingEccentric(e) = &l.law;
                LoadReport {
                    name: l.name.clone(),
                    frequency_hz: e.frequency_hz,
                    eccentric_moment_kg_m: e.eccentric_moment_kg_m,
                    amplitude_n: e.amplitude_n(),
                }
            })
            .collect()
    }

    /// The mount run as reported: the scenario's, else the vehicle's default
    /// variant (None: the vehicle has none).
    pub fn mount_name(&self) -> Option<String> {
        self.assembly.mount.clone().or_else(|| self.vehicle.mounts.as_ref().map(|m| m.default.clone()))
    }
}

/// A terrain profile file (`x_m,left_m,right_m`), checked to cover
/// `lo_m .. hi_m` (m along the tracks) and scaled by `scale`; errors name the file.
pub fn read_profile(
    path: &std::path::Path,
    lo_m: f64,
    hi_m: f64,
    scale: f64,
) -> Result<Profile, ScenarioError> {
    let csv = |source| ScenarioError::TerrainCsv { path: path.to_path_buf(), source };
    let p = Profile::read_csv_path(path).map_err(csv)?;
    p.check_covers(lo_m, hi_m).map_err(csv)?;
    Ok(p.scaled(scale)?)
}

/// A run's terrain as reported: `summary` always; `spec` for generated
/// terrain; `csv` and `scale` for a profile file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainReport {
    /// One line describing it.
    pub summary: String,
    /// The generated terrain's specification.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spec: Option<TerrainSpec>,
    /// The profile file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
    /// The profile file's scale, dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
}

/// One rotating eccentric load as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadReport {
    /// The load's name.
    pub name: String,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Eccentric moment `m_e*e`, kg m.
    pub eccentric_moment_kg_m: f64,
    /// Force amplitude `m_e*e*omega^2`, N.
    pub amplitude_n: f64,
}

/// `doc` as a `T`; an error names the key where it lies. Read plainly
/// first: tracking the path costs about four times the read itself (the
/// preset's vehicle, on every point of a study), so it is done only to
/// word an error.
pub(crate) fn from_value<T: serde::de::DeserializeOwned>(doc: &serde_json::Value) -> Result<T, String> {
    if let Ok(v) = T::deserialize(doc) {
        return Ok(v);
    }
    serde_path_to_error::deserialize(doc).map_err(|e| {
        let path = e.path().to_string();
        if path == "." {
            e.into_inner().to_string()
        } else {
            format!("{path}: {}", e.into_inner())
        }
    })
}

/// One line describing a terrain specification.
pub fn terrain_summary(s: &TerrainSpec) -> String {
    let rough = match s.roughness {
        Roughness::Flat => return "flat".to_string(),
        Roughness::Iso8608(c) => format!("ISO 8608 class {c:?}"),
        Roughness::PowerLaw { gd_n0_m3, waviness } => format!("G_d(n0) = {gd_n0_m3:e} m^3, w = {waviness}"),
    };
    format!(
        "{rough}, band {}-{} cycle/m, {:?} tracks, seed {}, spacing {} m, scale {}",
        s.band.n_min,
        s.band.n_max,
        s.coherence,
        s.seed,
        s.spacing_m,
        // Five significant digits of a calibrated scale; the exact value is in the JSON.
        format!("{:.5}", s.scale).trim_end_matches('0').trim_end_matches('.')
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scenario_round_trips_through_json_and_toml() {
        let s = Scenario {
            mount: Some("hpi".into()),
            terrain: TerrainRequest {
                roughness: Some("iso8608:C".into()),
                seed: Some(7),
                ..Default::default()
            },
            solver: SolverRequest { rtol: Some(1e-3), ..Default::default() },
            ..Default::default()
        };
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<Scenario>(&json).unwrap(), s);
        let toml = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<Scenario>(&toml).unwrap(), s);
        // Every key has a default: an empty request is the default scenario.
        assert_eq!(toml::from_str::<Scenario>("").unwrap(), Scenario::default());
    }

    #[test]
    fn unknown_keys_are_refused_with_their_name() {
        let e = toml::from_str::<Scenario>("duration = 10").unwrap_err().to_string();
        assert!(e.contains("unknown field `duration`"), "{e}");
        let e = toml::from_str::<Scenario>("[terrain]\nclass = \"C\"").unwrap_err().to_string();
        assert!(e.contains("unknown field `class`"), "{e}");
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases: [(Scenario, &str); 7] = [
            (Scenario { duration_s: f64::NAN, ..Default::default() }, "duration_s: must be a finite"),
            (
                Scenario { settle_s: 59.999999, ..Default::default() },
                "settle_s: the statistics window from 59.999999 s to `duration_s` (60 s) holds 1 samples at 512 Hz; the statistics need at least 4",
            ),
            (
                Scenario { settle_s: 70.0, ..Default::default() },
                "settle_s: must be >= 0 and below `duration_s` (60 s)",
            ),
            (
                Scenario {
                    solver: SolverRequest {
                        integrator: IntegratorKind::Dopri5,
                        fixed_step: true,
                        ..Default::default()
                    },
                    ..Default::default()
                },
                "solver.fixed_step: applies to `solver.integrator` exponential only",
            ),
            (
                Scenario {
                    terrain: TerrainRequest { scale: Some(-1.0), ..Default::default() },
                    ..Default::default()
                },
                "terrain.scale: must be a finite number >= 0, got -1",
            ),
            (
                Scenario {
                    terrain: TerrainRequest { roughness: Some("bumpy".into()), ..Default::default() },
                    ..Default::default()
                },
                "terrain.roughness: cannot read `bumpy`",
            ),
            (
                Scenario {
                    terrain: TerrainRequest {
                        track_width_m: Some(1.0),
                        coherence: Some("identical".into()),
                        ..Default::default()
                    },
                    ..Default::default()
                },
                "terrain.track_width_m: only used with `terrain.coherence` isotropic",
            ),
        ];
        for (s, want) in cases {
            let e = s.prepare().unwrap_err().to_string();
            assert!(e.starts_with(want), "{e}\nwanted: {want}");
        }
    }

    #[test]
    fn overrides_apply_to_the_vehicle_default_terrain() {
        let s = Scenario {
            terrain: TerrainRequest {
                roughness: Some("iso8608:C".into()),
                band_cycles_per_m: Some([0.05, 5.0]),
                coherence: Some("isotropic".into()),
                track_width_m: Some(1.89),
                seed: Some(7),
                ..Default::default()
            },
            ..Default::default()
        };
        let p = s.prepare().unwrap();
        let t = p.terrain.unwrap();
        assert_eq!(t.roughness, Roughness::Iso8608(ridelab_terrain::IsoClass::C));
        assert_eq!(t.coherence, Coherence::Isotropic { track_width_m: 1.89 });
        assert_eq!((t.seed, t.band.n_min, t.band.n_max), (7, 0.05, 5.0));
        // No override: the vehicle's own default terrain.
        let d = Scenario::default().prepare().unwrap();
        assert_eq!(d.terrain, Some(d.vehicle.default_terrain()));
    }
}
