//! ridelab-comfort: whole-body vibration evaluation to ISO 2631-1:1997, with the frequency
//! weightings of ISO 8041-1:2017 (and Wm of ISO 2631-2), the daily exposure of directive
//! 2002/44/EC and the repeated shocks of ISO 2631-5:2018.
//!
//! # Conventions (stated once)
//! - Frequencies in Hz (`s = j 2π f` inside the analog definitions), times in s unless a
//!   name says hours, sample rates in Hz.
//! - Translational accelerations in m/s², rotational in rad/s²; VDV in m/s^1.75, MSDV in
//!   m/s^1.5. Weighting factors are dimensionless.
//! - r.m.s. is `sqrt(mean(a²))` with the mean **not** removed.
//! - Both filter realisations start from rest (zero initial state) at the first sample;
//!   [`evaluate_channel`] starts its statistics after their start-up ([`start_up_s`]) by default.
//! - PSDs are one-sided ((m/s²)²/Hz), see `ridelab_signal`.
//!
//! # Modules
//! [`weighting`] (analog definition), [`filter_exact`], [`filter_iir`], [`metrics`],
//! [`judgement`], [`total_value`], [`csv_input`], [`evaluate_channel`], and
//! [`assessment`] (comfort, health and 2002/44/EC over a set of channels),
//! [`measurement`] (a measurement file read and evaluated), [`exposure`] (a working
//! day of several operations: A(8), daily VDV, the Directive's action and limit values),
//! [`iso2631_5`] (ISO 2631-5:2018, repeated shocks: spine response, acceleration dose,
//! the lumbar spine's risk).
#![deny(missing_docs)]

mod error;
mod evaluation;

pub mod assessment;
pub mod csv_input;
pub mod exposure;
pub mod filter_exact;
pub mod filter_iir;
pub mod iso2631_5;
pub mod judgement;
pub mod measurement;
pub mod metrics;
pub mod total_value;
pub mod weighting;

pub use error::ComfortError;
pub use evaluation::{
    evaluate_channel, first_sample_at, start_up_s, statistics_start_s, ChannelEvaluation, EvaluationOptions,
    Realisation, START_UP_DECAY,
};
pub use filter_exact::{weight_exact, ExactWeightingStream};
pub use filter_iir::{weight_iir, Biquad, IirWeightingFilter};
pub use metrics::MetricsAccumulator;
pub use weighting::{AnalogStage, Weighting, WeightingParameters};
