//! Errors of the terrain crate.

use std::path::PathBuf;

/// Everything that can go wrong when reading, building or generating a profile.
#[derive(Debug, thiserror::Error)]
pub enum TerrainError {
    /// The profile file could not be opened or read.
    #[error("{path}: cannot read or write terrain profile")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// A CSV profile is malformed (header, cell, ordering ...).
    #[error("{path}: {reason}")]
    Csv {
        /// File (or `<input>` for readers without a path).
        path: PathBuf,
        /// What is wrong, naming the row and column where it applies.
        reason: String,
    },
    /// A profile built in memory is invalid.
    #[error("invalid terrain profile: {0}")]
    Invalid(String),
    /// A run needs elevations outside the sampled range.
    #[error(
        "terrain profile covers x = {start_m:.3} .. {end_m:.3} m but the run needs x = {need_start_m:.3} .. {need_end_m:.3} m; supply a longer profile or shorten the run"
    )]
    TooShort {
        /// First sampled distance, m.
        start_m: f64,
        /// Last sampled distance, m.
        end_m: f64,
        /// First distance the run needs, m.
        need_start_m: f64,
        /// Last distance the run needs, m.
        need_end_m: f64,
    },
    /// A terrain specification, option or argument is invalid.
    #[error("{option}: {reason}")]
    Spec {
        /// The option or key at fault (CLI flag and/or TOML key).
        option: String,
        /// What is wrong and what is expected.
        reason: String,
    },
}

impl TerrainError {
    /// A [`TerrainError::Spec`] naming `option`.
    pub fn spec(option: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Spec { option: option.into(), reason: reason.into() }
    }
}
