//! Studies over ridelab runs.
//!
//! - [`response`]: one run's named responses and their statistics over the
//!   statistics window (unweighted r.m.s.; ISO 2631-1 evaluation).
#![deny(missing_docs)]

pub mod response;

pub use response::{summarize_responses, ResponseSummary, StudyError};
