//! Metrics against closed-form oracles.

use ridelab_comfort::metrics::{
    compute_metrics, msdv, rms, running_rms_exponential, running_rms_linear, vdv,
};

fn tone_then_silence(fs: f64) -> (Vec<f64>, usize) {
    // r.m.s. 1 tone at 100 Hz (whole periods in any 10 ms) for 10 s, then 10 s of silence.
    let on = (10.0 * fs) as usize;
    let x = (0..2 * on)
        .map(|k| {
            if k < on {
                std::f64::consts::SQRT_2 * (2.0 * std::f64::consts::PI * 100.0 * k as f64 / fs).sin()
            } else {
                0.0
            }
        })
        .collect();
    (x, on)
}

fn time_to_fall_below(r: &[f64], from: usize, level: f64, fs: f64) -> f64 {
    let k = (from..r.len()).find(|&k| r[k] < level).expect("never fell");
    (k - from) as f64 / fs
}

#[test]
fn linear_running_rms_falls_to_10_percent_in_0_99_tau() {
    let fs = 1000.0;
    let (x, off) = tone_then_silence(fs);
    for tau in [1.0, 0.5] {
        let r = running_rms_linear(&x, fs, tau);
        assert!((r[off - 1] - 1.0).abs() < 1e-3, "steady value {}", r[off - 1]);
        let t = time_to_fall_below(&r, off, 0.1, fs);
        assert!((t - 0.99 * tau).abs() <= 2.0 / fs, "tau {tau}: {t}");
    }
}

#[test]
fn exponential_running_rms_falls_to_10_percent_in_2_tau_ln10() {
    let fs = 1000.0;
    let (x, off) = tone_then_silence(fs);
    let tau = 1.0;
    let r = running_rms_exponential(&x, fs, tau);
    assert!((r[off - 1] - 1.0).abs() < 0.01, "steady value {}", r[off - 1]);
    let t = time_to_fall_below(&r, off, 0.1 * r[off - 1], fs);
    let expected = 2.0 * tau * 10f64.ln();
    assert!((t / expected - 1.0).abs() < 0.01, "{t} vs {expected}");
}

#[test]
fn dose_values_of_a_sine() {
    // VDV of A sin over T: (3/8 A^4 T)^(1/4); MSDV: A sqrt(T/2); integer periods.
    let (fs, a, f, t) = (1000.0, 2.0, 5.0, 20.0);
    let x: Vec<f64> =
        (0..(t * fs) as usize).map(|k| a * (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin()).collect();
    assert!((vdv(&x, fs) / (0.375 * a.powi(4) * t).powf(0.25) - 1.0).abs() < 1e-6);
    assert!((msdv(&x, fs) / (a * (t / 2.0).sqrt()) - 1.0).abs() < 1e-6);
    let m = compute_metrics(&x, fs, 1.0).unwrap();
    assert!((m.rms - a / std::f64::consts::SQRT_2).abs() < 1e-9);
    assert!((m.crest_factor - std::f64::consts::SQRT_2).abs() < 1e-3);
    // A steady sine: MTVV = a_w, ratio 1; VDV ratio (3/8)^(1/4)·2^(1/2) = 1.107.
    assert!((m.mtvv_ratio - 1.0).abs() < 1e-3);
    assert!((m.vdv_ratio - (0.375f64).powf(0.25) * 2f64.sqrt()).abs() < 1e-3);
    assert!(!m.mtvv_ratio_exceeded && !m.vdv_ratio_exceeded);
}

#[test]
fn mean_is_not_removed_and_shocks_raise_the_flags() {
    assert!((rms(&[3.0; 10]) - 3.0).abs() < 1e-12);
    let fs = 100.0;
    let mut x = vec![0.01; 6000];
    x[3000] = 50.0;
    let m = compute_metrics(&x, fs, 1.0).unwrap();
    assert!(m.mtvv_ratio > 1.5 && m.mtvv_ratio_exceeded);
    assert!(m.vdv_ratio > 1.75 && m.vdv_ratio_exceeded);
}

#[test]
fn bad_input_is_refused() {
    assert!(compute_metrics(&[], 100.0, 1.0).is_err());
    assert!(compute_metrics(&[1.0, f64::NAN], 100.0, 1.0).unwrap_err().to_string().contains("sample 1"));
    assert!(compute_metrics(&[1.0], 0.0, 1.0).is_err());
    assert!(compute_metrics(&[1.0], 100.0, -1.0).unwrap_err().to_string().contains("integration_time_s"));
}
