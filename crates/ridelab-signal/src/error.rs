//! Errors of the signal analysis functions.

/// Why a spectral analysis could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The sample rate is zero, negative or not finite.
    #[error("sample rate must be positive and finite, got {0} Hz")]
    BadSampleRate(f64),
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Zero-based index of the offending sample.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The record holds fewer samples than one segment.
    #[error("record of {len} samples is shorter than one Welch segment of {segment_length} samples")]
    TooShort {
        /// Number of samples given.
        len: usize,
        /// Segment length asked for.
        segment_length: usize,
    },
    /// An option is out of its range.
    #[error("option `{option}`: {reason}")]
    BadOption {
        /// Name of the option.
        option: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}
