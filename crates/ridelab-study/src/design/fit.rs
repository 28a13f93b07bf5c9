//! Least-squares fitting of parameters to targets: Levenberg-Marquardt
//! (Marquardt 1963, with the diagonal scaling of `J^T J`) on the parameters
//! scaled to `[0, 1]` on their scales, residuals `value_k/target_k - 1`.
//!
//! Each iteration evaluates the Jacobian by forward differences (step
//! [`FD_STEP`] in the unit cube, backwards at the upper bound), its `d`
//! runs in parallel, then trial steps until one lowers the residual: the
//! pieces of [`crate::fit::lm`] (the one damping rule and damped step of
//! both fits), over this study's points, which a resumed study replays
//! from its journal in the order they are asked for. At the end, the standard errors
//! of the parameters come from the Jacobian at the best point:
//! `cov = s^2 (J^T J)^-1` with `s^2 = |r|^2/(m - d)` for `m` targets and `d`
//! parameters (only when `m > d`: with as many targets as parameters the
//! fit is exact and the spread is not estimable), converted from the unit
//! cube to each parameter's unit.

use super::{summarise, Point, RunOptions, Study, StudyError, StudyReport};
use crate::fit::lm::{self, sum_sq};
use faer::linalg::solvers::Solve;
use faer::Mat;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::sync::atomic::Ordering;
use std::sync::Mutex;

/// Forward-difference step of the Jacobian, in the unit cube.
pub const FD_STEP: f64 = 1e-3;

/// What a fit found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Objective (`response.metric`) -> value, target and relative residual at the best point.
    pub residuals: BTreeMap<String, FitResidual>,
    /// Root mean square of the relative residuals at the best point.
    pub rms_relative_residual: f64,
    /// Parameter path -> standard error, in its unit (None: not estimable, `m <= d`, or a singular Jacobian).
    pub standard_errors: Option<BTreeMap<String, f64>>,
    /// Accepted steps.
    pub iterations: usize,
    /// Why it stopped.
    pub stopped: String,
}

/// One target at the best point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitResidual {
    /// The value reached.
    pub value: f64,
    /// The target.
    pub target: f64,
    /// `value/target - 1`.
    pub relative: f64,
}

/// Runs points in order of request, reusing resumed ones.
struct Evaluator<'a> {
    study: &'a Study,
    opts: &'a RunOptions<'a>,
    points: Vec<Point>,
    /// Set when a resumed point is not the one asked for at its index;
    /// nothing runs after that.
    replay_error: Mutex<Option<StudyError>>,
}

impl Evaluator<'_> {
    /// The points of `batch` (unit-cube positions), run in parallel, indexed in order.
    fn run(&mut self, batch: &[Vec<f64>]) -> Vec<Point> {
        let f = &self.study.file;
        let base = self.points.len();
        let out: Vec<Point> = batch
            .par_iter()
            .enumerate()
            .map(|(k, u)| {
                let values: Vec<Value> =
                    u.iter().zip(&f.parameter).map(|(u, p)| Value::from(p.at(*u))).collect();
                let index = base + k;
                if let Some(p) = self.opts.done.iter().find(|p| p.index == index) {
                    if p.parameters == self.study.parameters_of(&values) {
                        return p.clone();
                    }
                    self.replay_error.lock().expect("replay").get_or_insert(StudyError::Replayed { index });
                }
                if self.replay_error.lock().expect("replay").is_some() {
                    return Point::pending(index, &[], "cancelled");
                }
                let p = self.study.evaluate(index, &values);
                if let Some(cb) = self.opts.on_point {
                    cb(&p);
                }
                p
            })
            .collect();
        self.points.extend(out.iter().cloned());
        out
    }

    fn cancelled(&self) -> bool {
        self.opts.cancel.as_ref().is_some_and(|c| c.load(Ordering::SeqCst))
            || self.replay_error.lock().expect("replay").is_some()
    }
}

/// The relative residuals of a point (None: the run failed or lacks a quantity).
fn residuals(study: &Study, p: &Point) -> Option<Vec<f64>> {
    if !p.ok() {
        return None;
    }
    study
        .file
        .objective
        .iter()
        .map(|o| p.value(&o.quantity).map(|v| v / o.target.expect("checked") - 1.0))
        .collect()
}

/// `J` (m x d) by forward differences (step [`FD_STEP`]) around `u` with
/// residuals `r0`, its `d` points one batch of the evaluator.
fn jacobian(ev: &mut Evaluator<'_>, u: &[f64], r0: &[f64]) -> Option<Mat<f64>> {
    lm::forward_jacobian(u, r0, FD_STEP, |batch| {
        let pts = ev.run(batch);
        pts.iter().map(|p| residuals(ev.study, p)).collect()
    })
}

/// The trial runs of one damped step: one point a batch, while the
/// budget holds and nothing cancelled.
struct StudyTrials<'e, 'a> {
    ev: &'e mut Evaluator<'a>,
    max_runs: usize,
}

impl lm::Trials for StudyTrials<'_, '_> {
    fn may_run(&mut self) -> bool {
        self.ev.points.len() < self.max_runs && !self.ev.cancelled()
    }

    fn residuals(&mut self, u: &[f64]) -> Option<Vec<f64>> {
        let p = self.ev.run(std::slice::from_ref(&u.to_vec()));
        residuals(self.ev.study, &p[0])
    }
}

/// Runs a fit; refuses resumed points that are not the ones it asks for
/// ([`StudyError::Replayed`]).
pub fn fit(study: &Study, opts: &RunOptions<'_>) -> Result<StudyReport, StudyError> {
    let mut ev = Evaluator { study, opts, points: Vec::new(), replay_error: Mutex::new(None) };
    let report = fit_with(&mut ev);
    match ev.replay_error.into_inner().expect("replay") {
        Some(e) => Err(e),
        None => Ok(report),
    }
}

fn fit_with(ev: &mut Evaluator<'_>) -> StudyReport {
    let study = ev.study;
    let f = &study.file;
    let d = f.parameter.len();
    let max_runs = f.study.max_runs.unwrap_or(60);
    let mut u: Vec<f64> = f.parameter.iter().map(|p| p.initial.map_or(0.5, |x| p.unit_of(x))).collect();
    let first = ev.run(std::slice::from_ref(&u));
    let Some(mut r) = residuals(study, &first[0]) else {
        let mut rep = summarise(study, std::mem::take(&mut ev.points), 1, None);
        rep.note = Some("the starting point's run failed; nothing to fit from".into());
        return rep;
    };
    let (mut best_index, mut damping, mut iterations) = (0usize, lm::Damping::default(), 0usize);
    let mut stopped = format!("the run budget (max_runs = {max_runs})");
    let mut jac: Option<(Vec<f64>, Mat<f64>)> = None;
    while ev.points.len() + d < max_runs && !ev.cancelled() {
        let Some(j) = jacobian(ev, &u, &r) else {
            stopped = "a run of the Jacobian failed".into();
            break;
        };
        let (jtj, g) = lm::normal_equations(&j, &r);
        jac = Some((u.clone(), j.clone()));
        let mut trials = StudyTrials { ev, max_runs };
        match lm::damped_step(&jtj, &g, &mut u, &mut r, &mut damping, &mut trials) {
            lm::Step::Accepted { converged } => {
                // The accepted trial is the last point run.
                best_index = ev.points.last().expect("a trial ran").index;
                iterations += 1;
                if converged {
                    stopped = "converged (the step no longer reduces the residual)".into();
                    break;
                }
            }
            lm::Step::Stalled => {
                stopped = "converged (no step reduces the residual)".into();
                break;
            }
            // The budget or a cancel cut the trial steps off.
            lm::Step::OutOfRuns => break,
        }
    }
    if ev.cancelled() && !stopped.starts_with("converged") {
        let n = ev.points.len();
        stopped = format!("cancelled after {n} run{}", if n == 1 { "" } else { "s" });
    }
    // The Jacobian at the best point, for the uncertainty (d more runs, past the budget if need be).
    if jac.as_ref().is_none_or(|(at, _)| *at != u) && !ev.cancelled() {
        if let Some(j) = jacobian(ev, &u, &r) {
            jac = Some((u.clone(), j));
        }
    }
    let m = r.len();
    let standard_errors = match &jac {
        Some((at, j)) if *at == u && m > d => {
            let s2 = sum_sq(&r) / (m - d) as f64;
            let jtj = j.transpose() * j;
            let mut inv = Mat::<f64>::identity(d, d);
            jtj.partial_piv_lu().solve_in_place(&mut inv);
            let ok = (0..d).all(|i| inv[(i, i)].is_finite() && inv[(i, i)] >= 0.0);
            ok.then(|| {
                f.parameter
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let [lo, hi] = p.range.expect("checked");
                        let dx_du = match p.scale {
                            super::spec::Scale::Linear => hi - lo,
                            super::spec::Scale::Log => p.at(u[i]) * (hi / lo).ln(),
                        };
                        (p.path.clone(), (s2 * inv[(i, i)]).sqrt() * dx_du)
                    })
                    .collect()
            })
        }
        _ => None,
    };
    let best = &ev.points[best_index];
    let residuals_at_best = f
        .objective
        .iter()
        .zip(&r)
        .map(|(o, rel)| {
            let target = o.target.expect("checked");
            (
                o.quantity.key(),
                FitResidual { value: best.value(&o.quantity).unwrap_or(f64::NAN), target, relative: *rel },
            )
        })
        .collect();
    let report = FitReport {
        residuals: residuals_at_best,
        rms_relative_residual: (sum_sq(&r) / m as f64).sqrt(),
        standard_errors,
        iterations,
        stopped,
    };
    let n = ev.points.len();
    let best_point = super::Best {
        index: best.index,
        parameters: best.parameters.clone(),
        objective: sum_sq(&r),
        constraints: BTreeMap::new(),
    };
    let mut rep = summarise(study, std::mem::take(&mut ev.points), n, None);
    rep.best = Some(best_point);
    rep.fit = Some(report);
    rep
}
