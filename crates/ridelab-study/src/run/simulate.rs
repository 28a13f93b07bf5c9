//! One time-domain run of a [`Scenario`], start to summary: the terrain
//! built, the run streamed into the ISO 2631-1 evaluation and the element
//! levels (and any extra sink, e.g. [`crate::timeseries::CsvSink`]), the
//! global accuracy check, and the typed [`RunReport`]. What
//! `ridelab simulate` does, for any front end.

use crate::accuracy::{self, CheckedRun};
use crate::compaction::CompactionMeter;
use crate::element_levels::ElementLevels;
use crate::response::{EvaluationError, EvaluationSettings, StudyError};
use crate::run_report::{self, RunReport, RunSettings, SolverReport};
use crate::scenario::{Prepared, Scenario, ScenarioError};
use crate::stream::{StreamingEvaluation, Tee};
use ridelab_model::{RunError, SampleSink};

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The request is invalid (bad input).
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// The run failed (no equilibrium, divergence, a sink's failure).
    #[error("{0}")]
    Run(#[from] RunError),
    /// The evaluation of the responses failed.
    #[error("{0}")]
    Evaluation(#[from] EvaluationError),
    /// The element levels failed.
    #[error("{0}")]
    Levels(#[from] StudyError),
}

/// Checks `scenario` ([`Scenario::prepare`]) and runs it ([`run`]).
pub fn simulate(scenario: &Scenario) -> Result<RunReport, SimulateError> {
    run(&scenario.prepare()?, None)
}

/// Runs a prepared scenario, feeding every sample also to `extra` if given.
/// A failure of `extra` stops the run with its [`RunError::Sink`].
pub fn run(prepared: &Prepared, extra: Option<&mut dyn SampleSink>) -> Result<RunReport, SimulateError> {
    let terrain = prepared.profile(0, 1.0)?;
    run_on(prepared, terrain.as_ref(), extra)
}

/// As [`run`], on a terrain profile already built for it
/// ([`Prepared::profile`]`(0, 1.0)`; a study reuses one across its points).
pub fn run_on(
    prepared: &Prepared,
    terrain: Option<&ridelab_terrain::Profile>,
    extra: Option<&mut dyn SampleSink>,
) -> Result<RunReport, SimulateError> {
    let s = &prepared.scenario;
    let asm = &prepared.assembly;
    let config = s.run_config();
    let settings = EvaluationSettings::default();
    let responses = &prepared.vehicle.responses;
    let mut stats = StreamingEvaluation::new(asm, responses, &config, s.settle_s, &settings, None)?;
    let mut levels = ElementLevels::new(asm, terrain, s.speed_m_per_s, s.settle_s);
    let mut meter = CompactionMeter::new(
        asm,
        &prepared.vehicle.loads,
        terrain,
        s.speed_m_per_s,
        s.settle_s,
        s.sample_rate_hz,
    );
    // Only a vehicle with a suspension seat gets the end-stop counter.
    let mut end_stops = accuracy::EndStopSwitches::new(asm);
    // Only a controlled vehicle gets the valves' meter.
    let mut valves = crate::control_levels::ControlMeter::new(asm, terrain, s.speed_m_per_s, s.settle_s);
    let wall = std::time::Instant::now();
    let out = {
        let mut both = Tee(&mut stats, &mut levels);
        let mut none = NoSink;
        let mut compaction: &mut dyn SampleSink = match meter.as_mut() {
            Some(m) => m,
            None => &mut none,
        };
        let mut with_stops;
        if let Some(c) = end_stops.as_mut() {
            with_stops = Tee(compaction, c);
            compaction = &mut with_stops;
        }
        let mut with_valves;
        if let Some(v) = valves.as_mut() {
            with_valves = Tee(compaction, v);
            compaction = &mut with_valves;
        }
        let mut three = Tee(&mut both, compaction);
        let r = match extra {
            None => ridelab_model::simulate_into(asm, terrain, &config, &mut three),
            Some(x) => ridelab_model::simulate_into(asm, terrain, &config, &mut Tee(&mut three, x)),
        };
        match r {
            // The statistics' own failure first, if it was theirs.
            Err(e @ RunError::Sink { .. }) => return Err(stats.finish().err().map_or(e.into(), Into::into)),
            other => other?,
        }
    };
    let wall_time_s = wall.elapsed().as_secs_f64();
    let (responses_report, _, _) = stats.finish()?;
    let checked = CheckedRun {
        asm,
        responses,
        profile: terrain,
        config: &config,
        settle_s: s.settle_s,
        evaluation: &settings,
        cancel: None,
    };
    let stop_switches = end_stops.as_ref().map_or(0, accuracy::EndStopSwitches::switches);
    let accuracy = accuracy::check(s.accuracy_check, &checked, &out.stats, stop_switches, &responses_report);
    let window = crate::operator::StatsWindow {
        start_s: s.settle_s,
        duration_s: s.duration_s - s.settle_s,
        sample_rate_hz: s.sample_rate_hz,
    };
    let operator =
        crate::operator::judge(responses, &responses_report, s.exposure_hours, &window, &settings.comfort);
    let mut warnings = out.warnings.clone();
    warnings.extend(accuracy.warning());
    // A drum on soil with an eccentric has a compaction report, or a warning why not.
    let compaction = match meter.as_ref().map(CompactionMeter::finish) {
        Some(Ok(report)) => Some(report),
        Some(Err(why)) => {
            warnings.push(why.to_string());
            None
        }
        None => None,
    };
    let elements = levels.finish()?.into_iter().map(|l| (l.connection.clone(), l)).collect();
    let n = asm.n_dof();
    let equilibrium = (0..n).map(|i| (asm.dof_names[i].clone(), out.equilibrium.state[i])).collect();
    let internal = asm
        .state_names
        .iter()
        .enumerate()
        .map(|(j, (name, _))| (name.clone(), out.equilibrium.state[2 * n + j]))
        .collect();
    let tol = s.solver.tolerance();
    let control = valves.as_ref().map(crate::control_levels::ControlMeter::finish).unwrap_or_default();
    Ok(RunReport {
        compaction,
        control,
        warnings: prepared.warnings.clone(),
        operator,
        ridelab_version: env!("CARGO_PKG_VERSION").into(),
        vehicle: asm.name.clone(),
        mount: prepared.mount_name(),
        config: RunSettings {
            duration_s: s.duration_s,
            speed_m_per_s: s.speed_m_per_s,
            sample_rate_hz: s.sample_rate_hz,
            settle_s: s.settle_s,
            terrain: prepared.terrain_report(0, 1.0),
            loads: prepared.loads_report(),
        },
        equilibrium,
        equilibrium_internal_states: internal,
        equilibrium_newton_iterations: out.equilibrium.iterations,
        responses: responses_report,
        elements,
        elements_note: run_report::ELEMENTS_NOTE.into(),
        solver: SolverReport {
            integrator: s.solver.name().into(),
            method: config.integrator.describe(),
            rtol: tol.rtol,
            atol: tol.atol,
            stats: out.stats,
            stats_note: run_report::STATS_NOTE.into(),
            accuracy,
            accuracy_note: run_report::ACCURACY_NOTE.into(),
            warnings,
            wall_time_s,
            timing_note: run_report::TIMING_NOTE.into(),
            timing: (&out.timing).into(),
        },
        scenario: s.clone(),
    })
}

/// A sink that takes nothing (where an optional sink is absent).
struct NoSink;

impl SampleSink for NoSink {
    fn push(&mut self, _t_s: f64, _y: &[f64], _dy: &[f64]) -> Result<(), RunError> {
        Ok(())
    }
}
