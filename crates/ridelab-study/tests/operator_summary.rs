//! The simulated operator's one-line verdict (`simulate`, `compare`) states
//! what its judgement holds: the daily VDV against the 2002/44/EC values
//! beside A(8), and the hours to them at a precision a person reads.

use ridelab_comfort::judgement::{
    comfort_judgement, daily_vdv, directive_judgement, health_judgement_with_vdv, MeasuredVdv,
};
use ridelab_study::operator::OperatorJudgement;

fn operator(a_w: f64, vdv: f64, duration_s: f64, basic_method_sufficient: bool) -> OperatorJudgement {
    let hours = 8.0;
    let daily = daily_vdv([0.0, 0.0, vdv], duration_s, hours);
    OperatorJudgement {
        seat_response: "seat_heave".into(),
        exposure_hours: hours,
        comfort: comfort_judgement(a_w).unwrap(),
        health: health_judgement_with_vdv(a_w, hours, Some(daily), basic_method_sufficient).unwrap(),
        directive: directive_judgement(
            [0.0, 0.0, a_w],
            hours,
            Some(MeasuredVdv { xyz: [0.0, 0.0, vdv], duration_s }),
        )
        .unwrap(),
        warnings: Vec::new(),
    }
}

/// A(8) below the action value with a daily VDV above it (a shocky ride):
/// the line says both, with the VDV's verdict and hours (VDV 2 m/s^1.75
/// over 60 s: daily `2 (8 h / 60 s)^1/4` = 9.36 m/s^1.75; 9.1 reached after
/// `60 s (9.1 / 2)^4` = 7.14 h). It said "A(8) 0.300 m/s^2, not above the
/// action value" and nothing of the VDV.
#[test]
fn the_operators_line_judges_the_daily_vdv_too() {
    let j = operator(0.3, 2.0, 60.0, false);
    let s = j.summary();
    let daily = 2.0 * (8.0 * 3600.0 / 60.0f64).powf(0.25);
    let to_action = 60.0 / 3600.0 * (9.1f64 / 2.0).powi(4);
    assert!(s.contains("A(8) 0.300 m/s^2, not above the action value"), "{s}");
    let vdv = format!(
        "daily VDV {daily:.2} m/s^1.75, above the action value, not above the limit value (9.1 m/s^1.75 after {to_action:.2} h"
    );
    assert!(s.contains(&vdv), "{s}\nwants: {vdv}");
    assert!(s.contains("judge the day by its daily VDV"), "{s}");
    assert!(!operator(0.3, 0.5, 60.0, true).summary().contains("judge the day"));
}

/// Hours below one are in minutes: a_w 10 m/s^2 reaches the action value
/// after `8 h (0.5 / 10)^2` = 1.2 min (it read "after 0.0 h").
#[test]
fn the_operators_hours_below_one_are_in_minutes() {
    let s = operator(10.0, 30.0, 60.0, true).summary();
    assert!(s.contains("(0.5 m/s^2 after 1.2 min, 1.15 m/s^2 after 6.3 min)"), "{s}");
}
