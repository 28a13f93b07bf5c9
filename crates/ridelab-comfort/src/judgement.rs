//! Judgements: the ISO 2631-1 Annex C comfort scale, the Annex B health guidance caution
//! zone, and the daily exposure of directive 2002/44/EC.
//!
//! Accelerations are in m/s², VDV in m/s^1.75, times in hours unless a name says `_s`.

use serde::{Deserialize, Serialize};

use crate::ComfortError;

/// Reactions of ISO 2631-1 Annex C (C.2.3), in increasing order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ComfortClass {
    /// Less than 0.315 m/s².
    NotUncomfortable,
    /// 0.315 m/s² to 0.63 m/s².
    ALittleUncomfortable,
    /// 0.5 m/s² to 1 m/s².
    FairlyUncomfortable,
    /// 0.8 m/s² to 1.6 m/s².
    Uncomfortable,
    /// 1.25 m/s² to 2.5 m/s².
    VeryUncomfortable,
    /// Greater than 2 m/s².
    ExtremelyUncomfortable,
}

/// `(class, lower, upper)` of Annex C, m/s².
pub const COMFORT_BANDS: [(ComfortClass, f64, f64); 6] = [
    (ComfortClass::NotUncomfortable, 0.0, 0.315),
    (ComfortClass::ALittleUncomfortable, 0.315, 0.63),
    (ComfortClass::FairlyUncomfortable, 0.5, 1.0),
    (ComfortClass::Uncomfortable, 0.8, 1.6),
    (ComfortClass::VeryUncomfortable, 1.25, 2.5),
    (ComfortClass::ExtremelyUncomfortable, 2.0, f64::INFINITY),
];

/// A comfort judgement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComfortJudgement {
    /// Total value judged, m/s².
    pub total_value: f64,
    /// The single class by this crate's convention: the **highest** class whose lower limit
    /// the value has reached (lower limits inclusive), so that overlaps resolve to the more
    /// severe reaction: `< 0.315` not, `[0.315, 0.5)` a little, `[0.5, 0.8)` fairly,
    /// `[0.8, 1.25)` uncomfortable, `[1.25, 2)` very, `≥ 2` extremely uncomfortable.
    pub class: ComfortClass,
    /// Every Annex C band containing the value (lower inclusive, upper exclusive).
    pub overlapping: Vec<ComfortClass>,
}

impl ComfortClass {
    /// The class in Annex C's words (`fairly uncomfortable`).
    pub fn words(self) -> &'static str {
        match self {
            ComfortClass::NotUncomfortable => "not uncomfortable",
            ComfortClass::ALittleUncomfortable => "a little uncomfortable",
            ComfortClass::FairlyUncomfortable => "fairly uncomfortable",
            ComfortClass::Uncomfortable => "uncomfortable",
            ComfortClass::VeryUncomfortable => "very uncomfortable",
            ComfortClass::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }
}

impl HealthZone {
    /// The zone in words, with what Annex B says of it.
    pub fn words(self) -> &'static str {
        match self {
            HealthZone::Below => "below the caution zone (health effects not clearly documented)",
            HealthZone::Caution => "in the caution zone (potential health risks)",
            HealthZone::Above => "above the caution zone (health risks likely)",
        }
    }

    /// The zone in a few words (`below the caution zone`).
    pub fn short_words(self) -> &'static str {
        match self {
            HealthZone::Below => "below the caution zone",
            HealthZone::Caution => "in the caution zone",
            HealthZone::Above => "above the caution zone",
        }
    }
}

/// A 2002/44/EC verdict in words from whether the action and the limit
/// value are exceeded (a value equal to one is not above it: Art. 5).
pub fn exposure_verdict(exceeds_action: bool, exceeds_limit: bool) -> &'static str {
    match (exceeds_action, exceeds_limit) {
        (_, true) => "ABOVE THE LIMIT VALUE",
        (true, false) => "above the action value, not above the limit value",
        _ => "not above the action value",
    }
}

impl ComfortJudgement {
    /// The verdict in words: the class, and where Annex C's bands overlap at
    /// the value, every reaction they give (`uncomfortable (Annex C's bands
    /// overlap here: fairly uncomfortable or uncomfortable)` at 0.9 m/s²).
    pub fn words(&self) -> String {
        if self.overlapping.len() > 1 {
            let all: Vec<&str> = self.overlapping.iter().map(|c| c.words()).collect();
            format!("{} (Annex C's bands overlap here: {})", self.class.words(), all.join(" or "))
        } else {
            self.class.words().to_string()
        }
    }
}

/// A duration given in hours `h`, in words at a precision a person reads:
/// hours from 1 h (`2.14 h`), minutes from 1 min (`31.5 min`), seconds below
/// (`5.0 s`); `never` where it is infinite (no vibration).
pub fn duration_words(h: f64) -> String {
    if !h.is_finite() {
        "never".into()
    } else if h >= 1.0 {
        format!("{h:.2} h")
    } else if h >= 1.0 / 60.0 {
        format!("{:.1} min", h * 60.0)
    } else {
        format!("{:.1} s", h * 3600.0)
    }
}

/// Judges a total value `a_v` (m/s²) on the Annex C scale.
pub fn comfort_judgement(total_value: f64) -> Result<ComfortJudgement, ComfortError> {
    check_non_negative("total_value", total_value)?;
    let class = COMFORT_BANDS
        .iter()
        .rev()
        .find(|(_, lo, _)| total_value >= *lo)
        .map(|b| b.0)
        .unwrap_or(ComfortClass::NotUncomfortable);
    let overlapping = COMFORT_BANDS
        .iter()
        .filter(|(_, lo, hi)| total_value >= *lo && total_value < *hi)
        .map(|b| b.0)
        .collect();
    Ok(ComfortJudgement { total_value, class, overlapping })
}

/// Position relative to the health guidance caution zone, in increasing
/// order of risk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthZone {
    /// Below the zone: health effects not clearly documented.
    Below,
    /// In the zone: caution with respect to potential health risks.
    Caution,
    /// Above the zone: health risks likely.
    Above,
}

/// Lower bound of the zone at 8 h, m/s² (eq. (B.1) line through 4 h to 8 h).
pub const HEALTH_LOWER_8H: f64 = 0.45;
/// Upper bound of the zone at 8 h, m/s².
pub const HEALTH_UPPER_8H: f64 = 0.9;

/// Lower bound of the zone as a daily VDV, m/s^1.75 (ISO 2631-1 B.3.1, eq. (B.2)).
pub const HEALTH_VDV_LOWER: f64 = 8.5;
/// Upper bound of the zone as a daily VDV, m/s^1.75.
pub const HEALTH_VDV_UPPER: f64 = 17.0;

/// The method of ISO 2631-1 that gives a health verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthMethod {
    /// The basic method: the weighted r.m.s. a_w against the zone of eq. (B.1).
    Rms,
    /// The additional method (6.3.3): the daily VDV against the zone of eq. (B.2).
    Vdv,
}

impl HealthMethod {
    /// The method in words (`r.m.s.`, `VDV`).
    pub fn words(self) -> &'static str {
        match self {
            HealthMethod::Rms => "r.m.s.",
            HealthMethod::Vdv => "VDV",
        }
    }
}

/// A health guidance judgement (ISO 2631-1 Annex B): the basic method
/// (eq. (B.1)) and, with a daily VDV, the additional one (eq. (B.2)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthJudgement {
    /// Weighted acceleration judged (highest `k · a_w` of the seat axes), m/s².
    pub weighted_acceleration: f64,
    /// Daily exposure time, h.
    pub exposure_hours: f64,
    /// Lower zone bound at this exposure, `0.45 · sqrt(8 h / T)`, m/s².
    pub lower_bound: f64,
    /// Upper zone bound at this exposure, `0.9 · sqrt(8 h / T)`, m/s².
    pub upper_bound: f64,
    /// The verdict: where the exposure lies (bounds belong to the zone), by
    /// the method `governed_by` names.
    pub zone: HealthZone,
    /// Where `weighted_acceleration` lies by the basic (r.m.s.) method.
    pub rms_zone: HealthZone,
    /// Daily VDV judged (highest `k · VDV` of the seat axes scaled to the
    /// daily exposure by the 4th root), m/s^1.75 (None: no VDV given).
    pub daily_vdv: Option<f64>,
    /// Where `daily_vdv` lies against 8.5 to 17 m/s^1.75 (bounds belong to
    /// the zone; None without a VDV).
    pub vdv_zone: Option<HealthZone>,
    /// Whether the basic method suffices for the seat channels judged: crest
    /// factor at most 9 (6.2.1), MTVV/a_w at most 1.5 and VDV/(a_w T^1/4) at
    /// most 1.75 (6.3.3).
    pub basic_method_sufficient: bool,
    /// The method that gives `zone`: the r.m.s. where the basic method
    /// suffices; otherwise the more severe of the two zones (the VDV on a
    /// tie, as the method 6.3.3 asks for).
    pub governed_by: HealthMethod,
    /// Whether `T` lies outside the 10 min to 24 h range of Figure B.1 (extrapolated).
    pub extrapolated: bool,
}

impl HealthJudgement {
    /// The verdict in words, naming the method where the additional one was
    /// needed: `above the caution zone (health risks likely) by the VDV
    /// (daily VDV 25.1 m/s^1.75 against 8.5 to 17 m/s^1.75; the basic r.m.s.
    /// method is not sufficient, ISO 2631-1 6.3.3; by the r.m.s. below the
    /// caution zone)`.
    pub fn verdict(&self) -> String {
        match (self.basic_method_sufficient, self.daily_vdv, self.vdv_zone) {
            (false, Some(v), Some(vz)) => {
                let (other, other_zone) = match self.governed_by {
                    HealthMethod::Vdv => (HealthMethod::Rms, self.rms_zone),
                    HealthMethod::Rms => (HealthMethod::Vdv, vz),
                };
                format!(
                    "{} by the {} (daily VDV {v:.2} m/s^1.75 against {HEALTH_VDV_LOWER} to {HEALTH_VDV_UPPER} m/s^1.75; the basic r.m.s. method is not sufficient, ISO 2631-1 6.3.3; by the {} {})",
                    self.zone.words(),
                    self.governed_by.words(),
                    other.words(),
                    other_zone.short_words()
                )
            }
            (false, _, _) => format!(
                "{} by the r.m.s. (the basic method is not sufficient, ISO 2631-1 6.3.3, and no VDV was given)",
                self.zone.words()
            ),
            _ => self.zone.words().to_string(),
        }
    }
}

/// The largest allowed daily exposure, h: a day.
pub const MAX_EXPOSURE_HOURS: f64 = 24.0;

/// The one rule for a daily exposure time `hours` (h): in (0, 24]. The
/// reason on failure (`must be in (0, 24] h, got 30`), for each front end to
/// name its own option.
pub fn check_exposure_hours(hours: f64) -> Result<(), String> {
    if hours.is_finite() && hours > 0.0 && hours <= MAX_EXPOSURE_HOURS {
        Ok(())
    } else {
        Err(format!("must be in (0, {MAX_EXPOSURE_HOURS}] h, got {hours}"))
    }
}

fn exposure_hours_ok(hours: f64) -> Result<(), ComfortError> {
    check_exposure_hours(hours).map_err(|reason| ComfortError::BadOption { option: "exposure_hours", reason })
}

fn zone_of(value: f64, lower: f64, upper: f64) -> HealthZone {
    if value < lower {
        HealthZone::Below
    } else if value <= upper {
        HealthZone::Caution
    } else {
        HealthZone::Above
    }
}

/// The daily VDV of seat VDVs `xyz` (m/s^1.75, 0 for an axis not measured)
/// measured over `duration_s` s, for `exposure_hours` h a day: the highest of
/// `1.4 VDV_x, 1.4 VDV_y, VDV_z` times `(T / T_meas)^{1/4}`, m/s^1.75.
pub fn daily_vdv(xyz: [f64; 3], duration_s: f64, exposure_hours: f64) -> f64 {
    let (_, v) = argmax([1.4 * xyz[0], 1.4 * xyz[1], xyz[2]]);
    v * (exposure_hours * 3600.0 / duration_s).powf(0.25)
}

/// Health guidance caution zone for weighted acceleration `a_w` (m/s²) and daily exposure
/// `exposure_hours` (h), by eq. (B.1) (`a_w1 T1^{1/2} = a_w2 T2^{1/2}`) anchored at
/// 0.45 m/s² and 0.9 m/s² for 8 h.
/// The basic method alone (no VDV; [`health_judgement_with_vdv`]).
pub fn health_judgement(a_w: f64, exposure_hours: f64) -> Result<HealthJudgement, ComfortError> {
    health_judgement_with_vdv(a_w, exposure_hours, None, true)
}

/// Health guidance by both methods of Annex B: `a_w` (m/s²) against eq.
/// (B.1)'s zone and the daily VDV `daily_vdv` (m/s^1.75, [`daily_vdv`])
/// against 8.5 to 17 m/s^1.75 (B.3.1). Where `basic_method_sufficient` is
/// false (crest factor above 9 or a ratio of 6.3.3 exceeded), the verdict is
/// the more severe of the two zones ([`HealthJudgement::governed_by`]).
pub fn health_judgement_with_vdv(
    a_w: f64,
    exposure_hours: f64,
    daily_vdv: Option<f64>,
    basic_method_sufficient: bool,
) -> Result<HealthJudgement, ComfortError> {
    check_non_negative("weighted_acceleration", a_w)?;
    exposure_hours_ok(exposure_hours)?;
    if let Some(v) = daily_vdv {
        check_non_negative("daily_vdv", v)?;
    }
    let scale = (8.0 / exposure_hours).sqrt();
    let (lower_bound, upper_bound) = (HEALTH_LOWER_8H * scale, HEALTH_UPPER_8H * scale);
    let rms_zone = zone_of(a_w, lower_bound, upper_bound);
    let vdv_zone = daily_vdv.map(|v| zone_of(v, HEALTH_VDV_LOWER, HEALTH_VDV_UPPER));
    let (zone, governed_by) = match vdv_zone {
        Some(vz) if !basic_method_sufficient && vz >= rms_zone => (vz, HealthMethod::Vdv),
        _ => (rms_zone, HealthMethod::Rms),
    };
    Ok(HealthJudgement {
        weighted_acceleration: a_w,
        exposure_hours,
        lower_bound,
        upper_bound,
        zone,
        rms_zone,
        daily_vdv,
        vdv_zone,
        basic_method_sufficient,
        governed_by,
        extrapolated: !(10.0 / 60.0..=24.0).contains(&exposure_hours),
    })
}

/// Directive 2002/44/EC exposure action value A(8), m/s².
pub const A8_ACTION: f64 = 0.5;
/// Directive 2002/44/EC exposure limit value A(8), m/s².
pub const A8_LIMIT: f64 = 1.15;
/// Directive 2002/44/EC exposure action value as VDV, m/s^1.75.
pub const VDV_ACTION: f64 = 9.1;
/// Directive 2002/44/EC exposure limit value as VDV, m/s^1.75.
pub const VDV_LIMIT: f64 = 21.0;

/// Daily exposure by directive 2002/44/EC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectiveJudgement {
    /// Daily exposure time, h.
    pub exposure_hours: f64,
    /// Axis giving the highest of `1.4 a_wx, 1.4 a_wy, a_wz` ("x", "y" or "z").
    pub dominant_axis: String,
    /// `A(8) = max(1.4 a_wx, 1.4 a_wy, a_wz) · sqrt(T / 8 h)`, m/s².
    pub a8: f64,
    /// Each axis's A(8), `k a_w sqrt(T / 8 h)` with k = 1.4, 1.4, 1.0, m/s²
    /// (`a8` is the highest of them).
    pub a8_by_axis: crate::exposure::ByAxis,
    /// `A(8) > 0.5 m/s²` (2002/44/EC Art. 5(2): the action value "exceeded").
    pub exceeds_action_value: bool,
    /// `A(8) > 1.15 m/s²` (Art. 5(3): exposed "above" the limit value).
    pub exceeds_limit_value: bool,
    /// Exposure time at which A(8) reaches 0.5 m/s², h (infinite for zero vibration).
    pub hours_to_action_value: f64,
    /// Exposure time at which A(8) reaches 1.15 m/s², h.
    pub hours_to_limit_value: f64,
    /// Daily VDV `max(1.4 VDV_x, 1.4 VDV_y, VDV_z) · (T / T_meas)^{1/4}`, m/s^1.75
    /// (`None` without VDVs).
    pub daily_vdv: Option<f64>,
    /// Daily VDV > 9.1 m/s^1.75.
    pub vdv_exceeds_action_value: Option<bool>,
    /// Daily VDV > 21 m/s^1.75.
    pub vdv_exceeds_limit_value: Option<bool>,
    /// Exposure time at which the daily VDV reaches 9.1 m/s^1.75, h.
    pub hours_to_vdv_action_value: Option<f64>,
    /// Exposure time at which the daily VDV reaches 21 m/s^1.75, h.
    pub hours_to_vdv_limit_value: Option<f64>,
}

/// Seat VDVs of one measurement for [`directive_judgement`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredVdv {
    /// VDV of x, y, z (m/s^1.75; 0 for an axis not measured).
    pub xyz: [f64; 3],
    /// Duration over which they were measured, s.
    pub duration_s: f64,
}

/// A(8) (and optionally the daily VDV) from seat accelerations `[a_wx, a_wy, a_wz]` (m/s²;
/// 0 for an axis not measured) for a daily exposure of `exposure_hours`.
pub fn directive_judgement(
    a_w_xyz: [f64; 3],
    exposure_hours: f64,
    vdv: Option<MeasuredVdv>,
) -> Result<DirectiveJudgement, ComfortError> {
    for (i, a) in a_w_xyz.iter().enumerate() {
        check_non_negative(["a_wx", "a_wy", "a_wz"][i], *a)?;
    }
    exposure_hours_ok(exposure_hours)?;
    let scaled = [1.4 * a_w_xyz[0], 1.4 * a_w_xyz[1], a_w_xyz[2]];
    let (idx, top) = argmax(scaled);
    let a8 = top * (exposure_hours / 8.0).sqrt();
    let a8_by_axis = scaled.map(|a| a * (exposure_hours / 8.0).sqrt()).into();
    let hours_to = |value: f64| if top > 0.0 { 8.0 * (value / top).powi(2) } else { f64::INFINITY };
    let mut j = DirectiveJudgement {
        exposure_hours,
        dominant_axis: ["x", "y", "z"][idx].to_string(),
        a8,
        a8_by_axis,
        exceeds_action_value: a8 > A8_ACTION,
        exceeds_limit_value: a8 > A8_LIMIT,
        hours_to_action_value: hours_to(A8_ACTION),
        hours_to_limit_value: hours_to(A8_LIMIT),
        daily_vdv: None,
        vdv_exceeds_action_value: None,
        vdv_exceeds_limit_value: None,
        hours_to_vdv_action_value: None,
        hours_to_vdv_limit_value: None,
    };
    if let Some(m) = vdv {
        check_positive("vdv.duration_s", m.duration_s)?;
        let (_, v) = argmax([1.4 * m.xyz[0], 1.4 * m.xyz[1], m.xyz[2]]);
        let daily = daily_vdv(m.xyz, m.duration_s, exposure_hours);
        let to = |value: f64| {
            if v > 0.0 {
                m.duration_s / 3600.0 * (value / v).powi(4)
            } else {
                f64::INFINITY
            }
        };
        j.daily_vdv = Some(daily);
        j.vdv_exceeds_action_value = Some(daily > VDV_ACTION);
        j.vdv_exceeds_limit_value = Some(daily > VDV_LIMIT);
        j.hours_to_vdv_action_value = Some(to(VDV_ACTION));
        j.hours_to_vdv_limit_value = Some(to(VDV_LIMIT));
    }
    Ok(j)
}

/// Index and value of the largest of x, y, z (z wins ties).
pub(crate) fn argmax(v: [f64; 3]) -> (usize, f64) {
    let mut best = (2, v[2]);
    for (i, &x) in v.iter().enumerate().take(2) {
        if x > best.1 {
            best = (i, x);
        }
    }
    best
}

fn check_non_negative(option: &'static str, v: f64) -> Result<(), ComfortError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ComfortError::BadOption { option, reason: format!("must be finite and >= 0, got {v}") })
    }
}

fn check_positive(option: &'static str, v: f64) -> Result<(), ComfortError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ComfortError::BadOption { option, reason: format!("must be finite and > 0, got {v}") })
    }
}
