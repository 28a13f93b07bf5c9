//! Run options shared by `simulate` and `compare`, lowered into a
//! [`ridelab_study::scenario::Scenario`] (which checks them).

use super::terrain::TerrainOptions;
use super::vehicle_args::VehicleArgs;
use ridelab_study::accuracy::AccuracyCheck;
use ridelab_study::scenario::{Excitation, IntegratorKind, Scenario, SchemeKind, SoilContact, SolverRequest};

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
    /// Drum on soil: `bilateral` (the soil also pulls, as in Jiao et al. 2020) or
    /// `unilateral` (the drum lifts off) for every elastoplastic_soil element
    /// (default: each element's own `unilateral` key; jiao2020: bilateral).
    #[arg(long, value_enum, value_name = "bilateral|unilateral")]
    pub soil_contact: Option<SoilContactChoice>,
    /// Seat variant of the vehicle's `[seats]`, on top of the mount (default: the
    /// vehicle's default seat; jiao2020: `linear`, the paper's, or `suspension`, with
    /// friction and end stops).
    #[arg(long, value_name = "NAME")]
    pub seat: Option<String>,
    /// Control variant of the vehicle's `[controls]`, on top of mount and seat
    /// (default: the vehicle's default, `passive`: no controller; jiao2020:
    /// `skyhook`, `groundhook` or `hybrid` on the HPI mounts' c_h, with `--mount hpi`).
    #[arg(long, value_name = "NAME")]
    pub control: Option<String>,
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
    /// Largest memory a run may keep, MB (10^6 bytes): the generated
    /// terrain's window (generated block by block as the run advances; its
    /// bound depends on the shaping filter, not on the run's length) and the
    /// drum's compaction meter. A run that would need more is refused before
    /// it starts, with the size it would need. A --terrain-csv profile is
    /// read whole, as given, and not counted.
    #[arg(long, value_name = "MB", default_value_t = 2000.0, allow_negative_numbers = true)]
    pub max_memory_mb: f64,
    /// The operator's daily exposure, h: the run's comfort class, health zone and
    /// 2002/44/EC A(8) of the seat are judged for it.
    #[arg(long, value_name = "H", default_value_t = 8.0, allow_negative_numbers = true)]
    pub exposure_hours: f64,
    /// Added to every DOF's velocity at the start, m/s (rad/s for a
    /// rotation), within +-1. A run starts at rest in its static
    /// equilibrium; a tiny value (1e-9) makes a member of an ensemble of a
    /// chaotic regime, whose statistics depend on the initial state (a
    /// study over it: docs/accuracy.md, "Chaotic regimes").
    #[arg(long, value_name = "M_PER_S", default_value_t = 0.0, allow_negative_numbers = true)]
    pub initial_velocity_perturbation: f64,
}

/// The `--soil-contact` choices ([`SoilContact`]).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoilContactChoice {
    /// The soil pulls as well as pushes.
    Bilateral,
    /// The drum lifts off.
    Unilateral,
}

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
    /// On every run (about three times the cost: a companion and a twin run).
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
    /// The scenario these flags ask for, with the vehicle and mount given
    /// (its checks run in [`Scenario::prepare`]; map its errors with
    /// [`super::scenario_flags::lift`]).
    pub fn scenario(&self, vehicle: &VehicleArgs, mount: Option<String>) -> anyhow::Result<Scenario> {
        let s = self.scenario_without_edits(vehicle, mount)?;
        s.with_edits(&vehicle.set).map_err(super::scenario_flags::lift)
    }

    fn scenario_without_edits(
        &self,
        vehicle: &VehicleArgs,
        mount: Option<String>,
    ) -> anyhow::Result<Scenario> {
        Ok(Scenario {
            vehicle: vehicle.source(),
            mount,
            seat: self.seat.clone(),
            control: self.control.clone(),
            duration_s: self.duration,
            speed_m_per_s: self.speed,
            sample_rate_hz: self.sample_rate,
            settle_s: self.settle,
            excitation: Excitation {
                frequency_hz: self.drum_frequency,
                eccentric_moment_kg_m: self.eccentric_moment,
            },
            terrain: self.terrain.request()?,
            solver: SolverRequest {
                integrator: match self.integrator {
                    IntegratorChoice::Exponential => IntegratorKind::Exponential,
                    IntegratorChoice::Dopri5 => IntegratorKind::Dopri5,
                },
                max_step_s: self.step,
                refine_levels: self.refine_levels,
                error_levels: self.error_levels,
                scheme: self.scheme.map(|c| match c {
                    SchemeChoice::Etdrk4 => SchemeKind::Etdrk4,
                    SchemeChoice::HochbruckOstermann => SchemeKind::HochbruckOstermann,
                    SchemeChoice::Etd2rk => SchemeKind::Etd2rk,
                }),
                rtol: self.rtol,
                atol: self.atol,
                fixed_step: self.fixed_step,
            },
            accuracy_check: match self.accuracy_check {
                AccuracyCheckChoice::Auto => AccuracyCheck::Auto,
                AccuracyCheckChoice::Always => AccuracyCheck::Always,
                AccuracyCheckChoice::Off => AccuracyCheck::Off,
            },
            max_terrain_memory_mb: self.max_memory_mb,
            exposure_hours: self.exposure_hours,
            initial_velocity_perturbation_m_per_s: self.initial_velocity_perturbation,
            soil_contact: self.soil_contact.map(|c| match c {
                SoilContactChoice::Bilateral => SoilContact::Bilateral,
                SoilContactChoice::Unilateral => SoilContact::Unilateral,
            }),
        })
    }
}
