//! EN ISO 7096 platform signals against their class: the r.m.s. over the
//! class's band and the Welch PSD within G ± 10 % of G_max, for every class
//! and three seeds (ISO 10326-1's three runs), with their agreement.

use ridelab_signal::iso7096::{synthesise, CLASSES};
use ridelab_signal::{welch, WelchOptions};

/// r.m.s. of `x` over `band` from its one-sided periodogram.
fn band_rms(x: &[f64], fs: f64, band: (f64, f64)) -> f64 {
    let psd =
        welch(x, fs, &WelchOptions { segment_length: x.len().next_power_of_two() / 2, ..Default::default() })
            .unwrap();
    let df = psd.frequency_hz[1] - psd.frequency_hz[0];
    psd.frequency_hz
        .iter()
        .zip(&psd.density)
        .filter(|(f, _)| **f >= band.0 && **f <= band.1)
        .map(|(_, g)| g * df)
        .sum::<f64>()
        .sqrt()
}

#[test]
fn each_class_meets_its_rms_and_psd_tolerance() {
    // 1 h at 64 Hz; Welch with 8 s Hann segments (0.125 Hz, about 900
    // averages: a relative standard error of about 3.3 % of G; 4 s segments
    // leak 8 % of G_max at EM7's 8th-order slopes). The worst bin measured
    // 4.1 % of G_max (EM7), against the 10 % tolerance.
    let (fs, duration) = (64.0, 3600.0);
    for c in &CLASSES {
        let computed = c.rms_over(c.band_hz);
        let mut run_rms = Vec::new();
        for seed in 1..=3u64 {
            let x = synthesise(c, fs, duration, seed).unwrap();
            let psd = welch(&x, fs, &WelchOptions { segment_length: 512, ..Default::default() }).unwrap();
            let g_max = c.psd_max();
            let mut worst: f64 = 0.0;
            for (f, g) in psd.frequency_hz.iter().zip(&psd.density) {
                if *f >= c.band_hz.0 && *f <= c.band_hz.1 {
                    worst = worst.max((g - c.psd(*f)).abs() / g_max);
                }
            }
            assert!(worst < 0.1, "{} seed {seed}: PSD off by {:.3} G_max", c.name, worst);
            let rms = band_rms(&x, fs, c.band_hz);
            assert!((rms / computed - 1.0).abs() < 0.02, "{} seed {seed}: {rms} vs {computed}", c.name);
            run_rms.push(rms);
        }
        // The three runs agree within 5 % (ISO 10326-1's condition on SEAT).
        let (lo, hi) = run_rms.iter().fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
        assert!(hi / lo - 1.0 < 0.05, "{}: {run_rms:?}", c.name);
    }
}

#[test]
fn a_seed_gives_the_same_signal_and_another_seed_another() {
    let c = &CLASSES[0];
    let a = synthesise(c, 100.0, 30.0, 7).unwrap();
    assert_eq!(a, synthesise(c, 100.0, 30.0, 7).unwrap());
    assert_ne!(a, synthesise(c, 100.0, 30.0, 8).unwrap());
    assert!(synthesise(c, 100.0, 0.01, 7).is_err());
}

/// The displacement of `synthesise_motion` has the synthesised acceleration
/// as its second derivative: bin by bin of their DFTs, `A_k = -(2 pi f_k)^2 D_k`
/// (to 1e-9 of the largest bin); the acceleration is `synthesise`'s for the
/// same arguments, and the displacement has zero mean.
#[test]
fn motion_displacement_is_the_double_integral_of_the_acceleration() {
    let fs = 256.0;
    let t = 20.0;
    for class in &CLASSES {
        let m = ridelab_signal::iso7096::synthesise_motion(class, fs, t, 7).unwrap();
        assert_eq!(m.acceleration_m_per_s2, ridelab_signal::iso7096::synthesise(class, fs, t, 7).unwrap());
        let mut planner = realfft::RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(m.displacement_m.len());
        let spectrum = |x: &[f64]| {
            let mut input = x.to_vec();
            let mut out = fft.make_output_vec();
            fft.process(&mut input, &mut out).unwrap();
            out
        };
        let (d, a) = (spectrum(&m.displacement_m), spectrum(&m.acceleration_m_per_s2));
        let largest = a.iter().map(|c| c.norm()).fold(0.0, f64::max);
        for (k, (dk, ak)) in d.iter().zip(&a).enumerate() {
            let w = 2.0 * std::f64::consts::PI * k as f64 / t;
            let miss = (*ak + *dk * (w * w)).norm();
            assert!(miss < 1e-9 * largest, "{} bin {k}: {miss:.3e} of {largest:.3e}", class.name);
        }
        assert!(d[0].norm() < 1e-9 * largest, "{}: zero mean", class.name);
    }
}
