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

const RATES: [f64; 14] = [256.0, 260.0, 280.0, 300.0, 400.0, 500.0, 512.0, 640.0, 800.0, 1000.0, 1024.0, 2000.0, 4096.0, 10000.0];

#[test]
fn iir_within_1_percent_up_to_band_edge_at_every_rate() {
    let mut report = String::new();
    let mut failures = Vec::new();
    for w in Weighting::ALL {
        for fs in RATES {
            let f = IirWeightingFilter::new(w, fs).unwrap();
            let (e, at) = worst_error(&f, w, w.check_limit_hz());
            let (e80, at80) = worst_error(&f, w, w.check_limit_hz().min(80.0));
            report.push_str(&format!(
                "{w} fs={fs}: to f2 {:.4} % at {at:.2} Hz; to 80 Hz {:.4} % at {at80:.2} Hz\n",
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

/// Known shortfall: at 256 Hz Wk and Wb reach 1.04 % and 1.09 % (see the module docs of
/// `filter_iir`). Run with `--ignored` to see it fail.
#[test]
#[ignore = "known shortfall at fs = 256 Hz: Wk 1.04 %, Wb 1.09 %"]
fn iir_within_1_percent_at_256_hz() {
    let mut failures = Vec::new();
    for w in Weighting::ALL {
        let f = IirWeightingFilter::new(w, 256.0).unwrap();
        let (e, at) = worst_error(&f, w, w.check_limit_hz());
        println!("{w} fs=256: worst {:.4} % at {at:.2} Hz", 100.0 * e);
        if e > 0.01 {
            failures.push(format!("{w}: {:.3} % at {at:.2} Hz", 100.0 * e));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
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
