//! Errors of the evaluation.

use crate::Weighting;

/// Why an evaluation could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComfortError {
    /// The sample rate is too low for the weighting's band.
    #[error(
        "sample rate {sample_rate_hz} Hz is too low for weighting {weighting}: at least {minimum_hz} Hz is needed"
    )]
    SampleRateTooLow {
        /// The weighting asked for.
        weighting: Weighting,
        /// The sample rate given, Hz.
        sample_rate_hz: f64,
        /// The lowest sample rate accepted, Hz.
        minimum_hz: f64,
    },
    /// The sample rate is too low for ISO 2631-5's seat-to-spine response.
    #[error(
        "sample rate {sample_rate_hz} Hz is too low for ISO 2631-5 (0.01 Hz to 80 Hz): at least {minimum_hz} Hz is needed"
    )]
    ShockSampleRateTooLow {
        /// The sample rate given, Hz.
        sample_rate_hz: f64,
        /// The lowest sample rate accepted, Hz.
        minimum_hz: f64,
    },
    /// The sample rate is so high that the exact realisation's kernel,
    /// which spans the weighting's memory at that rate, would not fit the
    /// bound [`crate::filter_exact::MAX_EXACT_FFT_LEN`].
    #[error(
        "sample rate {sample_rate_hz} Hz is too high for the exact realisation of weighting {weighting}: its kernel would hold {kernel} samples (the limit, {limit}, is reached above {maximum_hz:.0} Hz); check the time column's unit, or give --realisation iir"
    )]
    SampleRateTooHigh {
        /// The weighting asked for.
        weighting: Weighting,
        /// The sample rate given, Hz.
        sample_rate_hz: f64,
        /// The kernel length it would need, samples.
        kernel: u64,
        /// The largest kernel made, samples.
        limit: u64,
        /// The highest sample rate within the limit, Hz.
        maximum_hz: f64,
    },
    /// A weighting name that is none of Wk, Wd, Wf, Wc, We, Wj, Wb, Wm, band.
    #[error("unknown weighting `{0}` (expected one of Wk, Wd, Wf, Wc, We, Wj, Wb, Wm, band)")]
    UnknownWeighting(String),
    /// A location name that is none of seat, backrest, feet, floor, seat_base.
    #[error("unknown location `{0}` (expected one of seat, backrest, feet, floor, seat_base)")]
    UnknownLocation(String),
    /// An axis name that is none of x, y, z, rx, ry, rz.
    #[error("unknown axis `{0}` (expected one of x, y, z, rx, ry, rz)")]
    UnknownAxis(String),
    /// No multiplying factor is defined for this location, axis and purpose.
    #[error("ISO 2631-1 defines no {purpose} factor k for axis {axis} at the {location}")]
    NoFactor {
        /// Purpose asked for.
        purpose: String,
        /// Location.
        location: String,
        /// Axis.
        axis: String,
    },
    /// The signal is empty or holds no sample in the statistics window.
    #[error("no samples to evaluate ({0})")]
    NoSamples(String),
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Zero-based index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// An option is out of range.
    #[error("option `{option}`: {reason}")]
    BadOption {
        /// Option name.
        option: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The IIR design failed (should not happen for sample rates the weighting accepts).
    #[error("IIR design of {weighting} at {sample_rate_hz} Hz failed: {reason}")]
    DesignFailed {
        /// Weighting.
        weighting: Weighting,
        /// Sample rate, Hz.
        sample_rate_hz: f64,
        /// Why.
        reason: String,
    },
    /// Spectral analysis failed.
    #[error("spectral analysis: {0}")]
    Signal(#[from] ridelab_signal::SignalError),
}
