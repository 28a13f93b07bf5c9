//! Modal analysis of the linearised first-order system about the static
//! equilibrium on flat ground (loads off).
//!
//! The analytic Jacobian `A = df/dy` ([`Assembly::jacobian`]) at the
//! equilibrium `y*` is decomposed, `A*u_k = lambda_k*u_k`. Then:
//! - **oscillatory modes** (`Im(lambda) > 0`, one of each conjugate pair):
//!   natural frequency `|lambda|/(2*pi)` (Hz) and damping ratio
//!   `zeta = -Re(lambda)/|lambda|`;
//! - **first-order modes** (real `lambda`, from internal states and
//!   overdamped motion): time constant `tau = -1/lambda` (s).
//!
//! # Mode shapes
//! The shape `phi` is the DOF block (first n entries) of `u_k`, divided by
//! its entry of largest modulus, so that this entry is `1` (real and
//! positive) and every other entry is a complex ratio to it.
//!
//! # Energy shares
//! With `phi_i` the (complex) shape entry of DOF i, `m_i` its mass or
//! inertia and `omega = |lambda|`:
//! - kinetic energy of DOF i: `T_i = m_i*omega^2*|phi_i|^2/2`; the share of a
//!   body is `sum(T_i, i in body)/sum(T_i)` (omega cancels);
//! - strain energy of connection c: `V_c = K_c*|delta_c|^2/2` with
//!   `delta_c = row_L*phi - row_U*phi` the modal compression (a ground end
//!   does not move) and `K_c` the element's quasi-static stiffness
//!   ([`crate::elements::ElementJacobian::static_stiffness`]: internal states
//!   at rest); the share is `V_c/sum(V_c)`.
//!
//! Linearisation of the non-smooth laws uses the one-sided values stated
//! in [`crate::elements::ElementJacobian`]; at rest the quadratic dampers
//! (`|v|*v`) contribute no damping to the tangent, so HPI/HI modes have
//! only the linear damping there; [`modal_analysis_with`] and
//! [`Linearisation::Statistical`] give them the Gaussian equivalent damping
//! of a velocity r.m.s.

use crate::assembly::{Assembly, End, Inputs};
pub use crate::elements::{Linearisation, Linearisations};
use crate::equilibrium::static_equilibrium;
use crate::error::RunError;
use crate::linearise::Eigenvalue;
use faer::Mat;

/// Errors of the modal analysis.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    /// No static equilibrium.
    #[error("static equilibrium: {0}")]
    Equilibrium(#[from] RunError),
    /// The eigen-solver failed or the Jacobian is not finite.
    #[error("eigen-decomposition of the {n}x{n} Jacobian failed ({reason})")]
    Eigen {
        /// Matrix size.
        n: usize,
        /// What went wrong.
        reason: String,
    },
}

/// One entry of a mode shape.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShapeEntry {
    /// DOF name.
    pub dof: String,
    /// Body owning the DOF.
    pub body: String,
    /// Real part of the normalised entry (m or rad per unit of the largest entry).
    pub re: f64,
    /// Imaginary part of the normalised entry.
    pub im: f64,
    /// Share of the mode's kinetic energy in this DOF, 0..1.
    pub kinetic_share: f64,
}

/// A named energy share, 0..1.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Share {
    /// Body or connection name.
    pub name: String,
    /// Share of the total, 0..1.
    pub share: f64,
}

/// An oscillatory mode.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Eigenvalue (1/s, rad/s), `Im > 0`.
    pub eigenvalue: Eigenvalue,
    /// Natural frequency `|lambda|/(2*pi)`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio `-Re(lambda)/|lambda|`, dimensionless.
    pub damping_ratio: f64,
    /// Normalised shape in DOF order.
    pub shape: Vec<ShapeEntry>,
    /// Kinetic-energy share per body (bodies in first-DOF order).
    pub kinetic_energy: Vec<Share>,
    /// Strain-energy share per connection (connection order).
    pub strain_energy: Vec<Share>,
}

/// A real (first-order) eigenvalue.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FirstOrderMode {
    /// Eigenvalue, 1/s.
    pub lambda_per_s: f64,
    /// Time constant `-1/lambda`, s (None for lambda = 0; negative: unstable).
    pub time_constant_s: Option<f64>,
    /// The internal state with the largest eigenvector entry (state name;
    /// the largest entry overall if the mode has no internal-state part).
    pub dominant_state: String,
}

/// The modal analysis of one assembly.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModalAnalysis {
    /// Oscillatory modes, ascending frequency.
    pub modes: Vec<Mode>,
    /// First-order modes, ascending |lambda| (slowest first).
    pub first_order: Vec<FirstOrderMode>,
}

#[derive(Clone, Copy)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    fn abs2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: C) -> C {
        let d = o.abs2();
        C { re: (self.re * o.re + self.im * o.im) / d, im: (self.im * o.re - self.re * o.im) / d }
    }
}

/// Eigen-decomposes a square matrix: eigenvalues and eigenvectors (columns).
fn eigen(a: &Mat<f64>) -> Result<(Vec<C>, Vec<Vec<C>>), ModalError> {
    let n = a.nrows();
    let bad = |reason: &str| ModalError::Eigen { n, reason: reason.into() };
    for i in 0..n {
        for j in 0..n {
            if !a[(i, j)].is_finite() {
                return Err(bad("non-finite entry"));
            }
        }
    }
    let e = a.eigen().map_err(|e| bad(&format!("{e:?}")))?;
    let s = e.S().column_vector();
    let u = e.U();
    let vals = (0..n).map(|k| C { re: s[k].re, im: s[k].im }).collect();
    let vecs = (0..n).map(|k| (0..n).map(|i| C { re: u[(i, k)].re, im: u[(i, k)].im }).collect()).collect();
    Ok((vals, vecs))
}

/// Modal analysis about the static equilibrium of `asm` on flat ground
/// with loads off (tangent linearisation).
pub fn modal_analysis(asm: &Assembly) -> Result<ModalAnalysis, ModalError> {
    modal_analysis_with(asm, Linearisation::Tangent)
}

/// As [`modal_analysis`], with the amplitude-dependent dampers linearised
/// by `lin` (e.g. statistically, so that HPI/HI modes get their damping),
/// one for all connections or one per connection.
pub fn modal_analysis_with(
    asm: &Assembly,
    lin: impl Into<Linearisations>,
) -> Result<ModalAnalysis, ModalError> {
    let inp = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
    let eq = static_equilibrium(asm, &inp)?;
    modal_analysis_at(asm, &eq.state, &inp, lin)
}

/// Modal analysis of the linearisation at state `y` (normally a static
/// equilibrium) with inputs `inp`.
pub fn modal_analysis_at(
    asm: &Assembly,
    y: &[f64],
    inp: &Inputs,
    lin: impl Into<Linearisations>,
) -> Result<ModalAnalysis, ModalError> {
    let j = asm.jacobian_with(0.0, y, inp, lin);
    let a = Mat::from_fn(j.len(), j.len(), |r, c| j[r][c]);
    let (vals, vecs) = eigen(&a)?;
    let n = asm.n_dof();
    let stiff: Vec<f64> = (0..asm.connections.len())
        .map(|ci| {
            asm.connection_jacobian(ci, 0.0, y, inp).static_stiffness(asm.connections[ci].element.n_states())
        })
        .collect();
    let mut bodies: Vec<String> = Vec::new();
    for b in &asm.dof_body {
        if !bodies.contains(b) {
            bodies.push(b.clone());
        }
    }
    let mut modes = Vec::new();
    let mut first_order = Vec::new();
    for (lam, u) in vals.iter().zip(&vecs) {
        let mag = lam.re.hypot(lam.im);
        let real = lam.im.abs() <= 1e-9 * mag.max(1e-300);
        if real {
            // Largest internal-state entry (mixed units make the full
            // vector's largest entry meaningless), else the largest entry.
            let largest = |from: usize| {
                u.iter().enumerate().skip(from).fold((0, -1.0), |(bi, bv), (i, c)| {
                    if c.abs2() > bv {
                        (i, c.abs2())
                    } else {
                        (bi, bv)
                    }
                })
            };
            let (imax, v) = largest(2 * n);
            let imax = if v > 0.0 { imax } else { largest(0).0 };
            first_order.push(FirstOrderMode {
                lambda_per_s: lam.re,
                time_constant_s: if lam.re != 0.0 { Some(-1.0 / lam.re) } else { None },
                dominant_state: asm.state_name(imax),
            });
            continue;
        }
        if lam.im < 0.0 {
            continue;
        }
        let ev = Eigenvalue { re: lam.re, im: lam.im };
        let q = &u[..n];
        let (imax, _) =
            q.iter()
                .enumerate()
                .fold((0, -1.0), |(bi, bv), (i, c)| if c.abs2() > bv { (i, c.abs2()) } else { (bi, bv) });
        let pivot = q[imax];
        let phi: Vec<C> =
            if pivot.abs2() > 0.0 { q.iter().map(|c| c.div(pivot)).collect() } else { q.to_vec() };
        let t: Vec<f64> = (0..n).map(|i| asm.mass[i] * phi[i].abs2()).collect();
        let t_sum: f64 = t.iter().sum();
        let norm = |x: f64, s: f64| if s > 0.0 { x / s } else { 0.0 };
        let shape = (0..n)
            .map(|i| ShapeEntry {
                dof: asm.dof_names[i].clone(),
                body: asm.dof_body[i].clone(),
                re: phi[i].re,
                im: phi[i].im,
                kinetic_share: norm(t[i], t_sum),
            })
            .collect();
        let kinetic_energy = bodies
            .iter()
            .map(|b| Share {
                name: b.clone(),
                share: norm((0..n).filter(|&i| &asm.dof_body[i] == b).map(|i| t[i]).sum(), t_sum),
            })
            .collect();
        let row_dot = |terms: &mut dyn Iterator<Item = (usize, f64)>| {
            terms.fold(C { re: 0.0, im: 0.0 }, |acc, (j, cj)| C {
                re: acc.re + cj * phi[j].re,
                im: acc.im + cj * phi[j].im,
            })
        };
        let v: Vec<f64> = asm
            .connections
            .iter()
            .zip(&stiff)
            .map(|(c, &k)| {
                let wu = row_dot(&mut c.upper.terms());
                let wl = match &c.lower {
                    End::Body(r) => row_dot(&mut r.terms()),
                    End::Terrain { .. } => C { re: 0.0, im: 0.0 },
                };
                let d = C { re: wl.re - wu.re, im: wl.im - wu.im };
                0.5 * k.abs() * d.abs2()
            })
            .collect();
        let v_sum: f64 = v.iter().sum();
        let strain_energy = asm
            .connections
            .iter()
            .zip(&v)
            .map(|(c, &x)| Share { name: c.name.clone(), share: norm(x, v_sum) })
            .collect();
        modes.push(Mode {
            eigenvalue: ev,
            frequency_hz: ev.natural_frequency_hz(),
            damping_ratio: ev.damping_ratio(),
            shape,
            kinetic_energy,
            strain_energy,
        });
    }
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    first_order.sort_by(|a, b| a.lambda_per_s.abs().total_cmp(&b.lambda_per_s.abs()));
    Ok(ModalAnalysis { modes, first_order })
}
