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
//!
//! A drum on unilateral soil can make an iterate lift the drum off and,
//! with it, pitch a tyre off its ground, where the Jacobian is singular
//! (measured: 4 of 40 terrain seeds of the preset, `tri`, with
//! `--soil-contact unilateral`). If Newton's method fails so, it is started
//! again from the equilibrium of the same vehicle with every
//! elastoplastic soil bilateral, which is the solution itself wherever the
//! soil carries load at rest (the usual case), and is otherwise a start on
//! the loaded branch. The first failure is reported if this fails too.
//!
//! Where a Newton step is not finite or moves a state by more than 1e6 (in
//! its unit), the Jacobian is singular: the vehicle has a direction without
//! support. That direction is named from the null space of the static
//! stiffness `K` (n x n, the one [`check_static_stability`] assembles) at
//! the failing iterate, not from where the step's round-off landed: every
//! DOF whose share of the null space, `sum_k v_ki^2` over the orthonormal
//! null vectors `v_k` (basis-independent), is at least a quarter of the
//! largest share, with its body. Where `K` has no null space (the
//! singularity is in an element's internal states), the state with the
//! largest component of the Jacobian's last right singular vector is named.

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
    let first = match newton(asm, asm.initial_guess(&inp), &inp) {
        Ok(e) => return Ok(e),
        Err(e) => e,
    };
    let Some(bilateral) = with_bilateral_soil(asm) else { return Err(first) };
    let start = match newton(&bilateral, bilateral.initial_guess(&inp), &inp) {
        Ok(e) => e,
        Err(_) => return Err(first),
    };
    newton(asm, start.state, &inp)
        .map(|e| Equilibrium { iterations: e.iterations + start.iterations, ..e })
        .or(Err(first))
}

/// `asm` with every unilateral elastoplastic soil made bilateral; None if
/// it has none.
fn with_bilateral_soil(asm: &Assembly) -> Option<Assembly> {
    let mut b = asm.clone();
    let mut changed = false;
    for c in &mut b.connections {
        if let crate::elements::Element::ElastoplasticSoil(s) = &mut c.element {
            changed |= s.unilateral;
            s.unilateral = false;
        }
    }
    changed.then_some(b)
}

/// Damped Newton from `y` (the module docs).
fn newton(asm: &Assembly, mut y: Vec<f64>, inp: &Inputs) -> Result<Equilibrium, RunError> {
    let n = asm.n_state();
    let inp = *inp;
    let mut f = vec![0.0; n];
    let max_iter = 100;
    for it in 1..=max_iter {
        let mut jac = analytic_jacobian(asm, 0.0, &y, &inp);
        if !all_finite(&jac) {
            jac = jacobian(asm, 0.0, &y, &inp);
        }
        let lu = jac.partial_piv_lu();
        asm.rhs(0.0, &y, &mut f, &inp);
        let mut step = newton_step(&lu, &f);
        if !asm.controllers.is_empty() {
            // At rest the velocities are zero; a round-off velocity would
            // flip an on-off controller's command (its sign at rest).
            let d = asm.n_dof();
            step[d..2 * d].iter_mut().for_each(|v| *v = 0.0);
        }
        check_step(asm, &step, &y, &inp)?;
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

/// Refuses a step that is not finite or too long (a singular Jacobian at
/// `y`), naming the unsupported direction (module docs).
fn check_step(asm: &Assembly, step: &[f64], y: &[f64], inp: &Inputs) -> Result<(), RunError> {
    if step.iter().all(|v| v.is_finite() && v.abs() <= 1e6) {
        return Ok(());
    }
    Err(RunError::Singular { unsupported: unsupported(asm, y, inp) })
}

/// The DOFs without support at `y`, with their bodies, from the null space
/// of the static stiffness; else the state the Jacobian's null direction
/// moves most (module docs).
fn unsupported(asm: &Assembly, y: &[f64], inp: &Inputs) -> String {
    let n = asm.n_dof();
    let (ks, rows) = static_stiffness(asm, y, inp);
    let k = Mat::from_fn(n, n, |i, j| ks.iter().zip(&rows).map(|(k, g)| k * g[i] * g[j]).sum::<f64>());
    let finite = (0..n).all(|i| (0..n).all(|j| k[(i, j)].is_finite()));
    if let (true, Ok(eig)) = (finite && n > 0, k.self_adjoint_eigen(faer::Side::Lower)) {
        let s = eig.S().column_vector();
        let largest = (0..n).map(|i| s[i].abs()).fold(0.0f64, f64::max);
        let null: Vec<usize> = (0..n).filter(|&k| s[k].abs() <= 1e-10 * largest).collect();
        if !null.is_empty() {
            let u = eig.U();
            let share: Vec<f64> = (0..n).map(|i| null.iter().map(|&k| u[(i, k)].powi(2)).sum()).collect();
            let most = share.iter().copied().fold(0.0f64, f64::max);
            // In the vehicle's DOF order.
            return (0..n)
                .filter(|&i| share[i] >= 0.25 * most)
                .map(|i| format!("`{}` of body `{}`", asm.dof_names[i], asm.dof_body[i]))
                .collect::<Vec<_>>()
                .join(", ");
        }
    }
    // The singular direction is not a displacement alone: the full Jacobian's.
    let mut jac = analytic_jacobian(asm, 0.0, y, inp);
    if !all_finite(&jac) {
        jac = jacobian(asm, 0.0, y, inp);
    }
    let state = match (all_finite(&jac), jac.svd()) {
        (true, Ok(svd)) => {
            let v = svd.V();
            let last = v.ncols() - 1;
            (0..v.nrows()).max_by(|&a, &b| v[(a, last)].abs().total_cmp(&v[(b, last)].abs())).unwrap_or(0)
        }
        _ => 0,
    };
    format!("`{}`", asm.state_name(state))
}

/// Each connection's quasi-static stiffness `k_c` at `y` (internal states at
/// rest) and its row `g_c = upper - lower` over the DOFs.
fn static_stiffness(asm: &Assembly, y: &[f64], inp: &Inputs) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = asm.n_dof();
    let mut ks = Vec::with_capacity(asm.connections.len());
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(asm.connections.len());
    for (ci, c) in asm.connections.iter().enumerate() {
        let ej = asm.connection_jacobian(ci, 0.0, y, inp);
        ks.push(ej.static_stiffness(c.element.n_states()));
        let mut g = vec![0.0; n];
        for (j, cj) in c.upper.terms() {
            g[j] += cj;
        }
        if let crate::assembly::End::Body(r) = &c.lower {
            for (j, cj) in r.terms() {
                g[j] -= cj;
            }
        }
        rows.push(g);
    }
    (ks, rows)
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

/// Refuses a statically unstable equilibrium (a negative-stiffness path).
///
/// The static stiffness `K = sum_c k_c g_c g_c^T` (n x n) is assembled from
/// every connection's quasi-static stiffness `k_c = dF/d(delta)` with its
/// internal states at rest ([`crate::elements::ElementJacobian::static_stiffness`])
/// and its row `g_c = upper - lower`; its mass-normalised form
/// `M^-1/2 K M^-1/2` has eigenvalues `omega^2` (1/s^2). An eigenvalue below
/// `-1e-8` times the largest magnitude means a direction in which the
/// vehicle falls away from equilibrium exponentially: it is refused with the
/// DOF that dominates that direction and the elements of negative stiffness
/// (or, if none is negative alone, the ones with the most negative energy in
/// that direction).
pub fn check_static_stability(asm: &Assembly, eq: &Equilibrium, inputs: &Inputs) -> Result<(), RunError> {
    let inp = Inputs { speed_m_per_s: 0.0, loads_on: false, ..*inputs };
    let n = asm.n_dof();
    if n == 0 {
        return Ok(());
    }
    let (ks, rows) = static_stiffness(asm, &eq.state, &inp);
    let inv_sqrt_m: Vec<f64> = asm.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let a = Mat::from_fn(n, n, |i, j| {
        let k: f64 = ks.iter().zip(&rows).map(|(k, g)| k * g[i] * g[j]).sum();
        k * inv_sqrt_m[i] * inv_sqrt_m[j]
    });
    if (0..n).any(|i| (0..n).any(|j| !a[(i, j)].is_finite())) {
        let connections: Vec<String> = asm
            .connections
            .iter()
            .zip(&ks)
            .filter(|(_, k)| !k.is_finite())
            .map(|(c, _)| format!("`{}`", c.name))
            .collect();
        return Err(RunError::NonFiniteStiffness { connections: connections.join(", ") });
    }
    let Ok(eig) = a.self_adjoint_eigen(faer::Side::Lower) else {
        return Ok(());
    };
    let s = eig.S().column_vector();
    let lambda_max = (0..n).map(|i| s[i].abs()).fold(0.0f64, f64::max);
    let lambda_min = s[0];
    if !(lambda_min < -1e-8 * lambda_max) {
        return Ok(());
    }
    let u = eig.U();
    // The direction in displacements: x = M^-1/2 * u.
    let x: Vec<f64> = (0..n).map(|i| u[(i, 0)] * inv_sqrt_m[i]).collect();
    let dof = (0..n)
        .max_by(|&i, &j| (u[(i, 0)].abs()).total_cmp(&u[(j, 0)].abs()))
        .map(|i| asm.dof_names[i].clone())
        .unwrap_or_default();
    let negative: Vec<String> = asm
        .connections
        .iter()
        .zip(&ks)
        .filter(|(_, k)| **k < 0.0)
        .map(|(c, k)| format!("`{}` ({k:.4e} N/m or N m/rad)", c.name))
        .collect();
    let elements = if !negative.is_empty() {
        format!("elements with negative stiffness at equilibrium: {}", negative.join(", "))
    } else {
        let energy = |ci: usize| {
            let d: f64 = rows[ci].iter().zip(&x).map(|(g, xi)| g * xi).sum();
            ks[ci] * d * d
        };
        let worst = (0..asm.connections.len()).min_by(|&a, &b| energy(a).total_cmp(&energy(b)));
        match worst {
            Some(ci) => format!("element most involved: `{}`", asm.connections[ci].name),
            None => "no element supports it".into(),
        }
    };
    Err(RunError::UnstableEquilibrium { dof, growth_rate_per_s: (-lambda_min).sqrt(), elements })
}
