//! The operator's working day: daily exposure A(8) and daily VDV from
//! several operations (Directive 2002/44/EC, Annex A.1 and its Article 3
//! values; ISO 2631-1 for the weighted quantities).
//!
//! Each operation has its seat's frequency-weighted r.m.s. per axis `a_wj`
//! (m/s^2; Wd for x and y, Wk for z), its measured VDVs per axis
//! (m/s^1.75) over a measured duration, and its daily duration T_i (h).
//!
//! - Partial exposure of operation i on axis j: `A_ji(8) = k_j a_wji
//!   sqrt(T_i / 8 h)`, k = 1.4, 1.4, 1.0 for x, y, z.
//! - Daily exposure per axis: `A_j(8) = sqrt(sum_i A_ji(8)^2)`; the
//!   Directive's A(8) is the highest of the three (not their vector sum),
//!   and its axis is the dominant one.
//! - VDV of an operation scaled to its daily duration: `k_j VDV_ji
//!   (T_i / T_meas,i)^(1/4)`; the day's VDV per axis `(sum_i VDV_ji^4)^(1/4)`,
//!   the daily VDV the highest of the three.
//! - Action and limit values: A(8) 0.5 and 1.15 m/s^2; VDV 9.1 and 21
//!   m/s^1.75. Hours to each: the day's mix of operations lengthened (or
//!   shortened) in proportion until A(8) reaches the value.
//! - The dominant operation: the largest partial exposure on the dominant axis.

use crate::judgement::{argmax, A8_ACTION, A8_LIMIT, VDV_ACTION, VDV_LIMIT};
use crate::ComfortError;
use serde::{Deserialize, Serialize};

/// The Directive's axis factors k for x, y, z.
pub const K_XYZ: [f64; 3] = [1.4, 1.4, 1.0];

/// One operation of the day, as measured or simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Operation {
    /// Its name (e.g. `compacting`).
    pub name: String,
    /// Daily duration, h.
    pub hours: f64,
    /// Seat weighted r.m.s. a_w for x, y, z, m/s^2 (0 for an axis not measured).
    pub a_w_m_per_s2: [f64; 3],
    /// Seat VDV for x, y, z over the measurement, m/s^1.75 (0 for an axis not measured).
    pub vdv_m_per_s1_75: [f64; 3],
    /// Duration of the measurement the VDVs are over, s.
    pub measured_s: f64,
    /// Seat crest factor for x, y, z (dimensionless; 0 for an axis not measured).
    #[serde(default)]
    pub crest_factor: [f64; 3],
    /// Whether ISO 2631-1's basic (r.m.s.) method suffices for the seat's
    /// channels: crest factor at most 9 (6.2.1), neither ratio of 6.3.3
    /// exceeded. Where it does not for some operation, the day's VDV governs.
    #[serde(default = "yes")]
    pub basic_method_sufficient: bool,
}

fn yes() -> bool {
    true
}

/// The quantity a day's verdict is given by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExposureBasis {
    /// A(8), the r.m.s. basis (the basic method suffices for every operation).
    A8,
    /// The daily VDV: ISO 2631-1's basic method is not sufficient for some
    /// operation (crest factor above 9 or a ratio of 6.3.3 exceeded).
    Vdv,
}

/// Per-axis values, m/s^2 or m/s^1.75 as the key says.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ByAxis {
    /// x (fore-aft).
    pub x: f64,
    /// y (lateral).
    pub y: f64,
    /// z (vertical).
    pub z: f64,
}

impl From<[f64; 3]> for ByAxis {
    fn from(v: [f64; 3]) -> Self {
        Self { x: v[0], y: v[1], z: v[2] }
    }
}

/// One operation's share of the day.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperationExposure {
    /// Its name.
    pub name: String,
    /// Daily duration, h.
    pub hours: f64,
    /// Seat a_w per axis, m/s^2.
    pub a_w_m_per_s2: ByAxis,
    /// Seat VDV per axis over the operation's daily duration, k-weighted, m/s^1.75.
    pub vdv_m_per_s1_75: ByAxis,
    /// Partial exposure A_ji(8) per axis, m/s^2.
    pub partial_a8_m_per_s2: ByAxis,
}

/// A working day's exposure: what `ridelab exposure --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DailyExposure {
    /// The Directive's daily exposure A(8), the highest axis's, m/s^2.
    pub a8_m_per_s2: f64,
    /// A_j(8) per axis, m/s^2.
    pub a8_by_axis: ByAxis,
    /// The axis of A(8): `x`, `y` or `z`.
    pub dominant_axis: String,
    /// The operation with the largest partial exposure on that axis.
    pub dominant_operation: String,
    /// The day's VDV, the highest axis's (k-weighted), m/s^1.75.
    pub vdv_m_per_s1_75: f64,
    /// The day's VDV per axis, m/s^1.75.
    pub vdv_by_axis: ByAxis,
    /// Total daily duration, h.
    pub hours: f64,
    /// The operations.
    pub operations: Vec<OperationExposure>,
    /// A(8) above the exposure action value (0.5 m/s^2; 2002/44/EC Art. 5(2): "exceeded").
    pub exceeds_action_value: bool,
    /// A(8) above the exposure limit value (1.15 m/s^2; Art. 5(3): "above").
    pub exceeds_limit_value: bool,
    /// The day's VDV above its action value (9.1 m/s^1.75).
    pub vdv_exceeds_action_value: bool,
    /// The day's VDV above its limit value (21 m/s^1.75).
    pub vdv_exceeds_limit_value: bool,
    /// Hours of this day's mix of operations until A(8) reaches the action value.
    pub hours_to_action_value: f64,
    /// Hours of this day's mix until A(8) reaches the limit value.
    pub hours_to_limit_value: f64,
    /// Hours of this mix until the daily VDV reaches its action value.
    pub hours_to_vdv_action_value: f64,
    /// Hours of this mix until the daily VDV reaches its limit value.
    pub hours_to_vdv_limit_value: f64,
    /// The values judged against, for the reader: A(8) action and limit
    /// (m/s^2), VDV action and limit (m/s^1.75).
    pub values: ExposureValues,
    /// The quantity the day's verdict is by: the daily VDV where the basic
    /// method is not sufficient for some operation, else A(8).
    pub governed_by: ExposureBasis,
    /// What limits the result: operations whose crest factor is above 9 or
    /// whose ratios of ISO 2631-1 6.3.3 are exceeded.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// ISO 2631-5's daily dose over the operations, when asked for (set by
    /// the caller from [`crate::iso2631_5::daily_shock_dose`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso2631_5: Option<crate::iso2631_5::DailyShockDose>,
}

/// The Directive's action and limit values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExposureValues {
    /// A(8) action value, m/s^2.
    pub a8_action_m_per_s2: f64,
    /// A(8) limit value, m/s^2.
    pub a8_limit_m_per_s2: f64,
    /// VDV action value, m/s^1.75.
    pub vdv_action_m_per_s1_75: f64,
    /// VDV limit value, m/s^1.75.
    pub vdv_limit_m_per_s1_75: f64,
}

/// The day's exposure from its operations.
pub fn daily_exposure(ops: &[Operation]) -> Result<DailyExposure, ComfortError> {
    let bad = |option: &'static str, reason: String| Err(ComfortError::BadOption { option, reason });
    if ops.is_empty() {
        return bad("operations", "a working day needs at least one operation".into());
    }
    for o in ops {
        if let Err(reason) = crate::judgement::check_exposure_hours(o.hours) {
            return bad("hours", format!("operation `{}`: {reason}", o.name));
        }
        if o.a_w_m_per_s2.iter().chain(&o.vdv_m_per_s1_75).any(|v| !(v.is_finite() && *v >= 0.0)) {
            return bad("a_w", format!("operation `{}`: a_w and VDV must be finite and >= 0", o.name));
        }
        if !(o.measured_s.is_finite() && o.measured_s > 0.0) {
            return bad(
                "measured_s",
                format!("operation `{}`: measured duration {} s", o.name, o.measured_s),
            );
        }
    }
    let hours: f64 = ops.iter().map(|o| o.hours).sum();
    if hours > crate::judgement::MAX_EXPOSURE_HOURS + 1e-9 {
        return bad("hours", format!("the operations add up to {hours} h, more than a day"));
    }
    let partial = |o: &Operation, j: usize| K_XYZ[j] * o.a_w_m_per_s2[j] * (o.hours / 8.0).sqrt();
    let vdv_day = |o: &Operation, j: usize| {
        K_XYZ[j] * o.vdv_m_per_s1_75[j] * (o.hours * 3600.0 / o.measured_s).powf(0.25)
    };
    let a8_axis: [f64; 3] =
        std::array::from_fn(|j| ops.iter().map(|o| partial(o, j).powi(2)).sum::<f64>().sqrt());
    let vdv_axis: [f64; 3] =
        std::array::from_fn(|j| ops.iter().map(|o| vdv_day(o, j).powi(4)).sum::<f64>().powf(0.25));
    let (axis, a8) = argmax(a8_axis);
    let (_, vdv) = argmax(vdv_axis);
    let dominant = ops
        .iter()
        .max_by(|a, b| partial(a, axis).total_cmp(&partial(b, axis)))
        .expect("at least one operation");
    // A(8) grows as sqrt of the day's length at a fixed mix, the VDV as its 4th root.
    let hours_to = |value: f64, level: f64, power: i32| {
        if level > 0.0 {
            hours * (value / level).powi(power)
        } else {
            f64::INFINITY
        }
    };
    Ok(DailyExposure {
        a8_m_per_s2: a8,
        a8_by_axis: a8_axis.into(),
        dominant_axis: ["x", "y", "z"][axis].into(),
        dominant_operation: dominant.name.clone(),
        vdv_m_per_s1_75: vdv,
        vdv_by_axis: vdv_axis.into(),
        hours,
        operations: ops
            .iter()
            .map(|o| OperationExposure {
                name: o.name.clone(),
                hours: o.hours,
                a_w_m_per_s2: o.a_w_m_per_s2.into(),
                vdv_m_per_s1_75: std::array::from_fn(|j| vdv_day(o, j)).into(),
                partial_a8_m_per_s2: std::array::from_fn(|j| partial(o, j)).into(),
            })
            .collect(),
        exceeds_action_value: a8 > A8_ACTION,
        exceeds_limit_value: a8 > A8_LIMIT,
        vdv_exceeds_action_value: vdv > VDV_ACTION,
        vdv_exceeds_limit_value: vdv > VDV_LIMIT,
        hours_to_action_value: hours_to(A8_ACTION, a8, 2),
        hours_to_limit_value: hours_to(A8_LIMIT, a8, 2),
        hours_to_vdv_action_value: hours_to(VDV_ACTION, vdv, 4),
        hours_to_vdv_limit_value: hours_to(VDV_LIMIT, vdv, 4),
        values: ExposureValues {
            a8_action_m_per_s2: A8_ACTION,
            a8_limit_m_per_s2: A8_LIMIT,
            vdv_action_m_per_s1_75: VDV_ACTION,
            vdv_limit_m_per_s1_75: VDV_LIMIT,
        },
        governed_by: if ops.iter().all(|o| o.basic_method_sufficient) {
            ExposureBasis::A8
        } else {
            ExposureBasis::Vdv
        },
        warnings: ops
            .iter()
            .filter(|o| !o.basic_method_sufficient)
            .map(|o| {
                let (axis, crest) = argmax(o.crest_factor);
                let why = if crest > crate::metrics::CREST_FACTOR_LIMIT {
                    format!(
                        "the seat's crest factor {crest:.2} (axis {}) is above {}",
                        ["x", "y", "z"][axis],
                        crate::metrics::CREST_FACTOR_LIMIT
                    )
                } else {
                    "a ratio of ISO 2631-1 6.3.3 (MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75) is exceeded".into()
                };
                format!(
                    "operation `{}`: {why}: the basic r.m.s. method (A(8)) may underestimate the effect; the day is judged by its daily VDV",
                    o.name
                )
            })
            .collect(),
        iso2631_5: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn op(name: &str, hours: f64, a: [f64; 3]) -> Operation {
        Operation {
            name: name.into(),
            hours,
            a_w_m_per_s2: a,
            vdv_m_per_s1_75: [0.0; 3],
            measured_s: 600.0,
            crest_factor: [0.0; 3],
            basic_method_sufficient: true,
        }
    }

    /// A worked case (arithmetic by hand): compacting 5 h at a_wz 0.6,
    /// travel 1 h at 0.9, idling 1 h at 0.2 m/s^2:
    /// A(8) = sqrt((0.36*5 + 0.81 + 0.04) / 8) = sqrt(0.33125) = 0.57554 m/s^2.
    #[test]
    fn a_compactor_day() {
        let day = daily_exposure(&[
            op("compacting", 5.0, [0.0, 0.0, 0.6]),
            op("travel", 1.0, [0.0, 0.0, 0.9]),
            op("idling", 1.0, [0.0, 0.0, 0.2]),
        ])
        .unwrap();
        assert!((day.a8_m_per_s2 - 0.33125f64.sqrt()).abs() < 1e-12, "{}", day.a8_m_per_s2);
        assert_eq!(day.dominant_axis, "z");
        assert_eq!(day.dominant_operation, "compacting");
        assert!(day.exceeds_action_value && !day.exceeds_limit_value);
        // 7 h of the mix give 0.5755; the action value is reached after 7 (0.5/0.5755)^2 h.
        assert!((day.hours_to_action_value - 7.0 * 0.25 / 0.33125).abs() < 1e-9);
        let partial = day.operations[0].partial_a8_m_per_s2.z;
        assert!((partial - 0.6 * (5.0f64 / 8.0).sqrt()).abs() < 1e-12);
    }

    /// The basis is the highest of 1.4 a_wx, 1.4 a_wy, a_wz, not the vector sum.
    #[test]
    fn the_highest_axis_not_the_vector_sum() {
        let day = daily_exposure(&[op("loading", 8.0, [0.4, 0.3, 0.5])]).unwrap();
        assert!((day.a8_m_per_s2 - 0.56).abs() < 1e-12);
        assert_eq!(day.dominant_axis, "x");
        assert!((day.a8_by_axis.z - 0.5).abs() < 1e-12);
    }

    /// VDV scaled to the daily duration by the 4th root and summed in the 4th power.
    #[test]
    fn daily_vdv() {
        let mut a = op("a", 4.0, [0.0; 3]);
        a.vdv_m_per_s1_75 = [0.0, 0.0, 5.0];
        a.measured_s = 3600.0;
        let mut b = op("b", 1.0, [0.0; 3]);
        b.vdv_m_per_s1_75 = [2.0, 0.0, 3.0];
        b.measured_s = 3600.0;
        let day = daily_exposure(&[a, b]).unwrap();
        let vz = (5.0f64.powi(4) * 4.0 + 3.0f64.powi(4)).powf(0.25);
        assert!((day.vdv_by_axis.z - vz).abs() < 1e-12);
        assert!((day.vdv_by_axis.x - 1.4 * 2.0).abs() < 1e-12);
        assert!((day.vdv_m_per_s1_75 - vz).abs() < 1e-12);
        assert!((day.hours_to_vdv_action_value - 5.0 * (9.1 / vz).powi(4)).abs() < 1e-9);
    }

    #[test]
    fn bad_days_are_refused() {
        assert!(daily_exposure(&[]).is_err());
        assert!(daily_exposure(&[op("x", 0.0, [0.0; 3])]).is_err());
        assert!(daily_exposure(&[op("x", 20.0, [0.0; 3]), op("y", 5.0, [0.0; 3])]).is_err());
        assert!(daily_exposure(&[op("x", 2.0, [f64::NAN, 0.0, 0.0])]).is_err());
    }
}
