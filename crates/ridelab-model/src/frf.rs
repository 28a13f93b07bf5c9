//! Frequency response functions of the vehicle linearised about its static
//! equilibrium (flat ground, loads off).
//!
//! With `A` the analytic Jacobian ([`crate::assembly::Assembly::jacobian`])
//! the linear system is `y' = A*y + b0*u + b1*u'` for each input `u`, so in
//! steady state at angular frequency `omega = 2*pi*f` the state response
//! per unit input is `X = (j*omega*I - A)^-1 * (b0 + j*omega*b1)`, and an
//! output DOF i gives `H = X_i` (displacement), `j*omega*X_i` (velocity) or
//! `-omega^2*X_i` (acceleration). `A` is reduced once to upper Hessenberg
//! form by orthogonal (Householder) similarity, `A = Q*H*Q^T`; each
//! frequency then costs one O(n^2) elimination of `j*omega*I - H`
//! (backward stable; no eigenvector expansion, whose accuracy would depend
//! on the conditioning of the eigenbasis).
//!
//! # Inputs
//! - **Terrain elevation under each ground contact** (m): one input per
//!   connection with a ground end, `u = r_c(t)`, entering through the
//!   element's partial derivatives with respect to `w_L` and `w_L'` (so
//!   `b1` carries the ground-velocity terms). Each contact is a separate
//!   input; for one track elevation profile `r(x)` at speed `V` the contact
//!   at longitudinal position `x_c` sees `r(t - tau_c)`, `tau_c = (x_0 - x_c)/V`
//!   behind the front-most contact `x_0` on that track, so the track FRF is
//!   `sum_c H_c*exp(-j*omega*tau_c)` ([`Frf::track`]).
//! - **Each load** (N): a unit vertical force at the load's body point (the
//!   drum exciter; its amplitude `m_e*e*omega^2` is not included).

use crate::assembly::{Assembly, End, Inputs};
pub use crate::elements::{Linearisation, Linearisations};
use crate::equilibrium::static_equilibrium;
use crate::error::RunError;
use crate::vehicle::{Quantity, VehicleFile};
use ridelab_terrain::Track;

/// Errors of the frequency response.
#[derive(Debug, thiserror::Error)]
pub enum FrfError {
    /// No static equilibrium.
    #[error("static equilibrium: {0}")]
    Equilibrium(#[from] RunError),
    /// An output names a DOF the assembly lacks.
    #[error("output `{output}`: unknown DOF `{dof}`")]
    UnknownDof {
        /// Output name.
        output: String,
        /// DOF name.
        dof: String,
    },
    /// A frequency is not finite and >= 0.
    #[error("frequency {0} Hz: must be finite and >= 0")]
    BadFrequency(f64),
    /// `j*omega*I - A` is singular at a frequency (e.g. a rigid-body mode at 0 Hz).
    #[error("j*omega*I - A is singular at {0} Hz")]
    Singular(f64),
    /// The track delay needs a speed > 0.
    #[error("speed {0} m/s: the wheelbase delay needs a finite speed > 0")]
    BadSpeed(f64),
}

/// What an input is.
#[derive(Debug, Clone, PartialEq)]
pub enum InputKind {
    /// Terrain elevation under a ground contact, m.
    Terrain {
        /// Connection index in [`Assembly::connections`].
        connection: usize,
        /// Track.
        track: Track,
        /// Longitudinal position of the contact (vehicle frame), m.
        x_m: f64,
    },
    /// Unit vertical force of a load, N.
    Load {
        /// Load index in [`Assembly::loads`].
        load: usize,
    },
}

/// One input.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfInput {
    /// Name: `terrain under <connection>` or `force <load>`.
    pub name: String,
    /// Unit of the input: `m` or `N`.
    pub unit: &'static str,
    /// What it is.
    pub kind: InputKind,
}

/// One output: a DOF's displacement, velocity or acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfOutput {
    /// Name (e.g. `seat_heave`).
    pub name: String,
    /// DOF name.
    pub dof: String,
    /// Quantity.
    pub quantity: Quantity,
}

impl FrfOutput {
    /// Unit of the output for a DOF unit `m` or `rad` (e.g. `m/s^2`).
    pub fn unit(&self, dof_unit: &str) -> String {
        match self.quantity {
            Quantity::Displacement => dof_unit.to_string(),
            Quantity::Velocity => format!("{dof_unit}/s"),
            Quantity::Acceleration => format!("{dof_unit}/s^2"),
        }
    }
}

/// The vehicle's named responses as FRF outputs (jiao2020: seat heave,
/// cab pitch and cab roll accelerations).
pub fn default_outputs(v: &VehicleFile) -> Vec<FrfOutput> {
    v.responses
        .iter()
        .map(|r| FrfOutput { name: r.name.clone(), dof: r.dof.clone(), quantity: r.quantity })
        .collect()
}

/// A complex number (re, im).
pub type Complex = (f64, f64);

/// Frequency responses: `h[f][o][i]` is output o per unit input i at
/// frequency f (output unit per input unit, e.g. (m/s^2)/m).
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    /// Frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Inputs.
    pub inputs: Vec<FrfInput>,
    /// Outputs.
    pub outputs: Vec<FrfOutput>,
    /// Unit of each output (`m/s^2`, `rad/s^2`, ...).
    pub output_units: Vec<String>,
    /// Responses `[frequency][output][input]`.
    pub h: Vec<Vec<Vec<Complex>>>,
}

impl Frf {
    /// The response of every output to one track elevation `r(x)` at speed
    /// `speed_m_per_s` (m/s): `sum_c H_c*exp(-j*omega*tau_c)` over the
    /// contacts c on `track`, `tau_c` the delay behind the front-most of
    /// them. `[frequency][output]`, output unit per m; None if the track has
    /// no contact.
    pub fn track(&self, track: Track, speed_m_per_s: f64) -> Result<Option<Vec<Vec<Complex>>>, FrfError> {
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(FrfError::BadSpeed(speed_m_per_s));
        }
        let contacts: Vec<(usize, f64)> = self
            .inputs
            .iter()
            .enumerate()
            .filter_map(|(i, inp)| match inp.kind {
                InputKind::Terrain { track: t, x_m, .. } if t == track => Some((i, x_m)),
                _ => None,
            })
            .collect();
        let Some(x0) = contacts.iter().map(|c| c.1).reduce(f64::max) else { return Ok(None) };
        Ok(Some(
            self.frequencies_hz
                .iter()
                .zip(&self.h)
                .map(|(&f, hf)| {
                    let w = 2.0 * std::f64::consts::PI * f;
                    hf.iter()
                        .map(|ho| {
                            contacts.iter().fold((0.0, 0.0), |acc, &(i, x)| {
                                let ph = -w * (x0 - x) / speed_m_per_s;
                                let (c, s) = (ph.cos(), ph.sin());
                                let (a, b) = ho[i];
                                (acc.0 + a * c - b * s, acc.1 + a * s + b * c)
                            })
                        })
                        .collect()
                })
                .collect(),
        ))
    }
}

/// `n` frequencies from `f_min` to `f_max` (Hz), logarithmically spaced.
pub fn log_frequencies(f_min: f64, f_max: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![f_min];
    }
    let (a, b) = (f_min.ln(), f_max.ln());
    (0..n).map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp()).collect()
}

/// Frequency responses of `outputs` to every input of `asm` (terrain under
/// each ground contact, each load), linearised about the static
/// equilibrium on flat ground, at `frequencies_hz` (Hz).
pub fn frf(asm: &Assembly, outputs: &[FrfOutput], frequencies_hz: &[f64]) -> Result<Frf, FrfError> {
    frf_with(asm, outputs, frequencies_hz, Linearisation::Tangent)
}

/// As [`frf`], with the amplitude-dependent dampers linearised by `lin`.
pub fn frf_with(
    asm: &Assembly,
    outputs: &[FrfOutput],
    frequencies_hz: &[f64],
    lin: impl Into<Linearisations>,
) -> Result<Frf, FrfError> {
    let inp = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
    let eq = static_equilibrium(asm, &inp)?;
    frf_at(asm, &eq.state, &inp, outputs, frequencies_hz, lin)
}

/// As [`frf_with`], linearised at state `y` with inputs `inp`.
pub fn frf_at(
    asm: &Assembly,
    y: &[f64],
    inp: &Inputs,
    outputs: &[FrfOutput],
    frequencies_hz: &[f64],
    lin: impl Into<Linearisations>,
) -> Result<Frf, FrfError> {
    let out_idx: Vec<usize> = outputs
        .iter()
        .map(|o| {
            asm.dof_index(&o.dof)
                .ok_or_else(|| FrfError::UnknownDof { output: o.name.clone(), dof: o.dof.clone() })
        })
        .collect::<Result<_, _>>()?;
    if let Some(&f) = frequencies_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
        return Err(FrfError::BadFrequency(f));
    }
    let n = asm.n_dof();
    let ns = asm.n_state();
    let lin = lin.into();
    let a = asm.jacobian_with(0.0, y, inp, &lin);
    let inv_m = asm.inverse_mass();
    // Input columns b0 (per unit u) and b1 (per unit u').
    let mut inputs = Vec::new();
    let mut b0: Vec<Vec<f64>> = Vec::new();
    let mut b1: Vec<Vec<f64>> = Vec::new();
    for (ci, c) in asm.connections.iter().enumerate() {
        let End::Terrain { track, x_m } = c.lower else { continue };
        let ej = asm.connection_jacobian_with(ci, 0.0, y, inp, lin.get(ci));
        let (mut c0, mut c1) = (vec![0.0; ns], vec![0.0; ns]);
        for (i, ci_) in c.upper.terms() {
            c0[n + i] += ci_ * ej.force_kin[2] * inv_m[i];
            c1[n + i] += ci_ * ej.force_kin[3] * inv_m[i];
        }
        let o = 2 * n + c.state_offset;
        for s in 0..c.element.n_states() {
            c0[o + s] += ej.rates_kin[s][2];
            c1[o + s] += ej.rates_kin[s][3];
        }
        inputs.push(FrfInput {
            name: format!("terrain under {}", c.name),
            unit: "m",
            kind: InputKind::Terrain { connection: ci, track, x_m },
        });
        b0.push(c0);
        b1.push(c1);
    }
    for (li, l) in asm.loads.iter().enumerate() {
        let mut c0 = vec![0.0; ns];
        for (i, ci_) in l.row.terms() {
            c0[n + i] += ci_ * inv_m[i];
        }
        inputs.push(FrfInput {
            name: format!("force {}", l.name),
            unit: "N",
            kind: InputKind::Load { load: li },
        });
        b0.push(c0);
        b1.push(vec![0.0; ns]);
    }
    let ni = inputs.len();
    // A = Q*H*Q^T once (orthogonal, backward stable); then O(ns^2) per frequency.
    let hess = HessenbergForm::new(&a, &b0, &b1, &out_idx);
    let mut h = Vec::with_capacity(frequencies_hz.len());
    for &f in frequencies_hz {
        let w = 2.0 * std::f64::consts::PI * f;
        let x = hess.states(w);
        let mut hf = Vec::with_capacity(outputs.len());
        for (o, xo) in outputs.iter().zip(&x) {
            let row: Vec<Complex> = xo
                .iter()
                .map(|&(xr, xi)| match o.quantity {
                    Quantity::Displacement => (xr, xi),
                    Quantity::Velocity => (-w * xi, w * xr),
                    Quantity::Acceleration => (-w * w * xr, -w * w * xi),
                })
                .collect();
            if row.iter().any(|c| !(c.0.is_finite() && c.1.is_finite())) {
                return Err(FrfError::Singular(f));
            }
            hf.push(row);
        }
        debug_assert_eq!(hf.first().map_or(ni, Vec::len), ni);
        h.push(hf);
    }
    let output_units = outputs.iter().zip(&out_idx).map(|(o, &i)| o.unit(asm.dof_units[i])).collect();
    Ok(Frf { frequencies_hz: frequencies_hz.to_vec(), inputs, outputs: outputs.to_vec(), output_units, h })
}

/// `A = Q*H*Q^T` with `H` upper Hessenberg and `Q` orthogonal (Householder
/// reflections), so that `(j*w*I - A)^-1*b = Q*(j*w*I - H)^-1*(Q^T*b)`: the
/// reduction costs O(ns^3) once, each frequency O(ns^2) per input (Gaussian
/// elimination with partial pivoting on the Hessenberg matrix, where a
/// column has one entry below the diagonal). Backward stable, unlike an
/// eigenvector expansion with an ill-conditioned eigenbasis (Laub 1981).
struct HessenbergForm {
    /// H, row-major.
    h: Vec<Vec<f64>>,
    /// `Q^T*b0`, `Q^T*b1` per input.
    qb0: Vec<Vec<f64>>,
    qb1: Vec<Vec<f64>>,
    /// Rows of Q for the output DOFs.
    q_out: Vec<Vec<f64>>,
}

impl HessenbergForm {
    fn new(a: &[Vec<f64>], b0: &[Vec<f64>], b1: &[Vec<f64>], out_idx: &[usize]) -> Self {
        let n = a.len();
        let mut h: Vec<Vec<f64>> = a.to_vec();
        let (mut qb0, mut qb1) = (b0.to_vec(), b1.to_vec());
        // Q accumulated as Q = P_0*P_1*...; start from I.
        let mut q: Vec<Vec<f64>> =
            (0..n).map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect()).collect();
        for k in 0..n.saturating_sub(2) {
            let norm = (k + 1..n).map(|i| h[i][k] * h[i][k]).sum::<f64>().sqrt();
            if norm == 0.0 {
                continue;
            }
            let alpha = if h[k + 1][k] > 0.0 { -norm } else { norm };
            let mut v: Vec<f64> = (k + 1..n).map(|i| h[i][k]).collect();
            v[0] -= alpha;
            let vn2: f64 = v.iter().map(|x| x * x).sum();
            if vn2 == 0.0 {
                continue;
            }
            // P = I - 2*v*v^T/|v|^2 acting on indices k+1..n.
            let reflect = |x: &mut [f64]| {
                let d: f64 = v.iter().zip(&x[k + 1..]).map(|(a, b)| a * b).sum::<f64>() * 2.0 / vn2;
                for (xi, vi) in x[k + 1..].iter_mut().zip(&v) {
                    *xi -= d * vi;
                }
            };
            // H <- P*H (columns), H <- H*P (rows); b <- P*b; Q <- Q*P (rows of Q).
            let scale = 2.0 / vn2;
            let dots: Vec<f64> =
                (0..n).map(|c| v.iter().zip(&h[k + 1..]).map(|(vi, row)| vi * row[c]).sum::<f64>()).collect();
            for (vi, row) in v.iter().zip(h[k + 1..].iter_mut()) {
                for (x, d) in row.iter_mut().zip(&dots) {
                    *x -= scale * d * vi;
                }
            }
            for row in h.iter_mut() {
                reflect(row);
            }
            for b in qb0.iter_mut().chain(qb1.iter_mut()) {
                reflect(b);
            }
            for row in q.iter_mut() {
                reflect(row);
            }
            for row in h.iter_mut().skip(k + 2) {
                row[k] = 0.0;
            }
        }
        let q_out = out_idx.iter().map(|&d| q[d].clone()).collect();
        Self { h, qb0, qb1, q_out }
    }

    /// `X_d(w)` for every output DOF and input.
    fn states(&self, w: f64) -> Vec<Vec<Complex>> {
        use faer::c64;
        let n = self.h.len();
        let ni = self.qb0.len();
        let jw = c64::new(0.0, w);
        // M = j*w*I - H (upper Hessenberg), right-hand sides Q^T*(b0 + j*w*b1).
        let mut m: Vec<Vec<c64>> = self
            .h
            .iter()
            .enumerate()
            .map(|(i, row)| {
                row.iter()
                    .enumerate()
                    .map(|(j, &x)| if i == j { jw - x } else { c64::new(-x, 0.0) })
                    .collect()
            })
            .collect();
        let mut rhs: Vec<Vec<c64>> = (0..n)
            .map(|i| (0..ni).map(|k| c64::new(self.qb0[k][i], 0.0) + jw * self.qb1[k][i]).collect())
            .collect();
        for k in 0..n.saturating_sub(1) {
            if m[k + 1][k].norm() > m[k][k].norm() {
                m.swap(k, k + 1);
                rhs.swap(k, k + 1);
            }
            let piv = m[k][k];
            if piv.norm() == 0.0 {
                continue;
            }
            let l = m[k + 1][k] / piv;
            if l.norm() == 0.0 {
                continue;
            }
            let (top, bottom) = m.split_at_mut(k + 1);
            for (x, &y) in bottom[0][k..].iter_mut().zip(&top[k][k..]) {
                *x -= l * y;
            }
            let (rt, rb) = rhs.split_at_mut(k + 1);
            for (x, &y) in rb[0].iter_mut().zip(&rt[k]) {
                *x -= l * y;
            }
        }
        // Back substitution (a zero pivot gives non-finite values: singular).
        for i in (0..n).rev() {
            let (head, tail) = rhs.split_at_mut(i + 1);
            for (kk, x) in head[i].iter_mut().enumerate() {
                let mut acc = *x;
                for (mij, rj) in m[i][i + 1..].iter().zip(tail.iter()) {
                    acc -= *mij * rj[kk];
                }
                *x = acc / m[i][i];
            }
        }
        self.q_out
            .iter()
            .map(|qd| {
                (0..ni)
                    .map(|kk| {
                        let x =
                            qd.iter().zip(&rhs).fold(c64::new(0.0, 0.0), |acc, (&qv, r)| acc + r[kk] * qv);
                        (x.re, x.im)
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::{by_name, jiao2020};
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    /// The state responses `X_d` (per output DOF d, per input) at angular
    /// frequency `w` by an LU solve of the real form of
    /// `(j*w*I - A)(xr + j*xi) = b0 + j*w*b1`.
    fn direct_states(
        a: &[Vec<f64>],
        b0: &[Vec<f64>],
        b1: &[Vec<f64>],
        out_idx: &[usize],
        w: f64,
    ) -> Vec<Vec<Complex>> {
        let ns = a.len();
        let ni = b0.len();
        let m = Mat::from_fn(2 * ns, 2 * ns, |r, c| {
            let (rb, cb) = (r / ns, c / ns);
            let (ri, cj) = (r % ns, c % ns);
            let diag = if ri == cj { w } else { 0.0 };
            match (rb, cb) {
                (0, 0) | (1, 1) => -a[ri][cj],
                (0, 1) => -diag,
                _ => diag,
            }
        });
        let mut rhs = Mat::from_fn(2 * ns, ni, |r, k| if r < ns { b0[k][r] } else { w * b1[k][r - ns] });
        m.partial_piv_lu().solve_in_place(&mut rhs);
        out_idx.iter().map(|&d| (0..ni).map(|k| (rhs[(d, k)], rhs[(ns + d, k)])).collect()).collect()
    }

    /// The Hessenberg solve is backward stable over 0.01-100 Hz for every
    /// preset mount kind, tangent and statistical: the normwise backward
    /// error of `(j*w*I - A)*x = b0 + j*w*b1`,
    /// `|r|_inf/(|j*w*I - A|_inf*|x|_inf + |b|_inf)`, is below 1e-14 (about
    /// n*eps; the dense LU of the real form is held to the same). The
    /// two solutions differ by up to ~1e-6 of the row scale at high
    /// frequency: the preset's `j*w*I - A` is ill-conditioned (soil
    /// stiffness 1e8 N/m next to cab inertias), so that difference is the
    /// problem's conditioning, not either solver's error.
    #[test]
    fn hessenberg_solve_is_backward_stable_for_the_preset() {
        let v = by_name("jiao2020").unwrap();
        let inp = Inputs { terrain: None, speed_m_per_s: 0.0, loads_on: false };
        for kind in jiao2020::MOUNT_KINDS {
            let asm = Assembly::new(&v, Some(kind), &VehicleFile::preset_label("jiao2020")).unwrap();
            let y = static_equilibrium(&asm, &inp).unwrap().state;
            for lin in [Linearisation::Tangent, Linearisation::Statistical { velocity_rms_m_per_s: 0.1 }] {
                let a = asm.jacobian_with(0.0, &y, &inp, lin);
                let ns = a.len();
                // Inputs: the first ground contact's columns and a unit force on the first DOF.
                let (mut b0, mut b1) = (vec![vec![0.0; ns]], vec![vec![0.0; ns]]);
                let ci = asm.connections.iter().position(|c| matches!(c.lower, End::Terrain { .. })).unwrap();
                let c = &asm.connections[ci];
                let ej = asm.connection_jacobian_with(ci, 0.0, &y, &inp, lin);
                let n = asm.n_dof();
                for (i, cc) in c.upper.terms() {
                    b0[0][n + i] += cc * ej.force_kin[2] * asm.inverse_mass()[i];
                    b1[0][n + i] += cc * ej.force_kin[3] * asm.inverse_mass()[i];
                }
                let mut f = vec![0.0; ns];
                f[n] = 1.0 / asm.mass[0];
                b0.push(f);
                b1.push(vec![0.0; ns]);
                let m = HessenbergForm::new(&a, &b0, &b1, &(0..ns).collect::<Vec<_>>());
                let all: Vec<usize> = (0..ns).collect();
                let mut worst = 0.0f64;
                for f in log_frequencies(0.01, 100.0, 41) {
                    let w = 2.0 * std::f64::consts::PI * f;
                    for (which, x) in
                        [("hessenberg", m.states(w)), ("dense", direct_states(&a, &b0, &b1, &all, w))]
                    {
                        for k in 0..b0.len() {
                            // Normwise: |r|_inf / (|M|_inf*|x|_inf + |b|_inf).
                            let (mut r, mut mn, mut bn) = (0.0f64, 0.0f64, 0.0f64);
                            let xn = (0..ns).fold(0.0f64, |s, j| s.max(x[j][k].0.hypot(x[j][k].1)));
                            for i in 0..ns {
                                let (mut rr, mut ri) = (-b0[k][i], -w * b1[k][i]);
                                bn = bn.max(b0[k][i].hypot(w * b1[k][i]));
                                let mut row = 0.0;
                                for j in 0..ns {
                                    let (xr, xi) = x[j][k];
                                    let d = if i == j { w } else { 0.0 };
                                    rr += -a[i][j] * xr - d * xi;
                                    ri += -a[i][j] * xi + d * xr;
                                    row += a[i][j].abs().hypot(d);
                                }
                                r = r.max(rr.hypot(ri));
                                mn = mn.max(row);
                            }
                            let e = r / (mn * xn + bn);
                            assert!(e < 1e-14, "{kind} {lin:?} {which} {f} Hz input {k}: {e:e}");
                            worst = worst.max(e);
                        }
                    }
                }
                eprintln!("{kind} {lin:?}: largest backward error {worst:.1e}");
            }
        }
    }
}
