//! Verdicts of issue 31 (docs/bad-input.md, "Verdicts"): the weighting's
//! start-up before the statistics, the MTVV of a record shorter than its
//! integration time, the seated and standing totals, the health verdict by
//! the VDV where the basic method is not sufficient, one exposure rule.

use ridelab_comfort::metrics::compute_metrics;
use ridelab_comfort::{evaluate_channel, EvaluationOptions, Realisation, Weighting};

fn sine(f: f64, amp: f64, phase: f64, fs: f64, seconds: f64) -> Vec<f64> {
    (0..(seconds * fs) as usize)
        .map(|k| amp * (2.0 * std::f64::consts::PI * f * k as f64 / fs + phase).sin())
        .collect()
}

/// A steady sine evaluated with the default options (no `stats_start_s`)
/// reads the steady-state crest factor sqrt(2), MTVV = a_w and
/// a_w = A |W(f)| / sqrt(2) (within 1 %), for both realisations and several
/// phases: the statistics start after the weighting's start-up (issue 31,
/// item 10; from the first sample the 8 Hz sine through Wd read crest 2.00
/// and an MTVV 5 % high). Asked to start at 0, the evaluation says the
/// start-up is in its window.
#[test]
fn a_steady_sine_reads_its_steady_state_values_by_default() {
    let fs = 512.0;
    for (w, f) in [(Weighting::Wd, 8.0), (Weighting::Wk, 8.0), (Weighting::Wk, 2.0), (Weighting::Wd, 1.0)] {
        for phase in [0.0, 0.7, 1.9, 3.0] {
            let x = sine(f, 1.3, phase, fs, 60.0);
            let expected = 1.3 * w.magnitude(f) / std::f64::consts::SQRT_2;
            for realisation in [Realisation::Exact, Realisation::Iir] {
                let opts = EvaluationOptions { realisation, ..Default::default() };
                let e = evaluate_channel(&x, fs, w, &opts).unwrap();
                let at = format!("{w} {f} Hz phase {phase} {realisation:?}");
                assert!(
                    (e.crest_factor / std::f64::consts::SQRT_2 - 1.0).abs() < 0.01,
                    "{at}: crest {}",
                    e.crest_factor
                );
                assert!(
                    (e.mtvv_linear / e.weighted_rms - 1.0).abs() < 0.01,
                    "{at}: MTVV/a_w {}",
                    e.mtvv_ratio
                );
                assert!(
                    (e.weighted_rms / expected - 1.0).abs() < 0.01,
                    "{at}: a_w {} vs {expected}",
                    e.weighted_rms
                );
                assert!(!e.start_up_in_window && e.stats_start_s == ridelab_comfort::start_up_s(w), "{at}");
                let from_zero = EvaluationOptions { skip_start_up: false, ..opts };
                let e = evaluate_channel(&x, fs, w, &from_zero).unwrap();
                assert!(e.start_up_in_window && e.stats_start_s == 0.0, "{at}");
            }
        }
    }
}

/// A record shorter than the MTVV's integration time (10 ms against 1 s):
/// the running r.m.s. can only integrate over the record, so the MTVV is
/// the record's r.m.s. (both averagings), not a_w scaled by 10 ms / 1 s
/// (issue 31, item 11: it read 0.0017 against 0.017).
#[test]
fn an_mtvv_over_a_record_shorter_than_its_integration_time_is_the_records_rms() {
    let fs = 1000.0;
    let x: Vec<f64> = (0..10).map(|k| 0.017 * if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
    let m = compute_metrics(&x, fs, 1.0).unwrap();
    assert!((m.rms - 0.017).abs() < 1e-15);
    assert_eq!(m.mtvv_linear, m.rms);
    assert_eq!(m.mtvv_exponential, m.rms);
    assert_eq!(m.mtvv_ratio, 1.0);
    // At least one integration time: the running r.m.s. over a full window.
    let x: Vec<f64> = (0..2000).map(|k| if k < 1000 { 0.0 } else { 0.5 }).collect();
    let m = compute_metrics(&x, fs, 1.0).unwrap();
    assert!((m.mtvv_linear - 0.5).abs() < 1e-12, "{}", m.mtvv_linear);
}

use ridelab_comfort::assessment::assess;
use ridelab_comfort::exposure::{daily_exposure, ExposureBasis};
use ridelab_comfort::judgement::{check_exposure_hours, health_judgement, HealthMethod, HealthZone};
use ridelab_comfort::total_value::ChannelPlace;

fn place(s: &str) -> ChannelPlace {
    s.parse().unwrap()
}

/// The seated person's comfort total combines only seat, backrest and feet
/// (ISO 2631-1 8.2): a floor channel (a standing person's) makes its own
/// total, and a `seat_base` channel (SEAT's input) enters none, though SEAT
/// takes it (issue 31, item 3: a 4 Hz sine read 0.683 seat only and 0.966
/// with a floor channel).
#[test]
fn a_floor_or_seat_base_channel_stays_out_of_the_seated_total() {
    let fs = 256.0;
    let x = sine(4.0, 1.0, 0.0, fs, 120.0);
    let opts = EvaluationOptions::default();
    let e = |w| evaluate_channel(&x, fs, w, &opts).unwrap();
    let seat_only = assess(vec![("az".into(), place("seat:z"), e(Weighting::Wk))], 8.0).unwrap();
    let a_w = seat_only.channels["az"].evaluation.weighted_rms;
    assert_eq!(seat_only.total_value.comfort, Some(a_w));
    assert!(seat_only.standing_comfort.is_none());
    for base in ["floor:z", "seat_base:z"] {
        let a = assess(
            vec![
                ("az".into(), place("seat:z"), e(Weighting::Wk)),
                ("fz".into(), place(base), e(Weighting::Wk)),
            ],
            8.0,
        )
        .unwrap();
        assert_eq!(a.total_value.comfort, Some(a_w), "{base}");
        assert_eq!(a.comfort.as_ref().unwrap().class, seat_only.comfort.as_ref().unwrap().class, "{base}");
        let standing = (base == "floor:z").then_some(a_w);
        assert_eq!(a.total_value.standing, standing, "{base}");
        assert_eq!(a.channels["fz"].k_comfort, standing.map(|_| 1.0), "{base}");
    }
    // Only a floor channel: the standing person's total, no seated one.
    let a = assess(vec![("fz".into(), place("floor:z"), e(Weighting::Wk))], 8.0).unwrap();
    assert_eq!((a.total_value.comfort, a.total_value.standing), (None, Some(a_w)));
    assert!(a.comfort.is_none() && a.health.is_none());
}

/// Background vibration with three shocks: crest factor far above 9, a_w
/// below the r.m.s. caution zone, the daily VDV above its 17 m/s^1.75. The
/// health verdict is by the VDV and says so; by the r.m.s. alone it read
/// "below the caution zone" (issue 31, item 4). The daily VDV is the
/// channel's VDV scaled by (8 h / T)^(1/4), re-computed here.
fn shocks(fs: f64) -> Vec<f64> {
    (0..(120.0 * fs) as usize)
        .map(|k| {
            let t = k as f64 / fs;
            let background = 0.05 * (2.0 * std::f64::consts::PI * 5.0 * t).sin();
            let tau = t % 40.0 - 20.0;
            let shock = if (0.0..0.05).contains(&tau) {
                20.0 * (std::f64::consts::PI * tau / 0.05).sin()
            } else {
                0.0
            };
            background + shock
        })
        .collect()
}

#[test]
fn the_health_verdict_is_by_the_vdv_where_the_crest_factor_is_above_9() {
    let fs = 256.0;
    let e = evaluate_channel(&shocks(fs), fs, Weighting::Wk, &EvaluationOptions::default()).unwrap();
    assert!(e.crest_factor > 9.0, "crest {}", e.crest_factor);
    let a = assess(vec![("az".into(), place("seat:z"), e.clone())], 8.0).unwrap();
    let h = a.health.unwrap();
    let daily = e.vdv * (8.0 * 3600.0 / e.duration_s).powf(0.25);
    assert!((h.daily_vdv.unwrap() / daily - 1.0).abs() < 1e-12);
    assert!(daily > 17.0, "daily VDV {daily}");
    assert_eq!(h.rms_zone, HealthZone::Below, "a_w {}", e.weighted_rms);
    assert_eq!(
        (h.zone, h.governed_by, h.basic_method_sufficient),
        (HealthZone::Above, HealthMethod::Vdv, false)
    );
    assert!(
        h.verdict().starts_with("above the caution zone (health risks likely) by the VDV"),
        "{}",
        h.verdict()
    );
    assert!(a.warnings.iter().any(|w| w.starts_with("health: above the caution zone")), "{:?}", a.warnings);
    // Where the basic method suffices, the r.m.s. governs even with a VDV.
    let j = ridelab_comfort::judgement::health_judgement_with_vdv(0.2, 8.0, Some(30.0), true).unwrap();
    assert_eq!((j.zone, j.governed_by), (HealthZone::Below, HealthMethod::Rms));
    // The working day of the same operation says which quantity governs and why.
    let m = ridelab_comfort::exposure::Operation {
        name: "compacting".into(),
        hours: 8.0,
        a_w_m_per_s2: [0.0, 0.0, e.weighted_rms],
        vdv_m_per_s1_75: [0.0, 0.0, e.vdv],
        measured_s: e.duration_s,
        crest_factor: [0.0, 0.0, e.crest_factor],
        basic_method_sufficient: e.basic_method_sufficient,
    };
    let day = daily_exposure(&[m]).unwrap();
    assert_eq!(day.governed_by, ExposureBasis::Vdv);
    assert_eq!(day.warnings.len(), 1);
    assert!(
        day.warnings[0].starts_with("operation `compacting`: the seat's crest factor"),
        "{}",
        day.warnings[0]
    );
}

/// One rule for the daily exposure everywhere: in (0, 24] h (issue 31:
/// `evaluate --exposure-hours 30` was accepted while `simulate` refused it).
#[test]
fn a_daily_exposure_is_at_most_a_day() {
    assert_eq!(check_exposure_hours(30.0).unwrap_err(), "must be in (0, 24] h, got 30");
    assert!(check_exposure_hours(24.0).is_ok() && check_exposure_hours(0.0).is_err());
    assert!(health_judgement(0.5, 30.0).unwrap_err().to_string().contains("must be in (0, 24] h"));
    let x = sine(4.0, 1.0, 0.0, 256.0, 60.0);
    let e = evaluate_channel(&x, 256.0, Weighting::Wk, &EvaluationOptions::default()).unwrap();
    let err = assess(vec![("az".into(), place("seat:z"), e)], 30.0).unwrap_err().to_string();
    assert!(err.contains("exposure_hours") && err.contains("must be in (0, 24] h, got 30"), "{err}");
}

/// An empty record is refused with a reason; a constant one (an
/// accelerometer's 1 g) weights to nothing and is judged not uncomfortable,
/// with no crest factor or ratio flagged.
#[test]
fn empty_and_constant_records() {
    let opts = EvaluationOptions::default();
    let err = evaluate_channel(&[], 256.0, Weighting::Wk, &opts).unwrap_err().to_string();
    assert_eq!(err, "no samples to evaluate (the record has no samples)");
    let g = vec![9.81; 256 * 60];
    let e = evaluate_channel(&g, 256.0, Weighting::Wk, &opts).unwrap();
    assert!(e.weighted_rms < 1e-3, "{}", e.weighted_rms);
    let a = assess(vec![("az".into(), place("seat:z"), e)], 8.0).unwrap();
    assert_eq!(a.comfort.unwrap().class, ridelab_comfort::judgement::ComfortClass::NotUncomfortable);
    assert_eq!(a.health.unwrap().zone, HealthZone::Below);
}

/// 2002/44/EC acts where the action value is "exceeded" (Art. 5(2)) and
/// forbids exposure "above" the limit value (Art. 5(3)): an A(8) or daily
/// VDV equal to a value is not above it (it read "above the action value"
/// at exactly 0.5 m/s^2), one a hair above it is.
#[test]
fn a_value_equal_to_the_action_or_limit_value_is_not_above_it() {
    use ridelab_comfort::judgement::{directive_judgement, exposure_verdict, MeasuredVdv};
    for (a, action, limit) in
        [(0.5, false, false), (0.5 + 1e-12, true, false), (1.15, true, false), (1.15 + 1e-12, true, true)]
    {
        let j = directive_judgement([0.0, 0.0, a], 8.0, None).unwrap();
        assert_eq!((j.exceeds_action_value, j.exceeds_limit_value), (action, limit), "A(8) {a}");
    }
    // A daily VDV of exactly 9.1 and 21 m/s^1.75: measured over the 8 h day itself.
    let vdv = |v: f64| MeasuredVdv { xyz: [0.0, 0.0, v], duration_s: 8.0 * 3600.0 };
    let j = directive_judgement([0.0; 3], 8.0, Some(vdv(9.1))).unwrap();
    assert_eq!((j.vdv_exceeds_action_value, j.vdv_exceeds_limit_value), (Some(false), Some(false)));
    let j = directive_judgement([0.0; 3], 8.0, Some(vdv(21.0))).unwrap();
    assert_eq!((j.vdv_exceeds_action_value, j.vdv_exceeds_limit_value), (Some(true), Some(false)));
    assert_eq!(exposure_verdict(false, false), "not above the action value");
    assert_eq!(exposure_verdict(true, false), "above the action value, not above the limit value");
    let op = |a: f64| ridelab_comfort::exposure::Operation {
        name: "x".into(),
        hours: 8.0,
        a_w_m_per_s2: [0.0, 0.0, a],
        vdv_m_per_s1_75: [0.0; 3],
        measured_s: 600.0,
        crest_factor: [0.0; 3],
        basic_method_sufficient: true,
    };
    let day = daily_exposure(&[op(0.5)]).unwrap();
    assert!(!day.exceeds_action_value);
    assert!(daily_exposure(&[op(1.15 + 1e-12)]).unwrap().exceeds_limit_value);
}

/// A record far longer than the MTVV's integration time is not warned of as
/// shorter than it, where the sample rate comes from a time column and is
/// off in its last bit (`1000.0000000000001` Hz: a 20 s record of `t`
/// printed to 1 µs read "the statistics window (16.113 s) is shorter than
/// the MTVV's integration time (1 s)"); a window of fewer samples than one
/// integration time still is.
#[test]
fn a_long_record_is_not_warned_of_as_shorter_than_the_mtvv_integration_time() {
    use ridelab_comfort::assessment::short_mtvv_warning;
    for fs in [1000.0, 1000.0000000000001, 999.9999999999999, 512.0, 300.3] {
        let x = sine(4.0, 1.0, 0.0, fs, 20.0);
        let e = evaluate_channel(&x, fs, Weighting::Wk, &EvaluationOptions::default()).unwrap();
        assert!(e.duration_s > 10.0 * e.integration_time_s);
        assert_eq!(short_mtvv_warning("a", &e), None, "{fs} Hz: {}", e.mtvv_integration_s);
        let short = EvaluationOptions { integration_time_s: 2.0 * e.duration_s, ..Default::default() };
        let e = evaluate_channel(&x, fs, Weighting::Wk, &short).unwrap();
        assert!(short_mtvv_warning("a", &e).is_some(), "{fs} Hz");
    }
}

/// The comfort verdict in words names every reaction of ISO 2631-1 Annex C
/// where its bands overlap (0.5 to 0.63, 0.8 to 1, 1.25 to 1.6, 2 to 2.5
/// m/s^2), beside the more severe class it resolves to; at a band's upper
/// limit (exclusive) the overlap has ended. It said `uncomfortable` alone
/// for 0.9 m/s^2, which Annex C calls fairly uncomfortable or uncomfortable.
#[test]
fn the_comfort_words_name_both_reactions_where_annex_c_overlaps() {
    use ridelab_comfort::judgement::comfort_judgement;
    let o = |a: &str, b: &str| format!("{b} (Annex C's bands overlap here: {a} or {b})");
    let cases = [
        (0.2, "not uncomfortable".to_string()),
        (0.315, "a little uncomfortable".into()),
        (0.5, o("a little uncomfortable", "fairly uncomfortable")),
        (0.63, "fairly uncomfortable".into()),
        (0.8, o("fairly uncomfortable", "uncomfortable")),
        (0.9, o("fairly uncomfortable", "uncomfortable")),
        (1.0, "uncomfortable".into()),
        (1.25, o("uncomfortable", "very uncomfortable")),
        (1.6, "very uncomfortable".into()),
        (2.0, o("very uncomfortable", "extremely uncomfortable")),
        (2.5, "extremely uncomfortable".into()),
    ];
    for (a, words) in cases {
        assert_eq!(comfort_judgement(a).unwrap().words(), words, "{a} m/s^2");
    }
}
