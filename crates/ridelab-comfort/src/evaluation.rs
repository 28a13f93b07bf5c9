//! Evaluation of one channel: weighting, metrics, PSD and peaks.

use serde::{Deserialize, Serialize};

use crate::metrics::{compute_metrics, Metrics};
use crate::{weight_exact, weight_iir, ComfortError, Weighting};

/// Which realisation of the weighting filter to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Realisation {
    /// Frequency-domain, zero-padded (see [`weight_exact`]). Default.
    #[default]
    Exact,
    /// Causal IIR cascade (see [`crate::IirWeightingFilter`]).
    Iir,
}

impl std::str::FromStr for Realisation {
    type Err = ComfortError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "exact" => Ok(Realisation::Exact),
            "iir" => Ok(Realisation::Iir),
            _ => Err(ComfortError::BadOption {
                option: "realisation",
                reason: format!("`{s}` is neither `exact` nor `iir`"),
            }),
        }
    }
}

/// Options of [`evaluate_channel`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationOptions {
    /// Filter realisation. Default [`Realisation::Exact`].
    pub realisation: Realisation,
    /// Statistics use samples with `t_k = k / fs ≥ stats_start_s`, s. Default 0 (the engine
    /// passes 5 s for its 60 s records).
    pub stats_start_s: f64,
    /// Start the statistics no earlier than the weighting filter's start-up
    /// time [`start_up_s`] (where the record is more than twice as long).
    /// Default true; false takes `stats_start_s` as given.
    #[serde(default = "yes")]
    pub skip_start_up: bool,
    /// Integration time τ of the running r.m.s. (MTVV), s. Default 1 s.
    pub integration_time_s: f64,
    /// Peak detection in the PSD of the unweighted statistics window.
    pub peaks: ridelab_signal::PeakOptions,
    /// Welch options of that PSD (segment length is shortened to the largest power of two
    /// that fits when the window is shorter than one segment).
    pub welch: ridelab_signal::WelchOptions,
}

fn yes() -> bool {
    true
}

impl Default for EvaluationOptions {
    fn default() -> Self {
        Self {
            realisation: Realisation::Exact,
            stats_start_s: 0.0,
            skip_start_up: true,
            integration_time_s: 1.0,
            peaks: Default::default(),
            welch: Default::default(),
        }
    }
}

/// Evaluation of one channel. Accelerations in m/s² (rad/s² for rotational channels).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelEvaluation {
    /// Weighting applied.
    pub weighting: Weighting,
    /// Realisation used.
    pub realisation: Realisation,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Start of the statistics window, s.
    pub stats_start_s: f64,
    /// The weighting filter's start-up time from the record's first sample
    /// ([`start_up_s`]), s.
    #[serde(default)]
    pub start_up_s: f64,
    /// The statistics window starts within the filter's start-up
    /// (`stats_start_s < start_up_s`): crest factor, MTVV and VDV may read
    /// high ([`crate::assessment::start_up_warning`]).
    #[serde(default)]
    pub start_up_in_window: bool,
    /// Duration of the statistics window, s.
    pub duration_s: f64,
    /// Unweighted r.m.s. (mean not removed), m/s².
    pub rms: f64,
    /// Weighted r.m.s. a_w, m/s².
    pub weighted_rms: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Motion sickness dose value of the Wf-weighted signal (ISO 2631-1 9.2.2,
    /// whatever the channel's own weighting; meaningful for vertical motion), m/s^1.5.
    pub msdv: f64,
    /// MTVV, linear integration over τ, m/s².
    pub mtvv_linear: f64,
    /// MTVV, exponential averaging with τ, m/s².
    pub mtvv_exponential: f64,
    /// The MTVV's integration time τ asked for, s.
    #[serde(default)]
    pub integration_time_s: f64,
    /// The time the MTVVs integrate over, `min(τ, duration_s)`, s (a record
    /// shorter than τ: its MTVV is its r.m.s.).
    #[serde(default)]
    pub mtvv_integration_s: f64,
    /// Peak of the weighted signal, m/s².
    pub peak: f64,
    /// Crest factor (weighted peak / a_w), dimensionless.
    pub crest_factor: f64,
    /// `MTVV_linear / a_w` (ISO 2631-1 6.3), dimensionless.
    pub mtvv_ratio: f64,
    /// `VDV / (a_w T^{1/4})` (ISO 2631-1 6.3), dimensionless.
    pub vdv_ratio: f64,
    /// `mtvv_ratio > 1.5`.
    pub mtvv_ratio_exceeded: bool,
    /// `vdv_ratio > 1.75`.
    pub vdv_ratio_exceeded: bool,
    /// `crest_factor > 9` (ISO 2631-1 6.2.1): the basic method may
    /// underestimate; for repeated shocks on a seat see ISO 2631-5
    /// ([`crate::iso2631_5`]).
    pub crest_factor_exceeded: bool,
    /// Crest factor at most 9 and neither ratio exceeded: the basic (r.m.s.)
    /// method is sufficient (ISO 2631-1 6.2.1, 6.3).
    pub basic_method_sufficient: bool,
    /// Resonance peaks of the PSD of the unweighted statistics window.
    pub peaks: Vec<ridelab_signal::Peak>,
    /// That PSD ((m/s²)²/Hz); not serialised.
    #[serde(skip, default)]
    pub psd: ridelab_signal::Psd,
}

/// The index of the first sample `t_k = k/fs` at or after `start_s` (s): the
/// start of a statistics window (a sample within 1e-9 s before counts).
pub fn first_sample_at(start_s: f64, sample_rate_hz: f64) -> usize {
    (start_s * sample_rate_hz - 1e-9).ceil().max(0.0) as usize
}

/// The weighting's start-up transient has decayed by this factor at
/// [`start_up_s`], dimensionless.
pub const START_UP_DECAY: f64 = 1e3;

/// The weighting filter's start-up time, s: `ln(START_UP_DECAY) / σ_min`
/// with σ_min its slowest pole decay ([`Weighting::slowest_decay_per_s`]):
/// 3.9 s for Wk, Wd, Wc, We; 19.5 s for Wf. Both realisations start from rest
/// at the record's first sample, so a record's first seconds hold the
/// filter's response to being switched on (a steady 8 Hz sine through Wd
/// reads crest factor 2.0 there instead of 1.41).
pub fn start_up_s(weighting: Weighting) -> f64 {
    START_UP_DECAY.ln() / weighting.slowest_decay_per_s()
}

/// The start of the statistics window, s, of a record `record_s` long
/// whose filter starts from rest at its first sample and settles in
/// `start_up_s`: `stats_start_s`, or with `skip_start_up` the later of it
/// and `start_up_s` where the record is more than twice that long (a
/// shorter record keeps `stats_start_s`). The one rule of ISO 2631-1's
/// statistics ([`evaluate_channel`], the weighting's [`start_up_s`]) and
/// ISO 2631-5's ([`crate::iso2631_5::assess_shocks`], the spine filter's
/// [`crate::iso2631_5::spine_start_up_s`]).
pub fn statistics_start_s(stats_start_s: f64, skip_start_up: bool, start_up_s: f64, record_s: f64) -> f64 {
    if skip_start_up && record_s > 2.0 * start_up_s {
        stats_start_s.max(start_up_s)
    } else {
        stats_start_s
    }
}

/// Weights the whole record (filters from rest at its first sample), then
/// takes every statistic over samples with `t_k = k/fs ≥` the statistics
/// start (both ends included): `stats_start_s`, or with
/// [`EvaluationOptions::skip_start_up`] the later of it and the weighting's
/// [`start_up_s`] where the record is more than twice that long (a shorter
/// record is taken from `stats_start_s`, and
/// [`ChannelEvaluation::start_up_in_window`] says so).
pub fn evaluate_channel(
    samples: &[f64],
    sample_rate_hz: f64,
    weighting: Weighting,
    opts: &EvaluationOptions,
) -> Result<ChannelEvaluation, ComfortError> {
    weighting.check_sample_rate(sample_rate_hz)?;
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ComfortError::NonFinite { index, value });
    }
    if !(opts.stats_start_s.is_finite() && opts.stats_start_s >= 0.0) {
        return Err(ComfortError::BadOption {
            option: "stats_start_s",
            reason: format!("must be finite and >= 0, got {}", opts.stats_start_s),
        });
    }
    if samples.is_empty() {
        return Err(ComfortError::NoSamples("the record has no samples".into()));
    }
    let k0 = first_sample_at(opts.stats_start_s, sample_rate_hz);
    if k0 >= samples.len() {
        return Err(ComfortError::NoSamples(format!(
            "{} samples at {sample_rate_hz} Hz end before stats_start_s = {} s",
            samples.len(),
            opts.stats_start_s
        )));
    }
    let start_up = start_up_s(weighting);
    let record_s = samples.len() as f64 / sample_rate_hz;
    let stats_start_s = statistics_start_s(opts.stats_start_s, opts.skip_start_up, start_up, record_s);
    let k0 = first_sample_at(stats_start_s, sample_rate_hz);
    let weighted = match opts.realisation {
        Realisation::Exact => weight_exact(samples, sample_rate_hz, weighting)?,
        Realisation::Iir => weight_iir(samples, sample_rate_hz, weighting)?,
    };
    let window = &samples[k0..];
    let m = compute_metrics(&weighted[k0..], sample_rate_hz, opts.integration_time_s)?;
    let msdv = if weighting == Weighting::Wf {
        m.msdv
    } else {
        let wf = match opts.realisation {
            Realisation::Exact => weight_exact(samples, sample_rate_hz, Weighting::Wf)?,
            Realisation::Iir => weight_iir(samples, sample_rate_hz, Weighting::Wf)?,
        };
        crate::metrics::msdv(&wf[k0..], sample_rate_hz)
    };
    let mut welch_opts = opts.welch.clone();
    if window.len() < welch_opts.segment_length {
        welch_opts.segment_length = 1usize << (usize::BITS - 1 - window.len().max(2).leading_zeros());
    }
    let psd = ridelab_signal::welch(window, sample_rate_hz, &welch_opts)?;
    let peaks = ridelab_signal::find_peaks(&psd, &opts.peaks);
    Ok(ChannelEvaluation::from_metrics(
        weighting,
        opts,
        sample_rate_hz,
        (stats_start_s, start_up),
        crate::metrics::rms(window),
        msdv,
        &m,
        peaks,
        psd,
    ))
}

impl ChannelEvaluation {
    /// A channel's evaluation from its weighted metrics `m` (the flags and
    /// ratios as [`Metrics::from_values`] derives them): what
    /// [`evaluate_channel`] returns for a record, and what a front end with
    /// its own (streaming) statistics builds to be judged by
    /// [`crate::assessment::assess`]. `window` is the statistics start and
    /// the weighting's start-up time (s; the window is in the start-up when
    /// the first is below the second, 0 for a signal from rest);
    /// `unweighted_rms` m/s², `msdv` m/s^1.5 (Wf-weighted).
    #[allow(clippy::too_many_arguments)]
    pub fn from_metrics(
        weighting: Weighting,
        opts: &EvaluationOptions,
        sample_rate_hz: f64,
        window: (f64, f64),
        unweighted_rms: f64,
        msdv: f64,
        m: &Metrics,
        peaks: Vec<ridelab_signal::Peak>,
        psd: ridelab_signal::Psd,
    ) -> ChannelEvaluation {
        let (stats_start_s, start_up_s) = window;
        ChannelEvaluation {
            weighting,
            realisation: opts.realisation,
            sample_rate_hz,
            stats_start_s,
            start_up_s,
            start_up_in_window: first_sample_at(stats_start_s, sample_rate_hz)
                < first_sample_at(start_up_s, sample_rate_hz),
            duration_s: m.duration_s,
            rms: unweighted_rms,
            weighted_rms: m.rms,
            vdv: m.vdv,
            msdv,
            mtvv_linear: m.mtvv_linear,
            mtvv_exponential: m.mtvv_exponential,
            integration_time_s: opts.integration_time_s,
            mtvv_integration_s: m.mtvv_integration_s,
            peak: m.peak,
            crest_factor: m.crest_factor,
            mtvv_ratio: m.mtvv_ratio,
            vdv_ratio: m.vdv_ratio,
            mtvv_ratio_exceeded: m.mtvv_ratio_exceeded,
            vdv_ratio_exceeded: m.vdv_ratio_exceeded,
            crest_factor_exceeded: m.crest_factor_exceeded,
            basic_method_sufficient: m.basic_method_sufficient(),
            peaks,
            psd,
        }
    }
}
