//! IIR magnitude against the analog weighting over a sweep of sample rates.
//!
//! Requirement: within 1 % of the analog magnitude from 0.1 Hz (Wf: 0.02 Hz) up to the band
//! edge f2 (100 Hz, beyond the 80 Hz of ISO 2631-1; Wf: 0.63 Hz) at every sample rate from
//! 256 Hz. Also shows that the plain bilinear transform fails it.

use ridelab_comfort::{IirWeightingFilter, Weighting};

fn worst_error(filter: &IirWeightingFilter, w: Weighting, f_hi: f64) -> (f64, f64) {
    let f_lo = if w == Weighting::Wf { 0.02 } else { 0.1 };
    let n = 400;
    let mut worst = (0.0, 0.0);
    for i in 0..=n {
        let f = f_lo * (f_hi / f_lo).powf(i as f64 / n as f64);
        let e = (filter.magnitude(f) / w.magnitude(f) - 1.0).abs();
        if e > worst.0 {
            worst = (e, f);
        }
    }
    worst
}

/// Sample rates of the sweep, Hz, for the whole-body weightings (`f2` = 100 Hz): the
/// oversampled range (below `4 f2`), its upper edge, and the direct range.
const RATES: [f64; 17] = [
    256.0, 260.0, 280.0, 300.0, 320.0, 350.0, 399.0, 400.0, 500.0, 512.0, 640.0, 800.0, 1000.0, 1024.0,
    2000.0, 4096.0, 10000.0,
];

/// The rates of the sweep for one weighting: [`RATES`], and for `Wf` (band edge 0.63 Hz) also
/// the same multiples of its band edge, so that its low-rate range (from 1.6128 Hz) is covered.
fn rates_for(w: Weighting) -> Vec<f64> {
    let mut rates = RATES.to_vec();
    if w == Weighting::Wf {
        rates.extend(RATES.iter().map(|fs| fs * w.band_edge_hz() / 100.0));
    }
    rates
}

/// The whole chain's response (`IirWeightingFilter::response`: interpolator, cascade and
/// decimation combined exactly when the filter oversamples) against the analog magnitude.
#[test]
fn iir_within_1_percent_up_to_band_edge_at_every_rate() {
    let mut report = String::new();
    let mut failures = Vec::new();
    for w in Weighting::ALL {
        for fs in rates_for(w) {
            let f = IirWeightingFilter::new(w, fs).unwrap();
            let (e, at) = worst_error(&f, w, w.check_limit_hz());
            let (e80, at80) = worst_error(&f, w, w.check_limit_hz().min(80.0));
            report.push_str(&format!(
                "{w} fs={fs} (internal {} Hz): to f2 {:.4} % at {at:.2} Hz; to 80 Hz {:.4} % at {at80:.2} Hz\n",
                f.internal_rate_hz(),
                100.0 * e,
                100.0 * e80
            ));
            if e > 0.01 {
                failures.push(format!("{w} at {fs} Hz: {:.3} % at {at:.2} Hz", 100.0 * e));
            }
        }
    }
    println!("{report}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The lowest accepted rate on its own (the sweep covers it too): measured worst error 0.11 %
/// (Wb), against 1.09 % before the cascade was oversampled there.
#[test]
fn iir_within_1_percent_at_256_hz() {
    let mut failures = Vec::new();
    for w in Weighting::ALL {
        let fs = w.min_sample_rate_hz();
        let f = IirWeightingFilter::new(w, fs).unwrap();
        let (e, at) = worst_error(&f, w, w.check_limit_hz());
        println!("{w} fs={fs}: worst {:.4} % at {at:.2} Hz", 100.0 * e);
        if e > 0.01 {
            failures.push(format!("{w}: {:.3} % at {at:.2} Hz", 100.0 * e));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `response()` is what the sweep measures; this checks it against the filter itself run
/// sample by sample: the DFT of the impulse response from `process` (long enough for the
/// slowest pole to decay below 1e-15) equals `response()` at frequencies up to the band edge,
/// both where the filter oversamples (256 Hz to 399 Hz) and where it does not.
#[test]
fn response_is_the_response_of_the_time_domain_chain() {
    for w in [Weighting::Wk, Weighting::Wd, Weighting::Wb, Weighting::Wf] {
        for ratio in [2.56, 2.8, 3.99, 4.0, 5.12] {
            let fs = ratio * w.band_edge_hz();
            let mut f = IirWeightingFilter::new(w, fs).unwrap();
            let n = (40.0 / w.slowest_decay_per_s() * fs).ceil() as usize;
            let h: Vec<f64> = (0..n).map(|k| f.process(if k == 0 { 1.0 } else { 0.0 })).collect();
            let mut worst = 0.0f64;
            for i in 1..=40 {
                let freq = w.band_edge_hz() * i as f64 / 40.0;
                let step = -2.0 * std::f64::consts::PI * freq / fs;
                let (mut re, mut im) = (0.0, 0.0);
                for (k, v) in h.iter().enumerate() {
                    let (s, c) = (step * k as f64).sin_cos();
                    re += v * c;
                    im += v * s;
                }
                let r = f.response(freq);
                let d = ((re - r.re).powi(2) + (im - r.im).powi(2)).sqrt() / r.norm();
                worst = worst.max(d);
            }
            println!("{w} fs={fs}: time-domain vs response() {worst:.2e}");
            assert!(worst < 1e-9, "{w} at {fs} Hz: {worst}");
        }
    }
}

#[test]
fn plain_bilinear_misses_badly_near_80_hz() {
    let analog = Weighting::Wk.magnitude(80.0);
    let at =
        |fs: f64| IirWeightingFilter::new_bilinear(Weighting::Wk, fs).unwrap().magnitude(80.0) / analog - 1.0;
    let (e400, e1000) = (at(400.0), at(1000.0));
    println!("bilinear Wk at 80 Hz: {:.1} % at 400 Hz, {:.1} % at 1 kHz", 100.0 * e400, 100.0 * e1000);
    assert!(e400 < -0.15, "{e400}");
    assert!(e1000 < -0.02, "{e1000}");
    let ours = IirWeightingFilter::new(Weighting::Wk, 400.0).unwrap().magnitude(80.0) / analog - 1.0;
    assert!(ours.abs() < 0.01);
}

#[test]
fn too_low_a_sample_rate_is_refused() {
    let e = IirWeightingFilter::new(Weighting::Wk, 200.0).unwrap_err();
    assert!(e.to_string().contains("200 Hz is too low for weighting Wk"), "{e}");
    assert!(IirWeightingFilter::new(Weighting::Wf, 20.0).is_ok());
    assert!(IirWeightingFilter::new(Weighting::Wk, f64::NAN).is_err());
}
