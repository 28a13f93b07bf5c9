//! Typed results of the linearised vehicle: its modes ([`ModesReport`],
//! what `ridelab modes --json` prints) and its frequency responses
//! ([`FrfReport`], what `ridelab frf` writes as `frf.csv` and prints with
//! `--json`), both `Serialize` and `Deserialize`; and the per-connection
//! linearisation as reported ([`linearisation_by_connection`]).
//!
//! Conventions: frequencies in Hz, eigenvalues' real parts in 1/s and
//! imaginary parts in rad/s; mode shapes normalised so that their largest
//! entry is 1 (m or rad per unit); FRF magnitudes in the output's unit per
//! the input's unit (m of terrain elevation, N of force), phases in degrees.

use ridelab_model::elements::{Linearisation, Linearisations};
use ridelab_model::frf::{Complex, Frf, FrfError};
use ridelab_model::modal::ModalAnalysis;
use ridelab_model::Assembly;
use ridelab_terrain::Track;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The statistical-linearisation formula, for help texts and JSON output.
pub const STATISTICAL_FORMULA: &str =
    "Gaussian statistical linearisation: a damper F = c*|v|^beta*sign(v) gets \
c_eq = E[F*v]/E[v^2] = beta*c*sigma^(beta-1)*2^((beta-1)/2)*Gamma(beta/2)/sqrt(pi) \
(c*sigma*sqrt(8/pi) for beta = 2) at the r.m.s. sigma of its relative velocity; a unilateral \
contact gets its contact stiffness times P(delta > 0) = Phi(mean/std) of its compression";

/// The linearisation of every amplitude-dependent element by one Gaussian
/// velocity r.m.s. across each damper, m/s (`None`: the tangent at rest),
/// and its description; an error says why the level is refused.
pub fn damper_linearisation(velocity_rms_m_per_s: Option<f64>) -> Result<(Linearisation, String), String> {
    match velocity_rms_m_per_s {
        None => Ok((Linearisation::Tangent, "tangent".to_string())),
        Some(s) if s.is_finite() && s >= 0.0 => Ok((
            Linearisation::Statistical { velocity_rms_m_per_s: s },
            format!("statistical, Gaussian velocity r.m.s. {s} m/s across each nonlinear damper ({STATISTICAL_FORMULA})"),
        )),
        Some(s) => Err(format!("must be a finite number of m/s >= 0, got {s}")),
    }
}

/// How one amplitude-dependent connection was linearised.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConnectionLinearisation {
    /// The velocity r.m.s. its damping was linearised at, m/s.
    pub velocity_rms_m_per_s: f64,
    /// The contact probability its stiffness was scaled by (unilateral contacts), dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_probability: Option<f64>,
}

/// Connection name -> its linearisation, for the connections not taken at their tangent.
pub fn linearisation_by_connection(
    asm: &Assembly,
    lin: &Linearisations,
) -> BTreeMap<String, ConnectionLinearisation> {
    asm.connections
        .iter()
        .enumerate()
        .filter_map(|(ci, c)| {
            let l = match lin.get(ci) {
                Linearisation::Tangent => return None,
                Linearisation::Statistical { velocity_rms_m_per_s } => {
                    ConnectionLinearisation { velocity_rms_m_per_s, contact_probability: None }
                }
                Linearisation::Gaussian { velocity_rms_m_per_s, contact_probability } => {
                    ConnectionLinearisation {
                        velocity_rms_m_per_s,
                        contact_probability: Some(contact_probability),
                    }
                }
            };
            Some((c.name.clone(), l))
        })
        .collect()
}

/// What the linearisation is about (`linearised_about`).
pub const LINEARISED_ABOUT: &str = "static equilibrium, flat ground, loads off";

/// An eigenvalue: `re_per_s` (1/s) and `im_rad_per_s` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EigenvalueReport {
    /// Real part, 1/s.
    pub re_per_s: f64,
    /// Imaginary part, rad/s.
    pub im_rad_per_s: f64,
}

/// One oscillatory mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// Damped natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio, dimensionless.
    pub damping_ratio: f64,
    /// The eigenvalue.
    pub eigenvalue: EigenvalueReport,
    /// DOF name -> real part of the shape (largest entry 1).
    pub shape: BTreeMap<String, f64>,
    /// DOF name -> imaginary part of the shape.
    pub shape_imag: BTreeMap<String, f64>,
    /// Body name -> fraction of the mode's kinetic energy.
    pub energy_share: BTreeMap<String, f64>,
    /// DOF name -> fraction of the mode's kinetic energy.
    pub kinetic_energy_share_by_dof: BTreeMap<String, f64>,
    /// Connection name -> fraction of the mode's strain energy.
    pub strain_energy_share: BTreeMap<String, f64>,
}

/// One real (first-order) mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FirstOrderReport {
    /// Eigenvalue, 1/s.
    pub lambda_per_s: f64,
    /// Time constant `-1/lambda`, s (None for lambda = 0).
    pub time_constant_s: Option<f64>,
    /// The state that dominates it.
    pub dominant_state: String,
}

/// The modes of the linearised vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModesReport {
    /// The vehicle's name.
    pub vehicle: String,
    /// The mount variant (None: the vehicle's own elements).
    pub mount: Option<String>,
    /// What it is linearised about ([`LINEARISED_ABOUT`]).
    pub linearised_about: String,
    /// The linearisation of the amplitude-dependent elements, in words.
    pub linearisation: String,
    /// Connection -> its linearisation (those not at their tangent).
    pub linearisation_by_connection: BTreeMap<String, ConnectionLinearisation>,
    /// Key -> unit or meaning.
    pub units: BTreeMap<String, String>,
    /// The oscillatory modes, by frequency.
    pub modes: Vec<ModeReport>,
    /// The real modes.
    pub first_order: Vec<FirstOrderReport>,
}

impl ModesReport {
    /// The report of a modal analysis of `asm` linearised as `lin`
    /// (`lin_text` describes it).
    pub fn new(asm: &Assembly, m: &ModalAnalysis, lin: &Linearisations, lin_text: &str) -> Self {
        let modes = m
            .modes
            .iter()
            .map(|md| {
                let by_dof = |f: &dyn Fn(&ridelab_model::modal::ShapeEntry) -> f64| {
                    md.shape.iter().map(|e| (e.dof.clone(), f(e))).collect()
                };
                ModeReport {
                    frequency_hz: md.frequency_hz,
                    damping_ratio: md.damping_ratio,
                    eigenvalue: EigenvalueReport {
                        re_per_s: md.eigenvalue.re,
                        im_rad_per_s: md.eigenvalue.im,
                    },
                    shape: by_dof(&|e| e.re),
                    shape_imag: by_dof(&|e| e.im),
                    energy_share: md.kinetic_energy.iter().map(|s| (s.name.clone(), s.share)).collect(),
                    kinetic_energy_share_by_dof: by_dof(&|e| e.kinetic_share),
                    strain_energy_share: md.strain_energy.iter().map(|s| (s.name.clone(), s.share)).collect(),
                }
            })
            .collect();
        let first_order = m
            .first_order
            .iter()
            .map(|f| FirstOrderReport {
                lambda_per_s: f.lambda_per_s,
                time_constant_s: f.time_constant_s,
                dominant_state: f.dominant_state.clone(),
            })
            .collect();
        let units = [
            ("frequency_hz", "Hz"),
            ("damping_ratio", "1"),
            ("shape", "m or rad per unit of the largest entry (normalised to 1)"),
            ("energy_share", "fraction of the mode's kinetic energy per body"),
            ("strain_energy_share", "fraction of the mode's strain energy per connection"),
            ("time_constant_s", "s"),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
        Self {
            vehicle: asm.name.clone(),
            mount: asm.mount.clone(),
            linearised_about: LINEARISED_ABOUT.into(),
            linearisation: lin_text.into(),
            linearisation_by_connection: linearisation_by_connection(asm, lin),
            units,
            modes,
            first_order,
        }
    }
}

/// A named signal of an FRF with its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrfSignal {
    /// Its name.
    pub name: String,
    /// Its unit (`m`, `N`, `m/s^2`, `rad/s^2`, ...).
    pub unit: String,
}

/// The frequency responses of the linearised vehicle: from each input
/// (terrain under each contact, each load's force, and each track with the
/// wheelbase delay at `speed_m_per_s`) to each output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrfReport {
    /// The vehicle's name.
    pub vehicle: String,
    /// The mount variant (None: the vehicle's own elements).
    pub mount: Option<String>,
    /// The linearisation, in words.
    pub linearisation: String,
    /// Speed of the per-track inputs' wheelbase delay, m/s.
    pub speed_m_per_s: f64,
    /// Frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// The outputs.
    pub outputs: Vec<FrfSignal>,
    /// The inputs.
    pub inputs: Vec<FrfSignal>,
    /// `|H|`, `[output][input][frequency]`, output unit per input unit.
    pub magnitude: Vec<Vec<Vec<f64>>>,
    /// `arg H`, degrees, `[output][input][frequency]`.
    pub phase_deg: Vec<Vec<Vec<f64>>>,
}

impl FrfReport {
    /// The report of `r`, with the per-track inputs at `speed_m_per_s` added.
    pub fn new(asm: &Assembly, r: &Frf, speed_m_per_s: f64, lin_text: &str) -> Result<Self, FrfError> {
        let mut inputs: Vec<FrfSignal> =
            r.inputs.iter().map(|i| FrfSignal { name: i.name.clone(), unit: i.unit.to_string() }).collect();
        // `[input][frequency][output]`.
        let mut h: Vec<Vec<Vec<Complex>>> = (0..r.inputs.len())
            .map(|i| r.h.iter().map(|hf| hf.iter().map(|ho| ho[i]).collect()).collect())
            .collect();
        for (track, label) in [(Track::Left, "left"), (Track::Right, "right")] {
            if let Some(ht) = r.track(track, speed_m_per_s)? {
                inputs.push(FrfSignal {
                    name: format!("{label} track at {speed_m_per_s} m/s (wheelbase delay)"),
                    unit: "m".into(),
                });
                h.push(ht);
            }
        }
        let per = |f: fn(Complex) -> f64| -> Vec<Vec<Vec<f64>>> {
            (0..r.outputs.len())
                .map(|o| h.iter().map(|hi| hi.iter().map(|hf| f(hf[o])).collect()).collect())
                .collect()
        };
        Ok(Self {
            vehicle: asm.name.clone(),
            mount: asm.mount.clone(),
            linearisation: lin_text.into(),
            speed_m_per_s,
            frequencies_hz: r.frequencies_hz.clone(),
            outputs: r
                .outputs
                .iter()
                .zip(&r.output_units)
                .map(|(o, u)| FrfSignal { name: o.name.clone(), unit: u.clone() })
                .collect(),
            inputs,
            magnitude: per(|c| c.0.hypot(c.1)),
            phase_deg: per(|c| c.1.atan2(c.0).to_degrees()),
        })
    }

    /// Writes the CSV: a `frequency [Hz]` column, then for each output and
    /// input `OUTPUT / INPUT magnitude [(out unit)/in unit]` and `... phase [deg]`.
    pub fn write_csv(&self, w: &mut dyn std::io::Write) -> Result<(), csv::Error> {
        let mut cw = csv::Writer::from_writer(w);
        let mut header = vec!["frequency [Hz]".to_string()];
        for out in &self.outputs {
            for inp in &self.inputs {
                let unit = format!("({})/{}", out.unit, inp.unit);
                header.push(format!("{} / {} magnitude [{unit}]", out.name, inp.name));
                header.push(format!("{} / {} phase [deg]", out.name, inp.name));
            }
        }
        cw.write_record(&header)?;
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            let mut rec = vec![format!("{f:.6e}")];
            for o in 0..self.outputs.len() {
                for i in 0..self.inputs.len() {
                    rec.push(format!("{:.9e}", self.magnitude[o][i][k]));
                    rec.push(format!("{:.6}", self.phase_deg[o][i][k]));
                }
            }
            cw.write_record(&rec)?;
        }
        cw.flush()?;
        Ok(())
    }
}
