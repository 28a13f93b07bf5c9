//! Studies over ridelab runs.
//!
//! - [`response`]: one run's named responses, their statistics over the
//!   statistics window (unweighted r.m.s.) and ISO 2631-1 evaluation.
//! - [`accuracy`]: a global error estimate of a run's statistics (companion run).
//! - [`compare`]: mount kinds on the same vehicle and terrain, in parallel,
//!   with reductions against the baseline and the gap to the values the
//!   vehicle file publishes (`[published]`), if any.
//! - [`calibrate`]: the roughness scale that makes the baseline hit a measured value.
//! - [`run_report`]: the typed summary of one run (`simulate --json`).
//! - [`seeds`]: mean and spread over terrain realisations.
//! - [`element_levels`]: each force element's response level in a run
//!   (for statistical linearisation).
//! - [`spectral`]: the spectral method (response PSDs without integration).
#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod calibrate;
pub mod compare;
pub mod compare_report;
pub mod element_levels;
pub mod response;
pub mod run_report;
pub mod seeds;
pub mod spectral;
pub mod stream;

pub use response::{EvaluationError, EvaluationSettings, ResponseReport, ResponseSummary, StudyError};
pub use stream::evaluate_responses;
