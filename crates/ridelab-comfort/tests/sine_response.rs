//! Oracle: a sine of amplitude A at f through a weighting gives a_w = A |W(f)| / sqrt(2)
//! (analog |W| from the ISO 8041-1 definition) within 0.5 % once the transient has gone,
//! for both realisations.

use ridelab_comfort::metrics::rms;
use ridelab_comfort::{weight_exact, weight_iir, Weighting};

fn check(w: Weighting, fs: f64, freqs: &[f64], settle_s: f64, periods_min_s: f64) {
    let amp = 1.7;
    for &f in freqs {
        let periods = (periods_min_s * f).ceil();
        let n_win = (periods * fs / f).round() as usize;
        let n0 = (settle_s * fs) as usize;
        let x: Vec<f64> =
            (0..n0 + n_win).map(|k| amp * (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin()).collect();
        let expected = amp * w.magnitude(f) / std::f64::consts::SQRT_2;
        for (name, y) in
            [("exact", weight_exact(&x, fs, w).unwrap()), ("iir", weight_iir(&x, fs, w).unwrap())]
        {
            let got = rms(&y[n0..]);
            let rel = got / expected - 1.0;
            assert!(
                rel.abs() < 0.005,
                "{w} {name} at {f} Hz, fs {fs}: {got} vs {expected} ({:.3} %)",
                100.0 * rel
            );
        }
    }
}

#[test]
fn whole_body_weightings_at_512_hz() {
    let freqs = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 80.0];
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wc, Weighting::We, Weighting::Wj, Weighting::Wb] {
        check(w, 512.0, &freqs, 10.0, 5.0);
    }
}

#[test]
fn wk_at_a_low_and_a_high_rate() {
    // 256 Hz and 300 Hz run the oversampled chain, 400 Hz the lowest directly designed rate.
    for fs in [256.0, 300.0, 400.0, 2000.0] {
        check(Weighting::Wk, fs, &[1.0, 6.3, 80.0, 100.0], 15.0, 10.0);
    }
}

#[test]
fn whole_body_weightings_at_the_lowest_rate() {
    // fs = 2.56 f2 = 256 Hz: the IIR oversamples internally (interpolator, cascade at 512 Hz,
    // every second sample kept); this measures that whole chain in the time domain.
    let freqs = [0.5, 1.0, 4.0, 16.0, 63.0, 80.0, 100.0];
    for w in [Weighting::Wd, Weighting::Wc, Weighting::We, Weighting::Wj, Weighting::Wb] {
        check(w, 256.0, &freqs, 10.0, 5.0);
    }
}

#[test]
fn wf_motion_sickness() {
    check(Weighting::Wf, 20.0, &[0.05, 0.1, 0.16, 0.25, 0.4, 0.63], 150.0, 100.0);
}

#[test]
fn exact_realisation_is_not_circular() {
    // A pulse at the very end of the record must not wrap into its beginning. What precedes
    // it by less than one block is the small acausal ringing of the sampled (band-limited at
    // fs/2) analog response, which decays with distance; it is measured and bounded here.
    let fs = 512.0;
    for w in [Weighting::Wk, Weighting::Wd, Weighting::We] {
        let n = 100_000;
        let mut x = vec![0.0; n];
        x[n - 1] = 1.0;
        let y = weight_exact(&x, fs, w).unwrap();
        assert!(y[..n - 40_000].iter().all(|v| *v == 0.0), "{w}: leaked to the start");
        let mut x = vec![0.0; n];
        x[n / 2] = 1.0;
        let y = weight_exact(&x, fs, w).unwrap();
        let peak = y[n / 2..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let far = y[..n / 2 - 1000].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!("{w}: peak {peak:.3e}, largest value 1000+ samples before it {far:.3e}");
        assert!(far < 1e-4 * peak, "{w}: {far} vs {peak}");
    }
}
