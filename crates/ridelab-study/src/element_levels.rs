//! Response levels of each force element over a run's statistics window,
//! for the statistical linearisation of the amplitude-dependent elements
//! (`ridelab simulate` writes them to its summary under `elements`;
//! `ridelab modes --linearise-at` reads them back).
//!
//! For every translational connection, over the samples `settle <= t_k <= T`:
//! - `velocity_rms_m_per_s`: r.m.s. of the compression rate
//!   `delta_dot = w_L' - w_U'` (m/s; mean not removed), the level at which the
//!   `c*|v|^beta*sign(v)` dampers are linearised;
//! - `compression_mean_m` and `compression_std_m`: mean and standard
//!   deviation of the compression `delta = w_L - w_U` (m; for a ground end
//!   `w_L` is the terrain elevation under the contact);
//! - for a unilateral contact (Bekker tyre, soil with `unilateral`):
//!   `open_fraction`, the fraction of samples with `delta <= 0` (the
//!   contact is open quasi-statically: the tyre and soil are unloaded at
//!   `delta = 0`; the massless tyre node can lag, so this estimates rather
//!   than counts zero-force time), and `contact_probability_gaussian`,
//!   `Phi(mean/std)`, the probability of `delta > 0` for a Gaussian
//!   compression, which is what the statistical linearisation uses.
//!
//! The connection rows are evaluated from the recorded DOF displacements
//! and velocities, so every DOF of a body end must have been recorded.

use crate::response::{window_start, StudyError};
use ridelab_model::assembly::{End, Inputs};
use ridelab_model::elements::{gaussian_contact_probability, Element, Motion};
use ridelab_model::run::RunOutput;
use ridelab_model::Assembly;
use ridelab_terrain::Profile;

/// The response level of one connection over the statistics window.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ElementLevel {
    /// Connection name.
    #[serde(skip)]
    pub connection: String,
    /// Element kind as in the vehicle file.
    pub kind: &'static str,
    /// r.m.s. of the compression rate across the element, m/s.
    pub velocity_rms_m_per_s: f64,
    /// Mean compression, m.
    pub compression_mean_m: f64,
    /// Standard deviation of the compression, m.
    pub compression_std_m: f64,
    /// Unilateral contacts: fraction of samples with compression <= 0, 0..1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_fraction: Option<f64>,
    /// Unilateral contacts: `Phi(mean/std)`, 0..1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_probability_gaussian: Option<f64>,
}

/// Whether an element is a unilateral contact.
pub fn is_unilateral(e: &Element) -> bool {
    match e {
        Element::BekkerTyre(_) => true,
        Element::ElastoplasticSoil(s) => s.unilateral,
        _ => false,
    }
}

/// Response levels of every translational connection of `asm` in run
/// `out` (made on `terrain` at `speed_m_per_s`, m/s) over `[settle_s, T]`.
pub fn element_levels(
    asm: &Assembly,
    out: &RunOutput,
    terrain: Option<&Profile>,
    speed_m_per_s: f64,
    settle_s: f64,
) -> Result<Vec<ElementLevel>, StudyError> {
    let n = asm.n_dof();
    let start = window_start(&out.time_s, settle_s);
    let len = out.time_s.len().saturating_sub(start);
    if len == 0 {
        return Err(StudyError::EmptyWindow {
            settle_s,
            duration_s: out.time_s.last().copied().unwrap_or(0.0),
        });
    }
    // Which recorded series holds each DOF.
    let mut series_of = vec![None; n];
    for (k, s) in out.series.iter().enumerate() {
        series_of[s.dof] = Some(k);
    }
    let inp = Inputs { terrain, speed_m_per_s, loads_on: true };
    let mut levels = Vec::new();
    for (ci, c) in asm.connections.iter().enumerate() {
        if c.element.motion() != Motion::Translational {
            continue;
        }
        let mut dofs: Vec<usize> = c.upper.terms().map(|(j, _)| j).collect();
        if let End::Body(r) = &c.lower {
            dofs.extend(r.terms().map(|(j, _)| j));
        }
        if let Some(&d) = dofs.iter().find(|&&d| series_of[d].is_none()) {
            return Err(StudyError::ConnectionNotRecorded {
                connection: c.name.clone(),
                dof: asm.dof_names[d].clone(),
            });
        }
        let mut y = vec![0.0; asm.n_state()];
        let (mut sv2, mut sd, mut sd2, mut open) = (0.0, 0.0, 0.0, 0usize);
        for k in start..out.time_s.len() {
            for &d in &dofs {
                let s = &out.series[series_of[d].expect("checked")];
                y[d] = s.displacement[k];
                y[n + d] = s.velocity[k];
            }
            let kin = asm.connection_kinematics(ci, out.time_s[k], &y, &inp);
            let (delta, rate) = (kin.delta(), kin.delta_dot());
            sv2 += rate * rate;
            sd += delta;
            sd2 += delta * delta;
            if delta <= 0.0 {
                open += 1;
            }
        }
        let m = len as f64;
        let mean = sd / m;
        let std = (sd2 / m - mean * mean).max(0.0).sqrt();
        let uni = is_unilateral(&c.element);
        levels.push(ElementLevel {
            connection: c.name.clone(),
            kind: c.element.kind_name(),
            velocity_rms_m_per_s: (sv2 / m).sqrt(),
            compression_mean_m: mean,
            compression_std_m: std,
            open_fraction: uni.then_some(open as f64 / m),
            contact_probability_gaussian: uni.then(|| gaussian_contact_probability(mean, std)),
        });
    }
    Ok(levels)
}
