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
//! Where the companion takes exactly the run's steps (the tolerance does
//! not set them: every step at the largest step or refined at a contact
//! switch), it differs by exactly 0 and measures nothing. The step
//! companion then measures instead: the run's tolerance with half its
//! largest step, which changes the steps that the largest step sets.
//!
//! The twin: the same run at the same tolerance, started with every
//! velocity [`TWIN_PERTURBATION`] away. A run whose statistics converge
//! with the tolerance leaves so small a perturbation where it was; a
//! chaotic one (the drum rocking or jumping aperiodically) amplifies it to
//! its own spread, and then no tolerance makes one run's statistics
//! reproducible: each is a sample. But at a loose tolerance a twin can
//! also take other step decisions than the run and then differs by about
//! the run's own error: so where the twin differs by more than
//! [`SENSITIVE_TWIN_DIFFERENCE`], the tight pair (the run and its twin at
//! a [`TIGHT_TOLERANCE_FACTOR`] times tighter tolerance) tells the two
//! apart. [`verdict`] names the case from the differences measured:
//! sensitive where the twin's divergence persists in the tight pair, not
//! measured where no companion measured anything, else limited by the
//! tolerance where the estimate exceeds the target, else within it.
//! `docs/accuracy.md`, "Chaotic regimes" and "Accuracy verdicts", has the
//! measurements.
//!
//! When it runs ([`AccuracyCheck`]): `auto` (the default) runs the
//! companion and the twin when the run's unilateral contacts and its
//! suspension seats' end stops changed state more than
//! [`AUTO_SWITCH_RATE_HZ`] times per second of run (the contacts counted
//! by the integrator between its accepted steps,
//! [`SolverStats::contact_switches`]; the end stops over the run's samples,
//! [`EndStopSwitches`]) or some step was accepted above its tolerance;
//! `always` on every run (about three times the cost, more where the step
//! companion or the tight pair runs); `off` never.
//! The rate threshold is a measured heuristic, not a bound: on the
//! catalogue the sensitive runs switch 60-70 times per second and the
//! others at most 7 (the preset's tyres, at 6.8 per second, are accurate
//! to 4e-5). A model that amplifies errors without switching contacts
//! that often is not checked in `auto`: use `always` for final numbers.

pub mod concurrent;
pub mod escalation;

use crate::response::{EvaluationSettings, ResponseReport};
use crate::stream::StreamingEvaluation;
use ridelab_model::assembly::Inputs;
use ridelab_model::compression::Compressions;
use ridelab_model::elements::{Element, EndStop, SuspensionSeat};
use ridelab_model::solver::{Dopri5Options, Integrator, SolverStats, Stepping, Tolerance};
use ridelab_model::vehicle::ResponseDef;
use ridelab_model::{Assembly, RunConfig, RunError, SampleSink};
use ridelab_terrain::Terrain;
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

/// The companion-vs-tight-pair factor: where the twin differs by more
/// than [`SENSITIVE_TWIN_DIFFERENCE`], the run and its twin are made again
/// at the tolerance (rtol and atol) divided by this, to tell a divergence
/// of the initial state from the tolerance's error (a twin at a loose
/// tolerance can take other step decisions than the run, and then differs
/// by about the run's own error). Measured (`docs/accuracy.md`,
/// "Accuracy verdicts"): on the preset with lift-off over 20 s the twin's
/// 4.2e-4 at the default tolerance falls to 5.2e-6 at 100x tighter; on the
/// chaotic cases it stays within a factor 7 of its value.
pub const TIGHT_TOLERANCE_FACTOR: f64 = 100.0;

/// The tightest tolerance the check's tight pair runs at: rtol 1e-10,
/// atol 1e-13 (the catalogue's reference; a run at or below it is not
/// tightened further).
pub const TIGHTEST_TOLERANCE: Tolerance = Tolerance { rtol: 1e-10, atol: 1e-13 };

/// A twin difference persists as the tolerance tightens when the tight
/// pair's is above [`SENSITIVE_TWIN_DIFFERENCE`] and at least the run's
/// twin difference divided by this (a chaotic regime's twin differences
/// are samples of its spread: within a factor 7 of each other on the
/// measured cases; an error of the tolerance shrinks with it).
pub const TWIN_SHRINK_FACTOR: f64 = 100.0;

/// What the check concludes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccuracyVerdict {
    /// A companion measured a difference within the target, and the twin
    /// does not show a divergence that persists as the tolerance tightens.
    WithinTarget,
    /// A measured difference (the companion's, or the run's against a run
    /// at a [`TIGHT_TOLERANCE_FACTOR`] times tighter tolerance) exceeds the
    /// target and the twin's divergence, if any, shrinks with the
    /// tolerance: the tolerance limits the statistics; tightening it helps.
    ToleranceLimited,
    /// The twin, from a start perturbed by [`TWIN_PERTURBATION`], differs
    /// by more than [`SENSITIVE_TWIN_DIFFERENCE`] at the run's tolerance
    /// and still at a [`TIGHT_TOLERANCE_FACTOR`] times tighter one (not
    /// shrunk by [`TWIN_SHRINK_FACTOR`] or more): the regime is sensitive
    /// to its initial state (chaotic), every tolerance gives one sample of
    /// a spread, and tightening it does not converge one run's statistics.
    InitialStateSensitive,
    /// No companion measured anything: each took exactly the run's steps
    /// (a difference of exactly 0), or failed. The reason says which. The
    /// statistics are not checked.
    NotMeasured,
}

impl AccuracyVerdict {
    /// The verdict's name in files (`within_target`, ...).
    pub fn name(self) -> &'static str {
        match self {
            AccuracyVerdict::WithinTarget => "within_target",
            AccuracyVerdict::ToleranceLimited => "tolerance_limited",
            AccuracyVerdict::InitialStateSensitive => "initial_state_sensitive",
            AccuracyVerdict::NotMeasured => "not_measured",
        }
    }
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
    /// State changes of the suspension seats' end stops over the run's
    /// samples ([`EndStopSwitches`]; 0 without a suspension seat).
    #[serde(skip_serializing_if = "is_zero", default)]
    pub end_stop_switches: u64,
    /// `contact_switches + end_stop_switches` per second of run, Hz (what
    /// `auto` compares with [`AUTO_SWITCH_RATE_HZ`]).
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
    /// The companion's difference from the run, dimensionless: the largest
    /// relative difference of a response's r.m.s. or weighted r.m.s.
    /// Exactly 0 where it took the run's steps (it then measured nothing).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_difference: Option<f64>,
    /// The step companion's largest step, s: made where the companion took
    /// the run's steps (the tolerance did not set them), at the run's
    /// tolerance with half the run's largest step.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub step_companion_max_step_s: Option<f64>,
    /// The step companion's steps, if it ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub step_companion_steps: Option<u64>,
    /// The step companion's difference from the run, dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub step_companion_difference: Option<f64>,
    /// The estimate, dimensionless: the largest difference measured of the
    /// companion's (or, where it took the run's steps, the step
    /// companion's) and, where the tight pair ran, the tight run's. None
    /// where nothing was measured.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub estimated_error: Option<f64>,
    /// Where it is largest: `response.statistic` (`rms` or `weighted_rms`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub worst: Option<String>,
    /// The target the estimate is held to ([`STATISTICS_TARGET`]).
    pub target: f64,
    /// Wall time of the check's extra runs (companions, twins), s (not reproducible).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_wall_time_s: Option<f64>,
    /// The companion's failure, if it failed (the run's results stand).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub companion_error: Option<String>,
    /// The twin's difference, dimensionless, if it ran: the largest
    /// relative difference of a response's r.m.s. or weighted r.m.s. from
    /// the run at the same tolerance started [`TWIN_PERTURBATION`] away.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_difference: Option<f64>,
    /// Where the twin's difference is largest (`response.statistic`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_worst: Option<String>,
    /// The twin's failure, if it failed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub twin_error: Option<String>,
    /// The tight pair's relative tolerance: made where the twin differs by
    /// more than [`SENSITIVE_TWIN_DIFFERENCE`], at the run's tolerance
    /// divided by [`TIGHT_TOLERANCE_FACTOR`] (not below [`TIGHTEST_TOLERANCE`]).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tight_rtol: Option<f64>,
    /// The tight pair's absolute tolerance (state units).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tight_atol: Option<f64>,
    /// The run's difference from the tight run, dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tight_difference: Option<f64>,
    /// The tight twin's difference from the tight run, dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tight_twin_difference: Option<f64>,
    /// The tight pair's failure, if one of its runs failed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub tight_error: Option<String>,
    /// What the check concludes, if it ran.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub verdict: Option<AccuracyVerdict>,
    /// The measurements the verdict follows from, in words.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub verdict_reason: Option<String>,
    /// Where the run was made again at tighter tolerances to meet the
    /// target ([`escalation`]): every attempt, the first (the requested
    /// tolerance) included; the run's results and this estimate are the
    /// last one's. Empty where one run sufficed.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub attempts: Vec<escalation::Attempt>,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl AccuracyEstimate {
    /// An estimate of a run not (yet) checked: its switch counts over
    /// `duration_s` (s) and the reason.
    pub fn unchecked(contact_switches: u64, end_stop_switches: u64, duration_s: f64, reason: String) -> Self {
        AccuracyEstimate {
            checked: false,
            reason,
            contact_switches,
            end_stop_switches,
            contact_switch_rate_hz: (contact_switches + end_stop_switches) as f64 / duration_s,
            companion_rtol: None,
            companion_atol: None,
            companion_steps: None,
            companion_difference: None,
            step_companion_max_step_s: None,
            step_companion_steps: None,
            step_companion_difference: None,
            estimated_error: None,
            worst: None,
            target: STATISTICS_TARGET,
            companion_wall_time_s: None,
            companion_error: None,
            twin_difference: None,
            twin_worst: None,
            twin_error: None,
            tight_rtol: None,
            tight_atol: None,
            tight_difference: None,
            tight_twin_difference: None,
            tight_error: None,
            verdict: None,
            verdict_reason: None,
            attempts: Vec::new(),
        }
    }

    /// True when the check ran and its verdict is not `within_target`:
    /// the estimate misses the target, nothing was measured, or the run is
    /// sensitive to its initial state (what a study marks).
    pub fn flagged(&self) -> bool {
        self.checked && self.verdict != Some(AccuracyVerdict::WithinTarget)
    }

    /// The warning to show, if the estimate or the twin's difference
    /// exceeds the target, nothing was measured, or a run of the check failed.
    pub fn warning(&self) -> Option<String> {
        if !self.checked {
            return None;
        }
        if let Some(e) = &self.twin_error {
            return Some(format!(
                "the accuracy check's twin run (started {TWIN_PERTURBATION:e} m/s away) failed ({e}); the run may be sensitive to its initial state"
            ));
        }
        let why = self.verdict_reason.as_deref().unwrap_or("?");
        let err = self.estimated_error.unwrap_or(0.0);
        let worst = self.worst.as_deref().unwrap_or("?");
        match self.verdict? {
            AccuracyVerdict::NotMeasured => Some(format!(
                "the accuracy check measured nothing: {why}; the statistics are not checked"
            )),
            AccuracyVerdict::InitialStateSensitive => {
                let twin = self.twin_difference.unwrap_or(0.0).max(self.tight_twin_difference.unwrap_or(0.0));
                if twin <= self.target && err <= self.target {
                    return None;
                }
                Some(format!(
                    "the statistics are one sample of a regime sensitive to its initial state: {why}; a tighter tolerance does not make one run's statistics converge. Read each as a sample with a spread of that order: lengthen the run, or take the mean of an ensemble (`compare --seeds N` over terrain realisations, or a study over `initial_velocity_perturbation`; docs/accuracy.md, \"Chaotic regimes\")"
                ))
            }
            AccuracyVerdict::ToleranceLimited => Some(format!(
                "the statistics may be off by about {:.2} % ({worst}; target {:.1} %): {why}. The tolerance is what limits them ({:.0} contact switches per second){}: tighten --rtol/--atol (e.g. 1e-7/1e-10) until the estimate is below the target",
                100.0 * err,
                100.0 * self.target,
                self.contact_switch_rate_hz,
                self.attempts_note()
            )),
            AccuracyVerdict::WithinTarget => None,
        }
    }

    /// `; N runs at rtol ... (the budget)` where the run was tightened
    /// ([`Self::attempts`]), else empty.
    fn attempts_note(&self) -> String {
        if self.attempts.len() < 2 {
            return String::new();
        }
        let tols: Vec<String> = self.attempts.iter().map(|a| format!("{:.0e}", a.rtol)).collect();
        format!(
            "; the run was made {} times, at rtol {} (the budget, docs/accuracy.md)",
            self.attempts.len(),
            tols.join(", ")
        )
    }
}

/// Counts the state changes of every suspension seat's end stops (none,
/// the bump stop, the top stop: each change is one switch) over a run's
/// samples, for `auto`'s trigger: a seat hitting its stops amplifies local
/// errors as a unilateral contact does, but its stops are part of one
/// force law and not a contact of the integrator's
/// ([`SolverStats::contact_switches`] does not see them). Sampled, so a
/// stop contact shorter than a sample interval can be missed.
pub struct EndStopSwitches<'a> {
    asm: &'a Assembly,
    seats: Vec<&'a SuspensionSeat>,
    compressions: Compressions,
    inputs: Inputs<'a>,
    state: Vec<Option<EndStop>>,
    delta: Vec<f64>,
    rate: Vec<f64>,
    switches: u64,
}

impl<'a> EndStopSwitches<'a> {
    /// A counter for `asm`'s suspension seats; None when it has none (the
    /// run then needs no sink).
    pub fn new(asm: &'a Assembly) -> Option<Self> {
        let (indices, seats): (Vec<usize>, Vec<&SuspensionSeat>) = asm
            .connections
            .iter()
            .enumerate()
            .filter_map(|(i, c)| match &c.element {
                Element::SuspensionSeat(s) => Some((i, s)),
                _ => None,
            })
            .unzip();
        if seats.is_empty() {
            return None;
        }
        let n = seats.len();
        Some(Self {
            asm,
            compressions: Compressions::new(asm, &indices),
            // A seat sits between bodies: no terrain input.
            inputs: Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: true },
            seats,
            state: vec![None; n],
            delta: vec![0.0; n],
            rate: vec![0.0; n],
            switches: 0,
        })
    }

    /// The switches counted so far.
    pub fn switches(&self) -> u64 {
        self.switches
    }
}

impl SampleSink for EndStopSwitches<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], _dy: &[f64]) -> Result<(), RunError> {
        self.compressions.eval(self.asm, t_s, y, &self.inputs, &mut self.delta, &mut self.rate);
        for (k, seat) in self.seats.iter().enumerate() {
            let now = seat.stop(self.delta[k], self.rate[k]).map(|s| s.0);
            if now != self.state[k] {
                // From one stop to the other is two switches (left, made).
                self.switches += if now.is_some() && self.state[k].is_some() { 2 } else { 1 };
                self.state[k] = now;
            }
        }
        Ok(())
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
    pub profile: Option<&'a Terrain>,
    /// The run's configuration.
    pub config: &'a RunConfig,
    /// Statistics start, s.
    pub settle_s: f64,
    /// Evaluation options.
    pub evaluation: &'a EvaluationSettings,
    /// Stops the companion (Ctrl-C).
    pub cancel: Option<Arc<AtomicBool>>,
    /// Whether the check may make two of its runs at once, the second on
    /// a second thread ([`concurrent`]; the same results either way): the
    /// caller's decision ([`concurrent::allowed`]).
    pub concurrent: bool,
}

/// Decides whether to check, runs the companion if so and compares its
/// statistics with the run's (`main`, with the run's solver counters
/// `stats` and the end-stop switches counted over its samples,
/// [`EndStopSwitches`]). Never fails: a companion that fails is recorded
/// in the estimate, and the run's results stand.
///
/// The runs it makes: the companion at [`COMPANION_TOLERANCE_FACTOR`]
/// times the tolerance; where that takes exactly the run's steps (a
/// difference of exactly 0: the tolerance did not set them), the step
/// companion, at the run's tolerance with half its largest step; the twin
/// ([`TWIN_PERTURBATION`]); and where the twin differs by more than
/// [`SENSITIVE_TWIN_DIFFERENCE`], the tight pair (the run and its twin at
/// the tolerance divided by [`TIGHT_TOLERANCE_FACTOR`]). [`verdict`] then
/// reads the differences.
pub fn check(
    mode: AccuracyCheck,
    run: &CheckedRun<'_>,
    stats: &SolverStats,
    end_stop_switches: u64,
    main: &BTreeMap<String, ResponseReport>,
) -> AccuracyEstimate {
    check_with(mode, run, stats, end_stop_switches, main, true, None, None)
}

/// Makes the check's tight run ([`check_with`]) for its caller, who may
/// keep the run's full results: it is the next attempt's run of
/// [`escalation::until_within_target`] (the same configuration at the
/// tolerance divided by [`TIGHT_TOLERANCE_FACTOR`] = [`escalation::ESCALATION_FACTOR`]),
/// which is then not made again. Returns the statistics and counters the
/// check reads, which must be those of [`StreamingEvaluation`] over the
/// run with `config` (as the check's own tight run computes them).
pub type TightRun<'f> =
    &'f mut dyn FnMut(&RunConfig) -> Result<(BTreeMap<String, ResponseReport>, SolverStats), String>;

/// [`check`], with the twin (and so the tight pair) only where `twin`
/// (a later attempt of [`escalation::until_within_target`] runs the
/// companions only: the first attempt's twin and tight pair showed how the
/// divergence goes with the tolerance). `tight_run`, if given, makes the
/// tight run (not its twin) in the check's stead ([`TightRun`]); the
/// estimate is the same. `ahead`, if given, is the companion already made
/// (beside the run, [`companion_beside`]); it is used where the check
/// runs and dropped where it does not. Where `run.concurrent`, the
/// companion and the twin, and the tight run and its twin, are made two at
/// a time ([`concurrent`]).
#[allow(clippy::too_many_arguments)]
pub fn check_with(
    mode: AccuracyCheck,
    run: &CheckedRun<'_>,
    stats: &SolverStats,
    end_stop_switches: u64,
    main: &BTreeMap<String, ResponseReport>,
    twin: bool,
    tight_run: Option<TightRun<'_>>,
    ahead: Option<concurrent::CheckRun>,
) -> AccuracyEstimate {
    let mut est = AccuracyEstimate::unchecked(
        stats.contact_switches,
        end_stop_switches,
        run.config.duration_s,
        String::new(),
    );
    let rate = est.contact_switch_rate_hz;
    let what = if end_stop_switches > 0 { "contact and end-stop switches" } else { "contact switches" };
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
            "auto: {rate:.1} {what} per second (> {AUTO_SWITCH_RATE_HZ}), where runs can amplify local errors"
        )),
        (AccuracyCheck::Auto, _) => (false, format!(
            "auto: not needed ({rate:.1} {what} per second <= {AUTO_SWITCH_RATE_HZ}, every step within tolerance); --accuracy-check always to check anyway"
        )),
    };
    est.reason = reason;
    let Some((integrator, tol)) = companion.filter(|_| needed) else { return est };
    est.checked = true;
    est.companion_rtol = Some(tol.rtol);
    est.companion_atol = Some(tol.atol);
    let wall = std::time::Instant::now();
    // The estimate: the companion's difference, or where it took the run's
    // steps, the step companion's.
    let mut measured: Option<(f64, String)> = None;
    let config = RunConfig { integrator, ..run.config.clone() };
    let twin_config = |config: &RunConfig| RunConfig {
        initial_velocity_perturbation: config.initial_velocity_perturbation + TWIN_PERTURBATION,
        ..config.clone()
    };
    // The companion (unless made ahead) and the twin at the run's
    // tolerance: independent runs, two at a time where allowed.
    let (companion_run, twin_run) = match (ahead, twin) {
        (Some(made), true) => (made, Some(companion_statistics(run, &twin_config(run.config)))),
        (Some(made), false) => (made, None),
        (None, true) => {
            let (c, t) =
                concurrent::beside(run, &twin_config(run.config), || companion_statistics(run, &config));
            (c, Some(t))
        }
        (None, false) => (companion_statistics(run, &config), None),
    };
    match companion_run {
        Ok((reports, cstats)) => {
            est.companion_steps = Some(cstats.steps);
            if let Some((d, worst)) = statistics_difference(main, &reports) {
                est.companion_difference = Some(d);
                if d != 0.0 {
                    measured = Some((d, worst));
                }
            }
        }
        Err(e) => est.companion_error = Some(e),
    }
    if est.companion_difference == Some(0.0) {
        if let Some(integrator) = halved_step(&run.config.integrator) {
            est.step_companion_max_step_s = max_step(&integrator);
            let config = RunConfig { integrator, ..run.config.clone() };
            match companion_statistics(run, &config) {
                Ok((reports, cstats)) => {
                    est.step_companion_steps = Some(cstats.steps);
                    if let Some((d, worst)) = statistics_difference(main, &reports) {
                        est.step_companion_difference = Some(d);
                        if d != 0.0 {
                            measured = Some((d, worst));
                        }
                    }
                }
                Err(e) => est.companion_error = Some(format!("the step companion: {e}")),
            }
        }
    }
    if let Some((d, w)) = &measured {
        est.estimated_error = Some(*d);
        est.worst = Some(w.clone());
    }
    match twin_run {
        None => {}
        Some(Ok((reports, _))) => {
            if let Some((d, worst)) = statistics_difference(main, &reports) {
                est.twin_difference = Some(d);
                est.twin_worst = Some(worst);
            }
        }
        Some(Err(e)) => est.twin_error = Some(e),
    }
    // The tight pair, where the twin differs: is it the initial state or
    // the tolerance?
    if est.twin_difference.is_some_and(|d| d > SENSITIVE_TWIN_DIFFERENCE) {
        if let Some((integrator, t)) = tightened(&run.config.integrator) {
            est.tight_rtol = Some(t.rtol);
            est.tight_atol = Some(t.atol);
            let tight = RunConfig { integrator, ..run.config.clone() };
            // The tight run here, its twin beside it where allowed.
            let (first, second) = concurrent::beside(run, &twin_config(&tight), || match tight_run {
                Some(f) => f(&tight),
                None => companion_statistics(run, &tight),
            });
            let pair = first.and_then(|(a, _)| Ok((a, second?.0)));
            match pair {
                Ok((a, b)) => {
                    if let Some((d, worst)) = statistics_difference(main, &a) {
                        est.tight_difference = Some(d);
                        if measured.as_ref().is_none_or(|(m, _)| d > *m) {
                            est.estimated_error = Some(d);
                            est.worst = Some(worst);
                        }
                    }
                    est.tight_twin_difference = statistics_difference(&a, &b).map(|(d, _)| d);
                }
                Err(e) => est.tight_error = Some(e),
            }
        }
    }
    est.companion_wall_time_s = Some(wall.elapsed().as_secs_f64());
    let (v, why) = verdict(&est);
    est.verdict = Some(v);
    est.verdict_reason = Some(why);
    est
}

/// `here()` (the run to be checked) and, beside it where `run.concurrent`
/// and `mode` is not `off`, that run's companion ([`companion_integrator`]
/// of `run.config`), made ahead for [`check_with`] (its `ahead`): a
/// tightened attempt of [`escalation::until_within_target`], whose check
/// runs the companion whatever the run gives (its attempt before was
/// checked). Where `auto` then finds no check needed, the companion is
/// dropped and the estimate is the one without it. None where it was not made.
pub fn companion_beside<T>(
    mode: AccuracyCheck,
    run: &CheckedRun<'_>,
    here: impl FnOnce() -> T,
) -> (T, Option<concurrent::CheckRun>) {
    let companion =
        companion_integrator(&run.config.integrator).filter(|_| run.concurrent && mode != AccuracyCheck::Off);
    match companion {
        Some((integrator, _)) => {
            let config = RunConfig { integrator, ..run.config.clone() };
            let (out, made) = concurrent::beside(run, &config, here);
            (out, Some(made))
        }
        None => (here(), None),
    }
}

/// The verdict and the measurements it follows from, in words, from the
/// differences recorded in `est` (dimensionless), in this order:
/// - `initial_state_sensitive` where the twin differs by more than
///   [`SENSITIVE_TWIN_DIFFERENCE`] and the tight pair's twin still does,
///   not shrunk by [`TWIN_SHRINK_FACTOR`] or more (or where the run is
///   already at [`TIGHTEST_TOLERANCE`], so there is no tighter pair);
/// - `not_measured` where no companion measured a difference (each took
///   exactly the run's steps, or failed) and no tight run did;
/// - `tolerance_limited` where the estimate exceeds the target;
/// - `within_target` otherwise.
pub fn verdict(est: &AccuracyEstimate) -> (AccuracyVerdict, String) {
    let sci = |d: f64| format!("{d:.2e}");
    let twin = est.twin_difference;
    let tol = match (est.companion_rtol, est.companion_atol) {
        (Some(r), Some(a)) => format!(
            "rtol {}, atol {}",
            sci(r / COMPANION_TOLERANCE_FACTOR),
            sci(a / COMPANION_TOLERANCE_FACTOR)
        ),
        _ => "the run's tolerance".into(),
    };
    if let Some(t) = twin.filter(|&t| t > SENSITIVE_TWIN_DIFFERENCE) {
        let twin_at = format!("a twin started {TWIN_PERTURBATION:e} m/s away differs by {} at {tol}", sci(t));
        match (est.tight_twin_difference, est.tight_rtol) {
            (Some(tt), Some(r)) if tt > SENSITIVE_TWIN_DIFFERENCE && tt * TWIN_SHRINK_FACTOR >= t => {
                return (
                    AccuracyVerdict::InitialStateSensitive,
                    format!(
                        "{twin_at} and by {} at a {TIGHT_TOLERANCE_FACTOR}x tighter tolerance (rtol {}): the divergence does not shrink with the tolerance",
                        sci(tt),
                        sci(r)
                    ),
                )
            }
            (None, None) if est.tight_error.is_none() => {
                return (
                    AccuracyVerdict::InitialStateSensitive,
                    format!("{twin_at}, the tightest tolerance checked (rtol {}): there is no tighter one to compare with", sci(TIGHTEST_TOLERANCE.rtol)),
                )
            }
            _ => {}
        }
    }
    let tight = match (est.tight_difference, est.tight_twin_difference, est.tight_rtol) {
        (Some(d), Some(tt), Some(r)) => format!(
            "; the twin's {} at the run's tolerance is the tolerance's error, not the initial state's: at a {TIGHT_TOLERANCE_FACTOR}x tighter tolerance (rtol {}) the twin differs by {} and the run differs from that tighter run by {}",
            sci(twin.unwrap_or(0.0)),
            sci(r),
            sci(tt),
            sci(d)
        ),
        _ => String::new(),
    };
    let mut failed =
        est.tight_error.as_ref().map_or(String::new(), |e| format!("; the tighter pair failed ({e})"));
    if let (Some(e), Some(_)) = (&est.companion_error, est.estimated_error) {
        failed.push_str(&format!("; the companion run failed ({e})"));
    }
    let Some(e) = est.estimated_error else {
        let why = match (&est.companion_error, est.companion_difference, est.step_companion_difference) {
            (Some(err), _, _) => format!("the companion run failed ({err})"),
            (None, Some(_), Some(_)) => format!(
                "the companion at {COMPANION_TOLERANCE_FACTOR}x the tolerance and the step companion (largest step halved) both took exactly the run's steps (differences of exactly 0)"
            ),
            (None, Some(_), None) => format!(
                "the companion at {COMPANION_TOLERANCE_FACTOR}x the tolerance took exactly the run's {} steps (a difference of exactly 0: the tolerance does not set them), and the largest step cannot be halved",
                est.companion_steps.unwrap_or(0)
            ),
            _ => "no companion difference".into(),
        };
        return (AccuracyVerdict::NotMeasured, format!("{why}{failed}"));
    };
    let by = if est.tight_difference == Some(e) {
        format!("the run differs by {} from a run at a {TIGHT_TOLERANCE_FACTOR}x tighter tolerance", sci(e))
    } else if est.step_companion_difference == Some(e) {
        format!(
            "the companion at {COMPANION_TOLERANCE_FACTOR}x the tolerance took exactly the run's steps; a step companion with half the largest step ({} s) differs by {}",
            est.step_companion_max_step_s.map_or("?".into(), sci),
            sci(e)
        )
    } else {
        format!("a companion at {COMPANION_TOLERANCE_FACTOR}x the tolerance differs by {}", sci(e))
    };
    let twin_note = match twin {
        Some(t) if tight.is_empty() => {
            format!("; a twin started {TWIN_PERTURBATION:e} m/s away differs by {}", sci(t))
        }
        _ => String::new(),
    };
    if e > est.target {
        (
            AccuracyVerdict::ToleranceLimited,
            format!("{by} (target {}){tight}{twin_note}{failed}", sci(est.target)),
        )
    } else {
        (
            AccuracyVerdict::WithinTarget,
            format!("{by}, within the target {}{tight}{twin_note}{failed}", sci(est.target)),
        )
    }
}

/// `integrator` with its largest step halved (the step companion); None
/// where it has no finite largest step or no tolerance.
fn halved_step(integrator: &Integrator) -> Option<Integrator> {
    match *integrator {
        Integrator::Dopri5(o)
            if o.max_step_s.is_finite() && matches!(o.stepping, Stepping::Adaptive { .. }) =>
        {
            Some(Integrator::Dopri5(Dopri5Options { max_step_s: 0.5 * o.max_step_s, ..o }))
        }
        Integrator::Exponential(o) if o.tolerance.is_some() => {
            Some(Integrator::Exponential(ridelab_model::solver::exprk::ExpRkOptions {
                max_step_s: 0.5 * o.max_step_s,
                ..o
            }))
        }
        _ => None,
    }
}

/// The largest step of `integrator`, s.
fn max_step(integrator: &Integrator) -> Option<f64> {
    match integrator {
        Integrator::Dopri5(o) => Some(o.max_step_s),
        Integrator::Exponential(o) => Some(o.max_step_s),
    }
}

/// `integrator` with its tolerance divided by [`TIGHT_TOLERANCE_FACTOR`],
/// not below [`TIGHTEST_TOLERANCE`], with the tolerance used; None where it
/// has no tolerance or is at the tightest already.
pub fn tightened(integrator: &Integrator) -> Option<(Integrator, Tolerance)> {
    let tight = |t: Tolerance| {
        let u = Tolerance {
            rtol: (t.rtol / TIGHT_TOLERANCE_FACTOR).max(TIGHTEST_TOLERANCE.rtol),
            atol: (t.atol / TIGHT_TOLERANCE_FACTOR).max(TIGHTEST_TOLERANCE.atol),
        };
        (u.rtol < t.rtol || u.atol < t.atol).then_some(u)
    };
    match *integrator {
        Integrator::Dopri5(o) => match o.stepping {
            Stepping::Adaptive { rtol, atol } => tight(Tolerance { rtol, atol }).map(|t| {
                let d = Dopri5Options { stepping: Stepping::Adaptive { rtol: t.rtol, atol: t.atol }, ..o };
                (Integrator::Dopri5(d), t)
            }),
            Stepping::Fixed(_) => None,
        },
        Integrator::Exponential(o) => o.tolerance.and_then(tight).map(|t| {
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

    /// A 2 s run of the lift-off quarter car at 15 m/s with online
    /// statistics from 0.5 s: `f` gets the run as the check sees it, the
    /// solver's statistics and the run's responses.
    fn with_quarter_car_run(f: impl FnOnce(&CheckedRun, &SolverStats, &BTreeMap<String, ResponseReport>)) {
        let (v, asm) = quarter_car();
        let config = RunConfig { duration_s: 2.0, speed_m_per_s: 15.0, ..Default::default() };
        let (lo, hi) = asm.terrain_range_m(15.0, 2.0).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let settings = EvaluationSettings::default();
        let run = CheckedRun {
            asm: &asm,
            responses: &v.responses,
            profile: Some(&profile),
            config: &config,
            settle_s: 0.5,
            evaluation: &settings,
            cancel: None,
            concurrent: false,
        };
        let mut sink = StreamingEvaluation::new(&asm, &v.responses, &config, 0.5, &settings, None).unwrap();
        let out = ridelab_model::simulate_into(&asm, Some(&profile), &config, &mut sink).unwrap();
        let (main, _, _) = sink.finish().unwrap();
        f(&run, &out.stats, &main);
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
        with_quarter_car_run(|run, stats, main| {
            // Below the auto threshold: explained, not run.
            let at = |switches| SolverStats { contact_switches: switches, ..*stats };
            let auto = check(AccuracyCheck::Auto, run, &at(3), 0, main);
            assert!(!auto.checked && auto.reason.starts_with("auto: not needed"), "{}", auto.reason);
            assert_eq!(auto.contact_switch_rate_hz, 1.5);
            assert!(auto.warning().is_none() && !auto.flagged());
            // Above it: run, as with `always`; this quarter car is accurate.
            let busy = check(AccuracyCheck::Auto, run, &at(30), 0, main);
            let always = check(AccuracyCheck::Always, run, &at(3), 0, main);
            for e in [&busy, &always] {
                assert!(e.checked, "{}", e.reason);
                assert_eq!(e.companion_rtol, Some(4e-2));
                assert!(e.estimated_error.unwrap() < STATISTICS_TARGET, "{e:?}");
                // The twin ran and the damped car forgot its start: no tight pair.
                assert!(e.twin_difference.unwrap() <= 1e-6, "{e:?}");
                assert!(e.tight_rtol.is_none(), "{e:?}");
                assert_eq!(e.verdict, Some(AccuracyVerdict::WithinTarget));
                assert!(e.verdict_reason.as_deref().unwrap().contains("within the target"), "{e:?}");
                assert!(e.warning().is_none() && !e.flagged());
            }
            assert_eq!(busy.estimated_error, always.estimated_error);
            let off = check(AccuracyCheck::Off, run, &at(30), 0, main);
            assert!(!off.checked && off.estimated_error.is_none());
        });
    }

    /// A suspension seat's end stops are unilateral too: their switches
    /// count for `auto` as the integrator's contact switches do.
    #[test]
    fn end_stop_switches_count_for_auto() {
        with_quarter_car_run(|run, stats, main| {
            let stats = SolverStats { contact_switches: 3, ..*stats };
            let e = check(AccuracyCheck::Auto, run, &stats, 30, main);
            assert!(e.checked, "{}", e.reason);
            assert_eq!((e.contact_switches, e.end_stop_switches), (3, 30));
            assert_eq!(e.contact_switch_rate_hz, 16.5);
            assert!(e.reason.contains("contact and end-stop switches"), "{}", e.reason);
        });
    }

    fn estimate() -> AccuracyEstimate {
        AccuracyEstimate {
            checked: true,
            companion_rtol: Some(4e-2),
            companion_atol: Some(4e-5),
            companion_steps: Some(1),
            ..AccuracyEstimate::unchecked(600, 0, 20.0, String::new())
        }
    }

    #[test]
    fn the_verdict_follows_from_what_was_measured() {
        use AccuracyVerdict::*;
        let with = |f: &dyn Fn(&mut AccuracyEstimate)| {
            let mut e = estimate();
            f(&mut e);
            verdict(&e)
        };
        // The companion measured: within or above the target.
        let (v, why) = with(&|e| {
            e.companion_difference = Some(0.004);
            e.estimated_error = Some(0.004);
            e.twin_difference = Some(5e-8);
        });
        assert_eq!(v, WithinTarget, "{why}");
        let (v, _) = with(&|e| {
            e.companion_difference = Some(0.02);
            e.estimated_error = Some(0.02);
            e.twin_difference = Some(5e-8);
        });
        assert_eq!(v, ToleranceLimited);
        // The companion took the run's steps and nothing else measured.
        let (v, why) = with(&|e| {
            e.companion_difference = Some(0.0);
            e.twin_difference = Some(5e-8);
        });
        assert_eq!(v, NotMeasured);
        assert!(why.contains("exactly the run's 1 steps"), "{why}");
        let (v, why) = with(&|e| e.companion_error = Some("diverged".into()));
        assert_eq!((v, why.contains("diverged")), (NotMeasured, true), "{why}");
        // A twin above 1e-4 whose divergence persists at a tighter
        // tolerance is sensitivity, whatever the companion says.
        let sensitive = |e: &mut AccuracyEstimate| {
            e.companion_difference = Some(0.0);
            e.twin_difference = Some(2e-2);
            e.tight_rtol = Some(1e-4);
            e.tight_atol = Some(1e-7);
            e.tight_difference = Some(0.03);
            e.estimated_error = Some(0.03);
            e.tight_twin_difference = Some(1e-2);
        };
        assert_eq!(with(&sensitive).0, InitialStateSensitive);
        // One that shrinks with the tolerance is the tolerance's error.
        let (v, why) = with(&|e| {
            sensitive(e);
            e.twin_difference = Some(4.2e-4);
            e.tight_twin_difference = Some(5.2e-6);
        });
        assert_eq!(v, ToleranceLimited, "{why}");
        assert!(why.contains("is the tolerance's error"), "{why}");
        // Above 1e-4 at both but shrunk by more than 100x: the tolerance's.
        let (v, _) = with(&|e| {
            sensitive(e);
            e.twin_difference = Some(0.3);
            e.tight_twin_difference = Some(2e-3);
        });
        assert_eq!(v, ToleranceLimited);
        // A twin above 1e-4 without its tight pair (it failed) is not
        // called sensitive.
        let (v, why) = with(&|e| {
            e.companion_difference = Some(0.02);
            e.estimated_error = Some(0.02);
            e.twin_difference = Some(2e-2);
            e.tight_rtol = Some(1e-4);
            e.tight_error = Some("diverged".into());
        });
        assert_eq!(v, ToleranceLimited, "{why}");
        assert!(why.contains("the tighter pair failed"), "{why}");
    }

    #[test]
    fn each_verdict_warns_with_what_it_measured() {
        let e = AccuracyEstimate {
            companion_difference: Some(0.082),
            estimated_error: Some(0.082),
            worst: Some("seat_heave.weighted_rms".into()),
            twin_difference: Some(5e-8),
            ..estimate()
        };
        let with_verdict = |e: AccuracyEstimate| {
            let (v, why) = verdict(&e);
            AccuracyEstimate { verdict: Some(v), verdict_reason: Some(why), ..e }
        };
        let limited = with_verdict(e.clone());
        assert!(limited.flagged());
        let w = limited.warning().unwrap();
        assert!(
            w.contains("about 8.20 %") && w.contains("seat_heave.weighted_rms") && w.contains("tighten"),
            "{w}"
        );
        let fine = with_verdict(AccuracyEstimate {
            estimated_error: Some(0.004),
            companion_difference: Some(0.004),
            ..e.clone()
        });
        assert!(fine.warning().is_none() && !fine.flagged());
        let nothing = with_verdict(AccuracyEstimate {
            estimated_error: None,
            worst: None,
            companion_difference: Some(0.0),
            ..e.clone()
        });
        assert_eq!(nothing.verdict, Some(AccuracyVerdict::NotMeasured));
        let w = nothing.warning().unwrap();
        assert!(w.contains("measured nothing") && w.contains("not checked"), "{w}");
        assert!(nothing.flagged());
        // A sensitive run says so, with the twins' differences, and does
        // not advise a tighter tolerance.
        let chaotic = with_verdict(AccuracyEstimate {
            twin_difference: Some(0.069),
            twin_worst: Some("seat_heave.rms".into()),
            tight_rtol: Some(1e-4),
            tight_atol: Some(1e-7),
            tight_difference: Some(0.05),
            tight_twin_difference: Some(0.049),
            ..e.clone()
        });
        assert_eq!(chaotic.verdict, Some(AccuracyVerdict::InitialStateSensitive));
        let w = chaotic.warning().unwrap();
        assert!(
            w.contains("sensitive to its initial state") && w.contains("6.90e-2") && w.contains("4.90e-2"),
            "{w}"
        );
        assert!(!w.contains("tighten"), "{w}");
        // Sensitive below the target on both counts: nothing to warn of.
        let mild = AccuracyEstimate {
            twin_difference: Some(0.001),
            tight_twin_difference: Some(0.001),
            estimated_error: Some(0.002),
            ..chaotic
        };
        assert!(mild.warning().is_none());
        let twin_failed = AccuracyEstimate { twin_error: Some("diverged at 3 s".into()), ..limited };
        assert!(twin_failed.warning().unwrap().contains("twin run"));
    }
}
