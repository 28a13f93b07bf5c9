//! Named responses of one run and their statistics.
//!
//! Statistics use the samples `t_k = k/fs` with `settle <= t_k <= T` (both
//! ends included); r.m.s. is `sqrt(mean(a^2))` with the mean not removed
//! (model specification section 8).

use ridelab_model::run::RunOutput;
use ridelab_model::vehicle::{Quantity, ResponseDef};
use ridelab_model::Assembly;
use std::collections::BTreeMap;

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
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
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

/// Summaries of every response, keyed by response name.
pub fn summarize_responses(
    asm: &Assembly,
    responses: &[ResponseDef],
    out: &RunOutput,
    settle_s: f64,
) -> Result<BTreeMap<String, ResponseSummary>, StudyError> {
    let start = window_start(&out.time_s, settle_s);
    if start >= out.time_s.len() {
        return Err(StudyError::EmptyWindow {
            settle_s,
            duration_s: out.time_s.last().copied().unwrap_or(0.0),
        });
    }
    let mut map = BTreeMap::new();
    for r in responses {
        let x = &response_samples(asm, out, r)?[start..];
        let d = asm.dof_index(&r.dof).expect("checked");
        let n = x.len() as f64;
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        let mean = x.iter().sum::<f64>() / n;
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        map.insert(
            r.name.clone(),
            ResponseSummary {
                dof: r.dof.clone(),
                quantity: r.quantity,
                unit: unit_of(asm.dof_units[d], r.quantity),
                rms,
                peak,
                mean,
                samples: x.len(),
            },
        );
    }
    Ok(map)
}

/// Options of the response evaluation.
#[derive(Debug, Clone, Default)]
pub struct EvaluationSettings {
    /// ISO 2631-1 evaluation options (realisation, averaging time, Welch and peak options);
    /// `stats_start_s` is overwritten by the settle time.
    pub comfort: ridelab_comfort::EvaluationOptions,
}

/// Statistics and ISO 2631-1 evaluation of one response.
#[derive(Debug, Clone, serde::Serialize)]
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
    /// Motion sickness dose value, `unit`*s^0.5.
    pub msdv: Option<f64>,
    /// Maximum transient vibration value (linear running r.m.s., 1 s), in `unit`.
    pub mtvv: Option<f64>,
    /// MTVV with exponential averaging (1 s), in `unit`.
    pub mtvv_exponential: Option<f64>,
    /// Crest factor of the weighted signal (peak / a_w), dimensionless.
    pub crest_factor: Option<f64>,
    /// Whether ISO 2631-1 6.3's basic method suffices (MTVV/a_w <= 1.5 and VDV/(a_w T^1/4) <= 1.75).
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

/// Statistics, PSD peaks and (where the response names a weighting) the
/// ISO 2631-1 evaluation of every response, keyed by response name.
pub fn evaluate_responses(
    asm: &Assembly,
    responses: &[ResponseDef],
    out: &RunOutput,
    settle_s: f64,
    sample_rate_hz: f64,
    settings: &EvaluationSettings,
) -> Result<BTreeMap<String, ResponseReport>, EvaluationError> {
    let summaries = summarize_responses(asm, responses, out, settle_s)?;
    let start = window_start(&out.time_s, settle_s);
    let mut opts = settings.comfort.clone();
    opts.stats_start_s = out.time_s[start];
    let mut map = BTreeMap::new();
    for r in responses {
        let all = response_samples(asm, out, r)?;
        let window = &all[start..];
        let name = r.name.clone();
        let mut welch_opts = opts.welch.clone();
        if welch_opts.segment_length > window.len() {
            welch_opts.segment_length = window.len().next_power_of_two() / 2;
        }
        let psd = ridelab_signal::welch(window, sample_rate_hz, &welch_opts)
            .map_err(|source| EvaluationError::Signal { response: name.clone(), source })?;
        let peaks = ridelab_signal::find_peaks(&psd, &opts.peaks);
        let max_psd_below_4hz = max_psd_below(&psd, 4.0);
        let mut rep = ResponseReport {
            summary: summaries[&r.name].clone(),
            weighting: None,
            weighted_rms: None,
            vdv: None,
            msdv: None,
            mtvv: None,
            mtvv_exponential: None,
            crest_factor: None,
            basic_method_sufficient: None,
            peaks,
            max_psd_below_4hz,
            psd,
        };
        if let Some(wname) = &r.weighting {
            let w: ridelab_comfort::Weighting = wname.parse().map_err(|_| {
                EvaluationError::UnknownWeighting { response: name.clone(), weighting: wname.clone() }
            })?;
            let ev = ridelab_comfort::evaluate_channel(all, sample_rate_hz, w, &opts)
                .map_err(|source| EvaluationError::Comfort { response: name.clone(), source })?;
            rep.weighting = Some(w.to_string());
            rep.weighted_rms = Some(ev.weighted_rms);
            rep.vdv = Some(ev.vdv);
            rep.msdv = Some(ev.msdv);
            rep.mtvv = Some(ev.mtvv_linear);
            rep.mtvv_exponential = Some(ev.mtvv_exponential);
            rep.crest_factor = Some(ev.crest_factor);
            rep.basic_method_sufficient = Some(ev.basic_method_sufficient);
        }
        map.insert(name, rep);
    }
    Ok(map)
}
