//! ISO 2631-5:2018 against its oracles: Annex C's worked example, the
//! seat-to-spine transfer function (Formula 1) evaluated independently here,
//! and closed forms of the dose of a steady sine.

use ridelab_comfort::iso2631_5::{
    acceleration_dose, assess_shocks, compressive_dose_mpa, daily_dose, probability, r_factor,
    response_peaks, spine_response, spine_transfer, DoseCondition, Sex, ShockOptions, WorkingLife,
};
use ridelab_comfort::ComfortError;
use std::f64::consts::PI;

/// Formula 1 written out here from the standard's constants (zero (34, 0.35);
/// poles (31, 0.21), (230, 0.88), (260, 0.80), (320, 0.40), (380, 0.75),
/// (420, 0.65), ω in rad/s), as `(ω_k² − ω² + 2 j ζ_k ω_k ω) / ω_k²`
/// factors: (magnitude, phase in rad) at `f` Hz.
fn formula_1(f: f64) -> (f64, f64) {
    let w = 2.0 * PI * f;
    let factor = |wk: f64, z: f64| {
        let (re, im) = ((wk * wk - w * w) / (wk * wk), 2.0 * z * w / wk);
        (re.hypot(im), im.atan2(re))
    };
    let (mut mag, mut phase) = factor(34.0, 0.35);
    for (wk, z) in [(31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65)] {
        let (m, p) = factor(wk, z);
        mag /= m;
        phase -= p;
    }
    (mag, phase)
}

/// Amplitude and phase of `y` against `sin(2π f t)` by least squares over the
/// samples from `from`.
fn fit_sine(y: &[f64], fs: f64, f: f64, from: usize) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, &v) in y.iter().enumerate().skip(from) {
        let (s, c) = (2.0 * PI * f * k as f64 / fs).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += v * s;
        yc += v * c;
    }
    let det = ss * cc - sc * sc;
    let (a, b) = ((ys * cc - yc * sc) / det, (yc * ss - ys * sc) / det);
    (a.hypot(b), b.atan2(a))
}

#[test]
fn annex_c_worked_example_male() {
    // Five response peaks of 40 m/s^2, measured over the whole daily exposure
    // (t_d = t_m), b = 20 years, n = 20 years, N = 120 days.
    let dz = acceleration_dose(&[40.0; 5]);
    assert!((dz - 55.97).abs() < 0.005, "D_z {dz}");
    let dzd = daily_dose(&[DoseCondition { dz_m_per_s2: dz, measured_s: 3600.0, daily_s: 3600.0 }]).unwrap();
    assert!((dzd - dz).abs() < 1e-12);
    let life = WorkingLife { start_age_years: 20.0, exposure_years: 20, days_per_year: 120.0 };
    assert_eq!(life, WorkingLife::default());
    let sd = compressive_dose_mpa(dzd, Sex::Male);
    assert!((sd - 0.029 * 55.97).abs() < 1e-3, "S_d {sd}");
    let r = r_factor(sd, &life, Sex::Male).unwrap();
    assert!((r - 1.22).abs() < 0.005, "R {r}");
    let p = probability(r, Sex::Male);
    assert!((p - 0.37).abs() < 0.005, "P {p}");
}

#[test]
fn female_constants_give_a_monotone_probability() {
    // No worked example covers them: only the shape is checked. P rises with R
    // from 0, and at R = alpha it is 1 - 1/e.
    let mut last = -1.0;
    for r in [0.0, 0.2, 0.5, 0.959, 1.5, 3.0] {
        let p = probability(r, Sex::Female);
        assert!(p > last && (0.0..=1.0).contains(&p));
        last = p;
    }
    assert!((probability(0.959, Sex::Female) - (1.0 - (-1f64).exp())).abs() < 1e-12);
    assert!((probability(1.613, Sex::Male) - (1.0 - (-1f64).exp())).abs() < 1e-12);
}

#[test]
fn the_transfer_function_is_formula_1() {
    assert!((spine_transfer(0.0).re - 1.0).abs() < 1e-15 && spine_transfer(0.0).im == 0.0);
    for f in [0.01, 0.1, 1.0, 4.93, 5.4, 10.0, 30.0, 80.0] {
        let (mag, phase) = formula_1(f);
        let h = spine_transfer(f);
        assert!((h.norm() / mag - 1.0).abs() < 1e-12, "{f} Hz");
        let dphi = (h.arg() - phase).rem_euclid(2.0 * PI);
        assert!(dphi.min(2.0 * PI - dphi) < 1e-12, "{f} Hz: {} vs {phase}", h.arg());
    }
}

#[test]
fn the_realised_response_follows_formula_1_at_256_hz() {
    // The rate of the standard's Annex D filter. Whole numbers of cycles, so
    // the sine has zero mean and mean removal leaves it alone; an offset of
    // 1 g is added to show that it is removed.
    let fs = 256.0;
    for f in [0.5, 2.0, 4.93, 10.0, 30.0, 60.0, 80.0] {
        let n = (20.0 * fs) as usize;
        let x: Vec<f64> = (0..n).map(|k| 9.80665 + (2.0 * PI * f * k as f64 / fs).sin()).collect();
        let y = spine_response(&x, fs).unwrap();
        let (amp, phase) = fit_sine(&y, fs, f, n / 2);
        let (mag, want) = formula_1(f);
        assert!((amp / mag - 1.0).abs() < 1e-4, "{f} Hz: {amp} vs {mag}");
        let dphi = (phase - want).rem_euclid(2.0 * PI);
        assert!(dphi.min(2.0 * PI - dphi) < 1e-4, "{f} Hz: phase {phase} vs {want}");
    }
}

#[test]
fn peaks_are_the_maxima_of_positive_runs() {
    // 4 Hz at 256 Hz: 64 samples a cycle, the crest on a sample.
    let (fs, a, cycles) = (256.0, 3.0, 10);
    let x: Vec<f64> = (0..64 * cycles).map(|k| a * (2.0 * PI * 4.0 * k as f64 / fs).sin()).collect();
    let peaks = response_peaks(&x);
    assert_eq!(peaks.len(), cycles);
    assert!(peaks.iter().all(|p| (p - a).abs() < 1e-12));
    assert_eq!(response_peaks(&[-1.0, 2.0, 5.0, 1.0, 0.0, 3.0, -2.0, 4.0]), vec![5.0, 3.0, 4.0]);
    assert!(response_peaks(&[-1.0, 0.0, -3.0]).is_empty());
}

#[test]
fn a_steady_sine_has_the_dose_of_its_response_amplitude() {
    // A sine of amplitude A at f gives, once the filter has settled, one peak
    // of A |H(f)| per cycle: D_z = 1.07 A |H(f)| k^(1/6) over k cycles. The
    // start from rest changes the first cycle, whose weight is 1/k of the sum.
    let fs = 512.0;
    for f in [1.0, 4.0, 8.0] {
        let (a, cycles) = (5.0, 200usize);
        let n = (cycles as f64 * fs / f).round() as usize;
        let x: Vec<f64> = (0..n).map(|k| a * (2.0 * PI * f * k as f64 / fs).sin()).collect();
        let opts = ShockOptions { exposure_hours: 2.0, ..Default::default() };
        let s = assess_shocks(&x, fs, &opts).unwrap();
        assert_eq!(s.peaks, cycles, "{f} Hz");
        let want = 1.07 * a * formula_1(f).0 * (cycles as f64).powf(1.0 / 6.0);
        assert!((s.dz_m_per_s2 / want - 1.0).abs() < 2e-3, "{f} Hz: {} vs {want}", s.dz_m_per_s2);
        // Formula 4: scaled to 2 h from the record's duration.
        let t_m = n as f64 / fs;
        assert!((s.dzd_m_per_s2 / (s.dz_m_per_s2 * (7200.0 / t_m).powf(1.0 / 6.0)) - 1.0).abs() < 1e-12);
        assert!(s.scope.within && s.warnings.is_empty(), "{:?}", s.warnings);
        assert!((s.sd_mpa.male / s.dzd_m_per_s2 - 0.029).abs() < 1e-12);
        assert!((s.sd_mpa.female / s.dzd_m_per_s2 - 0.025).abs() < 1e-12);
    }
}

#[test]
fn several_conditions_combine_by_formula_5() {
    let c = DoseCondition { dz_m_per_s2: 30.0, measured_s: 600.0, daily_s: 4.0 * 3600.0 };
    let one = daily_dose(&[c]).unwrap();
    assert!((one - 30.0 * 24f64.powf(1.0 / 6.0)).abs() < 1e-12);
    // The same condition split into two halves of the day is the same day.
    let half = DoseCondition { daily_s: 2.0 * 3600.0, ..c };
    assert!((daily_dose(&[half, half]).unwrap() - one).abs() < 1e-12);
    // Two conditions: the sixth powers add.
    let other = DoseCondition { dz_m_per_s2: 50.0, measured_s: 300.0, daily_s: 3600.0 };
    let both = daily_dose(&[c, other]).unwrap();
    let want = (daily_dose(&[c]).unwrap().powi(6) + daily_dose(&[other]).unwrap().powi(6)).powf(1.0 / 6.0);
    assert!((both - want).abs() < 1e-9);
}

#[test]
fn records_outside_the_scope_are_flagged() {
    let fs = 512.0;
    // A 20 g half-sine shock of 20 ms every second for 60 s.
    let x: Vec<f64> = (0..(60.0 * fs) as usize)
        .map(|k| {
            let t = (k as f64 / fs).fract();
            if t < 0.02 {
                20.0 * 9.80665 * (PI * t / 0.02).sin()
            } else {
                0.0
            }
        })
        .collect();
    let s = assess_shocks(&x, fs, &ShockOptions::default()).unwrap();
    assert!(!s.scope.within && s.scope.peak_input_m_per_s2 > 14.0 * 9.80665);
    assert!(s.warnings.iter().any(|w| w.contains("14 g")), "{:?}", s.warnings);
    // A 120 Hz tone lies above the scope's 80 Hz.
    let x: Vec<f64> = (0..(10.0 * fs) as usize).map(|k| (2.0 * PI * 120.0 * k as f64 / fs).sin()).collect();
    let s = assess_shocks(&x, fs, &ShockOptions::default()).unwrap();
    assert!(s.scope.out_of_band_fraction > 0.99, "{}", s.scope.out_of_band_fraction);
    assert!(s.warnings.iter().any(|w| w.contains("outside the standard's 0.01 Hz to 80 Hz")));
}

#[test]
fn bad_input_is_refused_with_the_reason() {
    let x = vec![0.0, 1.0, 0.0, -1.0];
    match assess_shocks(&x, 200.0, &ShockOptions::default()) {
        Err(ComfortError::ShockSampleRateTooLow { minimum_hz, .. }) => {
            assert!((minimum_hz - 204.8).abs() < 1e-9)
        }
        other => panic!("{other:?}"),
    }
    let e = assess_shocks(&[0.0, f64::NAN], 256.0, &ShockOptions::default()).unwrap_err();
    assert!(matches!(e, ComfortError::NonFinite { index: 1, .. }), "{e}");
    let old = ShockOptions {
        working_life: WorkingLife { start_age_years: 90.0, exposure_years: 40, days_per_year: 200.0 },
        ..Default::default()
    };
    let e = assess_shocks(&x.repeat(100), 256.0, &old).unwrap_err();
    assert!(e.to_string().contains("falls to the static stress"), "{e}");
    let e = r_factor(1.0, &WorkingLife { exposure_years: 0, ..Default::default() }, Sex::Male).unwrap_err();
    assert!(e.to_string().contains("exposure_years"), "{e}");
}
