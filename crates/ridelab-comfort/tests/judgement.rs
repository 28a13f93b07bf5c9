//! Judgements and total values against the numbers printed in ISO 2631-1 and 2002/44/EC.

use ridelab_comfort::judgement::*;
use ridelab_comfort::total_value::{vibration_total_value, ChannelPlace, Purpose};
use ridelab_comfort::Weighting;

#[test]
fn comfort_scale_boundaries_resolve_to_the_more_severe_class() {
    use ComfortClass::*;
    let class = |a: f64| comfort_judgement(a).unwrap().class;
    assert_eq!(class(0.0), NotUncomfortable);
    assert_eq!(class(0.3149), NotUncomfortable);
    assert_eq!(class(0.315), ALittleUncomfortable);
    assert_eq!(class(0.4999), ALittleUncomfortable);
    assert_eq!(class(0.5), FairlyUncomfortable);
    assert_eq!(class(0.8), Uncomfortable);
    assert_eq!(class(1.25), VeryUncomfortable);
    assert_eq!(class(2.0), ExtremelyUncomfortable);
    assert_eq!(class(10.0), ExtremelyUncomfortable);
    assert_eq!(comfort_judgement(0.55).unwrap().overlapping, vec![ALittleUncomfortable, FairlyUncomfortable]);
    assert_eq!(comfort_judgement(0.7).unwrap().overlapping, vec![FairlyUncomfortable]);
    assert!(comfort_judgement(-1.0).is_err());
}

#[test]
fn health_caution_zone() {
    let zone = |a: f64, h: f64| health_judgement(a, h).unwrap().zone;
    assert_eq!(zone(0.44, 8.0), HealthZone::Below);
    assert_eq!(zone(0.45, 8.0), HealthZone::Caution);
    assert_eq!(zone(0.90, 8.0), HealthZone::Caution);
    assert_eq!(zone(0.91, 8.0), HealthZone::Above);
    // Eq. (B.1): a T^(1/2) constant, so a quarter of the time doubles the bounds.
    let j = health_judgement(0.5, 2.0).unwrap();
    assert!((j.lower_bound - 0.9).abs() < 1e-12 && (j.upper_bound - 1.8).abs() < 1e-12);
    assert_eq!(j.zone, HealthZone::Below);
    assert!(!j.extrapolated && health_judgement(0.5, 0.1).unwrap().extrapolated);
    assert!(health_judgement(0.5, 0.0).unwrap_err().to_string().contains("exposure_hours"));
}

#[test]
fn directive_a8_and_times() {
    let j = directive_judgement([0.3, 0.2, 0.5], 8.0, None).unwrap();
    assert_eq!(j.dominant_axis, "z");
    // Exactly the action value is not above it (2002/44/EC Art. 5: "exceeded").
    assert!((j.a8 - 0.5).abs() < 1e-12 && !j.exceeds_action_value && !j.exceeds_limit_value);
    assert!((j.hours_to_action_value - 8.0).abs() < 1e-9);
    assert!((j.hours_to_limit_value - 8.0 * (1.15f64 / 0.5).powi(2)).abs() < 1e-9);
    // 1.4 a_x wins over a_z: 1.4 * 0.5 = 0.7 at 8 h; at 2 h A(8) = 0.35.
    let j = directive_judgement([0.5, 0.0, 0.6], 2.0, None).unwrap();
    assert_eq!(j.dominant_axis, "x");
    assert!((j.a8 - 0.35).abs() < 1e-12 && !j.exceeds_action_value);
    // VDV: 5 m/s^1.75 over 1 h; 8 h gives 5 * 8^(1/4) = 8.41 < 9.1; action reached after
    // (9.1/5)^4 h = 10.97 h; limit after (21/5)^4 h = 311 h.
    let j = directive_judgement(
        [0.1, 0.1, 0.4],
        8.0,
        Some(MeasuredVdv { xyz: [1.0, 1.0, 5.0], duration_s: 3600.0 }),
    )
    .unwrap();
    assert!((j.daily_vdv.unwrap() - 5.0 * 8f64.powf(0.25)).abs() < 1e-9);
    assert_eq!(j.vdv_exceeds_action_value, Some(false));
    assert!((j.hours_to_vdv_action_value.unwrap() - (9.1f64 / 5.0).powi(4)).abs() < 1e-9);
    assert!((j.hours_to_vdv_limit_value.unwrap() - (21.0f64 / 5.0).powi(4)).abs() < 1e-6);
}

#[test]
fn k_factors_weightings_and_total_value() {
    let place = |s: &str| s.parse::<ChannelPlace>().unwrap();
    assert_eq!(place("seat:z").default_weighting().unwrap(), Weighting::Wk);
    assert_eq!(place("seat:x").default_weighting().unwrap(), Weighting::Wd);
    assert_eq!(place("seat:rx").default_weighting().unwrap(), Weighting::We);
    assert_eq!(place("backrest:x").default_weighting().unwrap(), Weighting::Wc);
    assert_eq!(place("feet:z").default_weighting().unwrap(), Weighting::Wk);
    assert_eq!(place("seat:x").k_factor(Purpose::Health).unwrap(), 1.4);
    assert_eq!(place("seat:z").k_factor(Purpose::Health).unwrap(), 1.0);
    assert_eq!(place("seat:rx").k_factor(Purpose::Comfort).unwrap(), 0.63);
    assert_eq!(place("seat:ry").k_factor(Purpose::Comfort).unwrap(), 0.4);
    assert_eq!(place("seat:rz").k_factor(Purpose::Comfort).unwrap(), 0.2);
    assert_eq!(place("backrest:x").k_factor(Purpose::Comfort).unwrap(), 0.8);
    assert_eq!(place("backrest:y").k_factor(Purpose::Comfort).unwrap(), 0.5);
    assert_eq!(place("backrest:z").k_factor(Purpose::Comfort).unwrap(), 0.4);
    assert_eq!(place("feet:x").k_factor(Purpose::Comfort).unwrap(), 0.25);
    assert_eq!(place("feet:z").k_factor(Purpose::Comfort).unwrap(), 0.4);
    assert!(place("backrest:x").k_factor(Purpose::Health).is_err());
    // Health total of (0.3, 0.4, 0.5) on the seat: sqrt((1.4*0.3)^2 + (1.4*0.4)^2 + 0.5^2).
    let av = vibration_total_value(&[(1.4, 0.3), (1.4, 0.4), (1.0, 0.5)]);
    assert!((av - (0.42f64.powi(2) + 0.56f64.powi(2) + 0.25).sqrt()).abs() < 1e-12);
    assert!("seat:w".parse::<ChannelPlace>().unwrap_err().to_string().contains("unknown axis `w`"));
    assert!("roof:z".parse::<ChannelPlace>().unwrap_err().to_string().contains("unknown location"));
    assert!("seatz".parse::<ChannelPlace>().unwrap_err().to_string().contains("LOCATION:AXIS"));
}
