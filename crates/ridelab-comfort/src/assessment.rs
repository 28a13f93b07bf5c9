//! The whole ISO 2631-1 / 2002/44/EC assessment of a set of evaluated
//! channels ([`assess`] -> [`Assessment`], `Serialize` and `Deserialize`):
//! what `ridelab evaluate` reports, for any front end, and what the
//! simulated operator is judged by (`ridelab_study::operator`).
//!
//! - Comfort (ISO 2631-1 8.2): a total value per posture, over the channels
//!   of that posture only, each with its comfort k factor: the seated
//!   person's over the seat surface, backrest and feet; the standing
//!   person's over the floor. The seat's base (`seat_base`, SEAT's input)
//!   enters neither.
//! - Health (ISO 2631-1 7.2, Annex B): the seat's translational channels
//!   with their health k factors; the highest `k*a_w` against the caution
//!   zone for the daily exposure and, where the basic method is not
//!   sufficient (crest factor above 9, or a ratio of 6.3.3 exceeded), the
//!   daily VDV against 8.5 to 17 m/s^1.75: the more severe governs.
//! - 2002/44/EC: A(8) from the seat's x, y, z with the directive's factors,
//!   and the daily VDV, against the action and limit values.
//!
//! Health and the directive need at least one seat translational channel;
//! without one they are None.

use crate::judgement::{
    check_exposure_hours, comfort_judgement, daily_vdv, directive_judgement, health_judgement_with_vdv,
    ComfortJudgement, DirectiveJudgement, HealthJudgement, MeasuredVdv,
};
use crate::metrics::{MTVV_RATIO_LIMIT, VDV_RATIO_LIMIT};
use crate::total_value::{vibration_total_value, Axis, ChannelPlace, Location, Posture, Purpose};
use crate::{ChannelEvaluation, ComfortError, Weighting};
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
    /// Its comfort k factor (ISO 2631-1 8.2.2), dimensionless (None: the
    /// seat's base, in no person's total).
    pub k_comfort: Option<f64>,
}

/// The vibration total values, m/s² (ISO 2631-1 eq. 10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TotalValues {
    /// The seated person's: seat, backrest and feet channels with their
    /// comfort k factors (None: no such channel judged).
    pub comfort: Option<f64>,
    /// The standing person's: the floor channels (None: no floor channel judged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standing: Option<f64>,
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
    /// Comfort class of the seated person's total value (None: no seat,
    /// backrest or feet channel judged).
    pub comfort: Option<ComfortJudgement>,
    /// Comfort class of the standing person's total value (None: no floor
    /// channel judged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub standing_comfort: Option<ComfortJudgement>,
    /// Health caution zone (None: no seat translational channel).
    pub health: Option<HealthJudgement>,
    /// 2002/44/EC A(8) and VDV (None: no seat translational channel).
    pub directive: Option<DirectiveJudgement>,
    /// What limits the result: channels whose record is too short
    /// ([`short_record_warning`]), whose statistics include the filter's
    /// start-up ([`start_up_warning`]), whose MTVV has no full integration
    /// time ([`short_mtvv_warning`]), whose crest factor is above 9
    /// ([`crest_factor_warning`]) or whose ratios of 6.3.3 are exceeded
    /// ([`ratio_warning`]).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Periods of a weighting's lower band-limiting frequency a record should
/// span for its statistics to mean something ([`short_record_warning`]).
pub const MIN_PERIODS_OF_LOWEST_BAND: f64 = 20.0;

/// A warning where a channel's statistics window is shorter than
/// [`MIN_PERIODS_OF_LOWEST_BAND`] periods of its weighting's band-limiting
/// high-pass frequency f1 (Wk, Wd, Wc, We: 0.4 Hz, so 50 s; Wf: 0.08 Hz,
/// 250 s). ridelab's bound, stated: at 20 periods of the lowest band the
/// r.m.s. of a narrow-band random signal there still scatters by roughly
/// 1/sqrt(20) (about 20 %) between records.
pub fn short_record_warning(name: &str, e: &ChannelEvaluation) -> Option<String> {
    let f1 = e.weighting.parameters().f1_hz;
    let needed = MIN_PERIODS_OF_LOWEST_BAND / f1;
    (e.duration_s < needed).then(|| {
        format!(
            "channel `{name}`: the statistics window is {:.3} s, shorter than {MIN_PERIODS_OF_LOWEST_BAND} periods of {}'s lowest band-limiting frequency ({f1} Hz), {needed} s: its values are not statistically meaningful",
            e.duration_s, e.weighting
        )
    })
}

/// A warning where a channel's statistics window starts within its
/// weighting filter's start-up ([`crate::start_up_s`]; the filter starts
/// from rest at the record's first sample).
pub fn start_up_warning(name: &str, e: &ChannelEvaluation) -> Option<String> {
    e.start_up_in_window.then(|| {
        format!(
            "channel `{name}`: the statistics start at {} s, within {}'s start-up ({:.1} s from the record's first sample, where the filter starts from rest): the crest factor, MTVV and VDV may read high; start the statistics at {:.1} s or later",
            e.stats_start_s, e.weighting, e.start_up_s, e.start_up_s
        )
    })
}

/// A warning where a channel's statistics window is shorter than the MTVV's
/// integration time: its MTVV is the window's r.m.s. ([`crate::metrics::Metrics::mtvv_linear`]).
pub fn short_mtvv_warning(name: &str, e: &ChannelEvaluation) -> Option<String> {
    // Whole samples: the window was short where it held fewer samples than
    // one integration time (durations alone differ in their last bit).
    let window = crate::metrics::mtvv_window_samples(e.sample_rate_hz, e.integration_time_s);
    let held = (e.mtvv_integration_s * e.sample_rate_hz).round() as usize;
    (held < window).then(|| {
        format!(
            "channel `{name}`: the statistics window ({:.3} s) is shorter than the MTVV's integration time ({} s): its MTVV is the window's r.m.s.",
            e.duration_s, e.integration_time_s
        )
    })
}

/// A warning where a judged channel's ratio of ISO 2631-1 6.3.3 is exceeded
/// (`MTVV/a_w > 1.5`, eq. (9), or `VDV/(a_w T^1/4) > 1.75`, eq. (10)).
pub fn ratio_warning(name: &str, e: &ChannelEvaluation) -> Option<String> {
    let mut parts = Vec::new();
    if e.mtvv_ratio_exceeded {
        parts.push(format!("MTVV/a_w {:.2} is above {MTVV_RATIO_LIMIT}", e.mtvv_ratio));
    }
    if e.vdv_ratio_exceeded {
        parts.push(format!("VDV/(a_w T^1/4) {:.2} is above {VDV_RATIO_LIMIT}", e.vdv_ratio));
    }
    (!parts.is_empty() && e.weighting.judged_by_iso2631_1()).then(|| {
        format!(
            "channel `{name}`: {} (ISO 2631-1 6.3.3): the basic r.m.s. method may underestimate the effect",
            parts.join(" and ")
        )
    })
}

/// Assesses evaluated channels, named, for a daily exposure of
/// `exposure_hours` h (in (0, 24], [`check_exposure_hours`]). Where two
/// channels share a seat axis, the first counts for health and the
/// directive.
pub fn assess(
    channels: Vec<(String, ChannelPlace, ChannelEvaluation)>,
    exposure_hours: f64,
) -> Result<Assessment, ComfortError> {
    check_exposure_hours(exposure_hours)
        .map_err(|reason| ComfortError::BadOption { option: "exposure_hours", reason })?;
    // A Wf-weighted channel is for motion sickness only (its MSDV), a Wm one
    // for buildings, a band-limited one (`band`) for unweighted values: none
    // enters the comfort totals, health or the directive.
    let judged = Weighting::judged_by_iso2631_1;
    let total_of = |posture: Posture| -> Result<Option<f64>, ComfortError> {
        let mut terms = Vec::new();
        for (_, place, e) in channels.iter().filter(|c| judged(c.2.weighting)) {
            if place.location.posture() == Some(posture) {
                terms.push((place.k_factor(Purpose::Comfort)?, e.weighted_rms));
            }
        }
        Ok((!terms.is_empty()).then(|| vibration_total_value(&terms)))
    };
    let (seated_total, standing_total) = (total_of(Posture::Seated)?, total_of(Posture::Standing)?);
    let seat = |axis: Axis| {
        channels
            .iter()
            .filter(|c| judged(c.2.weighting))
            .find(|(_, p, _)| *p == ChannelPlace { location: Location::Seat, axis })
            .map(|c| &c.2)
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
        let sufficient = seat_xyz.iter().flatten().all(|e| e.basic_method_sufficient);
        let daily = (duration_s > 0.0).then(|| daily_vdv(vdv.xyz, duration_s, exposure_hours));
        (
            Some(vibration_total_value(&health_terms)),
            Some(health_judgement_with_vdv(highest, exposure_hours, daily, sufficient)?),
            Some(directive_judgement(a_w, exposure_hours, Some(vdv))?),
        )
    } else {
        (None, None, None)
    };
    let mut warnings: Vec<String> =
        channels.iter().filter_map(|(name, _, e)| short_record_warning(name, e)).collect();
    warnings.extend(channels.iter().filter_map(|(name, _, e)| start_up_warning(name, e)));
    warnings.extend(channels.iter().filter_map(|(name, _, e)| short_mtvv_warning(name, e)));
    warnings.extend(channels.iter().filter_map(|(name, place, e)| crest_factor_warning(name, place, e)));
    warnings.extend(channels.iter().filter_map(|(name, _, e)| ratio_warning(name, e)));
    if let Some(h) = health.as_ref().filter(|h| !h.basic_method_sufficient) {
        warnings.push(format!("health: {}", h.verdict()));
    }
    let mut out = BTreeMap::new();
    for (name, place, evaluation) in channels {
        let k_comfort = match place.location.posture() {
            Some(_) => Some(place.k_factor(Purpose::Comfort)?),
            None => None,
        };
        out.insert(
            name,
            AssessedChannel { evaluation, location: place.location, axis: place.axis, k_comfort },
        );
    }
    Ok(Assessment {
        exposure_hours,
        channels: out,
        total_value: TotalValues { comfort: seated_total, standing: standing_total, health: health_total },
        comfort: seated_total.map(comfort_judgement).transpose()?,
        standing_comfort: standing_total.map(comfort_judgement).transpose()?,
        health,
        directive,
        warnings,
    })
}

/// A warning where a judged channel's crest factor is above 9 (ISO 2631-1
/// 6.2.1), pointing to ISO 2631-5 for a seat's vertical axis.
pub fn crest_factor_warning(name: &str, place: &ChannelPlace, e: &ChannelEvaluation) -> Option<String> {
    let seat_z = *place == ChannelPlace { location: Location::Seat, axis: Axis::Z };
    (e.crest_factor_exceeded && e.weighting.judged_by_iso2631_1()).then(|| {
        format!(
            "channel `{name}`: crest factor {:.2} is above {} (ISO 2631-1 6.2.1): the basic r.m.s. method may underestimate the effect; use the VDV and MTVV{}",
            e.crest_factor,
            crate::metrics::CREST_FACTOR_LIMIT,
            if seat_z { ", and evaluate the repeated shocks to ISO 2631-5" } else { "" }
        )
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
    /// ISO 2631-5 of the seat's z channel, when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso2631_5: Option<crate::iso2631_5::ShockAssessment>,
    /// SEAT and the seat's transmissibility, for a file with `seat:z` and
    /// `floor:z` channels ([`crate::measurement::SeatTransmission`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_transmission: Option<crate::measurement::SeatTransmission>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{evaluate_channel, EvaluationOptions};

    fn signal(fs: f64) -> Vec<f64> {
        (0..(120.0 * fs) as usize)
            .map(|k| {
                let t = k as f64 / fs;
                0.8 * (2.0 * std::f64::consts::PI * 0.2 * t).sin()
                    + 0.5 * (2.0 * std::f64::consts::PI * 5.0 * t).sin()
            })
            .collect()
    }

    #[test]
    fn msdv_is_wf_weighted_whatever_the_channel_weighting() {
        let (fs, x) = (256.0, signal(256.0));
        // One window for both (past Wf's start-up, the longer of the two).
        let opts = EvaluationOptions { stats_start_s: 20.0, ..Default::default() };
        let wk = evaluate_channel(&x, fs, Weighting::Wk, &opts).unwrap();
        let wf = evaluate_channel(&x, fs, Weighting::Wf, &opts).unwrap();
        assert_eq!(wk.msdv, wf.msdv);
        // MSDV = a_w(Wf) sqrt(T) for the Wf-weighted signal.
        assert!((wf.msdv / (wf.weighted_rms * wf.duration_s.sqrt()) - 1.0).abs() < 1e-12);
        assert!(wk.weighted_rms != wf.weighted_rms);
    }

    #[test]
    fn a_wf_channel_counts_for_motion_sickness_only() {
        let (fs, x) = (256.0, signal(256.0));
        let opts = EvaluationOptions::default();
        let seat_z = ChannelPlace { location: Location::Seat, axis: Axis::Z };
        let wf = evaluate_channel(&x, fs, Weighting::Wf, &opts).unwrap();
        let a = assess(vec![("az".into(), seat_z, wf.clone())], 8.0).unwrap();
        assert!(a.health.is_none() && a.directive.is_none());
        assert_eq!(a.total_value.comfort, None);
        assert!(a.comfort.is_none());
        assert_eq!(a.channels["az"].evaluation.msdv, wf.msdv);
        // With the Wk channel beside it, health and A(8) are the Wk channel's.
        let wk = evaluate_channel(&x, fs, Weighting::Wk, &opts).unwrap();
        let a = assess(vec![("az_mot".into(), seat_z, wf), ("az".into(), seat_z, wk.clone())], 8.0).unwrap();
        assert_eq!(a.health.unwrap().weighted_acceleration, wk.weighted_rms);
        // 120 s is long enough for Wk (50 s) but not for Wf (250 s).
        assert_eq!(a.warnings.len(), 1, "{:?}", a.warnings);
        assert!(a.warnings[0].starts_with("channel `az_mot`"), "{:?}", a.warnings);
    }

    #[test]
    fn a_short_record_is_warned_of_with_the_bound() {
        let fs = 256.0;
        let x: Vec<f64> = signal(fs)[..(10.0 * fs) as usize].to_vec();
        let e = evaluate_channel(&x, fs, Weighting::Wk, &EvaluationOptions::default()).unwrap();
        let a = assess(vec![("az".into(), ChannelPlace { location: Location::Seat, axis: Axis::Z }, e)], 8.0)
            .unwrap();
        assert_eq!(a.warnings.len(), 1);
        assert!(
            a.warnings[0].contains("Wk's lowest band-limiting frequency (0.4 Hz), 50 s"),
            "{}",
            a.warnings[0]
        );
    }
}
