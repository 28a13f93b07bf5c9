//! How far a run's statistics can be trusted: a global error estimate of
//! the r.m.s. and weighted r.m.s. from a companion run (issue 15).
//!
//! The integrators control the *local* error of each step
//! ([`ridelab_model::solver::Tolerance`]). How much of it reaches the
//! statistics depends on how strongly the model amplifies a perturbation
//! over the run, which no step can see. Where a unilateral contact opens
//! and closes often (a drum that jumps at its excitation frequency), the
//! amplification measured on the catalogue (`docs/accuracy.md`) reached
//! about 3e4: the default tolerance then gives statistics 10 % off.
//!
//! The estimate: the same run again with the tolerance
//! [`COMPANION_TOLERANCE_FACTOR`] times looser, and the largest relative
//! difference of a response's r.m.s. or weighted r.m.s. between the two
//! runs. Where the error scales with the tolerance this estimates the
//! looser run's error, so it over-estimates the main run's (the warning is
//! conservative); where it does not (a sensitive run below its convergent
//! tolerance) the two runs differ by about their own errors, which is what
//! the warning must catch. A difference above [`STATISTICS_TARGET`] is a
//! warning that names the estimate.
//!
//! The twin: the same run at the same tolerance, started with every
//! velocity [`TWIN_PERTURBATION`] away. A run whose statistics converge
//! with the tolerance leaves so small a perturbation where it was (twin
//! differences of 1e-6 or less, measured); a chaotic one (the drum rocking
//! or jumping aperiodically) amplifies it to its own spread, and then no
//! tolerance makes one run's statistics reproducible: each is a sample.
//! The twin also sees what the companion cannot: where the tolerance does
//! not set the steps (they are set by the largest step and the contact
//! refinement), the companion takes the same steps and differs by exactly
//! 0 even in a chaotic run. [`AccuracyVerdict`] names the case: sensitive
//! above [`SENSITIVE_TWIN_DIFFERENCE`], else limited by the tolerance
//! where the companion differs by more than the target, else within it.
//! `docs/accuracy.md`, "Chaotic regimes", has the measurements.
//!
//! When it runs ([`AccuracyCheck`]): `auto` (the default) runs the
//! companion and the twin when the run's unilateral contacts changed state more than
//! [`AUTO_SWITCH_RATE_HZ`] times per second of run (counted by the
//! integrator between its accepted steps,
//! [`SolverStats::contact_switches`]) or some step was accepted above its
//! tolerance; `always` on every run (about three times the cost); `off` never.
//! The rate threshold is a measured heuristic, not a bound: on the
//! catalogue the sensitive runs switch 60-70 times per second and the
//! others at most 7 (the preset's tyres, at 6.8 per second, are accurate
//! to 4e-5). A model that amplifies errors without switching contacts
//! that often is not checked in `auto`: use `always` for final numbers.

use crate::response::{EvaluationSettings, ResponseReport};
use crate::stream::StreamingEvaluation;
use ridelab_model::solver::{Dopri5Options, Integrator, SolverStats, Stepping, Tolerance};
use ridelab_model::vehicle::ResponseDef;
use ridelab_model::{Assembly, RunConfig};
use ridelab_terrain::Profile;
use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The accuracy the statistics are held to: a relative difference of
/// 0.5 % in a response's r.m.s. or weighted r.m.s. (issue 15's target).
pub const STATISTICS_TARGET: f64 = 0.005;

/// The companion run's tolerance (rtol and atol) in units of the main
/// run's. 4 rather than 10: at 10 the companion of an accurate run on the
/// catalogue's lift-off `hpi` case was itself 15 % off (a false warning
/// by two orders of magnitude); at 4 the estimates were within a factor
/// of 10 of the measured error on every case (`docs/accuracy.md`).
pub const COMPANION_TOLERANCE_FACTOR: f64 = 4.0;

/// `auto` checks runs whose unilateral contacts change state more often
/// than this, per second of run, Hz.
pub const AUTO_SWITCH_RATE_HZ: f64 = 10.0;

/// The twin run's start: every velocity of the main run's start plus
/// this, m/s or rad/s ([`RunConfig::initial_velocity_perturbation`]).
/// Small enough to leave a run that does not amplify it unchanged to the
/// digits reported (a damped response of order 1e-9); any chaotic regime
/// amplifies it to the size of its own spread within a few seconds.
pub const TWIN_PERTURBATION: f64 = 1e-9;

/// A twin difference above this names the run sensitive to its initial
/// state rather than limited by its tolerance: an amplification of the
/// perturbation by 1e5 or more. Measured (`docs/accuracy.md`, "Chaotic
/// regimes"): runs that converge with the tolerance gave twin differences
/// of 1e-6 or less, chaotic ones 1e-2 or more.
pub const SENSITIVE_TWIN_DIFFERENCE: f64 = 1e-4;

/// What the check concludes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccuracyVerdict {
    /// The companion agrees within the target.
    WithinTarget,
    /// The companion differs by more than the target and the twin does
    /// not: the tolerance limits the statistics; tightening it helps.
    ToleranceLimited,
    /// The twin, at the same tolerance from a start perturbed by
    /// [`TWIN_PERTURBATION`], differs about as much as the companion: the
    /// regime is sensitive to its initial state (chaotic), every tolerance
    /// gives one sample of a spread, and tightening it does not converge
    /// the statistics of one run.
    InitialStateSensitive,
}

/// When the companion run is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AccuracyCheck {
    /// Where the run switched contacts often or missed its tolerance (the
    /// module docs say when exactly).
    #[default]
    Auto,
    /// On every run.
    Always,
    /// Never.
    Off,
}

/// What the accuracy check found (`solver.accuracy` of
/// `ridelab simulate --json`, `accuracy` of each mount in `compare --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AccuracyEstimate {
    /// Whether the companion run was made.
    pub checked: bool,
    /// Why it was or was not made.
    pub reason: String,
    /// State changes of the unilateral contacts over the whole run
    /// ([`SolverStats::contact_switches`]).
    pub contact_switches: u64,
    /// `contact_switches` per second of run, Hz.
    pub contact_switch_rate_hz: f64,
    /// The companion's tolerance, if it ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_rtol: Option<f64>,
    /// The companion's absolute tolerance (state units), if it ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_atol: Option<f64>,
    /// The companion's steps, if it ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_steps: Option<u64>,
    /// The estimate: the largest relative difference of a response's
    /// r.m.s. or weighted r.m.s. between the run and its companion,
    /// dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub estimated_error: Option<f64>,
    /// Where it is largest: `response.statistic` (`rms` or `weighted_rms`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub worst: Option<String>,
    /// The target the estimate is held to ([`STATISTICS_TARGET`]).
    pub target: f64,
    /// Wall time of the companion run and of the twin if it ran, s (not reproducible).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_wall_time_s: Option<f64>,
    /// The companion's failure, if it failed (the run's results stand).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_error: Option<String>,
    /// The twin's difference, dimensionless, if it ran (only where the
    /// companion's is above the target): the largest relative difference
    /// of a response's r.m.s. or weighted r.m.s. from the run at the same
    /// tolerance started [`TWIN_PERTURBATION`] away.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_difference: Option<f64>,
    /// Where the twin's difference is largest (`response.statistic`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_worst: Option<String>,
    /// The twin's failure, if it failed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_error: Option<String>,
    /// What the check concludes, if the companion ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub verdict: Option<AccuracyVerdict>,
}

impl AccuracyEstimate {
    /// The warning to show, if the estimate or the twin's difference
    /// exceeds the target, or the companion or the twin failed.
    pub fn warning(&self) -> Option<String> {
        if let Some(e) = &self.companion_error {
            return Some(format!(
                "the accuracy check's companion run failed ({e}); the statistics are not checked"
            ));
        }
        if let Some(e) = &self.twin_error {
            return Some(format!(
                "the accuracy check's twin run (started {TWIN_PERTURBATION:e} m/s away) failed ({e}); the run may be sensitive to its initial state"
            ));
        }
        let (err, worst) = (self.estimated_error?, self.worst.as_deref().unwrap_or("?"));
        if let (Some(AccuracyVerdict::InitialStateSensitive), Some(twin)) =
            (self.verdict, self.twin_difference)
        {
            if twin <= self.target && err <= self.target {
                return None;
            }
            return Some(format!(
                "the statistics are one sample of a regime sensitive to its initial state: a twin run started {TWIN_PERTURBATION:e} m/s away differs by {:.2} % ({}), a run at {COMPANION_TOLERANCE_FACTOR}x the tolerance by {:.2} % ({worst}); a tighter tolerance does not make one run's statistics converge. Read each as a sample with a spread of that order: lengthen the run, or take the mean of an ensemble (`compare --seeds N` over terrain realisations, or a study over `initial_velocity_perturbation`; docs/accuracy.md, \"Chaotic regimes\")",
                100.0 * twin,
                self.twin_worst.as_deref().unwrap_or("?"),
                100.0 * err,
            ));
        }
        (err > self.target).then(|| {
            format!(
                "the statistics may be off by about {:.2} % (estimated: {worst} differs by that much from a run at {COMPANION_TOLERANCE_FACTOR}x the tolerance; target {:.1} %). This run amplifies local errors ({:.0} contact switches per second) and a twin from a perturbed start agrees with it, so the tolerance is what limits it: tighten --rtol/--atol (e.g. 1e-7/1e-10) until the estimate is below the target",
                100.0 * err,
                100.0 * self.target,
                self.contact_switch_rate_hz
            )
        })
    }
}

/// The companion's integrator: `integrator` with its tolerance
/// [`COMPANION_TOLERANCE_FACTOR`] times looser; None for a fixed-step run
/// (no tolerance to loosen).
pub fn companion_integrator(integrator: &Integrator) -> Option<(Integrator, Tolerance)> {
    let f = COMPANION_TOLERANCE_FACTOR;
    match *integrator {
        Integrator::Dopri5(o) => match o.stepping {
            Stepping::Adaptive { rtol, atol } => {
                let (rtol, atol) = (rtol * f, atol * f);
                let d = Dopri5Options { stepping: Stepping::Adaptive { rtol, atol }, ..o };
                Some((Integrator::Dopri5(d), Tolerance { rtol, atol }))
            }
            Stepping::Fixed(_) => None,
        },
        Integrator::Exponential(o) => o.tolerance.map(|t| {
            let t = Tolerance { rtol: t.rtol * f, atol: t.atol * f };
            (
                Integrator::Exponential(ridelab_model::solver::exprk::ExpRkOptions {
                    tolerance: Some(t),
                    ..o
                }),
                t,
            )
        }),
    }
}

/// The largest relative difference of a response's r.m.s. or weighted
/// r.m.s. between `a` and `b` (same responses), with where it is
/// (`response.statistic`). A statistic that is 0 in both is no
/// difference; 0 in one only is a difference of 1.
pub fn statistics_difference(
    a: &BTreeMap<String, ResponseReport>,
    b: &BTreeMap<String, ResponseReport>,
) -> Option<(f64, String)> {
    let rel = |x: f64, y: f64| {
        let scale = x.abs().max(y.abs());
        if scale == 0.0 {
            0.0
        } else {
            (x - y).abs() / scale
        }
    };
    let mut worst: Option<(f64, String)> = None;
    for (name, ra) in a {
        let Some(rb) = b.get(name) else { continue };
        let mut pairs = vec![("rms", ra.summary.rms, rb.summary.rms)];
        if let (Some(x), Some(y)) = (ra.weighted_rms, rb.weighted_rms) {
            pairs.push(("weighted_rms", x, y));
        }
        for (stat, x, y) in pairs {
            let d = rel(x, y);
            if worst.as_ref().is_none_or(|(w, _)| d > *w || d.is_nan()) {
                worst = Some((d, format!("{name}.{stat}")));
            }
        }
    }
    worst
}

/// What the check needs of the run it checks.
pub struct CheckedRun<'a> {
    /// The assembled vehicle.
    pub asm: &'a Assembly,
    /// Its named responses.
    pub responses: &'a [ResponseDef],
    /// The terrain (None: flat).
    pub profile: Option<&'a Profile>,
    /// The run's configuration.
    pub config: &'a RunConfig,
    /// Statistics start, s.
    pub settle_s: f64,
    /// Evaluation options.
    pub evaluation: &'a EvaluationSettings,
    /// Stops the companion (Ctrl-C).
    pub cancel: Option<Arc<AtomicBool>>,
}

/// Decides whether to check, runs the companion if so and compares its
/// statistics with the run's (`main`, with the run's solver counters
/// `stats`). Never fails: a companion that fails is recorded in the
/// estimate, and the run's results stand.
pub fn check(
    mode: AccuracyCheck,
    run: &CheckedRun<'_>,
    stats: &SolverStats,
    main: &BTreeMap<String, ResponseReport>,
) -> AccuracyEstimate {
    let contact_switches = stats.contact_switches;
    let rate = contact_switches as f64 / run.config.duration_s;
    let mut est = AccuracyEstimate {
        checked: false,
        reason: String::new(),
        contact_switches,
        contact_switch_rate_hz: rate,
        companion_rtol: None,
        companion_atol: None,
        companion_steps: None,
        estimated_error: None,
        worst: None,
        target: STATISTICS_TARGET,
        companion_wall_time_s: None,
        companion_error: None,
        twin_difference: None,
        twin_worst: None,
        twin_error: None,
        verdict: None,
    };
    let companion = companion_integrator(&run.config.integrator);
    // One decision: whether to run the companion, and why.
    let (needed, reason) = match (mode, &companion) {
        (AccuracyCheck::Off, _) => (false, "off (--accuracy-check off)".into()),
        (_, None) => (false, "not available for a fixed-step run (no tolerance to loosen)".into()),
        (AccuracyCheck::Always, _) => (true, "always (--accuracy-check always)".into()),
        (AccuracyCheck::Auto, _) if stats.unmet_steps > 0 => {
            (true, format!("auto: {} steps accepted above the tolerance", stats.unmet_steps))
        }
        (AccuracyCheck::Auto, _) if rate > AUTO_SWITCH_RATE_HZ => (true, format!(
            "auto: {rate:.1} contact switches per second (> {AUTO_SWITCH_RATE_HZ}), where runs can amplify local errors"
        )),
        (AccuracyCheck::Auto, _) => (false, format!(
            "auto: not needed ({rate:.1} contact switches per second <= {AUTO_SWITCH_RATE_HZ}, every step within tolerance); --accuracy-check always to check anyway"
        )),
    };
    est.reason = reason;
    let Some((integrator, tol)) = companion.filter(|_| needed) else { return est };
    est.checked = true;
    est.companion_rtol = Some(tol.rtol);
    est.companion_atol = Some(tol.atol);
    let config = RunConfig { integrator, ..run.config.clone() };
    let wall = std::time::Instant::now();
    let result = companion_statistics(run, &config);
    est.companion_wall_time_s = Some(wall.elapsed().as_secs_f64());
    match result {
        Ok((reports, cstats)) => {
            est.companion_steps = Some(cstats.steps);
            if let Some((d, worst)) = statistics_difference(main, &reports) {
                est.estimated_error = Some(d);
                est.worst = Some(worst);
            }
        }
        Err(e) => est.companion_error = Some(e),
    }
    twin_check(run, main, &mut est);
    est
}

/// The twin run (same tolerance, start perturbed by [`TWIN_PERTURBATION`])
/// and the verdict: sensitive where the twin differs by more than
/// [`SENSITIVE_TWIN_DIFFERENCE`], else tolerance-limited where the
/// companion differs by more than the target, else within it.
fn twin_check(run: &CheckedRun<'_>, main: &BTreeMap<String, ResponseReport>, est: &mut AccuracyEstimate) {
    let config = RunConfig {
        initial_velocity_perturbation: run.config.initial_velocity_perturbation + TWIN_PERTURBATION,
        ..run.config.clone()
    };
    let wall = std::time::Instant::now();
    match companion_statistics(run, &config) {
        Ok((reports, _)) => {
            if let Some((d, worst)) = statistics_difference(main, &reports) {
                est.twin_difference = Some(d);
                est.twin_worst = Some(worst);
            }
        }
        Err(e) => est.twin_error = Some(e),
    }
    if let Some(w) = &mut est.companion_wall_time_s {
        *w += wall.elapsed().as_secs_f64();
    }
    est.verdict = verdict(est.twin_difference, est.estimated_error, est.target);
}

/// The verdict from the twin's and the companion's differences
/// (dimensionless) and the target: sensitive where the twin differs by
/// more than [`SENSITIVE_TWIN_DIFFERENCE`], else tolerance-limited where
/// the companion differs by more than `target`, else within it; None
/// where neither difference is known.
pub fn verdict(twin: Option<f64>, companion: Option<f64>, target: f64) -> Option<AccuracyVerdict> {
    match (twin, companion) {
        (Some(t), _) if t > SENSITIVE_TWIN_DIFFERENCE => Some(AccuracyVerdict::InitialStateSensitive),
        (_, Some(e)) if e > target => Some(AccuracyVerdict::ToleranceLimited),
        (_, Some(_)) => Some(AccuracyVerdict::WithinTarget),
        _ => None,
    }
}

/// The companion run's statistics and counters.
fn companion_statistics(
    run: &CheckedRun<'_>,
    config: &RunConfig,
) -> Result<(BTreeMap<String, ResponseReport>, SolverStats), String> {
    let mut sink =
        StreamingEvaluation::new(run.asm, run.responses, config, run.settle_s, run.evaluation, None)
            .map_err(|e| e.to_string())?;
    if let Some(flag) = &run.cancel {
        sink = sink.with_cancel(flag.clone());
    }
    let out =
        ridelab_model::simulate_into(run.asm, run.profile, config, &mut sink).map_err(|e| e.to_string())?;
    let (reports, _, _) = sink.finish().map_err(|e| e.to_string())?;
    Ok((reports, out.stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_model::solver::exprk::ExpRkOptions;
    use ridelab_model::VehicleFile;
    use std::path::Path;

    const LIFTOFF: &str = include_str!("../../../../examples/vehicles/quarter_car_liftoff.toml");

    fn quarter_car() -> (VehicleFile, Assembly) {
        let v = VehicleFile::from_toml_str(LIFTOFF, Path::new("quarter_car_liftoff.toml")).unwrap();
        let asm = Assembly::new(&v, None, Path::new("quarter_car_liftoff.toml")).unwrap();
        (v, asm)
    }

    fn report(rms: f64, weighted: Option<f64>) -> ResponseReport {
        ResponseReport {
            summary: crate::ResponseSummary {
                dof: "z".into(),
                quantity: ridelab_model::vehicle::Quantity::Acceleration,
                unit: "m/s^2".into(),
                rms,
                peak: 0.0,
                mean: 0.0,
                samples: 1,
            },
            weighting: weighted.map(|_| "Wk".into()),
            weighted_rms: weighted,
            vdv: None,
            msdv: None,
            mtvv: None,
            mtvv_exponential: None,
            crest_factor: None,
            basic_method_sufficient: None,
            peaks: vec![],
            max_psd_below_4hz: None,
            psd: Default::default(),
        }
    }

    #[test]
    fn statistics_difference_is_the_worst_relative_difference_and_names_it() {
        let a = BTreeMap::from([
            ("seat".to_string(), report(1.0, Some(0.5))),
            ("pitch".to_string(), report(2.0, None)),
        ]);
        let b = BTreeMap::from([
            ("seat".to_string(), report(1.01, Some(0.49))),
            ("pitch".to_string(), report(2.0, None)),
        ]);
        let (d, worst) = statistics_difference(&a, &b).unwrap();
        // |0.5 - 0.49| / 0.5 = 0.02 beats |1 - 1.01| / 1.01.
        assert!((d - 0.02).abs() < 1e-15, "{d}");
        assert_eq!(worst, "seat.weighted_rms");
        let zero = BTreeMap::from([("seat".to_string(), report(0.0, Some(0.0)))]);
        assert_eq!(statistics_difference(&zero, &zero).unwrap().0, 0.0);
    }

    #[test]
    fn the_companion_loosens_either_integrators_tolerance_and_not_a_fixed_step() {
        let (i, t) = companion_integrator(&Integrator::dopri5(1e-6, 1e-9)).unwrap();
        assert_eq!((t.rtol, t.atol), (4e-6, 4e-9));
        assert_eq!(i, Integrator::dopri5(4e-6, 4e-9));
        let exp = Integrator::Exponential(ExpRkOptions {
            tolerance: Some(Tolerance { rtol: 1e-2, atol: 1e-5 }),
            ..Default::default()
        });
        let (i, t) = companion_integrator(&exp).unwrap();
        assert_eq!((t.rtol, t.atol), (4e-2, 4e-5));
        match i {
            Integrator::Exponential(o) => assert_eq!(o.tolerance, Some(t)),
            other => panic!("{other:?}"),
        }
        assert!(companion_integrator(&Integrator::exponential_fixed(1.0 / 256.0, 2)).is_none());
    }

    #[test]
    fn check_runs_when_asked_and_explains_when_not() {
        let (v, asm) = quarter_car();
        let config = RunConfig { duration_s: 2.0, speed_m_per_s: 15.0, ..Default::default() };
        let (lo, hi) = asm.terrain_range_m(15.0, 2.0).unwrap();
        let profile = ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap();
        let settings = EvaluationSettings::default();
        let run = CheckedRun {
            asm: &asm,
            responses: &v.responses,
            profile: Some(&profile),
            config: &config,
            settle_s: 0.5,
            evaluation: &settings,
            cancel: None,
        };
        let mut sink = StreamingEvaluation::new(&asm, &v.responses, &config, 0.5, &settings, None).unwrap();
        let out = ridelab_model::simulate_into(&asm, Some(&profile), &config, &mut sink).unwrap();
        let (main, _, _) = sink.finish().unwrap();
        // Below the auto threshold: explained, not run.
        let at = |switches| SolverStats { contact_switches: switches, ..out.stats };
        let auto = check(AccuracyCheck::Auto, &run, &at(3), &main);
        assert!(!auto.checked && auto.reason.starts_with("auto: not needed"), "{}", auto.reason);
        assert_eq!(auto.contact_switch_rate_hz, 1.5);
        assert!(auto.warning().is_none());
        // Above it: run, as with `always`; this quarter car is accurate.
        let busy = check(AccuracyCheck::Auto, &run, &at(30), &main);
        let always = check(AccuracyCheck::Always, &run, &at(3), &main);
        for e in [&busy, &always] {
            assert!(e.checked, "{}", e.reason);
            assert_eq!(e.companion_rtol, Some(4e-2));
            assert!(e.estimated_error.unwrap() < STATISTICS_TARGET, "{e:?}");
            // The twin ran and the damped car forgot its start.
            assert!(e.twin_difference.unwrap() <= 1e-6, "{e:?}");
            assert_eq!(e.verdict, Some(AccuracyVerdict::WithinTarget));
            assert!(e.warning().is_none());
        }
        assert_eq!(busy.estimated_error, always.estimated_error);
        let off = check(AccuracyCheck::Off, &run, &at(30), &main);
        assert!(!off.checked && off.estimated_error.is_none());
    }

    #[test]
    fn the_verdict_puts_sensitivity_before_the_tolerance() {
        use AccuracyVerdict::*;
        let t = STATISTICS_TARGET;
        // A twin above 1e-4 is sensitivity, whatever the companion says
        // (it can be exactly 0 where the tolerance does not set the steps).
        assert_eq!(verdict(Some(2e-2), Some(0.0), t), Some(InitialStateSensitive));
        assert_eq!(verdict(Some(2e-4), Some(0.07), t), Some(InitialStateSensitive));
        // A twin at the perturbation's own size leaves the tolerance to blame.
        assert_eq!(verdict(Some(5e-8), Some(0.02), t), Some(ToleranceLimited));
        assert_eq!(verdict(Some(5e-8), Some(0.004), t), Some(WithinTarget));
        assert_eq!(verdict(None, Some(0.02), t), Some(ToleranceLimited));
        assert_eq!(verdict(None, None, t), None);
    }

    #[test]
    fn an_estimate_above_the_target_warns_with_its_value() {
        let e = AccuracyEstimate {
            checked: true,
            reason: String::new(),
            contact_switches: 600,
            contact_switch_rate_hz: 30.0,
            companion_rtol: Some(4e-2),
            companion_atol: Some(4e-5),
            companion_steps: Some(1),
            estimated_error: Some(0.082),
            worst: Some("seat_heave.weighted_rms".into()),
            target: STATISTICS_TARGET,
            companion_wall_time_s: None,
            companion_error: None,
            twin_difference: None,
            twin_worst: None,
            twin_error: None,
            verdict: Some(AccuracyVerdict::ToleranceLimited),
        };
        let w = e.warning().unwrap();
        assert!(w.contains("about 8.20 %") && w.contains("seat_heave.weighted_rms"), "{w}");
        let fine = AccuracyEstimate { estimated_error: Some(0.004), ..e.clone() };
        assert!(fine.warning().is_none());
        let failed = AccuracyEstimate { companion_error: Some("diverged".into()), ..e.clone() };
        assert!(failed.warning().unwrap().contains("diverged"));
        // A sensitive run says so, with the twin's difference, and does not
        // advise a tighter tolerance.
        let chaotic = AccuracyEstimate {
            twin_difference: Some(0.069),
            twin_worst: Some("seat_heave.rms".into()),
            verdict: Some(AccuracyVerdict::InitialStateSensitive),
            ..e.clone()
        };
        let w = chaotic.warning().unwrap();
        assert!(w.contains("sensitive to its initial state") && w.contains("6.90 %"), "{w}");
        assert!(!w.contains("tighten"), "{w}");
        // Sensitive below the target on both counts: nothing to warn of.
        let mild = AccuracyEstimate { twin_difference: Some(0.001), estimated_error: Some(0.002), ..chaotic };
        assert!(mild.warning().is_none());
        let twin_failed = AccuracyEstimate { twin_error: Some("diverged at 3 s".into()), ..e };
        assert!(twin_failed.warning().unwrap().contains("twin run"));
    }
}
