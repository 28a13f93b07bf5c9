//! The simulated operator judged: the seat's vertical response of a run
//! (the vehicle's first Wk-weighted translational response) on ISO 2631-1's
//! comfort scale (Annex C) and health guidance (Annex B) and as the
//! 2002/44/EC daily exposure A(8) and VDV, for a stated daily exposure.
//!
//! Only the seat's z axis is simulated by the vertical ride models ridelab
//! runs, so the comfort total value is that axis's a_w (k = 1) and A(8) is
//! its a_w scaled to the exposure; the judgement says which response it is.

use crate::response::ResponseReport;
use ridelab_comfort::assessment::assess;
use ridelab_comfort::judgement::{ComfortJudgement, DirectiveJudgement, HealthJudgement};
use ridelab_comfort::metrics::Metrics;
use ridelab_comfort::total_value::{Axis, ChannelPlace, Location};
use ridelab_comfort::{ChannelEvaluation, EvaluationOptions, Weighting};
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
    /// Health guidance caution zone (ISO 2631-1 Annex B), by the VDV too
    /// where the basic method is not sufficient.
    pub health: HealthJudgement,
    /// 2002/44/EC A(8) and VDV, with the hours to the action and limit values.
    pub directive: DirectiveJudgement,
    /// What limits the judgement, as for a measured record
    /// ([`ridelab_comfort::assessment::Assessment::warnings`]): a short
    /// statistics window, a crest factor above 9, a ratio of 6.3.3 exceeded.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// The seat's vertical response among a vehicle's: its first Wk-weighted
/// acceleration in m/s^2.
pub fn seat_response(defs: &[ResponseDef], reports: &BTreeMap<String, ResponseReport>) -> Option<String> {
    defs.iter()
        .filter(|d| d.weighting.as_deref() == Some("Wk"))
        .find(|d| reports.get(&d.name).is_some_and(|r| r.summary.unit == "m/s^2" && r.weighted_rms.is_some()))
        .map(|d| d.name.clone())
}

/// The statistics window of a run, as the operator is judged over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatsWindow {
    /// Its start (the settle time), s.
    pub start_s: f64,
    /// Its length, s.
    pub duration_s: f64,
    /// The run's sample rate, Hz.
    pub sample_rate_hz: f64,
}

/// The seat response's statistics as a channel evaluation at `seat:z`, for
/// [`assess`] (the ratios and flags derived by comfort from the values).
fn channel(r: &ResponseReport, window: &StatsWindow, opts: &EvaluationOptions) -> Option<ChannelEvaluation> {
    let a_w = r.weighted_rms?;
    let (vdv, crest) = (r.vdv?, r.crest_factor.unwrap_or(0.0));
    let mtvv = [r.mtvv?, r.mtvv_exponential?];
    let m = Metrics::from_values(
        a_w,
        vdv,
        r.msdv.unwrap_or(0.0),
        mtvv,
        opts.integration_time_s.min(window.duration_s),
        crest * a_w,
        window.duration_s,
    );
    // A run starts from its equilibrium (at rest), so the filter's start-up
    // is no transient of a signal cut off: no start-up in the window.
    Some(ChannelEvaluation::from_metrics(
        Weighting::Wk,
        opts,
        window.sample_rate_hz,
        (window.start_s, 0.0),
        r.summary.rms,
        r.msdv.unwrap_or(0.0),
        &m,
        r.peaks.clone(),
        Default::default(),
    ))
}

/// Judges a run's responses for `exposure_hours` h a day over the statistics
/// window `window`, with the options the responses were evaluated with, by
/// the assessment of a measured record ([`assess`]): the seat response at
/// `seat:z`. None if the vehicle has no seat response ([`seat_response`]).
pub fn judge(
    defs: &[ResponseDef],
    reports: &BTreeMap<String, ResponseReport>,
    exposure_hours: f64,
    window: &StatsWindow,
    opts: &EvaluationOptions,
) -> Option<OperatorJudgement> {
    let name = seat_response(defs, reports)?;
    let e = channel(&reports[&name], window, opts)?;
    let seat_z = ChannelPlace { location: Location::Seat, axis: Axis::Z };
    let a = assess(vec![(name.clone(), seat_z, e)], exposure_hours).ok()?;
    Some(OperatorJudgement {
        seat_response: name,
        exposure_hours,
        comfort: a.comfort?,
        health: a.health?,
        directive: a.directive?,
        warnings: a.warnings,
    })
}

impl OperatorJudgement {
    /// The judgements in words, one line (for the command line's text): the
    /// comfort class, the health verdict, A(8) and the daily VDV against the
    /// 2002/44/EC values, and, where the basic method is not sufficient,
    /// that the day is judged by its daily VDV.
    pub fn summary(&self) -> String {
        let class = self.comfort.words();
        let h = &self.health;
        let d = &self.directive;
        let hours = ridelab_comfort::judgement::duration_words;
        let level = ridelab_comfort::judgement::exposure_verdict;
        let mut s = format!(
            "{} for {} h a day: comfort {} (a_w {:.3} m/s^2); health {} ({:.2}-{:.2} m/s^2 at {} h); 2002/44/EC A(8) {:.3} m/s^2, {} (0.5 m/s^2 after {}, 1.15 m/s^2 after {})",
            self.seat_response,
            self.exposure_hours,
            class,
            self.comfort.total_value,
            h.verdict(),
            h.lower_bound,
            h.upper_bound,
            h.exposure_hours,
            d.a8,
            level(d.exceeds_action_value, d.exceeds_limit_value),
            hours(d.hours_to_action_value),
            hours(d.hours_to_limit_value),
        );
        if let (Some(v), Some(act), Some(lim)) =
            (d.daily_vdv, d.vdv_exceeds_action_value, d.vdv_exceeds_limit_value)
        {
            s += &format!(
                ", daily VDV {v:.2} m/s^1.75, {} (9.1 m/s^1.75 after {}, 21 m/s^1.75 after {})",
                level(act, lim),
                hours(d.hours_to_vdv_action_value.unwrap_or(f64::INFINITY)),
                hours(d.hours_to_vdv_limit_value.unwrap_or(f64::INFINITY)),
            );
            if !h.basic_method_sufficient {
                s += "; the basic r.m.s. method is not sufficient (ISO 2631-1 6.3.3): judge the day by its daily VDV";
            }
        }
        s
    }
}
