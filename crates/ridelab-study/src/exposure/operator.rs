//! The simulated operator judged: the seat's vertical response of a run
//! (the vehicle's first Wk-weighted translational response) on ISO 2631-1's
//! comfort scale (Annex C) and health guidance (Annex B) and as the
//! 2002/44/EC daily exposure A(8) and VDV, for a stated daily exposure.
//!
//! Only the seat's z axis is simulated by the vertical ride models ridelab
//! runs, so the comfort total value is that axis's a_w (k = 1) and A(8) is
//! its a_w scaled to the exposure; the judgement says which response it is.

use crate::response::ResponseReport;
use ridelab_comfort::judgement::{
    comfort_judgement, directive_judgement, health_judgement, ComfortJudgement, DirectiveJudgement,
    HealthJudgement, MeasuredVdv,
};
use ridelab_model::vehicle::ResponseDef;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The judgements of the simulated operator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatorJudgement {
    /// The response judged (the seat's vertical acceleration).
    pub seat_response: String,
    /// The daily exposure assumed, h.
    pub exposure_hours: f64,
    /// Comfort (ISO 2631-1 Annex C) of the seat's a_w.
    pub comfort: ComfortJudgement,
    /// Health guidance caution zone (ISO 2631-1 Annex B).
    pub health: HealthJudgement,
    /// 2002/44/EC A(8) and VDV, with the hours to the action and limit values.
    pub directive: DirectiveJudgement,
}

/// The seat's vertical response among a vehicle's: its first Wk-weighted
/// acceleration in m/s^2.
pub fn seat_response(defs: &[ResponseDef], reports: &BTreeMap<String, ResponseReport>) -> Option<String> {
    defs.iter()
        .filter(|d| d.weighting.as_deref() == Some("Wk"))
        .find(|d| reports.get(&d.name).is_some_and(|r| r.summary.unit == "m/s^2" && r.weighted_rms.is_some()))
        .map(|d| d.name.clone())
}

/// Judges a run's responses for `exposure_hours` h a day; `window_s` is the
/// statistics window the VDV is over. None if the vehicle has no seat
/// response ([`seat_response`]).
pub fn judge(
    defs: &[ResponseDef],
    reports: &BTreeMap<String, ResponseReport>,
    exposure_hours: f64,
    window_s: f64,
) -> Option<OperatorJudgement> {
    let name = seat_response(defs, reports)?;
    let r = &reports[&name];
    let a_w = r.weighted_rms?;
    let vdv = r.vdv.map(|v| MeasuredVdv { xyz: [0.0, 0.0, v], duration_s: window_s });
    Some(OperatorJudgement {
        seat_response: name,
        exposure_hours,
        comfort: comfort_judgement(a_w).ok()?,
        health: health_judgement(a_w, exposure_hours).ok()?,
        directive: directive_judgement([0.0, 0.0, a_w], exposure_hours, vdv).ok()?,
    })
}

impl OperatorJudgement {
    /// The judgements in words, one line (for the command line's text).
    pub fn summary(&self) -> String {
        let class = self.comfort.class.words();
        let h = &self.health;
        let zone = h.zone.words();
        let d = &self.directive;
        let hours = |x: f64| if x.is_finite() { format!("{x:.1} h") } else { "never".into() };
        let level = ridelab_comfort::judgement::exposure_verdict;
        format!(
            "{} for {} h a day: comfort {} (a_w {:.3} m/s^2); health {} ({:.2}-{:.2} m/s^2 at {} h); 2002/44/EC A(8) {:.3} m/s^2, {} (0.5 m/s^2 after {}, 1.15 m/s^2 after {})",
            self.seat_response,
            self.exposure_hours,
            class,
            self.comfort.total_value,
            zone,
            h.lower_bound,
            h.upper_bound,
            h.exposure_hours,
            d.a8,
            level(d.exceeds_action_value, d.exceeds_limit_value),
            hours(d.hours_to_action_value),
            hours(d.hours_to_limit_value),
        )
    }
}
