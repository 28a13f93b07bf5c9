//! Comparing a vehicle's mount variants on the same terrain, in parallel
//! across cores, with reductions against a baseline variant and, where the
//! vehicle file carries published values (`[published]`,
//! [`ridelab_model::published`]), ours beside them.
//!
//! Every mount runs on the same terrain realisation. Runs are independent
//! and each is single-threaded, so the numbers do not depend on the number
//! of threads. A mount that fails does not take the others with it: its
//! error is kept beside the finished results and the comparison is marked
//! incomplete; so is a mount whose run was interrupted through
//! [`CompareSpec::cancel`] (Ctrl-C). Statistics are computed online
//! ([`crate::stream`]), so memory does not grow with the duration.
//!
//! The workflow `ridelab compare`: this module runs the variants
//! ([`run_mounts`], [`compare()`]); [`compare_run`] is the whole job, request
//! to typed report (calibration, seeds, spread); [`calibrate`] finds the
//! roughness scale that meets a published value; [`seeds`] gives mean and
//! spread over terrain realisations; [`compare_report`] renders the tables,
//! figures and `report.html`.

pub mod calibrate;
pub mod compare_report;
pub mod compare_run;
pub mod seeds;

use crate::accuracy::{AccuracyCheck, AccuracyEstimate, CheckedRun};
use crate::response::{EvaluationError, EvaluationSettings, ResponseReport};
use crate::stream::StreamingEvaluation;
use rayon::prelude::*;
use ridelab_model::published::{Published, ReductionStatistic};
use ridelab_model::solver::SolverStats;
use ridelab_model::vehicle::ResponseDef;
use ridelab_model::{Assembly, RunConfig, RunError, VehicleError, VehicleFile};
use ridelab_terrain::Terrain;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// What to compare.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// Mount kinds, in display order (the baseline first).
    pub mounts: Vec<String>,
    /// Run parameters shared by every mount.
    pub run: RunConfig,
    /// Statistics start, s.
    pub settle_s: f64,
    /// Evaluation options.
    pub evaluation: EvaluationSettings,
    /// Keep the response time series (for figures).
    pub keep_series: bool,
    /// With `keep_series`: keep only the samples with `t0 <= t <= t1`, s
    /// (None: the whole run, 8 bytes per sample and response).
    pub series_window_s: Option<(f64, f64)>,
    /// When set, runs stop with [`RunError::Interrupted`] (Ctrl-C).
    pub cancel: Option<Arc<AtomicBool>>,
    /// When each mount's statistics get a global error estimate from a
    /// companion run ([`crate::accuracy`]).
    pub accuracy_check: AccuracyCheck,
}

/// Errors of one mount's run.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The vehicle or mount kind is invalid.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// The run failed.
    #[error("mount `{mount}`: {source}")]
    Run {
        /// Mount kind.
        mount: String,
        /// Cause.
        source: RunError,
    },
    /// The evaluation failed.
    #[error("mount `{mount}`: {source}")]
    Evaluation {
        /// Mount kind.
        mount: String,
        /// Cause.
        source: EvaluationError,
    },
}

/// One mount's results.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MountRun {
    /// Mount kind.
    pub mount: String,
    /// Named responses with their statistics and evaluation.
    #[serde(flatten)]
    pub responses: BTreeMap<String, ResponseReport>,
    /// Integrator counters.
    pub solver: SolverStats,
    /// Warnings about the run's accuracy ([`ridelab_model::RunSummary::warnings`]
    /// and the accuracy check's).
    pub warnings: Vec<String>,
    /// The global error estimate of the statistics ([`crate::accuracy`]).
    pub accuracy: AccuracyEstimate,
    /// Wall time of the integration, s (not reproducible; excluded from comparisons of runs).
    pub wall_time_s: f64,
    /// The floor under the seat and the in-vehicle SEAT ([`crate::seat_floor`];
    /// None: the vehicle has no seat on a body).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_floor: Option<crate::seat_floor::SeatFloorReport>,
    /// Sample times, s (empty unless series were kept).
    #[serde(skip)]
    pub time_s: Vec<f64>,
    /// Response samples by response name (empty unless series were kept).
    #[serde(skip)]
    pub series: BTreeMap<String, Vec<f64>>,
    /// A controlled vehicle's valves over the c(t) figure's window, by
    /// valve (empty unless series were kept;
    /// [`crate::valve_series::VALVE_WINDOW_S`] from the settle time).
    #[serde(skip)]
    pub valves: BTreeMap<String, crate::valve_series::ValveSeries>,
}

/// Runs one mount kind, with online statistics (memory does not grow with
/// the duration, except for the kept series).
pub fn run_mount(
    vehicle: &VehicleFile,
    label: &Path,
    mount: &str,
    profile: Option<&Terrain>,
    spec: &CompareSpec,
) -> Result<MountRun, CompareError> {
    run_vehicle(vehicle, label, Some(mount), profile, spec)
}

/// As [`run_mount`], for a vehicle with or without mount variants (`mount`
/// None: the vehicle's own elements or its default variant; the result's
/// `mount` is then the default variant's name, or empty).
pub fn run_vehicle(
    vehicle: &VehicleFile,
    label: &Path,
    mount: Option<&str>,
    profile: Option<&Terrain>,
    spec: &CompareSpec,
) -> Result<MountRun, CompareError> {
    let asm = Assembly::new(vehicle, mount, label)?;
    let mount = mount.or(vehicle.mounts.as_ref().map(|m| m.default.as_str())).unwrap_or("");
    // A run at its default tolerance whose check finds it limited by the
    // tolerance is made again at tighter ones ([`crate::accuracy::escalation`]).
    let first = spec.run.integrator;
    let escalate = crate::accuracy::escalation::escalates(&first);
    // The first attempt's check's tight run, kept whole with its
    // configuration: the second attempt's run where the loop tightens.
    let mut kept: Option<(RunConfig, OneMountRun)> = None;
    let (one, accuracy) =
        crate::accuracy::escalation::until_within_target(&first, escalate, |integrator, k| {
            let cfg = RunConfig { integrator: *integrator, ..spec.run.clone() };
            let (one, reused) = match kept.take() {
                Some((c, run)) if c == cfg => (run, true),
                _ => (one_mount_run(vehicle, &asm, mount, profile, spec, &cfg)?, false),
            };
            let mut keep = |c: &RunConfig| {
                let run = one_mount_run(vehicle, &asm, mount, profile, spec, c).map_err(|e| e.to_string())?;
                let read = (run.responses.clone(), run.out.stats);
                kept = Some((c.clone(), run));
                Ok(read)
            };
            // Only a run that may be tightened keeps its tight run.
            let tight_run: Option<crate::accuracy::TightRun<'_>> = (escalate && k == 0).then_some(&mut keep);
            let checked = CheckedRun {
                asm: &asm,
                responses: &vehicle.responses,
                profile,
                config: &cfg,
                settle_s: spec.settle_s,
                evaluation: &spec.evaluation,
                cancel: spec.cancel.clone(),
                // Mounts (and studies' points) run in parallel already.
                concurrent: false,
            };
            let accuracy = crate::accuracy::check_with(
                spec.accuracy_check,
                &checked,
                &one.out.stats,
                one.stop_switches,
                &one.responses,
                k == 0,
                tight_run,
                None,
            );
            let steps = one.out.stats.steps;
            Ok::<_, CompareError>((one, accuracy, steps, reused))
        })?;
    let OneMountRun { out, responses, time_s, series, valves, seat_floor, stop_switches: _, wall_time_s } =
        one;
    let mut warnings = out.warnings;
    warnings.extend(accuracy.warning());
    Ok(MountRun {
        mount: mount.to_string(),
        responses,
        solver: out.stats,
        warnings,
        accuracy,
        wall_time_s,
        seat_floor,
        time_s,
        series,
        valves,
    })
}

/// What one run of a mount gives.
struct OneMountRun {
    /// The run's summary.
    out: ridelab_model::RunSummary,
    /// The responses' statistics.
    responses: BTreeMap<String, ResponseReport>,
    /// The kept series' times, s.
    time_s: Vec<f64>,
    /// The kept series' values, by response.
    series: BTreeMap<String, Vec<f64>>,
    /// The valves' window (kept with the series).
    valves: BTreeMap<String, crate::valve_series::ValveSeries>,
    /// The floor under the seat, for a vehicle with a seat on a body.
    seat_floor: Option<crate::seat_floor::SeatFloorReport>,
    /// The suspension seats' end-stop switches.
    stop_switches: u64,
    /// The run's wall time, s.
    wall_time_s: f64,
}

/// One run of `asm` with `cfg` (the rest of `spec`), its statistics
/// streamed.
fn one_mount_run(
    vehicle: &VehicleFile,
    asm: &Assembly,
    mount: &str,
    profile: Option<&Terrain>,
    spec: &CompareSpec,
    cfg: &RunConfig,
) -> Result<OneMountRun, CompareError> {
    let eval_err = |source| CompareError::Evaluation { mount: mount.to_string(), source };
    let keep = spec.keep_series.then(|| spec.series_window_s.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)));
    let mut sink =
        StreamingEvaluation::new(asm, &vehicle.responses, cfg, spec.settle_s, &spec.evaluation, keep)
            .map_err(eval_err)?;
    if let Some(flag) = &spec.cancel {
        sink = sink.with_cancel(flag.clone());
    }
    // Only a vehicle with a suspension seat gets the end-stop counter.
    let mut end_stops = crate::accuracy::EndStopSwitches::new(asm);
    // Only a vehicle with a seat on a body gets the floor under it.
    let floor_point = crate::seat_floor::SeatFloorPoint::find(vehicle, asm);
    let mut floor = match &floor_point {
        Some(p) => Some(
            crate::seat_floor::SeatFloorMeter::new(p, asm, cfg, spec.settle_s, &spec.evaluation)
                .map_err(eval_err)?,
        ),
        None => None,
    };
    let window = (spec.settle_s, spec.settle_s + crate::valve_series::VALVE_WINDOW_S);
    let mut valves = if spec.keep_series {
        crate::valve_series::ValveRecorder::new(asm, profile, cfg.speed_m_per_s, window)
    } else {
        None
    };
    let wall = std::time::Instant::now();
    let run = {
        let (mut none, mut none2) = (NoSink, NoSink);
        let floor_sink: &mut dyn ridelab_model::SampleSink = match floor.as_mut() {
            Some(f) => f,
            None => &mut none,
        };
        let valve_sink: &mut dyn ridelab_model::SampleSink = match valves.as_mut() {
            Some(v) => v,
            None => &mut none2,
        };
        let mut extras = crate::stream::Tee(floor_sink, valve_sink);
        let extra: &mut dyn ridelab_model::SampleSink = &mut extras;
        match end_stops.as_mut() {
            None => {
                ridelab_model::simulate_into(asm, profile, cfg, &mut crate::stream::Tee(&mut sink, extra))
            }
            Some(c) => ridelab_model::simulate_into(
                asm,
                profile,
                cfg,
                &mut crate::stream::Tee(&mut crate::stream::Tee(&mut sink, c), extra),
            ),
        }
    };
    let wall_time_s = wall.elapsed().as_secs_f64();
    let out = match run {
        Ok(out) => out,
        // The statistics failed: report their own error.
        Err(source @ RunError::Sink { .. }) => {
            return Err(match sink.finish() {
                Err(e) => eval_err(e),
                Ok(_) => CompareError::Run { mount: mount.to_string(), source },
            })
        }
        Err(source) => return Err(CompareError::Run { mount: mount.to_string(), source }),
    };
    let (responses, time_s, series) = sink.finish().map_err(eval_err)?;
    let seat_floor = match (floor_point, floor) {
        (Some(p), Some(f)) => {
            Some(crate::seat_floor::seat_floor_report(asm, &p, f.finish().map_err(eval_err)?, &responses))
        }
        _ => None,
    };
    let stop_switches = end_stops.as_ref().map_or(0, crate::accuracy::EndStopSwitches::switches);
    let valves = valves.map(crate::valve_series::ValveRecorder::finish).unwrap_or_default();
    Ok(OneMountRun { out, responses, time_s, series, valves, seat_floor, stop_switches, wall_time_s })
}

/// A sink that takes nothing (where an optional sink is absent).
struct NoSink;

impl ridelab_model::SampleSink for NoSink {
    fn push(&mut self, _t_s: f64, _y: &[f64], _dy: &[f64]) -> Result<(), RunError> {
        Ok(())
    }
}

/// Runs every mount of `spec` in parallel (rayon's global pool); results in
/// `spec.mounts` order. `on_done(mount, ok)` is called as each finishes.
pub fn run_mounts(
    vehicle: &VehicleFile,
    label: &Path,
    profile: Option<&Terrain>,
    spec: &CompareSpec,
    on_done: &(dyn Fn(&str, bool) + Sync),
) -> Vec<(String, Result<MountRun, CompareError>)> {
    // A terrain serves one thread: each mount gets its own (a whole profile
    // shared, a generated one as an empty window over the same generator).
    let terrains: Vec<Option<Terrain>> = spec.mounts.iter().map(|_| profile.cloned()).collect();
    spec.mounts
        .par_iter()
        .zip(terrains)
        .map(|(m, terrain)| {
            let r = run_mount(vehicle, label, m, terrain.as_ref(), spec);
            on_done(m, r.is_ok());
            (m.clone(), r)
        })
        .collect()
}

/// Percent reductions of one response against the baseline: `100*(1 - x/x_base)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reduction {
    /// Of the weighted r.m.s., percent.
    pub weighted_rms_percent: Option<f64>,
    /// Of the unweighted r.m.s., percent.
    pub rms_percent: f64,
    /// Of the maximum PSD below 4 Hz, percent.
    pub max_psd_below_4hz_percent: Option<f64>,
}

/// Ours against a published value for one number.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gap {
    /// ridelab's value.
    pub ours: f64,
    /// The published value.
    pub published: f64,
    /// ours - published (same unit).
    pub difference: f64,
    /// 100*(ours - published)/published, percent.
    pub relative_percent: f64,
}

impl Gap {
    fn new(ours: f64, published: f64) -> Self {
        Self {
            ours,
            published,
            difference: ours - published,
            relative_percent: 100.0 * (ours - published) / published,
        }
    }
}

/// Our reduction of one variant against another beside the published one.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReductionGap {
    /// The variant compared.
    pub mount: String,
    /// The variant it is compared against.
    pub baseline: String,
    /// Which statistic.
    pub statistic: ReductionStatistic,
    /// Response -> our percent lower against the published percent lower
    /// (percentage points in `difference`).
    pub percent: BTreeMap<String, Gap>,
}

/// The `gap` block: ours against the vehicle's published values.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gaps {
    /// mount -> response -> weighted r.m.s. gap.
    pub weighted_rms: BTreeMap<String, BTreeMap<String, Gap>>,
    /// One entry per published reduction whose two variants finished.
    pub reductions: Vec<ReductionGap>,
}

/// A response as the comparison reports it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResponseInfo {
    /// Name (the vehicle's `[[response]]`).
    pub name: String,
    /// Unit of its samples (e.g. `m/s^2`).
    pub unit: String,
    /// Its ISO 2631-1 weighting, if any.
    pub weighting: Option<String>,
}

/// A whole comparison, as reported (JSON and tables).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Comparison {
    /// Mount kinds in display order.
    pub order: Vec<String>,
    /// The vehicle's responses, in its order.
    pub responses: Vec<ResponseInfo>,
    /// Results of the mounts that finished.
    pub mounts: BTreeMap<String, MountRun>,
    /// Mounts that failed, with their error.
    pub failed: BTreeMap<String, String>,
    /// Mounts whose run was interrupted (Ctrl-C) before it finished.
    pub interrupted: Vec<String>,
    /// Every mount finished (none failed, none interrupted).
    pub complete: bool,
    /// The baseline mount of `reductions`.
    pub baseline: String,
    /// mount -> response -> reductions against `baseline`.
    pub reductions: BTreeMap<String, BTreeMap<String, Reduction>>,
    /// mount -> resonance frequencies, Hz: the PSD peaks of all responses,
    /// merged where closer than 0.15 Hz, ascending.
    pub resonances_hz: BTreeMap<String, Vec<f64>>,
    /// The vehicle's published values (absent: it carries none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub published: Option<Published>,
    /// Ours against them (absent without published values).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap: Option<Gaps>,
}

fn pct(x: f64, base: f64) -> f64 {
    100.0 * (1.0 - x / base)
}

fn resonances(run: &MountRun) -> Vec<f64> {
    let mut f: Vec<f64> =
        run.responses.values().flat_map(|r| r.peaks.iter().map(|p| p.frequency_hz)).collect();
    f.sort_by(|a, b| a.total_cmp(b));
    let mut merged: Vec<f64> = Vec::new();
    for x in f {
        match merged.last() {
            Some(&last) if x - last < 0.15 => {}
            _ => merged.push(x),
        }
    }
    merged
}

/// Builds the comparison from the per-mount results: `baseline` is the
/// mount the reductions are taken against, `responses` the vehicle's (in
/// its order), `published` its published values (gaps only with them).
pub fn compare(
    results: Vec<(String, Result<MountRun, CompareError>)>,
    baseline: &str,
    responses: &[ResponseDef],
    published: Option<&Published>,
) -> Comparison {
    let order: Vec<String> = results.iter().map(|(m, _)| m.clone()).collect();
    let mut mounts = BTreeMap::new();
    let mut failed = BTreeMap::new();
    let mut interrupted = Vec::new();
    for (m, r) in results {
        match r {
            Ok(run) => {
                mounts.insert(m, run);
            }
            Err(CompareError::Run { source: RunError::Interrupted { .. }, .. }) => interrupted.push(m),
            Err(e) => {
                failed.insert(m, e.to_string());
            }
        }
    }
    let mut reductions = BTreeMap::new();
    if let Some(base) = mounts.get(baseline) {
        for (m, run) in &mounts {
            reductions.insert(m.clone(), reductions_of(run, base));
        }
    }
    let infos = responses
        .iter()
        .map(|r| {
            let unit =
                mounts.values().find_map(|run| run.responses.get(&r.name)).map(|x| x.summary.unit.clone());
            ResponseInfo {
                name: r.name.clone(),
                unit: unit.unwrap_or_default(),
                weighting: r.weighting.clone(),
            }
        })
        .collect();
    let gap = published.map(|p| gaps(&mounts, p));
    let resonances_hz = mounts.iter().map(|(m, r)| (m.clone(), resonances(r))).collect();
    Comparison {
        order,
        responses: infos,
        complete: failed.is_empty() && interrupted.is_empty(),
        mounts,
        failed,
        interrupted,
        baseline: baseline.to_string(),
        reductions,
        resonances_hz,
        published: published.cloned(),
        gap,
    }
}

/// Every response's reductions of `run` against `base`.
fn reductions_of(run: &MountRun, base: &MountRun) -> BTreeMap<String, Reduction> {
    run.responses
        .iter()
        .filter_map(|(name, r)| {
            let b = base.responses.get(name)?;
            Some((
                name.clone(),
                Reduction {
                    weighted_rms_percent: r.weighted_rms.zip(b.weighted_rms).map(|(x, y)| pct(x, y)),
                    rms_percent: pct(r.summary.rms, b.summary.rms),
                    max_psd_below_4hz_percent: r
                        .max_psd_below_4hz
                        .zip(b.max_psd_below_4hz)
                        .map(|(x, y)| pct(x[1], y[1])),
                },
            ))
        })
        .collect()
}

/// Ours against `p` for the mounts that finished.
fn gaps(mounts: &BTreeMap<String, MountRun>, p: &Published) -> Gaps {
    let mut gap = Gaps::default();
    for (m, run) in mounts {
        let per: BTreeMap<String, Gap> = run
            .responses
            .iter()
            .filter_map(|(name, r)| {
                Some((name.clone(), Gap::new(r.weighted_rms?, p.weighted_rms_of(m, name)?)))
            })
            .collect();
        if !per.is_empty() {
            gap.weighted_rms.insert(m.clone(), per);
        }
    }
    for red in &p.reductions {
        let (Some(run), Some(base)) = (mounts.get(&red.mount), mounts.get(&red.baseline)) else { continue };
        let ours = reductions_of(run, base);
        let percent = red
            .percent
            .iter()
            .filter_map(|(name, &published)| {
                let r = ours.get(name)?;
                let x = match red.statistic {
                    ReductionStatistic::WeightedRms => r.weighted_rms_percent,
                    ReductionStatistic::MaxPsdBelow4hz => r.max_psd_below_4hz_percent,
                }?;
                Some((name.clone(), Gap::new(x, published)))
            })
            .collect();
        gap.reductions.push(ReductionGap {
            mount: red.mount.clone(),
            baseline: red.baseline.clone(),
            statistic: red.statistic,
            percent,
        });
    }
    gap
}
