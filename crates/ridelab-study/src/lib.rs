//! Studies over ridelab runs, and ridelab's workflows as a library:
//! requests in ([`scenario::Scenario`], [`compare_run::CompareRequest`];
//! `serde` both ways), typed results out ([`run_report::RunReport`],
//! [`compare_run::CompareReport`], [`linear_report::ModesReport`],
//! [`linear_report::FrfReport`]; `Serialize` and `Deserialize`). The
//! `ridelab` command line is one face of it: it lowers its flags into these
//! requests and renders the results.
//!
//! ```
//! use ridelab_study::scenario::{Scenario, TerrainRequest};
//! // The preset with hydro-pneumatic cab mounts, 3 s on ISO 8608 class C ground.
//! let scenario = Scenario {
//!     mount: Some("hpi".into()),
//!     duration_s: 3.0,
//!     settle_s: 1.0,
//!     terrain: TerrainRequest { roughness: Some("iso8608:C".into()), ..Default::default() },
//!     ..Default::default()
//! };
//! let report = ridelab_study::simulate::simulate(&scenario)?;
//! let a_w = report.responses["seat_heave"].weighted_rms.expect("seat_heave is Wk-weighted");
//! assert!(a_w > 0.0);
//! // The same request as TOML (every key has a default).
//! let again: Scenario = toml::from_str(&toml::to_string(&scenario).unwrap()).unwrap();
//! assert_eq!(again, scenario);
//! # Ok::<(), ridelab_study::simulate::SimulateError>(())
//! ```
//!
//! - [`response`]: one run's named responses, their statistics over the
//!   statistics window (unweighted r.m.s.) and ISO 2631-1 evaluation.
//! - [`accuracy`]: a global error estimate of a run's statistics (companion run).
//! - [`compare`]: mount kinds on the same vehicle and terrain, in parallel,
//!   with reductions against the baseline and the gap to the values the
//!   vehicle file publishes (`[published]`), if any.
//! - [`compare_run`]: the whole `compare` job, request in, typed document out
//!   (calibration, seeds, the spread).
//! - [`design`]: design studies (sweeps, Sobol sensitivity, COBYLA
//!   optimisation) over parameter paths, resumable and shardable.
//! - [`calibrate`]: the roughness scale that makes the baseline hit a measured value.
//! - [`scenario`]: a run request as data (vehicle, mount, terrain,
//!   excitation, solver), its checks, and its lowering to the engine.
//! - [`operator`]: the simulated operator's comfort class, health zone and
//!   A(8) at a stated daily exposure.
//! - [`param_path`]: any value of a vehicle file or a run request by its
//!   keys (`connection."seat suspension".element.stiffness_n_per_m`), set
//!   to a new value (`--set`, a study's parameters).
//! - [`simulate`]: one run of a scenario, start to typed summary.
//! - [`exposure_day`]: a working day of measured and simulated operations
//!   (a day file) and its daily exposure.
//! - [`run_options`]: run options by the command line's long names
//!   (`duration`, `roughness_scale`), for other front ends.
//! - [`run_report`]: the typed summary of one run (`simulate --json`).
//! - [`timeseries`]: a run's time series as CSV, streamed.
//! - [`seeds`]: mean and spread over terrain realisations.
//! - [`element_levels`]: each force element's response level in a run
//!   (for statistical linearisation).
//! - [`linear_report`]: typed modes and FRF results of the linearised vehicle.
//! - [`spectral`]: the spectral method (response PSDs without integration).
#![deny(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod calibrate;
pub mod compaction;
pub mod compare;
pub mod compare_report;
pub mod compare_run;
pub mod design;
pub mod element_levels;
pub mod exposure_day;
pub mod linear_report;
pub mod operator;
pub mod param_path;
pub mod response;
pub mod run_options;
pub mod run_report;
pub mod scenario;
pub mod seat_test;
pub mod seeds;
pub mod simulate;
pub mod spectral;
pub mod stream;
pub mod timeseries;
mod vehicle_edit;

pub use response::{EvaluationError, EvaluationSettings, ResponseReport, ResponseSummary, StudyError};
pub use stream::evaluate_responses;

/// An error and its causes, `: `-separated, each cause once (as the
/// command line prints them), for front ends that take one message.
pub fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
        cause = c.source();
    }
    out
}
