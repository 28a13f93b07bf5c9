//! Least-squares fitting of parameters to targets: Levenberg-Marquardt
//! (Marquardt 1963, with the diagonal scaling of `J^T J`) on the parameters
//! scaled to `[0, 1]` on their scales, residuals `value_k/target_k - 1`.
//!
//! Each iteration evaluates the Jacobian by forward differences (step
//! [`FD_STEP`] in the unit cube, backwards at the upper bound), its `d`
//! runs in parallel, then one trial step. At the end, the standard errors
//! of the parameters come from the Jacobian at the best point:
//! `cov = s^2 (J^T J)^-1` with `s^2 = |r|^2/(m - d)` for `m` targets and `d`
//! parameters (only when `m > d`: with as many targets as parameters the
//! fit is exact and the spread is not estimable), converted from the unit
//! cube to each parameter's unit.

use super::{summarise, Point, RunOptions, Study, StudyError, StudyReport};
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

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// `J` (m x d) by forward differences around `u` with residuals `r0`.
fn jacobian(ev: &mut Evaluator<'_>, u: &[f64], r0: &[f64]) -> Option<Mat<f64>> {
    let d = u.len();
    let steps: Vec<f64> = u.iter().map(|&x| if x + FD_STEP <= 1.0 { FD_STEP } else { -FD_STEP }).collect();
    let batch: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut v = u.to_vec();
            v[k] += steps[k];
            v
        })
        .collect();
    let pts = ev.run(&batch);
    let cols: Option<Vec<Vec<f64>>> = pts.iter().map(|p| residuals(ev.study, p)).collect();
    let cols = cols?;
    Some(Mat::from_fn(r0.len(), d, |i, k| (cols[k][i] - r0[i]) / steps[k]))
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
    let (mut best_index, mut lambda, mut iterations) = (0usize, 1e-2, 0usize);
    let mut stopped = format!("the run budget (max_runs = {max_runs})");
    let mut jac: Option<(Vec<f64>, Mat<f64>)> = None;
    while ev.points.len() + d < max_runs && !ev.cancelled() {
        let Some(j) = jacobian(ev, &u, &r) else {
            stopped = "a run of the Jacobian failed".into();
            break;
        };
        let jtj = j.transpose() * &j;
        let g = j.transpose() * Mat::from_fn(r.len(), 1, |i, _| r[i]);
        jac = Some((u.clone(), j.clone()));
        // Why the trial steps ended without improving: the damped step
        // stopped moving (converged), or the budget or a cancel cut them off.
        let (mut improved, mut stalled) = (false, false);
        while ev.points.len() < max_runs && !ev.cancelled() {
            let a = Mat::from_fn(d, d, |i, k| {
                jtj[(i, k)] + if i == k { lambda * jtj[(i, i)].max(1e-12) } else { 0.0 }
            });
            let mut step = Mat::from_fn(d, 1, |i, _| -g[(i, 0)]);
            a.partial_piv_lu().solve_in_place(&mut step);
            let trial: Vec<f64> = (0..d).map(|i| (u[i] + step[(i, 0)]).clamp(0.0, 1.0)).collect();
            let moved = trial.iter().zip(&u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if moved < 1e-6 {
                stalled = true;
                break;
            }
            let p = ev.run(std::slice::from_ref(&trial));
            match residuals(study, &p[0]) {
                Some(rt) if sum_sq(&rt) < sum_sq(&r) => {
                    let gain = 1.0 - sum_sq(&rt) / sum_sq(&r).max(f64::MIN_POSITIVE);
                    (u, r, best_index) = (trial, rt, p[0].index);
                    lambda = (lambda / 3.0).max(1e-9);
                    improved = true;
                    iterations += 1;
                    if gain < 1e-6 || moved < 1e-4 {
                        stopped = "converged (the step no longer reduces the residual)".into();
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !improved {
            if stalled {
                stopped = "converged (no step reduces the residual)".into();
            }
            break;
        }
        if stopped.starts_with("converged") {
            break;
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
