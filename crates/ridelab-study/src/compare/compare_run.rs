//! The whole `compare` job as a request and a typed result: a
//! [`CompareRequest`] (a [`Scenario`] plus the variants, the baseline, the
//! seeds and the calibration; `serde` both ways) goes in, a
//! [`CompareReport`] (what `ridelab compare --json` prints and `--out`
//! writes as `comparison.json`; `Serialize` and `Deserialize`) comes out.
//!
//! The steps: check the request and the vehicle's variants; calibrate the
//! roughness scale (to the request's target, or by default to the value the
//! vehicle publishes in `published.calibrate_to` when the terrain is the
//! vehicle's own); then for each seed run every variant in parallel on the
//! same terrain ([`crate::compare::run_mounts`]) and compare
//! ([`crate::compare::compare`]); the spread over seeds
//! ([`crate::seeds::spread`]). A cancel flag stops it between and inside
//! runs; what finished is kept and the report says it is incomplete.

use crate::calibrate::{calibrate_scale, Calibration, CalibrationError, CalibrationTarget, Metric};
use crate::compare::{compare, run_mount, run_mounts, CompareSpec, Comparison};
use crate::scenario::{LoadReport, Prepared, Scenario, ScenarioError, TerrainReport};
use crate::seeds::ResponseSpread;
use ridelab_model::{Assembly, VehicleFile};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Relative tolerance of the calibration: `|m/target - 1|` below it.
pub const CALIBRATION_REL_TOL: f64 = 1e-4;

/// Most runs the calibration makes.
pub const CALIBRATION_MAX_RUNS: usize = 12;

/// Length of the time series kept for the figures, s (from the settle time).
pub const FIGURE_WINDOW_S: f64 = 5.0;

/// A comparison request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompareRequest {
    /// The vehicle, terrain and run options (its `mount` must be unset: the
    /// variants are `mounts`).
    pub scenario: Scenario,
    /// Variants to compare, in display order (None: all of the vehicle's).
    pub mounts: Option<Vec<String>>,
    /// Baseline of the reductions and the calibration (None: the vehicle's default variant).
    pub baseline: Option<String>,
    /// Terrain realisations: seeds `seed .. seed + seeds - 1` (at least 1).
    pub seeds: u64,
    /// The calibration of the roughness scale.
    pub calibration: CalibrationRequest,
    /// Keep the first seconds of the time series ([`FIGURE_WINDOW_S`]) for figures.
    pub keep_series: bool,
    /// Compare control variants (the vehicle's `[controls]`) on the one
    /// mount `control_mount` instead of mounts: the rows are these
    /// variants, the baseline the default (`passive`), and the calibration
    /// is made on the passive vehicle (docs/control.md). None: mounts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controls: Option<Vec<String>>,
    /// The mount of a comparison of `controls` (required with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_mount: Option<String>,
}

impl Default for CompareRequest {
    fn default() -> Self {
        Self {
            scenario: Scenario::default(),
            mounts: None,
            baseline: None,
            seeds: 1,
            calibration: CalibrationRequest::Published,
            keep_series: false,
            controls: None,
            control_mount: None,
        }
    }
}

/// Which calibration a comparison makes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CalibrationRequest {
    /// The vehicle's published target (`published.calibrate_to`) when the
    /// terrain's roughness is the vehicle's own; none otherwise.
    #[default]
    Published,
    /// None: the terrain as given.
    Off,
    /// The baseline's statistic to this value.
    Target(CalibrationTarget),
}

/// A calibration as made: the target, on which variant, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationPlan {
    /// What is matched.
    pub target: CalibrationTarget,
    /// The variant it is matched on.
    pub mount: String,
    /// Where the target comes from (`--calibrate`, the published value).
    pub origin: String,
}

/// The `calibration` block of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The result.
    #[serde(flatten)]
    pub result: Calibration,
    /// The variant calibrated on.
    pub mount: String,
    /// The response matched.
    pub response: String,
    /// The statistic matched.
    pub metric: Metric,
    /// Where the target comes from.
    pub origin: String,
    /// The seat the calibration ran with when the comparison runs another
    /// one (`--seat`): the vehicle's default seat, whose published value the
    /// target is, so that the ground is the same for every seat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat: Option<String>,
}

/// The `config` block of a comparison: the settings every variant ran with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareSettings {
    /// Simulated time, s.
    pub duration_s: f64,
    /// Travel speed, m/s.
    pub speed_m_per_s: f64,
    /// Output sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Statistics start, s.
    pub settle_s: f64,
    /// Relative local tolerance.
    pub rtol: f64,
    /// Absolute local tolerance (state units).
    pub atol: f64,
    /// The rotating eccentric loads.
    pub loads: Vec<LoadReport>,
    /// The terrain of the first seed, calibrated scale applied.
    pub terrain: TerrainReport,
}

/// The `seeds` block: the seeds run and the spread over them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedsReport {
    /// The terrain seeds, in order.
    pub seeds: Vec<u64>,
    /// Variant -> response -> spread over the seeds that finished.
    pub spread: BTreeMap<String, BTreeMap<String, ResponseSpread>>,
}

/// A comparison's document: the first seed's [`Comparison`] with the
/// settings, calibration, seeds and timing around it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompareReport {
    /// The ridelab version that made it.
    pub ridelab_version: String,
    /// The vehicle's name.
    pub vehicle: String,
    /// The first seed's comparison (its `complete` is false when any seed
    /// was cut short).
    #[serde(flatten)]
    pub comparison: Comparison,
    /// The settings.
    pub config: CompareSettings,
    /// The calibration made (None: none).
    pub calibration: Option<CalibrationReport>,
    /// With more than one seed: the seeds and the spread.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<SeedsReport>,
    /// Wall time of the whole comparison, s (not reproducible).
    pub wall_time_s: f64,
    /// Set when it was interrupted: by what.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interrupted_by: Option<String>,
    /// Set when it was interrupted: the seeds that finished completely.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds_completed: Option<usize>,
    /// Parameters outside their plausible ranges, the run options' and each
    /// variant's ([`plausibility_warnings`]); the runs went on with them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// The request that made it.
    pub request: CompareRequest,
    /// Each variant's simulated operator judged (comfort, health, 2002/44/EC
    /// at the request's `exposure_hours`), on the first seed's terrain.
    #[serde(default)]
    pub operator: BTreeMap<String, crate::operator::OperatorJudgement>,
    /// Every seed's comparison (the first is `comparison`); not in the document.
    #[serde(skip)]
    pub per_seed: Vec<Comparison>,
    /// The calibration plan (target, variant, origin); not in the document
    /// apart from `calibration`.
    #[serde(skip)]
    pub plan: Option<CalibrationPlan>,
}

impl CompareReport {
    /// True when every variant of every seed finished.
    pub fn is_complete(&self) -> bool {
        self.comparison.complete && self.interrupted_by.is_none()
    }
}

/// Errors of a comparison (the per-variant failures are in the report).
#[derive(Debug, thiserror::Error)]
pub enum CompareRunError {
    /// The request is invalid (bad input).
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// The vehicle has no variants to compare.
    #[error("{}: this vehicle defines no mount kinds ([mounts]); nothing to compare", label.display())]
    NoVariants {
        /// The vehicle's label.
        label: PathBuf,
    },
    /// The calibration failed.
    #[error("calibration: {0}")]
    Calibration(#[source] CalibrationError),
    /// The calibration was cancelled; nothing was compared.
    #[error("calibration interrupted; nothing compared")]
    CalibrationInterrupted,
}

/// A request checked against its vehicle: what [`run`] needs.
#[derive(Debug, Clone)]
pub struct PreparedComparison {
    /// The request.
    pub request: CompareRequest,
    /// The scenario prepared on the baseline variant.
    pub prepared: Prepared,
    /// The variants to run, in order.
    pub mounts: Vec<String>,
    /// The baseline variant.
    pub baseline: String,
    /// The calibration to make.
    pub calibration: Option<CalibrationPlan>,
    /// Parameters outside their plausible ranges ([`plausibility_warnings`]).
    pub warnings: Vec<String>,
}

/// The warnings of a comparison's parameters outside their plausible
/// ranges ([`ridelab_model::plausible`]): the run options' once
/// ([`Scenario::implausible`]), then each variant's bodies, elements and
/// loads ([`Assembly::implausible`]), a warning that holds for every
/// variant once and one that holds for some prefixed with them
/// (`` mounts `tri`, `pi`: ``), in the variants' order.
pub fn plausibility_warnings(
    scenario: &Scenario,
    vehicle: &ridelab_model::VehicleFile,
    label: &std::path::Path,
    mounts: &[String],
) -> Result<Vec<String>, ScenarioError> {
    let mut warnings = scenario.implausible();
    let mut by_warning: Vec<(String, Vec<&str>)> = Vec::new();
    for m in mounts {
        for w in Assembly::new(vehicle, Some(m), label)?.implausible() {
            match by_warning.iter_mut().find(|(x, _)| *x == w) {
                Some((_, ms)) => ms.push(m),
                None => by_warning.push((w, vec![m])),
            }
        }
    }
    for (w, ms) in by_warning {
        if ms.len() == mounts.len() {
            warnings.push(w);
        } else {
            let names: Vec<String> = ms.iter().map(|m| format!("`{m}`")).collect();
            let s = if ms.len() == 1 { "" } else { "s" };
            warnings.push(format!("mount{s} {}: {w}", names.join(", ")));
        }
    }
    Ok(warnings)
}

/// Checks a request: its scenario, the variants and baseline against the
/// vehicle's, the seeds, and chooses the calibration. Cheap: no terrain is
/// generated and nothing runs.
pub fn prepare(request: &CompareRequest) -> Result<PreparedComparison, CompareRunError> {
    if request.scenario.mount.is_some() {
        return Err(ScenarioError::field(
            "scenario.mount",
            "compare runs the variants in `mounts`; leave it unset",
        )
        .into());
    }
    request.scenario.check_run()?;
    let (vehicle, label) = request.scenario.load_vehicle()?;
    let kinds = vehicle.mount_kinds();
    if kinds.is_empty() {
        return Err(CompareRunError::NoVariants { label });
    }
    if let Some(controls) = &request.controls {
        return prepare_controls(request, controls, vehicle, label);
    }
    let mounts = request.mounts.clone().unwrap_or_else(|| kinds.clone());
    if let Some(m) = mounts.iter().find(|m| !kinds.contains(m)) {
        let reason = format!("unknown mount kind `{m}`; this vehicle has: {}", kinds.join(", "));
        return Err(ScenarioError::field("mounts", reason).into());
    }
    let baseline = request.baseline.clone().unwrap_or_else(|| kinds[0].clone());
    if !kinds.contains(&baseline) {
        let reason = format!("unknown mount kind `{baseline}`; this vehicle has: {}", kinds.join(", "));
        return Err(ScenarioError::field("baseline", reason).into());
    }
    if request.seeds == 0 {
        return Err(ScenarioError::field("seeds", "must be at least 1").into());
    }
    if request.seeds > 1 && request.scenario.terrain.csv.is_some() {
        return Err(ScenarioError::field(
            "seeds",
            "a terrain file has one realisation; drop `seeds` or `terrain.csv`",
        )
        .into());
    }
    let scenario = Scenario { mount: Some(baseline.clone()), ..request.scenario.clone() };
    let prepared = scenario.prepare_loaded(vehicle.clone(), label)?;
    let warnings = plausibility_warnings(&prepared.scenario, &vehicle, &prepared.label, &mounts)?;
    let calibration = match &request.calibration {
        CalibrationRequest::Off => None,
        CalibrationRequest::Target(t) => {
            Some(CalibrationPlan { target: t.clone(), mount: baseline.clone(), origin: "--calibrate".into() })
        }
        CalibrationRequest::Published if request.scenario.terrain.is_default_roughness() => {
            vehicle.published.as_ref().and_then(|p| p.calibration_target()).map(|(mount, response, value)| {
                CalibrationPlan {
                    target: CalibrationTarget {
                        response: response.to_string(),
                        metric: Metric::WeightedRms,
                        value,
                    },
                    mount: mount.to_string(),
                    origin: "the published value; --no-calibrate for scale 1".into(),
                }
            })
        }
        CalibrationRequest::Published => None,
    };
    Ok(PreparedComparison { request: request.clone(), prepared, mounts, baseline, calibration, warnings })
}

/// [`prepare`] of a comparison of control variants on one mount.
fn prepare_controls(
    request: &CompareRequest,
    controls: &[String],
    vehicle: VehicleFile,
    label: std::path::PathBuf,
) -> Result<PreparedComparison, CompareRunError> {
    let field = |k: &'static str, r: String| CompareRunError::from(ScenarioError::field(k, r));
    let Some(mount) = request.control_mount.clone() else {
        return Err(field("control_mount", "a comparison of controls runs on one mount; name it".into()));
    };
    let kinds = vehicle.mount_kinds();
    if !kinds.contains(&mount) {
        return Err(field(
            "control_mount",
            format!("unknown mount kind `{mount}`; this vehicle has: {}", kinds.join(", ")),
        ));
    }
    if request.scenario.control.is_some() {
        return Err(field(
            "scenario.control",
            "a comparison of controls runs the variants in `controls`; leave it unset".into(),
        ));
    }
    if request.mounts.is_some() {
        return Err(field(
            "mounts",
            "a comparison of controls runs one mount (`control_mount`); leave it unset".into(),
        ));
    }
    let ckinds = vehicle.control_kinds();
    let passive = ckinds.first().cloned().unwrap_or_else(|| ridelab_model::control::PASSIVE.to_string());
    for c in controls {
        vehicle.with_control(c, &label).map_err(|e| field("controls", e.to_string()))?;
    }
    if controls.is_empty() {
        return Err(field("controls", "names no control variant".into()));
    }
    let baseline = request.baseline.clone().unwrap_or(passive);
    if !controls.contains(&baseline) {
        return Err(field(
            "baseline",
            format!("`{baseline}` is not among the controls compared ({})", controls.join(", ")),
        ));
    }
    let mounts_request =
        CompareRequest { controls: None, control_mount: None, baseline: None, ..request.clone() };
    let mut pc = prepare(&mounts_request)?;
    pc.warnings = plausibility_warnings(
        &pc.prepared.scenario,
        &vehicle,
        &pc.prepared.label,
        std::slice::from_ref(&mount),
    )?;
    pc.request = request.clone();
    pc.mounts = controls.to_vec();
    pc.baseline = baseline;
    Ok(pc)
}

/// The runs of one seed: each mount, or each control variant on the
/// request's `control_mount`.
fn run_rows(
    pc: &PreparedComparison,
    profile: Option<&ridelab_terrain::Terrain>,
    spec: &CompareSpec,
    on_done: &(dyn Fn(&str, bool) + Sync),
) -> Vec<(String, Result<crate::compare::MountRun, crate::compare::CompareError>)> {
    use rayon::prelude::*;
    let vehicle = &pc.prepared.vehicle;
    let label = &pc.prepared.label;
    let Some(mount) = pc.request.control_mount.as_deref().filter(|_| pc.request.controls.is_some()) else {
        return run_mounts(vehicle, label, profile, spec, on_done);
    };
    // A terrain serves one thread: each row gets its own (as in `run_mounts`).
    let terrains: Vec<Option<ridelab_terrain::Terrain>> =
        pc.mounts.iter().map(|_| profile.cloned()).collect();
    pc.mounts
        .par_iter()
        .zip(terrains)
        .map(|(c, terrain)| {
            let r = vehicle
                .with_control(c, label)
                .map_err(crate::compare::CompareError::from)
                .and_then(|v| crate::compare::run_mount(&v, label, mount, terrain.as_ref(), spec));
            on_done(c, r.is_ok());
            (c.clone(), r)
        })
        .collect()
}

/// Called as each variant of each seed finishes: `(variant, ok)`.
pub type OnDone<'a> = &'a (dyn Fn(&str, bool) + Sync);

/// What a comparison reports as it goes, and how it is stopped.
#[derive(Default)]
pub struct CompareHooks<'a> {
    /// Called as each variant of each seed finishes: `(variant, ok)`.
    pub on_done: Option<OnDone<'a>>,
    /// When set, the runs stop (Ctrl-C); what finished is kept.
    pub cancel: Option<Arc<AtomicBool>>,
    /// What sets `cancel`, for the report's `interrupted_by` (default `cancelled`).
    pub cancel_cause: Option<&'a str>,
}

/// Runs a prepared comparison.
pub fn run(pc: &PreparedComparison, hooks: &CompareHooks<'_>) -> Result<CompareReport, CompareRunError> {
    let request = &pc.request;
    let s = &pc.prepared.scenario;
    let vehicle = &pc.prepared.vehicle;
    let label = &pc.prepared.label;
    let spec = CompareSpec {
        mounts: pc.mounts.clone(),
        run: s.run_config(),
        settle_s: s.settle_s,
        evaluation: Default::default(),
        keep_series: request.keep_series,
        series_window_s: Some((s.settle_s, (s.settle_s + FIGURE_WINDOW_S).min(s.duration_s))),
        cancel: hooks.cancel.clone(),
        accuracy_check: s.accuracy_check,
    };
    let cancelled = || hooks.cancel.as_ref().is_some_and(|c| c.load(Ordering::SeqCst));
    let wall = std::time::Instant::now();
    let mut calibration = None;
    let mut scale = 1.0;
    if let Some(plan) = &pc.calibration {
        let p0 = pc.prepared.profile(0, 1.0)?;
        // A published target is the default seat's: calibrate on it.
        let default_seat = s
            .seat
            .as_ref()
            .and(vehicle.seats.as_ref())
            .map(|m| m.default.clone())
            .filter(|d| s.seat.as_ref() != Some(d));
        // And on the passive vehicle (the calibration mount need not have
        // the controlled parameter).
        let on_default_seat = match (&default_seat, &s.control) {
            (None, None) => None,
            _ => {
                let seat = if default_seat.is_some() { None } else { s.seat.clone() };
                Some(crate::scenario::Scenario { seat, control: None, ..s.clone() }.load_vehicle()?.0)
            }
        };
        let calibration_vehicle = on_default_seat.as_ref().unwrap_or(vehicle);
        let single = CompareSpec { keep_series: false, ..spec.clone() };
        let t = &plan.target;
        let c = calibrate_scale(t.value, CALIBRATION_REL_TOL, CALIBRATION_MAX_RUNS, |k| {
            let p = p0.clone().map(|p| p.scaled(k)).transpose().map_err(|e| e.to_string())?;
            let r = run_mount(calibration_vehicle, label, &plan.mount, p.as_ref(), &single)
                .map_err(|e| e.to_string())?;
            t.metric_of(&r)
        })
        .map_err(|e| {
            if cancelled() {
                CompareRunError::CalibrationInterrupted
            } else {
                CompareRunError::Calibration(e)
            }
        })?;
        scale = c.scale;
        calibration = Some(CalibrationReport {
            result: c,
            mount: plan.mount.clone(),
            response: t.response.clone(),
            metric: t.metric,
            origin: plan.origin.clone(),
            seat: default_seat,
        });
    }
    let noop = |_: &str, _: bool| {};
    let on_done = hooks.on_done.unwrap_or(&noop);
    let mut per_seed: Vec<Comparison> = Vec::new();
    for k in 0..request.seeds {
        let p = pc.prepared.profile(k, scale)?;
        let results = run_rows(pc, p.as_ref(), &spec, on_done);
        per_seed.push(compare(results, &pc.baseline, &vehicle.responses, vehicle.published.as_ref()));
        if cancelled() {
            break;
        }
    }
    let interrupted = cancelled();
    let first_seed = pc.prepared.terrain.map_or(0, |t| t.seed);
    let seeds = (request.seeds > 1).then(|| SeedsReport {
        seeds: (0..request.seeds).map(|k| first_seed.wrapping_add(k)).collect(),
        spread: crate::seeds::spread(&per_seed),
    });
    let tol = s.solver.tolerance();
    let mut comparison = per_seed[0].clone();
    if interrupted {
        // Also when a later seed was cut short: the spread covers only the seeds done.
        comparison.complete = false;
    }
    let window = crate::operator::StatsWindow {
        start_s: s.settle_s,
        duration_s: s.duration_s - s.settle_s,
        sample_rate_hz: s.sample_rate_hz,
    };
    let comfort = ridelab_comfort::EvaluationOptions::default();
    let operator = comparison
        .mounts
        .iter()
        .filter_map(|(m, run)| {
            crate::operator::judge(&vehicle.responses, &run.responses, s.exposure_hours, &window, &comfort)
                .map(|j| (m.clone(), j))
        })
        .collect();
    Ok(CompareReport {
        operator,
        ridelab_version: env!("CARGO_PKG_VERSION").into(),
        vehicle: vehicle.vehicle.name.clone(),
        comparison,
        config: CompareSettings {
            duration_s: s.duration_s,
            speed_m_per_s: s.speed_m_per_s,
            sample_rate_hz: s.sample_rate_hz,
            settle_s: s.settle_s,
            rtol: tol.rtol,
            atol: tol.atol,
            loads: pc.prepared.loads_report(),
            terrain: pc.prepared.terrain_report(0, scale),
        },
        calibration,
        seeds,
        wall_time_s: wall.elapsed().as_secs_f64(),
        interrupted_by: interrupted.then(|| hooks.cancel_cause.unwrap_or("cancelled").to_string()),
        seeds_completed: interrupted.then(|| per_seed.iter().filter(|c| c.complete).count()),
        warnings: pc.warnings.clone(),
        request: request.clone(),
        per_seed,
        plan: pc.calibration.clone(),
    })
}
