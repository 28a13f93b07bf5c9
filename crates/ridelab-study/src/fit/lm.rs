//! Bounded Levenberg-Marquardt on the unit box: Marquardt's diagonal
//! scaling of `J^T J`, damping `lambda` from 1e-2, divided by 3 after a
//! step that lowers `|r|^2` and multiplied by 4 after one that does not,
//! forward differences backwards at the upper bound, the trial point
//! projected onto the box.
//!
//! The pieces are the one scheme of both of ridelab's fits: the Jacobian
//! by forward differences of a given step over a batch ([`forward_jacobian`]),
//! the damping rule ([`Damping`]) and the damped step, its trial runs until
//! one lowers the residual ([`damped_step`], over any [`Trials`]: a budget
//! and a run). [`descend`] is `fit`'s descent over a parallel batch
//! evaluator (the `d` runs of a Jacobian one batch, step [`FD_STEP`]);
//! [`crate::design::fit`] drives the same pieces over its resumable point
//! journal, with its own step and budget.

use faer::linalg::solvers::Solve;
use faer::Mat;

/// Forward-difference step of the Jacobian, in the unit box (a hundredth
/// of a percent of the range's span would sit in the integrator's own
/// noise on a nonlinear vehicle; 0.5 % does not, and its truncation error
/// is below the intervals' resolution).
pub const FD_STEP: f64 = 5e-3;

/// Evaluates a batch of unit-box points; None where a run failed.
pub type Batch<'a> = dyn Fn(&[Vec<f64>]) -> Vec<Option<Vec<f64>>> + Sync + 'a;

/// Where one descent ended.
#[derive(Debug, Clone)]
pub struct Descent {
    /// The best point, unit box.
    pub u: Vec<f64>,
    /// Its residuals.
    pub r: Vec<f64>,
    /// The Jacobian at `u` (m x d; None if one of its runs failed).
    pub jacobian: Option<Mat<f64>>,
    /// Accepted steps.
    pub iterations: usize,
    /// Runs made.
    pub runs: usize,
    /// Why it stopped.
    pub stopped: String,
}

/// Sum of squares.
pub fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// `J` (m x d) by forward differences of step `fd_step` around `u` with
/// residuals `r0` (backwards where a forward step would leave the box):
/// the `d` shifted points handed to `residuals` as one batch, which gives
/// their residuals in order (None: a run failed).
pub fn forward_jacobian(
    u: &[f64],
    r0: &[f64],
    fd_step: f64,
    residuals: impl FnOnce(&[Vec<f64>]) -> Option<Vec<Vec<f64>>>,
) -> Option<Mat<f64>> {
    let d = u.len();
    let steps: Vec<f64> = u.iter().map(|&x| if x + fd_step <= 1.0 { fd_step } else { -fd_step }).collect();
    let batch: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut v = u.to_vec();
            v[k] += steps[k];
            v
        })
        .collect();
    let cols = residuals(&batch)?;
    Some(Mat::from_fn(r0.len(), d, |i, k| (cols[k][i] - r0[i]) / steps[k]))
}

/// `J` of [`descend`]: step [`FD_STEP`], the batch through `eval`.
fn jacobian(eval: &Batch<'_>, u: &[f64], r0: &[f64]) -> Option<Mat<f64>> {
    forward_jacobian(u, r0, FD_STEP, |batch| eval(batch).into_iter().collect())
}

/// The damping `lambda` of the step and its rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damping {
    /// The factor on the diagonal of `J^T J` added to it (dimensionless).
    pub lambda: f64,
}

impl Default for Damping {
    /// `lambda` = 1e-2.
    fn default() -> Self {
        Self { lambda: 1e-2 }
    }
}

impl Damping {
    /// After a step that lowered the residual: divided by 3, not below 1e-9.
    pub fn accepted(&mut self) {
        self.lambda = (self.lambda / 3.0).max(1e-9);
    }

    /// After a step that did not (or whose run failed): multiplied by 4.
    pub fn rejected(&mut self) {
        self.lambda *= 4.0;
    }
}

/// Where a descent's trial points are run.
pub trait Trials {
    /// Whether one more run may be made (its budget, a cancel).
    fn may_run(&mut self) -> bool;
    /// The residuals at `u` (one run; None where it failed).
    fn residuals(&mut self, u: &[f64]) -> Option<Vec<f64>>;
}

/// How a [`damped_step`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// A trial lowered the residual and is the new point; `converged` when
    /// it gained less than 1e-6 of `|r|^2` or moved less than 1e-4.
    Accepted {
        /// The descent has converged.
        converged: bool,
    },
    /// The damped step no longer moves (by less than 1e-6): converged.
    Stalled,
    /// No more runs may be made.
    OutOfRuns,
}

/// One damped Gauss-Newton step from `u`, projected onto the box.
fn trial_point(jtj: &Mat<f64>, g: &Mat<f64>, u: &[f64], lambda: f64) -> Vec<f64> {
    let d = u.len();
    let a =
        Mat::from_fn(d, d, |i, k| jtj[(i, k)] + if i == k { lambda * jtj[(i, i)].max(1e-12) } else { 0.0 });
    let mut step = Mat::from_fn(d, 1, |i, _| -g[(i, 0)]);
    a.partial_piv_lu().solve_in_place(&mut step);
    (0..d).map(|i| (u[i] + step[(i, 0)]).clamp(0.0, 1.0)).collect()
}

/// The normal equations' `J^T J` and gradient `J^T r`.
pub fn normal_equations(j: &Mat<f64>, r: &[f64]) -> (Mat<f64>, Mat<f64>) {
    (j.transpose() * j, j.transpose() * Mat::from_fn(r.len(), 1, |i, _| r[i]))
}

/// Trial steps from `u` (residuals `r`, normal equations `jtj`, `g`),
/// `damping` updated after each, until one lowers `|r|^2` (then `u` and
/// `r` are that trial's), the step stalls, or `trials` may run no more.
pub fn damped_step(
    jtj: &Mat<f64>,
    g: &Mat<f64>,
    u: &mut Vec<f64>,
    r: &mut Vec<f64>,
    damping: &mut Damping,
    trials: &mut dyn Trials,
) -> Step {
    while trials.may_run() {
        let trial = trial_point(jtj, g, u, damping.lambda);
        let moved = trial.iter().zip(u.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if moved < 1e-6 {
            return Step::Stalled;
        }
        match trials.residuals(&trial) {
            Some(rt) if sum_sq(&rt) < sum_sq(r) => {
                let gain = 1.0 - sum_sq(&rt) / sum_sq(r).max(f64::MIN_POSITIVE);
                (*u, *r) = (trial, rt);
                damping.accepted();
                return Step::Accepted { converged: gain < 1e-6 || moved < 1e-4 };
            }
            _ => damping.rejected(),
        }
    }
    Step::OutOfRuns
}

/// [`descend`]'s trial runs: one point a batch, within its budget.
struct Budgeted<'a, 'b> {
    eval: &'a Batch<'b>,
    runs: &'a mut usize,
    max_runs: usize,
}

impl Trials for Budgeted<'_, '_> {
    fn may_run(&mut self) -> bool {
        *self.runs < self.max_runs
    }

    fn residuals(&mut self, u: &[f64]) -> Option<Vec<f64>> {
        *self.runs += 1;
        (self.eval)(&[u.to_vec()]).pop().flatten()
    }
}

/// Descends from `u` (residuals `r`) within `max_runs` runs.
pub fn descend(eval: &Batch<'_>, mut u: Vec<f64>, mut r: Vec<f64>, max_runs: usize) -> Descent {
    let d = u.len();
    let (mut damping, mut iterations, mut runs) = (Damping::default(), 0usize, 0usize);
    let mut stopped = format!("the run budget ({max_runs} runs)");
    let converged = "converged (no step lowers the residual)";
    let mut jac: Option<Mat<f64>> = None;
    while runs + d <= max_runs {
        runs += d;
        let Some(j) = jacobian(eval, &u, &r) else {
            stopped = "a run of the Jacobian failed".into();
            break;
        };
        let (jtj, g) = normal_equations(&j, &r);
        jac = Some(j);
        let mut trials = Budgeted { eval, runs: &mut runs, max_runs };
        match damped_step(&jtj, &g, &mut u, &mut r, &mut damping, &mut trials) {
            Step::Accepted { converged: done } => {
                iterations += 1;
                // The Jacobian is of the old point now.
                jac = None;
                if done {
                    stopped = converged.into();
                    break;
                }
            }
            Step::Stalled => {
                stopped = converged.into();
                break;
            }
            Step::OutOfRuns => {
                if damping.lambda > 1e12 {
                    stopped = converged.into();
                }
                break;
            }
        }
    }
    if jac.is_none() {
        runs += d;
        jac = jacobian(eval, &u, &r);
    }
    Descent { u, r, jacobian: jac, iterations, runs, stopped }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's valley as residuals `(10 (y - x^2), 1 - x)` on
    /// `x, y = 4u - 2`: the minimum at (1, 1), u = (0.75, 0.75).
    #[test]
    fn descends_rosenbrocks_valley_to_its_minimum() {
        let f = |u: &[f64]| {
            let (x, y) = (4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0);
            vec![10.0 * (y - x * x), 1.0 - x]
        };
        let eval = |b: &[Vec<f64>]| b.iter().map(|u| Some(f(u))).collect::<Vec<_>>();
        let u0 = vec![0.2, 0.9];
        let r0 = f(&u0);
        let out = descend(&eval, u0, r0, 2000);
        assert!(
            (out.u[0] - 0.75).abs() < 2e-3 && (out.u[1] - 0.75).abs() < 4e-3,
            "{:?} {}",
            out.u,
            out.stopped
        );
        assert!(out.stopped.starts_with("converged"), "{}", out.stopped);
    }

    /// A minimum outside the box ends on its bound.
    #[test]
    fn a_minimum_beyond_the_box_ends_on_the_bound() {
        let f = |u: &[f64]| vec![u[0] - 1.5, u[1] - 0.3];
        let eval = |b: &[Vec<f64>]| b.iter().map(|u| Some(f(u))).collect::<Vec<_>>();
        let out = descend(&eval, vec![0.5, 0.5], f(&[0.5, 0.5]), 200);
        assert!((out.u[0] - 1.0).abs() < 1e-12 && (out.u[1] - 0.3).abs() < 1e-6, "{:?}", out.u);
    }
}
