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
