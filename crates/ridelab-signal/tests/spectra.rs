//! Welch PSD, one-third-octave bands and peaks against closed-form oracles.

use ridelab_signal::{
    find_peaks, third_octave_bands, welch, PeakOptions, Psd, SignalError, WelchOptions, Window,
};

/// Deterministic standard-normal noise (SplitMix64 + Box-Muller).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    let mut next = move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let u1 = next().max(1e-300);
            let u2 = next();
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

fn sine(n: usize, fs: f64, amp: f64, f: f64) -> Vec<f64> {
    (0..n).map(|k| amp * (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin()).collect()
}

fn power_near(psd: &Psd, f: f64, half_width_hz: f64) -> f64 {
    let df = psd.resolution_hz();
    psd.frequency_hz
        .iter()
        .zip(&psd.density)
        .filter(|(fk, _)| (*fk - f).abs() <= half_width_hz)
        .map(|(_, d)| d * df)
        .sum()
}

#[test]
fn parseval_white_noise_recovers_the_variance() {
    let fs = 512.0;
    let x: Vec<f64> = noise(1 << 17, 7).iter().map(|v| 0.3 * v + 2.0).collect();
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
    for window in [Window::Hann, Window::Rectangular] {
        let psd = welch(&x, fs, &WelchOptions { window, ..Default::default() }).unwrap();
        let rel = psd.total_power() / var - 1.0;
        assert!(rel.abs() < 0.01, "{window:?}: {:.3} %", 100.0 * rel);
        // White: the density is flat at var / (fs/2) on average.
        let mid: f64 = psd.density[100..1900].iter().sum::<f64>() / 1800.0;
        assert!((mid / (var / (fs / 2.0)) - 1.0).abs() < 0.02);
    }
}

#[test]
fn sine_power_on_and_off_bin() {
    let fs = 512.0;
    let n = 60 * 512;
    for f in [10.0, 37.3, 3.05] {
        let x = sine(n, fs, 2.0, f);
        let psd = welch(&x, fs, &WelchOptions::default()).unwrap();
        let p = power_near(&psd, f, 4.0 * psd.resolution_hz());
        assert!((p / 2.0 - 1.0).abs() < 0.01, "{f} Hz: {p}");
        let peaks = find_peaks(&psd, &PeakOptions::default());
        assert_eq!(peaks.len(), 1, "{f} Hz: {peaks:?}");
        assert!((peaks[0].frequency_hz - f).abs() < 0.5 * psd.resolution_hz(), "{:?}", peaks[0]);
        assert!(peaks[0].prominence > 0.9 * peaks[0].density);
    }
}

#[test]
fn peaks_of_two_resonances_with_threshold() {
    let fs = 512.0;
    let n = 55 * 512;
    let big = sine(n, fs, 1.0, 2.0);
    let small = sine(n, fs, 0.1, 9.0);
    let bg = noise(n, 3);
    let x: Vec<f64> = (0..n).map(|k| big[k] + small[k] + 0.01 * bg[k]).collect();
    let psd = welch(&x, fs, &WelchOptions::default()).unwrap();
    let all = find_peaks(&psd, &PeakOptions { min_relative_prominence: 0.001, ..Default::default() });
    assert_eq!(all.len(), 2, "{all:?}");
    assert!((all[0].frequency_hz - 2.0).abs() < 0.07 && (all[1].frequency_hz - 9.0).abs() < 0.07);
    // The 9 Hz peak is 1 % of the 2 Hz one: a 5 % threshold drops it.
    let strong = find_peaks(&psd, &PeakOptions::default());
    assert_eq!(strong.len(), 1);
    assert!((strong[0].frequency_hz - 2.0).abs() < 0.07);
}

#[test]
fn third_octave_band_of_a_tone_and_band_sum() {
    let fs = 512.0;
    let x = sine(64 * 512, fs, std::f64::consts::SQRT_2, 10.0);
    let psd = welch(&x, fs, &WelchOptions::default()).unwrap();
    let bands = third_octave_bands(&psd, -10, 23);
    let b10 = bands.iter().find(|b| b.band == 10).unwrap();
    assert_eq!(b10.nominal_hz, 10.0);
    assert!((b10.rms - 1.0).abs() < 0.01, "{}", b10.rms);
    let total: f64 = bands.iter().map(|b| b.rms * b.rms).sum();
    assert!((total - 1.0).abs() < 0.01);
    assert_eq!(bands.iter().find(|b| b.band == 5).unwrap().nominal_hz, 3.15);
}

#[test]
fn bad_input_errors() {
    let x = vec![0.0; 100];
    assert_eq!(welch(&x, 0.0, &WelchOptions::default()), Err(SignalError::BadSampleRate(0.0)));
    assert!(matches!(
        welch(&x, 100.0, &WelchOptions::default()),
        Err(SignalError::TooShort { len: 100, segment_length: 4096 })
    ));
    let mut y = vec![0.0; 5000];
    y[17] = f64::NAN;
    assert!(matches!(
        welch(&y, 100.0, &WelchOptions::default()),
        Err(SignalError::NonFinite { index: 17, .. })
    ));
    let e = welch(&x, 100.0, &WelchOptions { overlap: 1.0, segment_length: 64, ..Default::default() })
        .unwrap_err();
    assert!(e.to_string().contains("overlap"));
    assert!(find_peaks(&Psd::default(), &PeakOptions::default()).is_empty());
}
