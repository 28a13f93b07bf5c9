//! Named responses of one run and their statistics.
//!
//! Statistics use the samples `t_k = k/fs` with `settle <= t_k <= T` (both
//! ends included); r.m.s. is `sqrt(mean(a^2))` with the mean not removed
//! (model specification section 8).

use ridelab_model::run::RunOutput;
use ridelab_model::vehicle::{Quantity, ResponseDef};
use ridelab_model::Assembly;
use std::collections::BTreeMap;

/// Errors of studies.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A response refers to something the run did not record.
    #[error("response `{0}`: its DOF was not recorded in this run")]
    NotRecorded(String),
    /// The statistics window is empty.
    #[error("statistics window is empty: settle time {settle_s} s is not below the duration {duration_s} s")]
    EmptyWindow {
        /// Settle time, s.
        settle_s: f64,
        /// Duration, s.
        duration_s: f64,
    },
}

/// Statistics of one response.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResponseSummary {
    /// DOF name.
    pub dof: String,
    /// Quantity.
    pub quantity: Quantity,
    /// Unit of the samples (e.g. `m/s^2`, `rad/s^2`).
    pub unit: String,
    /// Unweighted r.m.s. over the statistics window, in `unit`.
    pub rms: f64,
    /// Largest |value| over the window, in `unit`.
    pub peak: f64,
    /// Mean over the window, in `unit`.
    pub mean: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// Unit of a quantity of a DOF with base unit `m` or `rad`.
pub fn unit_of(base: &str, q: Quantity) -> String {
    match q {
        Quantity::Displacement => base.to_string(),
        Quantity::Velocity => format!("{base}/s"),
        Quantity::Acceleration => format!("{base}/s^2"),
    }
}

/// First sample index of the statistics window.
pub fn window_start(time_s: &[f64], settle_s: f64) -> usize {
    time_s.partition_point(|&t| t < settle_s - 1e-9)
}

/// The samples of a response over the whole run.
pub fn response_samples<'a>(
    asm: &Assembly,
    out: &'a RunOutput,
    r: &ResponseDef,
) -> Result<&'a [f64], StudyError> {
    let d = asm.dof_index(&r.dof).ok_or_else(|| StudyError::NotRecorded(r.name.clone()))?;
    let s = out.dof(d).ok_or_else(|| StudyError::NotRecorded(r.name.clone()))?;
    Ok(match r.quantity {
        Quantity::Displacement => &s.displacement,
        Quantity::Velocity => &s.velocity,
        Quantity::Acceleration => &s.acceleration,
    })
}

/// Summaries of every response, keyed by response name.
pub fn summarize_responses(
    asm: &Assembly,
    responses: &[ResponseDef],
    out: &RunOutput,
    settle_s: f64,
) -> Result<BTreeMap<String, ResponseSummary>, StudyError> {
    let start = window_start(&out.time_s, settle_s);
    if start >= out.time_s.len() {
        return Err(StudyError::EmptyWindow {
            settle_s,
            duration_s: out.time_s.last().copied().unwrap_or(0.0),
        });
    }
    let mut map = BTreeMap::new();
    for r in responses {
        let x = &response_samples(asm, out, r)?[start..];
        let d = asm.dof_index(&r.dof).expect("checked");
        let n = x.len() as f64;
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        let mean = x.iter().sum::<f64>() / n;
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        map.insert(
            r.name.clone(),
            ResponseSummary {
                dof: r.dof.clone(),
                quantity: r.quantity,
                unit: unit_of(asm.dof_units[d], r.quantity),
                rms,
                peak,
                mean,
                samples: x.len(),
            },
        );
    }
    Ok(map)
}
