//! An [`Assembly`] in semilinear form for [`super::exprk`].
//!
//! State `z = [y, c_1, s_1, ..., c_L, s_L]`: the model state `y` (see
//! [`crate::assembly`]) followed by `c_l = cos(omega_l t + phase_l)`,
//! `s_l = sin(omega_l t + phase_l)` of each rotating eccentric `l`. The
//! linear part is
//! ```text
//! A = [ J   B ]     J = df/dy at the static equilibrium (analytic, loads off)
//!     [ 0   R ]     R = blocks [[0, -omega_l], [omega_l, 0]]
//! ```
//! with `B` putting `amplitude_l * s_l` on the eccentric's body row (divided
//! by the masses), so that the harmonic forcing is part of the exactly
//! integrated linear flow, not an approximation. The remainder is
//! `N(t, z) = [f_0(t, y) - J y, 0]`, `f_0` the right-hand side with the
//! loads off: the terrain input and the nonlinearity (tyre contact law,
//! hydraulic mounts, lift-off) about the equilibrium.

use super::dense::Dense;
use super::exprk::SemilinearSystem;
use crate::assembly::{Assembly, Inputs};
use faer::Mat;

/// The semilinear form of an assembly on given inputs.
pub struct SplitAssembly<'a> {
    asm: &'a Assembly,
    /// The inputs with the loads off (the loads are in the linear part).
    inputs: Inputs<'a>,
    a: Mat<f64>,
    /// `-J` (model-state block).
    minus_j: Dense,
    /// (omega rad/s, phase rad) of each load (when loads are on).
    loads: Vec<(f64, f64)>,
}

impl<'a> SplitAssembly<'a> {
    /// Linearises `asm` about `y_eq` (the static equilibrium) on `inputs`.
    pub fn new(asm: &'a Assembly, inputs: &Inputs<'a>, y_eq: &[f64]) -> Self {
        let ns = asm.n_state();
        let n = asm.n_dof();
        let off = Inputs { loads_on: false, ..*inputs };
        let jac = asm.jacobian(0.0, y_eq, &off);
        let loads: Vec<(f64, f64)> = if inputs.loads_on {
            asm.loads
                .iter()
                .map(|l| (2.0 * std::f64::consts::PI * l.eccentric.frequency_hz, l.eccentric.phase_rad))
                .collect()
        } else {
            Vec::new()
        };
        let nz = ns + 2 * loads.len();
        let mut a = Mat::<f64>::zeros(nz, nz);
        for (i, row) in jac.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                a[(i, j)] = v;
            }
        }
        // Rows 0..n of f and of J y are both the velocities: N is exactly zero there.
        let minus_j = Dense::block(&Mat::from_fn(ns, ns, |i, j| -jac[i][j]), n..ns, 0..ns);
        let inv_mass = asm.inverse_mass();
        for (l, (load, &(omega, _))) in asm.loads.iter().zip(&loads).enumerate() {
            let (ic, is) = (ns + 2 * l, ns + 2 * l + 1);
            a[(ic, is)] = -omega;
            a[(is, ic)] = omega;
            let amp = load.eccentric.amplitude_n();
            for (j, cj) in load.row.terms() {
                a[(n + j, is)] += cj * amp * inv_mass[j];
            }
        }
        Self { asm, inputs: off, a, minus_j, loads }
    }

    /// The augmented state at time `t0` for model state `y0`.
    pub fn initial_state(&self, t0: f64, y0: &[f64]) -> Vec<f64> {
        let mut z = y0.to_vec();
        for &(omega, phase) in &self.loads {
            let arg = omega * t0 + phase;
            z.push(arg.cos());
            z.push(arg.sin());
        }
        z
    }

    /// Length of the model state (the leading part of `z`).
    pub fn model_state_len(&self) -> usize {
        self.asm.n_state()
    }
}

impl SemilinearSystem for SplitAssembly<'_> {
    fn state_len(&self) -> usize {
        self.a.nrows()
    }

    fn linear_part(&self) -> &Mat<f64> {
        &self.a
    }

    fn nonlinear(&self, t: f64, z: &[f64], out: &mut [f64]) {
        let ns = self.asm.n_state();
        let (y, _) = z.split_at(ns);
        let n = self.asm.n_dof();
        let (fy, rest) = out.split_at_mut(ns);
        self.asm.rhs(t, y, fy, &self.inputs);
        self.minus_j.mul_add(y, &mut fy[n..]);
        fy[..n].iter_mut().for_each(|v| *v = 0.0);
        rest.iter_mut().for_each(|v| *v = 0.0);
    }

    fn nonlinear_support(&self) -> std::ops::Range<usize> {
        self.asm.n_dof()..self.asm.n_state()
    }

    fn state_name(&self, i: usize) -> String {
        let ns = self.asm.n_state();
        if i < ns {
            self.asm.state_name(i)
        } else {
            let l = (i - ns) / 2;
            let part = if (i - ns) % 2 == 0 { "cos" } else { "sin" };
            format!("{}.{part}", self.asm.loads[l].name)
        }
    }
}
