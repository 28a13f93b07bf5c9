//! Run options shared by `simulate` and `compare`.

use super::terrain::TerrainOptions;
use ridelab_model::solver::exprk::{ExpRkOptions, Scheme};
use ridelab_model::solver::{
    Dopri5Options, Integrator, Stepping, Tolerance, DEFAULT_DOPRI5_TOLERANCE, DEFAULT_EXPONENTIAL_STEP_S,
    DEFAULT_TOLERANCE,
};
use ridelab_model::vehicle::LoadLaw;
use ridelab_model::{RunConfig, VehicleFile};

/// Duration, speed, excitation, terrain, sampling, statistics window and tolerances.
#[derive(clap::Args, Clone, Debug)]
pub struct RunArgs {
    /// Simulated time, s.
    #[arg(long, default_value_t = 60.0, value_name = "S", allow_negative_numbers = true)]
    pub duration: f64,
    /// Travel speed, m/s.
    #[arg(long, default_value_t = 0.83, value_name = "M_PER_S", allow_negative_numbers = true)]
    pub speed: f64,
    /// Frequency of every rotating eccentric, Hz (default: the vehicle's; jiao2020: 35).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub drum_frequency: Option<f64>,
    /// Eccentric moment m_e*e of every rotating eccentric, kg m (default: the vehicle's; jiao2020: 3.93).
    #[arg(long, value_name = "KG_M", allow_negative_numbers = true)]
    pub eccentric_moment: Option<f64>,
    /// Terrain options.
    #[command(flatten)]
    pub terrain: TerrainOptions,
    /// Output sample rate, Hz.
    #[arg(long, default_value_t = 512.0, value_name = "HZ", allow_negative_numbers = true)]
    pub sample_rate: f64,
    /// Statistics start at this time, s (the start-up transient before it is ignored).
    #[arg(long, default_value_t = 5.0, value_name = "S", allow_negative_numbers = true)]
    pub settle: f64,
    /// Time integrator: `exponential` (ETDRK4 on the linearisation at the static
    /// equilibrium, local error control, steps up to --step) or `dopri5` (explicit
    /// Dormand-Prince 5(4), adaptive; stability-limited on stiff soil, for references).
    #[arg(long, value_enum, default_value_t = IntegratorChoice::Exponential)]
    pub integrator: IntegratorChoice,
    /// Largest step, s. Exponential: the sample interval times the largest power of two up
    /// to 8 (samples inside a step from its continuous extension), or divided by the smallest
    /// integer, that brings the step to or below this (default 1/256 s); dopri5: a cap on its
    /// adaptive step (default none).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Exponential only: halvings of a step across which a unilateral contact (tyre or
    /// soil lift-off) is made or lost, recursively, down to the step / 2^LEVELS (default 2,
    /// at most 20; the error control refines further where its estimate asks).
    #[arg(long, value_name = "LEVELS")]
    pub refine_levels: Option<u32>,
    /// Exponential only: most halvings of a step by the local error control (default 12,
    /// at most 20).
    #[arg(long, value_name = "LEVELS")]
    pub error_levels: Option<u32>,
    /// Exponential only: the scheme (default etdrk4).
    #[arg(long, value_enum)]
    pub scheme: Option<SchemeChoice>,
    /// Relative local error tolerance of either integrator: each step's error estimate
    /// within atol + rtol*|y| of every state, RMS over the state (docs/accuracy.md).
    /// Default: 1e-2 exponential, 1e-6 dopri5.
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute local error tolerance of either integrator, in each state's unit
    /// (m, rad, m/s, rad/s, internal states). Default: 1e-5 exponential, 1e-9 dopri5.
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Exponential only: fixed steps (no local error control; refined at contact switches
    /// only), for convergence studies.
    #[arg(long)]
    pub fixed_step: bool,
    /// Global error estimate of the statistics from a companion run at 4x the tolerance
    /// (docs/accuracy.md): `auto` where the run switches contacts more than 10 times per
    /// second or missed its tolerance, `always`, or `off`. A warning names the estimate
    /// where it exceeds 0.5 %.
    #[arg(long, value_enum, default_value_t = AccuracyCheckChoice::Auto, value_name = "WHEN")]
    pub accuracy_check: AccuracyCheckChoice,
    /// Largest memory the generated terrain may take, MB (10^6 bytes). The
    /// profile is held in memory (estimated at 64 bytes per sample position
    /// while it is synthesised, both tracks); a run whose terrain would need
    /// more is refused before it starts, with the size it would need.
    #[arg(long, value_name = "MB", default_value_t = 2000.0, allow_negative_numbers = true)]
    pub max_memory_mb: f64,
}

/// Estimated peak memory of generating a terrain profile, bytes per sample
/// position (both tracks): `docs/performance.md` measured 54-62 bytes (10 km
/// at 5 mm: 108 MB independent tracks, 124 MB isotropic).
const TERRAIN_BYTES_PER_SAMPLE: f64 = 64.0;

/// Largest `--refine-levels`: a step halved 20 times (1/256 s to 3.7 ns).
const MAX_REFINE_LEVELS: u32 = 20;

/// The `--scheme` choices.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemeChoice {
    /// Cox-Matthews ETDRK4, order 4.
    Etdrk4,
    /// Hochbruck-Ostermann, stiff order 4 (5 stages).
    HochbruckOstermann,
    /// Cox-Matthews ETD2RK, order 2.
    Etd2rk,
}

/// The `--accuracy-check` choices ([`ridelab_study::accuracy::AccuracyCheck`]).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccuracyCheckChoice {
    /// Where the run switches contacts often or missed its tolerance.
    Auto,
    /// On every run (about twice the cost).
    Always,
    /// Never.
    Off,
}

/// The `--integrator` choices.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorChoice {
    /// Exponential Runge-Kutta (ETDRK4), local error control.
    Exponential,
    /// Dormand-Prince 5(4), adaptive.
    Dopri5,
}

impl RunArgs {
    /// The accuracy check of `--accuracy-check`.
    pub fn accuracy_check(&self) -> ridelab_study::accuracy::AccuracyCheck {
        use ridelab_study::accuracy::AccuracyCheck;
        match self.accuracy_check {
            AccuracyCheckChoice::Auto => AccuracyCheck::Auto,
            AccuracyCheckChoice::Always => AccuracyCheck::Always,
            AccuracyCheckChoice::Off => AccuracyCheck::Off,
        }
    }

    /// Checks the options (usage errors, exit code 2).
    pub fn check(&self) -> anyhow::Result<()> {
        let (duration, speed, sample_rate, settle) =
            (self.duration, self.speed, self.sample_rate, self.settle);
        if !(duration.is_finite() && duration > 0.0) {
            crate::usage!("--duration: must be a finite number of seconds > 0, got {duration}");
        }
        if !(speed.is_finite() && speed >= 0.0) {
            crate::usage!("--speed: must be a finite number of m/s >= 0, got {speed}");
        }
        if !(sample_rate.is_finite() && sample_rate > 0.0) {
            crate::usage!("--sample-rate: must be a finite number of Hz > 0, got {sample_rate}");
        }
        if let Some(step) = self.step {
            if !(step.is_finite() && step > 0.0) {
                crate::usage!("--step: must be a finite number of seconds > 0, got {step}");
            }
        }
        for (name, levels) in [("--refine-levels", self.refine_levels), ("--error-levels", self.error_levels)]
        {
            if let Some(l) = levels.filter(|&l| l > MAX_REFINE_LEVELS) {
                crate::usage!(
                    "{name}: must be at most {MAX_REFINE_LEVELS} (a step halved {MAX_REFINE_LEVELS} times), got {l}"
                );
            }
        }
        if self.integrator == IntegratorChoice::Dopri5 {
            let exponential_only = [
                ("--refine-levels", self.refine_levels.is_some()),
                ("--error-levels", self.error_levels.is_some()),
                ("--scheme", self.scheme.is_some()),
                ("--fixed-step", self.fixed_step),
            ];
            if let Some((name, _)) = exponential_only.iter().find(|(_, set)| *set) {
                crate::usage!("{name}: applies to --integrator exponential only, not dopri5");
            }
        }
        if !(settle >= 0.0 && settle < duration) {
            crate::usage!("--settle: must be >= 0 and below --duration ({duration} s), got {settle} s");
        }
        let t = self.tolerance();
        for (name, tol) in [("--rtol", t.rtol), ("--atol", t.atol)] {
            if !(tol.is_finite() && tol > 0.0) {
                crate::usage!("{name}: must be a finite number > 0, got {tol}");
            }
        }
        Ok(())
    }

    /// Refuses a generated terrain over `--max-memory-mb` for the track
    /// range `lo..hi` (m), with the size it would need (exit code 2). A CSV
    /// terrain is read as given; a flat one takes no memory.
    pub fn check_terrain_memory(
        &self,
        default: &ridelab_terrain::TerrainSpec,
        lo_m: f64,
        hi_m: f64,
    ) -> anyhow::Result<()> {
        let limit = self.max_memory_mb;
        if !(limit.is_finite() && limit > 0.0) {
            crate::usage!("--max-memory-mb: must be a finite number of MB > 0, got {limit}");
        }
        if self.terrain.terrain_csv.is_some() {
            return Ok(());
        }
        let spec = self.terrain.spec(default)?;
        if spec.psd().is_none() {
            return Ok(());
        }
        let samples = (hi_m - lo_m) / spec.spacing_m + 2.0;
        let bytes = samples * TERRAIN_BYTES_PER_SAMPLE;
        if bytes > limit * 1e6 {
            crate::usage!(
                "terrain: {:.3} km at {} m spacing is {:.0} samples per track and needs about {:.0} MB while it is generated (64 bytes per sample); the limit is --max-memory-mb {limit} MB. Shorten --duration or lower --speed, coarsen --terrain-spacing, or raise --max-memory-mb",
                (hi_m - lo_m) / 1e3,
                spec.spacing_m,
                samples,
                bytes / 1e6
            );
        }
        Ok(())
    }

    /// The engine's run configuration.
    pub fn config(&self) -> RunConfig {
        RunConfig {
            duration_s: self.duration,
            speed_m_per_s: self.speed,
            sample_rate_hz: self.sample_rate,
            integrator: self.integrator(),
            ..Default::default()
        }
    }

    /// The tolerance from `--rtol`/`--atol`, each defaulting to the chosen
    /// integrator's default.
    pub fn tolerance(&self) -> Tolerance {
        let d = match self.integrator {
            IntegratorChoice::Exponential => DEFAULT_TOLERANCE,
            IntegratorChoice::Dopri5 => DEFAULT_DOPRI5_TOLERANCE,
        };
        Tolerance { rtol: self.rtol.unwrap_or(d.rtol), atol: self.atol.unwrap_or(d.atol) }
    }

    /// The integrator with its options from the flags.
    pub fn integrator(&self) -> Integrator {
        let tolerance = self.tolerance();
        match self.integrator {
            IntegratorChoice::Exponential => {
                let d = ExpRkOptions::default();
                Integrator::Exponential(ExpRkOptions {
                    scheme: match self.scheme.unwrap_or(SchemeChoice::Etdrk4) {
                        SchemeChoice::Etdrk4 => Scheme::Etdrk4,
                        SchemeChoice::HochbruckOstermann => Scheme::HochbruckOstermann,
                        SchemeChoice::Etd2rk => Scheme::Etd2rk,
                    },
                    max_step_s: self.step.unwrap_or(DEFAULT_EXPONENTIAL_STEP_S),
                    refine_levels: self.refine_levels.unwrap_or(d.refine_levels),
                    error_levels: self.error_levels.unwrap_or(d.error_levels),
                    tolerance: (!self.fixed_step).then_some(tolerance),
                    ..d
                })
            }
            IntegratorChoice::Dopri5 => Integrator::Dopri5(Dopri5Options {
                stepping: Stepping::Adaptive { rtol: tolerance.rtol, atol: tolerance.atol },
                max_step_s: self.step.unwrap_or(f64::INFINITY),
                ..Default::default()
            }),
        }
    }

    /// A one-line description of the integrator and its setting.
    pub fn integrator_description(&self) -> String {
        self.integrator().describe()
    }

    /// Applies `--drum-frequency` / `--eccentric-moment` to every rotating eccentric.
    pub fn apply_eccentric(&self, v: &mut VehicleFile) -> anyhow::Result<()> {
        let (frequency_hz, moment_kg_m) = (self.drum_frequency, self.eccentric_moment);
        if (frequency_hz.is_some() || moment_kg_m.is_some()) && v.loads.is_empty() {
            crate::usage!("--drum-frequency/--eccentric-moment: this vehicle has no rotating eccentric load");
        }
        for (name, val) in [("--drum-frequency", frequency_hz), ("--eccentric-moment", moment_kg_m)] {
            if let Some(x) = val {
                if !(x.is_finite() && x >= 0.0) {
                    crate::usage!("{name}: must be finite and >= 0, got {x}");
                }
            }
        }
        for l in &mut v.loads {
            let LoadLaw::RotatingEccentric(e) = &mut l.law;
            if let Some(f) = frequency_hz {
                e.frequency_hz = f;
            }
            if let Some(m) = moment_kg_m {
                e.eccentric_moment_kg_m = m;
            }
        }
        Ok(())
    }

    /// The loads as JSON (name, frequency, eccentric moment, amplitude).
    pub fn loads_json(v: &VehicleFile) -> serde_json::Value {
        v.loads
            .iter()
            .map(|l| {
                let LoadLaw::RotatingEccentric(e) = &l.law;
                serde_json::json!({"name": l.name, "frequency_hz": e.frequency_hz,
                    "eccentric_moment_kg_m": e.eccentric_moment_kg_m, "amplitude_n": e.amplitude_n()})
            })
            .collect()
    }
}
