//! Frequency response functions of the vehicle linearised about its static
//! equilibrium (flat ground, loads off).
//!
//! With `A` the analytic Jacobian ([`crate::assembly::Assembly::jacobian`])
//! the linear system is `y' = A*y + b0*u + b1*u'` for each input `u`, so in
//! steady state at angular frequency `omega = 2*pi*f` the state response
//! per unit input is `X = (j*omega*I - A)^-1 * (b0 + j*omega*b1)`, and an
//! output DOF i gives `H = X_i` (displacement), `j*omega*X_i` (velocity) or
//! `-omega^2*X_i` (acceleration).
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
pub use crate::elements::Linearisation;
use crate::equilibrium::static_equilibrium;
use crate::error::RunError;
use crate::vehicle::{Quantity, VehicleFile};
use faer::linalg::solvers::Solve;
use faer::Mat;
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
    lin: Linearisation,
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
    lin: Linearisation,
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
    let a = asm.jacobian_with(0.0, y, inp, lin);
    let inv_m = asm.inverse_mass();
    // Input columns b0 (per unit u) and b1 (per unit u').
    let mut inputs = Vec::new();
    let mut b0: Vec<Vec<f64>> = Vec::new();
    let mut b1: Vec<Vec<f64>> = Vec::new();
    for (ci, c) in asm.connections.iter().enumerate() {
        let End::Terrain { track, x_m } = c.lower else { continue };
        let ej = asm.connection_jacobian_with(ci, 0.0, y, inp, lin);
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
    let mut h = Vec::with_capacity(frequencies_hz.len());
    for &f in frequencies_hz {
        let w = 2.0 * std::f64::consts::PI * f;
        // Real form of (j*w*I - A)(xr + j*xi) = br + j*bi.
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
        let mut hf = Vec::with_capacity(outputs.len());
        for (o, &di) in outputs.iter().zip(&out_idx) {
            let row: Vec<Complex> = (0..ni)
                .map(|k| {
                    let (xr, xi) = (rhs[(di, k)], rhs[(ns + di, k)]);
                    match o.quantity {
                        Quantity::Displacement => (xr, xi),
                        Quantity::Velocity => (-w * xi, w * xr),
                        Quantity::Acceleration => (-w * w * xr, -w * w * xi),
                    }
                })
                .collect();
            if row.iter().any(|c| !(c.0.is_finite() && c.1.is_finite())) {
                return Err(FrfError::Singular(f));
            }
            hf.push(row);
        }
        h.push(hf);
    }
    let output_units = outputs.iter().zip(&out_idx).map(|(o, &i)| o.unit(asm.dof_units[i])).collect();
    Ok(Frf { frequencies_hz: frequencies_hz.to_vec(), inputs, outputs: outputs.to_vec(), output_units, h })
}
