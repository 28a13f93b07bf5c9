//! Analog weighting magnitudes against the printed tables.
//!
//! Oracle 1: ISO 8041-1:2017 Annex B (Tables B.1 to B.9), design-goal factors at the exact
//! one-third-octave centres `10^(n/10)` Hz, printed to 4 significant figures; every printed
//! band is checked to half a unit of its last printed digit.
//!
//! Oracle 2: ISO 2631-1:1997 Tables 3 and 4, factors ×1000 printed at the *nominal*
//! one-third-octave frequencies (0.1, 0.125, ... 400 Hz), checked within 1 %.

use ridelab_comfort::Weighting;

/// (weighting, first band number, factors for bands first, first+1, ...)
const ANNEX_B: &[(Weighting, i32, &[f64])] = &[
    (
        Weighting::Wb,
        -10,
        &[
            0.02494, 0.03941, 0.06198, 0.09645, 0.1464, 0.2113, 0.2800, 0.3347, 0.3666, 0.3808, 0.3853,
            0.3864, 0.3916, 0.4168, 0.4960, 0.6653, 0.8850, 1.026, 1.054, 1.026, 0.9745, 0.9042, 0.8144,
            0.7088, 0.5973, 0.4906, 0.3950, 0.3118, 0.2389, 0.1734, 0.1154, 0.06929, 0.03818, 0.01999,
            0.01020, 0.005154, 0.002591,
        ],
    ),
    (
        Weighting::Wc,
        -10,
        &[
            0.06238, 0.09858, 0.1551, 0.2415, 0.3669, 0.5302, 0.7042, 0.8442, 0.9292, 0.9716, 0.9910, 1.000,
            1.006, 1.012, 1.017, 1.023, 1.024, 1.013, 0.9739, 0.8941, 0.7762, 0.6425, 0.5166, 0.4098, 0.3236,
            0.2549, 0.2002, 0.1557, 0.1182, 0.08538, 0.05665, 0.03394, 0.01868, 0.009772, 0.004987, 0.002518,
            0.001266,
        ],
    ),
    (
        Weighting::Wd,
        -10,
        &[
            0.06242, 0.09867, 0.1553, 0.2420, 0.3682, 0.5330, 0.7097, 0.8540, 0.9443, 0.9914, 1.011, 1.007,
            0.9707, 0.8913, 0.7733, 0.6398, 0.5143, 0.4081, 0.3226, 0.2550, 0.2017, 0.1597, 0.1266, 0.1004,
            0.07958, 0.06299, 0.04965, 0.03872, 0.02946, 0.02130, 0.01414, 0.008478, 0.004668, 0.002442,
            0.001246, 0.0006293, 0.0003164,
        ],
    ),
    (
        Weighting::We,
        -10,
        &[
            0.06252, 0.09893, 0.1560, 0.2435, 0.3715, 0.5394, 0.7198, 0.8635, 0.9389, 0.9423, 0.8798, 0.7683,
            0.6372, 0.5127, 0.4070, 0.3218, 0.2543, 0.2012, 0.1594, 0.1263, 0.1002, 0.07954, 0.06314,
            0.05011, 0.03975, 0.03147, 0.02481, 0.01935, 0.01473, 0.01065, 0.007071, 0.004239, 0.002334,
            0.001221, 0.0006232, 0.0003147, 0.0001582,
        ],
    ),
    (
        Weighting::Wf,
        -17,
        &[
            0.02407, 0.03803, 0.06021, 0.09619, 0.1575, 0.2675, 0.4537, 0.6951, 0.9000, 1.004, 0.9928,
            0.8501, 0.6149, 0.3884, 0.2225, 0.1157, 0.05434, 0.02352, 0.009705, 0.003916, 0.001566,
        ],
    ),
    (
        Weighting::Wj,
        -10,
        &[
            0.03099, 0.04897, 0.07703, 0.1199, 0.1821, 0.2630, 0.3489, 0.4176, 0.4585, 0.4776, 0.4844,
            0.4851, 0.4832, 0.4819, 0.4889, 0.5246, 0.6251, 0.7948, 0.9470, 1.016, 1.030, 1.026, 1.019,
            1.012, 1.006, 1.000, 0.9911, 0.9720, 0.9304, 0.8465, 0.7075, 0.5338, 0.3700, 0.2437, 0.1565,
            0.09951, 0.06297,
        ],
    ),
    (
        Weighting::Wk,
        -10,
        &[
            0.03121, 0.04931, 0.07756, 0.1207, 0.1832, 0.2644, 0.3504, 0.4188, 0.4588, 0.4767, 0.4825,
            0.4846, 0.4935, 0.5308, 0.6335, 0.8071, 0.9648, 1.039, 1.054, 1.037, 0.9884, 0.8989, 0.7743,
            0.6373, 0.5103, 0.4031, 0.3160, 0.2451, 0.1857, 0.1339, 0.08873, 0.05311, 0.02922, 0.01528,
            0.007795, 0.003935, 0.001978,
        ],
    ),
];

/// Half a unit in the 4th significant figure of `v`.
fn half_ulp_4sf(v: f64) -> f64 {
    0.5 * 10f64.powi(v.abs().log10().floor() as i32 - 3)
}

#[test]
fn annex_b_factors_at_every_band_to_printed_precision() {
    let mut checked = 0;
    let mut failures = Vec::new();
    for &(w, first, factors) in ANNEX_B {
        for (i, &printed) in factors.iter().enumerate() {
            let n = first + i as i32;
            let f = 10f64.powf(n as f64 / 10.0);
            let got = w.magnitude(f);
            // 1e-9 relative slack for the decimal rounding of the comparison itself.
            if (got - printed).abs() > half_ulp_4sf(printed) * (1.0 + 1e-9) {
                failures.push(format!("{w} band {n} ({f:.4} Hz): got {got:.6}, printed {printed}"));
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 6 * 37 + 21);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn annex_b_covers_0p1_to_400_hz_and_wf_from_0p02_hz() {
    for &(w, first, factors) in ANNEX_B {
        let last = first + factors.len() as i32 - 1;
        if w == Weighting::Wf {
            assert_eq!((first, last), (-17, 3));
        } else {
            assert_eq!((first, last), (-10, 26), "{w}");
        }
    }
}

/// ISO 8041-1 Table 1: factor at the reference frequency 100 rad/s (15.915 Hz) for the
/// whole-body weightings, 2.5 rad/s for Wf.
#[test]
fn table_1_reference_factors() {
    let at_100_rad_s = 100.0 / (2.0 * std::f64::consts::PI);
    for (w, printed) in [
        (Weighting::Wb, 0.8126),
        (Weighting::Wc, 0.5145),
        (Weighting::Wd, 0.1261),
        (Weighting::We, 0.06287),
        (Weighting::Wj, 1.019),
        (Weighting::Wk, 0.7718),
    ] {
        let got = w.magnitude(at_100_rad_s);
        assert!((got - printed).abs() <= half_ulp_4sf(printed), "{w}: {got} vs {printed}");
    }
    let got = Weighting::Wf.magnitude(2.5 / (2.0 * std::f64::consts::PI));
    assert!((got - 0.3888).abs() <= half_ulp_4sf(0.3888), "Wf: {got}");
}

/// ISO 2631-1:1997 Table 3, factors ×1000 at the nominal frequencies 0.1 Hz to 400 Hz
/// (band numbers -10 to 26), Wk and Wd columns.
const TABLE_3_WK: [f64; 37] = [
    31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0, 494.0, 531.0, 631.0,
    804.0, 967.0, 1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0, 314.0, 246.0, 186.0,
    132.0, 88.7, 54.0, 28.5, 15.2, 7.9, 3.98, 1.95,
];
const TABLE_3_WD: [f64; 37] = [
    62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0, 890.0, 776.0,
    642.0, 512.0, 409.0, 323.0, 253.0, 212.0, 161.0, 125.0, 100.0, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1, 14.1,
    8.63, 4.55, 2.43, 1.26, 0.64, 0.31,
];
/// Band number of the known misprint in the Wd column: 10 Hz is printed 212. The formula
/// gives 201.7, the Annex B value at 10 Hz is 0.2017, and the neighbours fall by the
/// asymptotic factor 10^(-0.1) ≈ 0.794 per band (253 → 201 → 161); 212 breaks that.
const WD_MISPRINT_BAND: i32 = 10;

#[test]
fn iso_2631_table_3_within_1_percent_at_nominal_frequencies() {
    for (w, column) in [(Weighting::Wk, &TABLE_3_WK), (Weighting::Wd, &TABLE_3_WD)] {
        for (i, &printed) in column.iter().enumerate() {
            let n = i as i32 - 10;
            let f = ridelab_signal::nominal_third_octave_hz(n);
            let got = 1000.0 * w.magnitude(f);
            let rel = (got / printed - 1.0).abs();
            if w == Weighting::Wd && n == WD_MISPRINT_BAND {
                assert!(rel > 0.04, "the misprint is no longer a misprint: {got} vs {printed}");
                let neighbours_geo = (column[i - 1] * column[i + 1]).sqrt();
                assert!((got / neighbours_geo - 1.0).abs() < 0.01);
                continue;
            }
            assert!(rel <= 0.01, "{w} at {f} Hz: {got:.3} vs printed {printed}");
        }
    }
}

#[test]
fn nominal_and_exact_centres_differ_measurably() {
    // Table 3 uses nominal frequencies, Annex B exact ones: at 80 Hz nominal (79.43 Hz exact)
    // the two readings of Wk differ by more than the 4-digit Annex B precision.
    let exact = Weighting::Wk.magnitude(10f64.powf(1.9));
    let nominal = Weighting::Wk.magnitude(80.0);
    assert!((exact - 0.1339).abs() < 5e-5);
    assert!((nominal - 0.1324).abs() < 5e-4);
}

#[test]
fn weighting_names_parse_and_display() {
    for w in Weighting::ALL {
        assert_eq!(w.to_string().to_lowercase().parse::<Weighting>().unwrap(), w);
    }
    assert!("Wz".parse::<Weighting>().is_err());
}

/// Wm (ISO 2631-2:2003 Annex A: f1 = 10^-0.1 Hz, f2 = 100 Hz, f3 = f4 =
/// 5.684 Hz, Q4 = 0.5, K = 1). No printed table of Wm is at hand in this
/// project, so the check is its closed form, computed independently of the
/// stage cascade: with Q4 = 1/2 and f3 = f4 the a-v transition is the
/// first-order low-pass 1/(1 + j f/f4), and the band limits are Butterworth,
/// |H|² = 1/(1 + (f1/f)^4) and 1/(1 + (f/f2)^4).
#[test]
fn wm_is_the_band_limited_first_order_low_pass_of_iso_2631_2() {
    let (f1, f2, f4) = (10f64.powf(-0.1), 100.0, 5.684);
    for n in -20..=26 {
        let f = 10f64.powf(n as f64 / 10.0);
        let closed =
            1.0 / ((1.0 + (f1 / f).powi(4)) * (1.0 + (f / f2).powi(4)) * (1.0 + (f / f4).powi(2))).sqrt();
        let got = Weighting::Wm.magnitude(f);
        assert!((got / closed - 1.0).abs() < 1e-12, "band {n}: {got} vs {closed}");
    }
    // Flat in acceleration below f4, in velocity above: 3 dB down at f4, and
    // f·|Wm| tends to f4 (the constant-velocity line) well inside the band.
    assert!((Weighting::Wm.magnitude(f4) * 2f64.sqrt() - 1.0).abs() < 1e-3);
    assert!((20.0 * Weighting::Wm.magnitude(20.0) / f4 - 1.0).abs() < 0.05);
    assert!(!Weighting::Wm.judged_by_iso2631_1());
}
