//! Named responses of one run and their statistics.
//!
//! Statistics use the samples `t_k = k/fs` with `settle <= t_k <= T` (both
//! ends included); r.m.s. is `sqrt(mean(a^2))` with the mean not removed
//! (docs/model-jiao2020.md section 8). The report types live here; the
//! statistics themselves are computed in [`crate::stream`], online during a
//! run or, by [`crate::stream::evaluate_responses`], from a recorded one.

use ridelab_model::run::RunOutput;
use ridelab_model::vehicle::{Quantity, ResponseDef};
use ridelab_model::Assembly;

/// Errors of studies.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A response refers to something the run did not record.
    #[error("response `{0}`: its DOF was not recorded in this run")]
    NotRecorded(String),
    /// A connection's end moves with a DOF the run did not record.
    #[error("connection `{connection}`: DOF `{dof}` was not recorded in this run")]
    ConnectionNotRecorded {
        /// Connection name.
        connection: String,
        /// DOF name.
        dof: String,
    },
    /// The statistics window is empty.
    #[error("statistics window is empty: settle time {settle_s} s is not below the duration {duration_s} s")]
    EmptyWindow {
        /// Settle time, s.
        settle_s: f64,
        /// Duration, s.
        duration_s: f64,
    },
}

/// Statistics of one response.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResponseSummary {
    /// DOF name.
    pub dof: String,
    /// Quantity.
    pub quantity: Quantity,
    /// Unit of the samples (e.g. `m/s^2`, `rad/s^2`).
    pub unit: String,
    /// Unweighted r.m.s. over the statistics window, in `unit`.
    pub rms: f64,
    /// Largest |value| over the window, in `unit`.
    pub peak: f64,
    /// Mean over the window, in `unit`.
    pub mean: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// Unit of a quantity of a DOF with base unit `m` or `rad`.
pub fn unit_of(base: &str, q: Quantity) -> String {
    match q {
        Quantity::Displacement => base.to_string(),
        Quantity::Velocity => format!("{base}/s"),
        Quantity::Acceleration => format!("{base}/s^2"),
    }
}

/// First sample index of the statistics window.
pub fn window_start(time_s: &[f64], settle_s: f64) -> usize {
    time_s.partition_point(|&t| t < settle_s - 1e-9)
}

/// The samples of a response over the whole run.
pub fn response_samples<'a>(
    asm: &Assembly,
    out: &'a RunOutput,
    r: &ResponseDef,
) -> Result<&'a [f64], StudyError> {
    let d = asm.dof_index(&r.dof).ok_or_else(|| StudyError::NotRecorded(r.name.clone()))?;
    let s = out.dof(d).ok_or_else(|| StudyError::NotRecorded(r.name.clone()))?;
    Ok(match r.quantity {
        Quantity::Displacement => &s.displacement,
        Quantity::Velocity => &s.velocity,
        Quantity::Acceleration => &s.acceleration,
    })
}

/// Options of the response evaluation.
#[derive(Debug, Clone, Default)]
pub struct EvaluationSettings {
    /// ISO 2631-1 evaluation options (realisation, averaging time, Welch and peak options);
    /// `stats_start_s` is overwritten by the settle time, and `skip_start_up`
    /// does not apply (a run starts at rest: its start-up is no transient of
    /// a signal cut off, and the settle time is the user's).
    pub comfort: ridelab_comfort::EvaluationOptions,
}

/// Statistics and ISO 2631-1 evaluation of one response.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ResponseReport {
    /// Unweighted statistics.
    #[serde(flatten)]
    pub summary: ResponseSummary,
    /// ISO 2631-1 weighting applied (None: the response names none).
    pub weighting: Option<String>,
    /// Weighted r.m.s. a_w over the window, in `unit`.
    pub weighted_rms: Option<f64>,
    /// Vibration dose value of the weighted signal over the window, `unit`*s^0.25.
    pub vdv: Option<f64>,
    /// Motion sickness dose value of the Wf-weighted signal (ISO 2631-1 9.2.2,
    /// whatever the response's own weighting; None for a rotational response), `unit`*s^0.5.
    pub msdv: Option<f64>,
    /// Maximum transient vibration value (linear running r.m.s., 1 s), in `unit`.
    pub mtvv: Option<f64>,
    /// MTVV with exponential averaging (1 s), in `unit`.
    pub mtvv_exponential: Option<f64>,
    /// Crest factor of the weighted signal (peak / a_w), dimensionless.
    pub crest_factor: Option<f64>,
    /// Whether ISO 2631-1's basic method suffices: crest factor <= 9 (6.2.1),
    /// MTVV/a_w <= 1.5 and VDV/(a_w T^1/4) <= 1.75 (6.3).
    pub basic_method_sufficient: Option<bool>,
    /// Resonance peaks of the unweighted PSD (Welch, Hann, 50 % overlap, one-sided).
    pub peaks: Vec<ridelab_signal::Peak>,
    /// Largest PSD value at 0 < f < 4 Hz: `[frequency Hz, density unit^2/Hz]`.
    pub max_psd_below_4hz: Option<[f64; 2]>,
    /// The unweighted PSD (for figures; not serialised).
    #[serde(skip)]
    pub psd: ridelab_signal::Psd,
}

/// Errors of the evaluation step.
#[derive(Debug, thiserror::Error)]
pub enum EvaluationError {
    /// Statistics failed.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The weighting name is unknown.
    #[error("response `{response}`: unknown weighting `{weighting}`")]
    UnknownWeighting {
        /// Response name.
        response: String,
        /// The name given.
        weighting: String,
    },
    /// The comfort evaluation failed.
    #[error("response `{response}`: {source}")]
    Comfort {
        /// Response name.
        response: String,
        /// Cause.
        source: ridelab_comfort::ComfortError,
    },
    /// The PSD failed.
    #[error("response `{response}`: {source}")]
    Signal {
        /// Response name.
        response: String,
        /// Cause.
        source: ridelab_signal::SignalError,
    },
}

/// The largest PSD value at `0 < f < f_max_hz`: `[frequency Hz, density]`.
pub fn max_psd_below(psd: &ridelab_signal::Psd, f_max_hz: f64) -> Option<[f64; 2]> {
    psd.frequency_hz.iter().zip(&psd.density).filter(|(f, _)| **f > 0.0 && **f < f_max_hz).fold(
        None,
        |best: Option<[f64; 2]>, (f, d)| match best {
            Some(b) if b[1] >= *d => Some(b),
            _ => Some([*f, *d]),
        },
    )
}
