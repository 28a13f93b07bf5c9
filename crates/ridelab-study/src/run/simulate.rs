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
use crate::seat_floor::{seat_floor_report, SeatFloorMeter, SeatFloorPoint};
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
///
/// A run at its integrator's default tolerance whose accuracy check finds
/// it limited by the tolerance is made again at tighter ones, within a
/// budget ([`accuracy::escalation`]); the report is the last attempt's and
/// `solver.accuracy.attempts` lists them. A run with an `extra` sink (a
/// time series being written) is made once: the sink cannot take a
/// second run's samples.
pub fn run_on(
    prepared: &Prepared,
    terrain: Option<&ridelab_terrain::Terrain>,
    extra: Option<&mut dyn SampleSink>,
) -> Result<RunReport, SimulateError> {
    let s = &prepared.scenario;
    let base = s.run_config();
    let settings = EvaluationSettings::default();
    let responses = &prepared.vehicle.responses;
    let escalate = extra.is_none() && accuracy::escalation::escalates(&base.integrator);
    let mut extra = extra;
    // The check's runs two at a time where a second thread is free and a
    // second terrain window fits (the same results either way).
    let concurrent = accuracy::concurrent::allowed(&prepared.memory_estimate(), s.max_terrain_memory_mb);
    // The first attempt's check's tight run, kept whole: the second
    // attempt's run where the loop tightens (the same configuration).
    let mut kept: Option<OneRun> = None;
    let (one, accuracy) =
        accuracy::escalation::until_within_target(&base.integrator, escalate, |integrator, k| {
            let config = ridelab_model::RunConfig { integrator: *integrator, ..base.clone() };
            let checked = CheckedRun {
                asm: &prepared.assembly,
                responses,
                profile: terrain,
                config: &config,
                settle_s: s.settle_s,
                evaluation: &settings,
                cancel: None,
                concurrent,
            };
            let (one, reused, ahead) = match kept.take() {
                Some(run) if run.config == config => (run, true, None),
                _ => {
                    let mut make = || one_run(prepared, terrain, config.clone(), &settings, extra.take());
                    // A tightened attempt's companion beside it.
                    let (one, ahead) = if k > 0 {
                        accuracy::companion_beside(s.accuracy_check, &checked, make)
                    } else {
                        (make(), None)
                    };
                    (one?, false, ahead)
                }
            };
            let mut keep = |c: &ridelab_model::RunConfig| {
                let run =
                    one_run(prepared, terrain, c.clone(), &settings, None).map_err(|e| e.to_string())?;
                let read = (run.responses.clone(), run.out.stats);
                kept = Some(run);
                Ok(read)
            };
            // Only a run that may be tightened keeps its tight run.
            let tight_run: Option<accuracy::TightRun<'_>> = (escalate && k == 0).then_some(&mut keep);
            let a = accuracy::check_with(
                s.accuracy_check,
                &checked,
                &one.out.stats,
                one.stop_switches,
                &one.responses,
                k == 0,
                tight_run,
                ahead,
            );
            let steps = one.out.stats.steps;
            Ok::<_, SimulateError>((one, a, steps, reused))
        })?;
    let asm = &prepared.assembly;
    let OneRun {
        config,
        out,
        responses: responses_report,
        levels,
        compaction,
        seat_floor,
        control,
        stop_switches: _,
        wall_time_s,
    } = one;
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
    let compaction = match compaction {
        Some(Ok(report)) => Some(report),
        Some(Err(why)) => {
            warnings.push(why);
            None
        }
        None => None,
    };
    let elements = levels.into_iter().map(|l| (l.connection.clone(), l)).collect();
    let n = asm.n_dof();
    let equilibrium = (0..n).map(|i| (asm.dof_names[i].clone(), out.equilibrium.state[i])).collect();
    let internal = asm
        .state_names
        .iter()
        .enumerate()
        .map(|(j, (name, _))| (name.clone(), out.equilibrium.state[2 * n + j]))
        .collect();
    // The last attempt's tolerance (the requested one where one run sufficed).
    let tol = accuracy::escalation::tolerance_of(&config.integrator).unwrap_or_else(|| s.solver.tolerance());
    Ok(RunReport {
        compaction,
        seat_floor,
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

/// One run's results, before the accuracy check.
struct OneRun {
    config: ridelab_model::RunConfig,
    out: ridelab_model::RunSummary,
    responses: std::collections::BTreeMap<String, crate::response::ResponseReport>,
    levels: Vec<crate::element_levels::ElementLevel>,
    /// The compaction report, or why there is none (as a warning).
    compaction: Option<Result<crate::compaction::CompactionReport, String>>,
    /// The floor under the seat, for a vehicle with a seat on a body.
    seat_floor: Option<crate::seat_floor::SeatFloorReport>,
    /// What each valve of a controlled vehicle did (empty without one).
    control: std::collections::BTreeMap<String, crate::control_levels::ControlLevel>,
    stop_switches: u64,
    wall_time_s: f64,
}

/// One run with `config`: the statistics, element levels, compaction
/// meter and end-stop counter fed from it (and `extra`, if given).
fn one_run(
    prepared: &Prepared,
    terrain: Option<&ridelab_terrain::Terrain>,
    config: ridelab_model::RunConfig,
    settings: &EvaluationSettings,
    extra: Option<&mut dyn SampleSink>,
) -> Result<OneRun, SimulateError> {
    let s = &prepared.scenario;
    let asm = &prepared.assembly;
    let responses = &prepared.vehicle.responses;
    let mut stats = StreamingEvaluation::new(asm, responses, &config, s.settle_s, settings, None)?;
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
    // Only a vehicle with a seat on a body gets the floor under it.
    let floor_point = SeatFloorPoint::find(&prepared.vehicle, asm);
    let mut floor = match &floor_point {
        Some(p) => Some(SeatFloorMeter::new(p, asm, &config, s.settle_s, settings)?),
        None => None,
    };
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
        let mut with_floor;
        if let Some(f) = floor.as_mut() {
            with_floor = Tee(compaction, f);
            compaction = &mut with_floor;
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
    let (responses, _, _) = stats.finish()?;
    let seat_floor = match (floor_point, floor) {
        (Some(p), Some(f)) => Some(seat_floor_report(asm, &p, f.finish()?, &responses)),
        _ => None,
    };
    Ok(OneRun {
        seat_floor,
        control: valves.as_ref().map(crate::control_levels::ControlMeter::finish).unwrap_or_default(),
        compaction: meter.as_ref().map(|m| m.finish().map_err(|why| why.to_string())),
        levels: levels.finish()?,
        stop_switches: end_stops.as_ref().map_or(0, accuracy::EndStopSwitches::switches),
        config,
        out,
        responses,
        wall_time_s,
    })
}

/// A sink that takes nothing (where an optional sink is absent).
struct NoSink;

impl SampleSink for NoSink {
    fn push(&mut self, _t_s: f64, _y: &[f64], _dy: &[f64]) -> Result<(), RunError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::{AccuracyCheck, AccuracyEstimate};
    use crate::param_path::Edit;
    use crate::scenario::{Excitation, TerrainRequest, VehicleSource};

    /// `drum_frame.toml` on flat soil of 120 MN/m with 10 kg m (chaos: the
    /// twin differs by about 1e-1, so the check runs its tight pair), 10 s,
    /// statistics after 5 s, the check always.
    fn drum_frame() -> Prepared {
        let file = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/vehicles/drum_frame.toml");
        let s = Scenario {
            vehicle: VehicleSource::File(file),
            duration_s: 10.0,
            settle_s: 5.0,
            excitation: Excitation { eccentric_moment_kg_m: Some(10.0), frequency_hz: None },
            terrain: TerrainRequest { roughness: Some("flat".into()), ..Default::default() },
            accuracy_check: AccuracyCheck::Always,
            ..Default::default()
        };
        let edit: Edit = "connection.soil.element.*_stiffness_n_per_m=120e6".parse().unwrap();
        s.with_edits(&[edit]).unwrap().prepare().unwrap()
    }

    /// A run's results as JSON (bit for bit: shortest round-trip floats),
    /// its wall time left out.
    fn results(r: &OneRun) -> String {
        let compaction = r.compaction.as_ref().map(|c| c.as_ref().map(serde_json::to_string).ok());
        format!(
            "{:?} {} {} {:?} {:?} {} {:?}",
            r.out.stats,
            serde_json::to_string(&r.responses).unwrap(),
            serde_json::to_string(&r.levels).unwrap(),
            compaction,
            r.seat_floor.as_ref().map(|f| serde_json::to_string(f).unwrap()),
            serde_json::to_string(&r.control).unwrap(),
            (r.stop_switches, r.out.equilibrium.state.clone(), r.config.clone()),
        )
    }

    /// The estimate as JSON, its wall time left out.
    fn estimate(mut e: AccuracyEstimate) -> String {
        e.companion_wall_time_s = None;
        serde_json::to_string(&e).unwrap()
    }

    #[test]
    fn the_kept_tight_run_is_a_fresh_run_at_that_tolerance_bit_for_bit() {
        let p = drum_frame();
        let terrain = p.profile(0, 1.0).unwrap();
        let terrain = terrain.as_ref();
        let settings = EvaluationSettings::default();
        let base = p.scenario.run_config();
        let first = one_run(&p, terrain, base.clone(), &settings, None).unwrap();
        let checked = CheckedRun {
            asm: &p.assembly,
            responses: &p.vehicle.responses,
            profile: terrain,
            config: &first.config,
            settle_s: p.scenario.settle_s,
            evaluation: &settings,
            cancel: None,
            concurrent: false,
        };
        let mut kept = None;
        let mut keep = |c: &ridelab_model::RunConfig| {
            let run = one_run(&p, terrain, c.clone(), &settings, None).map_err(|e| e.to_string())?;
            let read = (run.responses.clone(), run.out.stats);
            kept = Some(run);
            Ok(read)
        };
        let check = |tight: Option<accuracy::TightRun<'_>>| {
            accuracy::check_with(
                AccuracyCheck::Always,
                &checked,
                &first.out.stats,
                first.stop_switches,
                &first.responses,
                true,
                tight,
                None,
            )
        };
        let with = check(Some(&mut keep));
        let without = check(None);
        assert!(with.tight_rtol.is_some() && with.tight_difference.is_some(), "{with:?}");
        // The check reads the same from the kept run as from its own.
        assert_eq!(estimate(with), estimate(without));
        let kept = kept.expect("the tight run was kept");
        // It is the next attempt's configuration ...
        let next = accuracy::escalation::tighter(&base.integrator).unwrap();
        assert_eq!(kept.config, ridelab_model::RunConfig { integrator: next, ..base.clone() });
        // ... and the same run as a fresh one at that tolerance.
        let fresh = one_run(&p, terrain, kept.config.clone(), &settings, None).unwrap();
        assert_eq!(results(&kept), results(&fresh));
        assert!(kept.out.stats.steps > first.out.stats.steps, "a tighter run takes more steps");
    }

    /// The check of the chaotic `drum_frame` run (companion, step
    /// companion, twin, tight pair with the kept tight run) made two runs
    /// at a time, the second on a second thread, is the check made one run
    /// after the other: the same estimate and verdict, the same kept run.
    #[test]
    fn the_check_two_runs_at_a_time_is_the_check_one_after_the_other_bit_for_bit() {
        let p = drum_frame();
        let terrain = p.profile(0, 1.0).unwrap();
        let terrain = terrain.as_ref();
        let settings = EvaluationSettings::default();
        let first = one_run(&p, terrain, p.scenario.run_config(), &settings, None).unwrap();
        let check = |concurrent: bool| {
            let checked = CheckedRun {
                asm: &p.assembly,
                responses: &p.vehicle.responses,
                profile: terrain,
                config: &first.config,
                settle_s: p.scenario.settle_s,
                evaluation: &settings,
                cancel: None,
                concurrent,
            };
            let mut kept = None;
            let mut keep = |c: &ridelab_model::RunConfig| {
                let run = one_run(&p, terrain, c.clone(), &settings, None).map_err(|e| e.to_string())?;
                let read = (run.responses.clone(), run.out.stats);
                kept = Some(run);
                Ok(read)
            };
            let e = accuracy::check_with(
                AccuracyCheck::Always,
                &checked,
                &first.out.stats,
                first.stop_switches,
                &first.responses,
                true,
                Some(&mut keep),
                None,
            );
            (estimate(e), results(&kept.expect("the tight run was kept")))
        };
        let (one_after_the_other, kept) = check(false);
        assert!(one_after_the_other.contains("initial_state_sensitive"), "{one_after_the_other}");
        assert!(one_after_the_other.contains("step_companion_difference"), "{one_after_the_other}");
        assert_eq!(check(true), (one_after_the_other, kept));
    }

    /// A tightened attempt made with its companion beside it (a second
    /// thread) is the same run, and its check with that companion the same
    /// check, as the run made alone and checked after it.
    #[test]
    fn an_attempt_with_its_companion_beside_it_is_the_attempt_checked_after_it() {
        let p = drum_frame();
        let terrain = p.profile(0, 1.0).unwrap();
        let terrain = terrain.as_ref();
        let settings = EvaluationSettings::default();
        let base = p.scenario.run_config();
        let integrator = accuracy::escalation::tighter(&base.integrator).unwrap();
        let config = ridelab_model::RunConfig { integrator, ..base };
        let checked = |concurrent: bool| CheckedRun {
            asm: &p.assembly,
            responses: &p.vehicle.responses,
            profile: terrain,
            config: &config,
            settle_s: p.scenario.settle_s,
            evaluation: &settings,
            cancel: None,
            concurrent,
        };
        let check = |run: &OneRun, concurrent: bool, ahead| {
            estimate(accuracy::check_with(
                AccuracyCheck::Always,
                &checked(concurrent),
                &run.out.stats,
                run.stop_switches,
                &run.responses,
                false,
                None,
                ahead,
            ))
        };
        let alone = one_run(&p, terrain, config.clone(), &settings, None).unwrap();
        let after = check(&alone, false, None);
        let (beside, ahead) = accuracy::companion_beside(AccuracyCheck::Always, &checked(true), || {
            one_run(&p, terrain, config.clone(), &settings, None).unwrap()
        });
        assert!(ahead.is_some(), "the companion was made beside the run");
        assert_eq!(results(&beside), results(&alone));
        assert_eq!(check(&beside, true, ahead), after);
        // Not allowed, or the check off: nothing is made ahead.
        let (_, none) = accuracy::companion_beside(AccuracyCheck::Always, &checked(false), || ());
        let (_, off) = accuracy::companion_beside(AccuracyCheck::Off, &checked(true), || ());
        assert!(none.is_none() && off.is_none());
    }

    /// `run_on` outside a rayon pool (the check's runs two at a time where
    /// two cores are there) and on a pool's thread (one after the other,
    /// as a study's point): the same report but for its wall times.
    #[test]
    fn simulate_gives_the_same_report_with_its_check_two_at_a_time_or_not() {
        let p = drum_frame();
        let report = |r: RunReport| {
            let mut j = serde_json::to_value(&r).unwrap();
            fn strip(v: &mut serde_json::Value) {
                match v {
                    serde_json::Value::Object(m) => {
                        m.retain(|k, _| !k.contains("wall_time") && k != "timing");
                        m.values_mut().for_each(strip);
                    }
                    serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
                    _ => {}
                }
            }
            strip(&mut j);
            j
        };
        let here = report(run(&p, None).unwrap());
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let on_pool = report(pool.install(|| run(&p, None)).unwrap());
        assert_eq!(here, on_pool);
        assert_eq!(here["solver"]["accuracy"]["verdict"], "initial_state_sensitive", "{here}");
    }
}
