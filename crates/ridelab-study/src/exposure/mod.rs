//! The operator's exposure, the workflow of `ridelab exposure` and of the
//! `operator` block of a run: a working day of measured and simulated
//! operations read from a day file ([`exposure_day`]), and the simulated
//! operator's seat judged to ISO 2631-1 and 2002/44/EC at a stated daily
//! exposure ([`operator`]).

pub mod exposure_day;
pub mod operator;
