//! ISO 2631-5:2018 against its oracles: Annex C's worked example, the
//! seat-to-spine transfer function (Formula 1) evaluated independently here,
//! and closed forms of the dose of a steady sine.

use ridelab_comfort::iso2631_5::{
    acceleration_dose, assess_shocks, compressive_dose_mpa, daily_dose, effective_shocks, probability,
    r_factor, response_peaks, spine_response, spine_start_up_s, spine_transfer, DoseCondition, Sex,
    ShockOptions, WorkingLife,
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
    let life = WorkingLife {
        start_age_years: 20.0,
        exposure_years: 20,
        days_per_year: 120.0,
        static_stress_mpa: 0.25,
    };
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
    // Each record is at least the 50 s a representative one needs.
    let fs = 512.0;
    for f in [1.0, 4.0, 8.0] {
        let (a, cycles) = (5.0, (60.0_f64 * f).max(200.0) as usize);
        let n = (cycles as f64 * fs / f).round() as usize;
        let x: Vec<f64> = (0..n).map(|k| a * (2.0 * PI * f * k as f64 / fs).sin()).collect();
        // Over the whole record (the start-up kept), the closed form's.
        let opts = ShockOptions { exposure_hours: 2.0, skip_start_up: false, ..Default::default() };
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
        working_life: WorkingLife {
            start_age_years: 90.0,
            exposure_years: 40,
            days_per_year: 200.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let e = assess_shocks(&x.repeat(100), 256.0, &old).unwrap_err();
    assert!(e.to_string().contains("falls to the static stress"), "{e}");
    let e = r_factor(1.0, &WorkingLife { exposure_years: 0, ..Default::default() }, Sex::Male).unwrap_err();
    assert!(e.to_string().contains("exposure_years"), "{e}");
}

/// The case: half a second with one shock, scaled to an 8 h day
/// and a working life, read P(male) 0.99 with no word. Such a record is
/// flagged as not representative, for its length and for its one shock;
/// ten minutes of 60 such shocks are not.
#[test]
fn a_short_record_with_one_shock_is_flagged_as_not_representative() {
    let fs = 512.0;
    let shock = |t: f64| if (0.0..0.05).contains(&t) { 40.0 * (PI * t / 0.05).sin() } else { 0.0 };
    let x: Vec<f64> = (0..(0.5 * fs) as usize).map(|k| shock(k as f64 / fs - 0.1)).collect();
    let s = assess_shocks(&x, fs, &ShockOptions::default()).unwrap();
    assert!(!s.representative);
    assert!(s.effective_shocks < 2.0, "{}", s.effective_shocks);
    assert!(s.warnings.iter().any(|w| w.contains("0.500 s long, shorter than the 50 s")), "{:?}", s.warnings);
    assert!(
        s.warnings.iter().any(|w| w.contains("effective shocks") && w.contains("fewer than the 10")),
        "{:?}",
        s.warnings
    );
    // (Each shock 2 s into its 10 s, after the spine filter's 1.06 s start-up.)
    let x: Vec<f64> = (0..(600.0 * fs) as usize).map(|k| shock((k as f64 / fs) % 10.0 - 2.0)).collect();
    let s = assess_shocks(&x, fs, &ShockOptions::default()).unwrap();
    assert!(s.representative && s.warnings.is_empty(), "{} {:?}", s.effective_shocks, s.warnings);
    // Each shock's response rings (the 4.9 Hz pole, damping 0.21): its
    // later positive half-cycles add to the count, the same for each shock.
    let one: Vec<f64> = (0..(10.0 * fs) as usize).map(|k| shock(k as f64 / fs - 2.0)).collect();
    let each = assess_shocks(&one, fs, &ShockOptions::default()).unwrap().effective_shocks;
    assert!((1.0..1.5).contains(&each), "{each}");
    // (Not exactly: each record's own mean is removed first.)
    assert!((s.effective_shocks / (60.0 * each) - 1.0).abs() < 1e-2, "{} vs 60 x {each}", s.effective_shocks);
    // The effective number of shocks: k equal peaks give k; smaller ones count by the sixth power.
    assert_eq!(effective_shocks(&[3.0; 7]), 7.0);
    assert_eq!(effective_shocks(&[2.0, 1.0]), 1.0 + 1.0 / 64.0);
    assert_eq!(effective_shocks(&[]), 0.0);
}

/// S_stat is an input: Annex C's worked example gives R = 1.22 with the
/// default 0.25 MPa and 1.16 with 0; R is R_0 times no less than the ratio
/// of the strength margins, and a static stress at the strength is refused.
#[test]
fn the_static_stress_is_an_input_of_r() {
    let sd = compressive_dose_mpa(acceleration_dose(&[40.0; 5]), Sex::Male);
    let r = |s_stat: f64| {
        r_factor(sd, &WorkingLife { static_stress_mpa: s_stat, ..Default::default() }, Sex::Male)
    };
    assert!((r(0.25).unwrap() - 1.22).abs() < 0.005, "{:?}", r(0.25));
    assert!((r(0.0).unwrap() - 1.16).abs() < 0.005, "{:?}", r(0.0));
    assert!(r(0.5).unwrap() > r(0.25).unwrap());
    // Last year: strength 6.75 - 0.052 * 40 = 4.67 MPa.
    let e = r(4.67).unwrap_err().to_string();
    assert!(e.contains("falls to the static stress 4.67 MPa"), "{e}");
    assert!(r(-0.1).unwrap_err().to_string().contains("static_stress_mpa"));
    assert!(r(f64::NAN).is_err());
}

/// An independent realisation of Formula 1 for the oracle: the cascade of
/// its seven second-order factors integrated in time (classical Runge-Kutta,
/// 16 steps a sample, the input linear between samples), written apart from
/// the production code (which filters exactly in the frequency domain).
/// Factor 1 is the zero over the first pole; factors 2 to 7 the other poles.
fn spine_by_integration(x: &[f64], fs: f64) -> Vec<f64> {
    let (w0, z0) = (34.0_f64, 0.35);
    let poles = [(31.0_f64, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40), (380.0, 0.75), (420.0, 0.65)];
    // State: (position, velocity) of each pole's oscillator q'' + 2 z w q' + w^2 q = w^2 u.
    let deriv = |u: f64, q: &[f64; 12]| -> [f64; 12] {
        let mut d = [0.0; 12];
        let mut input = u;
        for (k, &(w, z)) in poles.iter().enumerate() {
            let (p, v) = (q[2 * k], q[2 * k + 1]);
            let acc = w * w * (input - p) - 2.0 * z * w * v;
            d[2 * k] = v;
            d[2 * k + 1] = acc;
            // The next factor's input: the first factor's output passes through the zero.
            input = if k == 0 { p + 2.0 * z0 / w0 * v + acc / (w0 * w0) } else { p };
        }
        d
    };
    let output = |u: f64, q: &[f64; 12]| {
        // The last factor's position is the response.
        let _ = u;
        q[10]
    };
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let u: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let sub = 16;
    let h = 1.0 / (fs * sub as f64);
    let mut q = [0.0; 12];
    let mut y = Vec::with_capacity(u.len());
    y.push(output(u[0], &q));
    for k in 1..u.len() {
        for j in 0..sub {
            let at = |s: f64| u[k - 1] + (u[k] - u[k - 1]) * s;
            let (s0, s1) = (j as f64 / sub as f64, (j + 1) as f64 / sub as f64);
            let add = |a: &[f64; 12], b: &[f64; 12], c: f64| {
                let mut r = *a;
                for i in 0..12 {
                    r[i] += c * b[i];
                }
                r
            };
            let k1 = deriv(at(s0), &q);
            let k2 = deriv(at(0.5 * (s0 + s1)), &add(&q, &k1, 0.5 * h));
            let k3 = deriv(at(0.5 * (s0 + s1)), &add(&q, &k2, 0.5 * h));
            let k4 = deriv(at(s1), &add(&q, &k3, h));
            for i in 0..12 {
                q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y.push(output(u[k], &q));
    }
    y
}

/// The spine filter against the independent time-domain integration of
/// Formula 1 on a signal designed for neither: a seeded random train of
/// shocks (Poisson arrivals, 0.8 a second; half-sine pulses of either sign,
/// 0.5 to 25 m/s^2, 40 to 250 ms long) over 60 s at 1024 Hz. The input is
/// smooth at the sample scale, so the linear interpolation of the
/// integration costs under about 0.05 % of a pulse; the response, its peaks
/// and D_z agree to 0.2 %, and the count of peaks exactly.
#[test]
fn the_spine_filter_matches_an_independent_integration_on_a_random_shock_train() {
    let mut state = 0x2631_0005_u64;
    let mut uniform = || {
        // SplitMix64, to [0, 1).
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let (fs, duration) = (1024.0_f64, 60.0_f64);
    let n = (fs * duration) as usize;
    let mut x = vec![0.0; n];
    let mut t: f64 = 0.5;
    while t < duration - 1.0 {
        let amp = (0.5 + 24.5 * uniform()) * if uniform() < 0.3 { -1.0 } else { 1.0 };
        let width = 0.04 + 0.21 * uniform();
        let (k0, k1) = ((t * fs).ceil() as usize, ((t + width) * fs).floor() as usize);
        for (k, v) in x.iter_mut().enumerate().take(k1 + 1).skip(k0) {
            *v += amp * (PI * (k as f64 / fs - t) / width).sin();
        }
        t += -uniform().max(1e-12).ln() / 0.8;
    }
    let want = spine_by_integration(&x, fs);
    let got = spine_response(&x, fs).unwrap();
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("largest difference {worst:.3e} of a response up to {scale:.3}");
    assert!(worst < 2e-3 * scale, "largest difference {worst:.3e} of a response up to {scale:.3}");
    // Peaks and D_z: the oracle's own positive-run maxima.
    let mut peaks = Vec::new();
    let mut run = 0.0f64;
    for &v in &want {
        if v > 0.0 {
            run = run.max(v);
        } else if run > 0.0 {
            peaks.push(run);
            run = 0.0;
        }
    }
    if run > 0.0 {
        peaks.push(run);
    }
    let dz_want = 1.07 * peaks.iter().map(|a| a.powi(6)).sum::<f64>().powf(1.0 / 6.0);
    // Over the whole record, as the oracle's (the start-up kept).
    let whole = ShockOptions { skip_start_up: false, ..Default::default() };
    let s = assess_shocks(&x, fs, &whole).unwrap();
    eprintln!("D_z {} vs {dz_want}; {} peaks vs {}", s.dz_m_per_s2, s.peaks, peaks.len());
    assert!((s.dz_m_per_s2 / dz_want - 1.0).abs() < 2e-3, "D_z {} vs {dz_want}", s.dz_m_per_s2);
    let big = |p: &[f64]| p.iter().filter(|&&a| a > 0.05 * scale).count();
    assert_eq!(big(&response_peaks(&got)), big(&peaks), "peaks above 5 % of the largest");
    assert!(peaks.len() > 40, "the train holds {} peaks", peaks.len());
}

/// A steady train of shocks gives the same D_z per shock whether or not
/// its record starts mid-train. The spine filter starts from rest at the
/// record's first sample: a record that starts on a shock's crest (the
/// seat's acceleration steps from rest to 40 m/s^2) holds the filter's
/// response to being switched on, which a record that began 10 s earlier
/// does not. ISO 2631-5's statistics skip the spine filter's start-up
/// ([`spine_start_up_s`]) by default, as ISO 2631-1's skip the weighting's
/// (one rule, [`ridelab_comfort::statistics_start_s`]): the two records'
/// windows over the same shocks then have the same peaks and D_z to 1e-5,
/// where the record's dose from its first sample differs from the steady
/// one by the start-up (measured: 6.5e-7 against 9.1e-4).
#[test]
fn a_steady_train_of_shocks_has_one_dose_per_shock_wherever_the_record_starts() {
    let fs = 256.0;
    let shock = |t: f64| if t < 0.2 { 40.0 * (PI * t / 0.2).sin() } else { 0.0 };
    // One shock a second (256 samples, whole periods: the two records have
    // one mean), 1 g of gravity on the seat. `mid` starts on a crest, 0.1 s
    // into a shock; `early` holds 10 s more of the same train before it.
    let train = |start_s: f64, periods: usize| -> Vec<f64> {
        (0..periods * 256).map(|k| 9.80665 + shock((k as f64 / fs + start_s + 0.1).rem_euclid(1.0))).collect()
    };
    let (mid, early) = (train(0.0, 119), train(-10.0, 129));
    let start_up = spine_start_up_s();
    let opts = ShockOptions::default();
    let b = assess_shocks(&mid, fs, &opts).unwrap();
    let a = assess_shocks(&early, fs, &ShockOptions { stats_start_s: 10.0 + start_up, ..opts }).unwrap();
    assert!((b.stats_start_s - start_up).abs() < 1.0 / fs, "{}", b.stats_start_s);
    assert_eq!((a.peaks, a.measured_s), (b.peaks, b.measured_s));
    assert!((b.dz_m_per_s2 / a.dz_m_per_s2 - 1.0).abs() < 1e-5, "D_z {} vs {}", b.dz_m_per_s2, a.dz_m_per_s2);
    // From the record's first sample (the start-up kept) the same shocks
    // read another dose than the steady train's.
    let keep = ShockOptions { skip_start_up: false, ..opts };
    let b = assess_shocks(&mid, fs, &keep).unwrap();
    let a = assess_shocks(&early, fs, &ShockOptions { stats_start_s: 10.0, ..keep }).unwrap();
    assert!((b.dz_m_per_s2 / a.dz_m_per_s2 - 1.0).abs() > 1e-4, "D_z {} vs {}", b.dz_m_per_s2, a.dz_m_per_s2);
}
