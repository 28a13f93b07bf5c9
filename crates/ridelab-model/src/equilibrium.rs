//! Static equilibrium under gravity.
//!
//! At rest every velocity is zero, loads are off and the terrain is frozen
//! at its t = 0 elevations, so the equilibrium is the root `y*` of the full
//! first-order right-hand side, `f(0, y*) = 0`: the displacement rows force
//! the velocities to zero, the acceleration rows balance the generalized
//! forces, and the internal-state rows put every element state at its rest
//! value (HPI: `v = delta`; soil: `s = k_sp*Delta/(k_sp + k_se)`; tyre node:
//! `k_t*(u - w) = F_soil(r - u)`). It is found by Newton's method with the
//! analytic Jacobian ([`Assembly::jacobian`], exact for every element law
//! away from the lift-off kinks) and Deuflhard's natural monotonicity test
//! for damping. Should the analytic Jacobian have a non-finite entry (a
//! parameter overflow), the central-difference Jacobian
//! ([`crate::linearise::jacobian`]) is used for that iteration instead.

use crate::assembly::{Assembly, Inputs};
use crate::error::RunError;
use crate::linearise::{analytic_jacobian, jacobian};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Result of the equilibrium iteration.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// The full static state (velocities zero).
    pub state: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest |f_i| at the solution (mixed units of each state's rate).
    pub residual: f64,
}

/// Finds the static equilibrium of `asm` on the terrain of `inputs` (its
/// speed is ignored: the terrain is frozen at t = 0; loads are off).
pub fn static_equilibrium(asm: &Assembly, inputs: &Inputs) -> Result<Equilibrium, RunError> {
    let inp = Inputs { speed_m_per_s: 0.0, loads_on: false, ..*inputs };
    let n = asm.n_state();
    let mut y = asm.initial_guess(&inp);
    let mut f = vec![0.0; n];
    let max_iter = 100;
    for it in 1..=max_iter {
        let mut jac = analytic_jacobian(asm, 0.0, &y, &inp);
        if !all_finite(&jac) {
            jac = jacobian(asm, 0.0, &y, &inp);
        }
        let lu = jac.partial_piv_lu();
        asm.rhs(0.0, &y, &mut f, &inp);
        let step = newton_step(&lu, &f);
        check_step(asm, &step)?;
        let norm0 = norm(&step);
        if norm0 <= 1e-13 * (1.0 + norm(&y)) {
            for (yi, s) in y.iter_mut().zip(&step) {
                *yi += s;
            }
            return finish(asm, y, it, &inp);
        }
        // Damped update with the natural monotonicity test.
        let mut lambda = 1.0;
        let mut accepted = false;
        let mut trial = y.clone();
        while lambda > 1e-6 {
            for i in 0..n {
                trial[i] = y[i] + lambda * step[i];
            }
            asm.rhs(0.0, &trial, &mut f, &inp);
            let next = newton_step(&lu, &f);
            if norm(&next) <= (1.0 - lambda / 4.0) * norm0 || norm(&next) < 1e-12 {
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            return Err(not_converged(asm, &y, it, &inp));
        }
        y.copy_from_slice(&trial);
    }
    Err(not_converged(asm, &y, max_iter, &inp))
}

fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

fn newton_step(lu: &faer::linalg::solvers::PartialPivLu<f64>, f: &[f64]) -> Vec<f64> {
    let mut b = Mat::from_fn(f.len(), 1, |i, _| -f[i]);
    lu.solve_in_place(&mut b);
    (0..f.len()).map(|i| b[(i, 0)]).collect()
}

fn check_step(asm: &Assembly, step: &[f64]) -> Result<(), RunError> {
    let (imax, vmax) = step.iter().enumerate().fold((0, 0.0f64), |(bi, bv), (i, v)| {
        if !v.is_finite() || v.abs() > bv {
            (i, if v.is_finite() { v.abs() } else { f64::INFINITY })
        } else {
            (bi, bv)
        }
    });
    if !vmax.is_finite() || vmax > 1e6 {
        return Err(RunError::Singular { state: asm.state_name(imax) });
    }
    Ok(())
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn finish(asm: &Assembly, y: Vec<f64>, iterations: usize, inp: &Inputs) -> Result<Equilibrium, RunError> {
    let mut f = vec![0.0; y.len()];
    asm.rhs(0.0, &y, &mut f, inp);
    let residual = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(Equilibrium { state: y, iterations, residual })
}

fn not_converged(asm: &Assembly, y: &[f64], iterations: usize, inp: &Inputs) -> RunError {
    let mut f = vec![0.0; y.len()];
    asm.rhs(0.0, y, &mut f, inp);
    let (i, r) = f
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |(bi, bv), (i, v)| if v.abs() > bv { (i, v.abs()) } else { (bi, bv) });
    RunError::EquilibriumNotConverged { iterations, residual: r, state: asm.state_name(i) }
}
