//! evaluate_channel: statistics window, agreement of the realisations, errors.

use ridelab_comfort::{evaluate_channel, EvaluationOptions, Realisation, Weighting};

fn engine_like_record() -> (Vec<f64>, f64) {
    // 60 s at 512 Hz: two resonances (2 Hz heave, 9 Hz) plus a small broadband part.
    let fs = 512.0;
    let mut s: u64 = 11;
    let x = (0..60 * 512)
        .map(|k| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = k as f64 / fs;
            0.8 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
                + 0.3 * (2.0 * std::f64::consts::PI * 9.0 * t).sin()
                + 0.05 * u
        })
        .collect();
    (x, fs)
}

#[test]
fn exact_and_iir_agree_and_find_the_resonances() {
    let (x, fs) = engine_like_record();
    let opts = EvaluationOptions { stats_start_s: 5.0, ..Default::default() };
    let exact = evaluate_channel(&x, fs, Weighting::Wk, &opts).unwrap();
    let iir = evaluate_channel(
        &x,
        fs,
        Weighting::Wk,
        &EvaluationOptions { realisation: Realisation::Iir, ..opts.clone() },
    )
    .unwrap();
    // Statistics window: t_k >= 5 s, both ends included.
    assert!((exact.duration_s - (60.0 * 512.0 - 5.0 * 512.0) / 512.0).abs() < 1e-12);
    for (a, b) in
        [(exact.weighted_rms, iir.weighted_rms), (exact.vdv, iir.vdv), (exact.mtvv_linear, iir.mtvv_linear)]
    {
        assert!((a / b - 1.0).abs() < 0.005, "{a} vs {b}");
    }
    // Expected a_w from the analog weighting: sqrt(sum (A |W(f)|)^2 / 2) (noise is tiny).
    let expected = ((0.8 * Weighting::Wk.magnitude(2.0)).powi(2) / 2.0
        + (0.3 * Weighting::Wk.magnitude(9.0)).powi(2) / 2.0)
        .sqrt();
    assert!((exact.weighted_rms / expected - 1.0).abs() < 0.005, "{} vs {expected}", exact.weighted_rms);
    assert!((exact.rms / ((0.64 + 0.09) / 2.0f64).sqrt() - 1.0).abs() < 0.01);
    let f: Vec<f64> = exact.peaks.iter().map(|p| p.frequency_hz).collect();
    assert_eq!(f.len(), 2, "{f:?}");
    assert!((f[0] - 2.0).abs() < 0.07 && (f[1] - 9.0).abs() < 0.07, "{f:?}");
    assert!(exact.basic_method_sufficient);
    let json = serde_json::to_value(&exact).unwrap();
    for key in [
        "weighting",
        "rms",
        "weighted_rms",
        "vdv",
        "msdv",
        "mtvv_linear",
        "mtvv_exponential",
        "crest_factor",
        "peaks",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    assert_eq!(json["weighting"], "Wk");
}

#[test]
fn errors() {
    let (x, _) = engine_like_record();
    let e = evaluate_channel(&x, 200.0, Weighting::Wk, &EvaluationOptions::default()).unwrap_err();
    assert!(e.to_string().contains("too low for weighting Wk"), "{e}");
    let opts = EvaluationOptions { stats_start_s: 100.0, ..Default::default() };
    assert!(evaluate_channel(&x, 512.0, Weighting::Wk, &opts)
        .unwrap_err()
        .to_string()
        .contains("stats_start_s"));
    assert!(evaluate_channel(&[], 512.0, Weighting::Wk, &EvaluationOptions::default()).is_err());
    assert!("iir".parse::<Realisation>().is_ok() && "fir".parse::<Realisation>().is_err());
}

/// The running r.m.s. behind MTVV at ISO 8041-1's other integration times:
/// a short tone burst (energy E) inside windows of 0.125 s and of 8 s gives
/// a linear running r.m.s. peak of sqrt(E/tau) for both, so the two MTVVs
/// are in the ratio sqrt(8/0.125) = 8. With the band-limiting-only
/// weighting at 16 Hz (gain 1 to 1e-4), E is the burst's own, A^2 T_b / 2.
#[test]
fn mtvv_scales_with_the_integration_time() {
    let fs = 1024.0;
    let (a, f, t0, tb) = (2.0, 16.0, 20.0, 0.0625);
    let x: Vec<f64> = (0..(40.0 * fs) as usize)
        .map(|k| {
            let t = k as f64 / fs;
            if (t0..t0 + tb).contains(&t) {
                a * (2.0 * std::f64::consts::PI * f * (t - t0)).sin()
            } else {
                0.0
            }
        })
        .collect();
    let mtvv = |tau: f64| {
        let opts = EvaluationOptions { integration_time_s: tau, ..Default::default() };
        evaluate_channel(&x, fs, Weighting::Band, &opts).unwrap().mtvv_linear
    };
    let (short, long) = (mtvv(0.125), mtvv(8.0));
    let energy = a * a * tb / 2.0;
    assert!((short / (energy / 0.125).sqrt() - 1.0).abs() < 0.02, "tau 0.125 s: {short}");
    assert!((long / (energy / 8.0).sqrt() - 1.0).abs() < 0.02, "tau 8 s: {long}");
    assert!((short / long / 8.0 - 1.0).abs() < 0.02, "ratio {}", short / long);
}
