//! The whole ISO 2631-1 / 2002/44/EC assessment of a set of evaluated
//! channels ([`assess`] -> [`Assessment`], `Serialize` and `Deserialize`):
//! what `ridelab evaluate` reports, for any front end.
//!
//! - Comfort (ISO 2631-1 8.2): the vibration total value over every
//!   channel with its comfort k factor, and the comfort class.
//! - Health (ISO 2631-1 7.2, Annex B): the seat's translational channels
//!   with their health k factors; the highest `k*a_w` against the caution
//!   zone for the daily exposure.
//! - 2002/44/EC: A(8) from the seat's x, y, z with the directive's factors,
//!   and the daily VDV, against the action and limit values.
//!
//! Health and the directive need at least one seat translational channel;
//! without one they are None.

use crate::judgement::{
    comfort_judgement, directive_judgement, health_judgement, ComfortJudgement, DirectiveJudgement,
    HealthJudgement, MeasuredVdv,
};
use crate::total_value::{vibration_total_value, Axis, ChannelPlace, Location, Purpose};
use crate::{ChannelEvaluation, ComfortError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One channel's evaluation with its place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AssessedChannel {
    /// The statistics and flags ([`ChannelEvaluation`]).
    #[serde(flatten)]
    pub evaluation: ChannelEvaluation,
    /// Where it was measured.
    pub location: Location,
    /// Its axis.
    pub axis: Axis,
    /// Its comfort k factor (ISO 2631-1 8.2.2), dimensionless.
    pub k_comfort: f64,
}

/// The vibration total values, m/s² (ISO 2631-1 eq. 10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TotalValues {
    /// Over every channel with its comfort k factor.
    pub comfort: f64,
    /// Over the seat's x, y, z with their health k factors (None: no seat channel).
    pub health: Option<f64>,
}

/// The assessment of a set of channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// Daily exposure the health zone and A(8) assume, h.
    pub exposure_hours: f64,
    /// Channel name -> evaluation and place.
    pub channels: BTreeMap<String, AssessedChannel>,
    /// The total values.
    pub total_value: TotalValues,
    /// Comfort class of the comfort total value.
    pub comfort: ComfortJudgement,
    /// Health caution zone (None: no seat translational channel).
    pub health: Option<HealthJudgement>,
    /// 2002/44/EC A(8) and VDV (None: no seat translational channel).
    pub directive: Option<DirectiveJudgement>,
}

/// Assesses evaluated channels, named, for a daily exposure of
/// `exposure_hours` h. Where two channels share a seat axis, the first
/// counts for health and the directive.
pub fn assess(
    channels: Vec<(String, ChannelPlace, ChannelEvaluation)>,
    exposure_hours: f64,
) -> Result<Assessment, ComfortError> {
    let mut comfort_terms = Vec::new();
    for (_, place, e) in &channels {
        comfort_terms.push((place.k_factor(Purpose::Comfort)?, e.weighted_rms));
    }
    let comfort_total = vibration_total_value(&comfort_terms);
    let comfort = comfort_judgement(comfort_total)?;
    let seat = |axis: Axis| {
        channels.iter().find(|(_, p, _)| *p == ChannelPlace { location: Location::Seat, axis }).map(|c| &c.2)
    };
    let seat_xyz = [seat(Axis::X), seat(Axis::Y), seat(Axis::Z)];
    let (health_total, health, directive) = if seat_xyz.iter().any(Option::is_some) {
        let a_w = seat_xyz.map(|e| e.map_or(0.0, |e| e.weighted_rms));
        let mut health_terms = Vec::new();
        for (axis, a) in [Axis::X, Axis::Y, Axis::Z].into_iter().zip(a_w) {
            health_terms
                .push((ChannelPlace { location: Location::Seat, axis }.k_factor(Purpose::Health)?, a));
        }
        let highest = health_terms.iter().map(|(k, a)| k * a).fold(0.0, f64::max);
        let duration_s = seat_xyz.iter().flatten().map(|e| e.duration_s).next().unwrap_or(0.0);
        let vdv = MeasuredVdv { xyz: seat_xyz.map(|e| e.map_or(0.0, |e| e.vdv)), duration_s };
        (
            Some(vibration_total_value(&health_terms)),
            Some(health_judgement(highest, exposure_hours)?),
            Some(directive_judgement(a_w, exposure_hours, Some(vdv))?),
        )
    } else {
        (None, None, None)
    };
    let mut out = BTreeMap::new();
    for (name, place, evaluation) in channels {
        let k_comfort = place.k_factor(Purpose::Comfort)?;
        out.insert(
            name,
            AssessedChannel { evaluation, location: place.location, axis: place.axis, k_comfort },
        );
    }
    Ok(Assessment {
        exposure_hours,
        channels: out,
        total_value: TotalValues { comfort: comfort_total, health: health_total },
        comfort,
        health,
        directive,
    })
}

/// The assessment of a measurement file: what `ridelab evaluate --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluationReport {
    /// The file evaluated.
    pub file: String,
    /// Its sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The weighting filters' realisation.
    pub realisation: crate::Realisation,
    /// The assessment.
    #[serde(flatten)]
    pub assessment: Assessment,
}
