//! The fit's request ([`FitRequest`], `serde` both ways) and its errors
//! ([`FitError`], each naming the field and the value that is wrong).

use crate::scenario::{Scenario, ScenarioError};
use ridelab_comfort::csv_input::{ReadFieldError, ReadFields};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A measured column and the vehicle response it is compared with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelMapping {
    /// The measured file's column (as `evaluate --channel` names it: header
    /// text or name without its unit), read in m/s^2 (rad/s^2).
    pub column: String,
    /// The vehicle's response (`[[response]]` name); it must be an acceleration.
    pub response: String,
}

impl std::str::FromStr for ChannelMapping {
    type Err = FitError;

    /// Parses `COLUMN=RESPONSE` (the last `=` splits: a column header may hold one).
    fn from_str(s: &str) -> Result<Self, FitError> {
        match s.rsplit_once('=') {
            Some((c, r)) if !c.trim().is_empty() && !r.trim().is_empty() => {
                Ok(Self { column: c.trim().to_string(), response: r.trim().to_string() })
            }
            _ => {
                Err(FitError::Syntax { field: "channels", text: s.to_string(), expected: "COLUMN=RESPONSE" })
            }
        }
    }
}

/// A parameter to fit and its range, in the parameter's own unit (the
/// unit its path's last key names, e.g. `stiffness_n_per_m`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitParameter {
    /// A parameter path as `--set` takes it (`connection.suspension.element.stiffness_n_per_m`).
    pub path: String,
    /// Lower bound, in the parameter's unit.
    pub lo: f64,
    /// Upper bound, in the parameter's unit.
    pub hi: f64,
}

impl std::str::FromStr for FitParameter {
    type Err = FitError;

    /// Parses `PATH=LO:HI` (the first `=` outside quotes splits, as in `--set`).
    fn from_str(s: &str) -> Result<Self, FitError> {
        let bad = || FitError::Syntax { field: "parameters", text: s.to_string(), expected: "PATH=LO:HI" };
        let mut quoted = false;
        let split = s.char_indices().find(|&(_, c)| {
            if c == '"' {
                quoted = !quoted;
            }
            c == '=' && !quoted
        });
        let (i, _) = split.ok_or_else(bad)?;
        let (path, range) = (s[..i].trim(), &s[i + 1..]);
        let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        if path.is_empty() {
            return Err(bad());
        }
        Ok(Self { path: path.to_string(), lo, hi })
    }
}

/// Parses a band `LO:HI` (Hz).
pub fn parse_band(s: &str) -> Result<[f64; 2], FitError> {
    let bad = || FitError::Syntax { field: "band_hz", text: s.to_string(), expected: "LO:HI (Hz)" };
    let (lo, hi) = s.split_once(':').ok_or_else(bad)?;
    Ok([lo.trim().parse().map_err(|_| bad())?, hi.trim().parse().map_err(|_| bad())?])
}

/// What to fit: a run request, a measured record, which columns are which
/// responses, the parameters and their ranges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRequest {
    /// The run (vehicle, mount, seat, terrain, duration, settle, ...); its
    /// statistics window `[settle_s, duration_s]` is the fit's window, on
    /// both the simulated and the measured record.
    pub scenario: Scenario,
    /// The measured file (any dialect the measurement reader reads; a time
    /// column or `measured_sample_rate_hz`).
    pub measured: PathBuf,
    /// The measured file's sample rate, Hz, where it has no time column.
    #[serde(default)]
    pub measured_sample_rate_hz: Option<f64>,
    /// How the measured file is read where detection cannot know: its
    /// time column's name, delimiter, decimal mark, preamble and channel
    /// units (the options `evaluate` takes; default: all detected). A
    /// unit is for a column mapped by a channel; the sample rate is
    /// `measured_sample_rate_hz`.
    #[serde(default)]
    pub measured_read: ReadFields,
    /// Measured columns and the responses they are compared with.
    pub channels: Vec<ChannelMapping>,
    /// The parameters fitted, with their ranges.
    pub parameters: Vec<FitParameter>,
    /// The frequency band of the objective, Hz: the one-third-octave bands
    /// whose centres lie in it (default 0.5 to 20 Hz).
    #[serde(default = "default_band")]
    pub band_hz: [f64; 2],
    /// Fit the terrain's roughness scale too (`run.terrain.scale`): None
    /// fits it when the terrain was not measured (no `terrain.csv`).
    #[serde(default)]
    pub fit_roughness_scale: Option<bool>,
    /// Range of the roughness scale when it is fitted, a factor on the
    /// request's scale (dimensionless; default 0.25 to 4).
    #[serde(default = "default_scale_range")]
    pub roughness_scale_range: [f64; 2],
    /// Starting points screened (a seeded Latin hypercube, plus the box's
    /// centre); the fit is refined from the best [`FitRequest::refine`]
    /// (default 2 per parameter).
    #[serde(default)]
    pub starts: Option<usize>,
    /// How many of the best starts Levenberg-Marquardt runs from (default 2).
    #[serde(default = "default_refine")]
    pub refine: usize,
    /// Seed of the starting points.
    #[serde(default)]
    pub seed: u64,
    /// Most runs of the whole fit (default 240).
    #[serde(default = "default_max_runs")]
    pub max_runs: usize,
}

/// A [`ReadFieldError`] of the request's `measured_read` as the request
/// spells its fields (`measured_read.delimiter`, ...; the sample rate is
/// `measured_sample_rate_hz`).
pub fn measured_read_error(e: ReadFieldError) -> FitError {
    let syntax = |field, text: String, expected| FitError::Syntax { field, text, expected };
    match e {
        ReadFieldError::TimeColumnAndRate { time_column } => syntax(
            "measured_read.time_column",
            time_column,
            "given with measured_sample_rate_hz (they exclude each other)",
        ),
        ReadFieldError::Delimiter { text, .. } => {
            syntax("measured_read.delimiter", text, "`,`, `;` or `tab`")
        }
        ReadFieldError::Decimal { text, .. } => syntax("measured_read.decimal", text, "`point` or `comma`"),
        ReadFieldError::CommaWithCommaDelimiter => {
            syntax("measured_read.decimal", "comma".into(), "possible with the delimiter `,`")
        }
        ReadFieldError::UnitNotAChannel { name } => {
            syntax("measured_read.units", name, "a column mapped by a channel")
        }
        ReadFieldError::UnknownUnit { unit, .. } => {
            syntax("measured_read.units", unit, "one of m/s^2, g, mm/s^2, cm/s^2")
        }
    }
}

fn default_band() -> [f64; 2] {
    [0.5, 20.0]
}

fn default_scale_range() -> [f64; 2] {
    [0.25, 4.0]
}

fn default_refine() -> usize {
    2
}

fn default_max_runs() -> usize {
    240
}

impl FitRequest {
    /// A request with the defaults for everything but its inputs.
    pub fn new(
        scenario: Scenario,
        measured: PathBuf,
        channels: Vec<ChannelMapping>,
        parameters: Vec<FitParameter>,
    ) -> Self {
        Self {
            scenario,
            measured,
            measured_sample_rate_hz: None,
            measured_read: ReadFields::default(),
            channels,
            parameters,
            band_hz: default_band(),
            fit_roughness_scale: None,
            roughness_scale_range: default_scale_range(),
            starts: None,
            refine: default_refine(),
            seed: 0,
            max_runs: default_max_runs(),
        }
    }
}

/// Why a fit could not be made. Fields are named as the request spells
/// them (`channels`, `parameters`, `band_hz`); the command line names its
/// flags.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// A value does not parse.
    #[error("{field}: `{text}` is not {expected}")]
    Syntax {
        /// The request field.
        field: &'static str,
        /// The text given.
        text: String,
        /// The form expected.
        expected: &'static str,
    },
    /// The run request is invalid.
    #[error("{0}")]
    Scenario(Box<ScenarioError>),
    /// No channel or no parameter was given.
    #[error("{field}: {reason}")]
    Missing {
        /// The request field.
        field: &'static str,
        /// What is missing.
        reason: &'static str,
    },
    /// A channel names a response the vehicle does not have.
    #[error("channel `{column}={response}`: vehicle `{vehicle}` has no response `{response}` (its responses: {known})")]
    UnknownResponse {
        /// The column.
        column: String,
        /// The response named.
        response: String,
        /// The vehicle.
        vehicle: String,
        /// Its responses, comma-separated.
        known: String,
    },
    /// A channel names a response that is not an acceleration (the measured
    /// record is read in m/s^2).
    #[error("channel `{column}={response}`: response `{response}` is a {quantity}; a measured channel is an acceleration (m/s^2), so map it to an acceleration response")]
    NotAcceleration {
        /// The column.
        column: String,
        /// The response.
        response: String,
        /// Its quantity.
        quantity: String,
    },
    /// A parameter path that the vehicle or the run does not have, or whose
    /// value is not a number.
    #[error("{source}")]
    UnknownParameter {
        /// The path.
        path: String,
        /// Cause.
        source: Box<ScenarioError>,
    },
    /// A range `LO:HI` with `LO >= HI` or not finite, or a log range not positive.
    #[error("{field} `{what}`: {reason}, got {lo}:{hi}")]
    Range {
        /// The request field (`parameters`, `band_hz`, `roughness_scale_range`).
        field: &'static str,
        /// Which (the parameter's path, or the field).
        what: String,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// A parameter given twice.
    #[error("parameters: `{path}` is given twice")]
    Duplicate {
        /// The path.
        path: String,
    },
    /// The measured file could not be read.
    #[error(transparent)]
    Measured(#[from] ridelab_comfort::csv_input::CsvError),
    /// The measured record does not cover the run's window.
    #[error("{file}: the measured record is {have_s:.3} s long, shorter than the settle time plus the statistics window ({settle_s} s + {window_s} s = {need_s} s); shorten --duration or give a longer record")]
    TooShort {
        /// The file.
        file: PathBuf,
        /// Its length, s.
        have_s: f64,
        /// What the run needs, s.
        need_s: f64,
        /// The settle time, s.
        settle_s: f64,
        /// The statistics window, s.
        window_s: f64,
    },
    /// The measured file's sample rate is too low for the band.
    #[error("{file}: sampled at {fs_hz} Hz, too slow for the band {lo} to {hi} Hz (no band below 0.45 of the rate)")]
    NoBands {
        /// The file.
        file: PathBuf,
        /// Its sample rate, Hz.
        fs_hz: f64,
        /// Band lower limit, Hz.
        lo: f64,
        /// Band upper limit, Hz.
        hi: f64,
    },
    /// A measured channel could not be analysed.
    #[error("{file}: channel `{column}`: {reason}")]
    MeasuredChannel {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// Why.
        reason: String,
    },
    /// The run at the starting point failed (a model that does not run
    /// cannot be fitted).
    #[error("the run of the vehicle as given failed: {0}")]
    BaseRun(String),
    /// Every starting point's run failed.
    #[error("every starting point's run failed; the first: {0}")]
    NoStart(String),
}

impl From<ScenarioError> for FitError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}
