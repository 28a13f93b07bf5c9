//! Linearisation of the first-order system about a state, and its
//! eigenvalues.
//!
//! The Jacobian `J = df/dy` is computed by central differences with step
//! `h_j = 1e-6*max(|y_j|, 1e-3)`; eigenvalues `lambda` of `J` give natural
//! frequencies `|lambda|/(2*pi)` (Hz) and damping ratios `-Re(lambda)/|lambda|`
//! for the oscillatory pairs (`Im(lambda) > 0`). [`analytic_jacobian`] gives
//! the same matrix from the elements' analytic partial derivatives.

use crate::assembly::{Assembly, Inputs};
use faer::Mat;

/// Central-difference Jacobian of the right-hand side at `(t, y)`.
pub fn jacobian(asm: &Assembly, t: f64, y: &[f64], inp: &Inputs) -> Mat<f64> {
    let n = y.len();
    let mut jac = Mat::zeros(n, n);
    let mut yp = y.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-6 * y[j].abs().max(1e-3);
        yp[j] = y[j] + h;
        asm.rhs(t, &yp, &mut fp, inp);
        yp[j] = y[j] - h;
        asm.rhs(t, &yp, &mut fm, inp);
        yp[j] = y[j];
        for i in 0..n {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Analytic Jacobian of the right-hand side at `(t, y)` as a faer matrix
/// (see [`Assembly::jacobian`]; terrain elevations are inputs, not states).
pub fn analytic_jacobian(asm: &Assembly, t: f64, y: &[f64], inp: &Inputs) -> Mat<f64> {
    let j = asm.jacobian(t, y, inp);
    Mat::from_fn(j.len(), j.len(), |r, c| j[r][c])
}

/// One eigenvalue of the linearised system.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Eigenvalue {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
}

impl Eigenvalue {
    /// Natural frequency |lambda|/(2*pi), Hz.
    pub fn natural_frequency_hz(&self) -> f64 {
        self.re.hypot(self.im) / (2.0 * std::f64::consts::PI)
    }
    /// Damping ratio -Re(lambda)/|lambda|.
    pub fn damping_ratio(&self) -> f64 {
        -self.re / self.re.hypot(self.im)
    }
}

/// Eigenvalues of the Jacobian, or None if the eigen-solver fails.
pub fn eigenvalues(jac: &Mat<f64>) -> Option<Vec<Eigenvalue>> {
    let ev = jac.eigenvalues().ok()?;
    Some(ev.into_iter().map(|c| Eigenvalue { re: c.re, im: c.im }).collect())
}

/// Natural frequencies (Hz, ascending) of the oscillatory eigenvalues.
pub fn oscillatory_frequencies_hz(eig: &[Eigenvalue]) -> Vec<f64> {
    let mut f: Vec<f64> = eig.iter().filter(|e| e.im > 1e-9).map(|e| e.natural_frequency_hz()).collect();
    f.sort_by(|a, b| a.total_cmp(b));
    f
}
