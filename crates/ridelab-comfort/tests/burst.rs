//! Oracle: ISO 8041-1:2017 5.9, Table 8 (whole-body application): saw-tooth bursts at
//! 100 rad/s (15.915 Hz), amplitude 1 m/s², starting at a rising zero crossing at 1 s and
//! repeated every 10 s, six bursts in a 60 s record (the continuous row fills the record from
//! t = 0). Printed indications (r.m.s., VDV, MTVV linear, MTVV exponential, τ = 1 s), with the
//! standard's tolerances 10 % (VDV 12 %). The figures measured here are printed with
//! `--nocapture`; they sit far inside the tolerance (see the asserted 0.5 % bound).

use ridelab_comfort::metrics::compute_metrics;
use ridelab_comfort::{weight_exact, weight_iir, Weighting};

fn sawtooth_record(fs: f64, cycles: Option<u32>) -> Vec<f64> {
    let f = 100.0 / (2.0 * std::f64::consts::PI);
    let n = (60.0 * fs).round() as usize;
    let saw = |tau: f64| {
        let ph = f * tau + 0.5;
        2.0 * (ph - ph.floor()) - 1.0
    };
    (0..n)
        .map(|k| {
            let t = k as f64 / fs;
            match cycles {
                None => saw(t),
                Some(c) => {
                    let start = 1.0 + 10.0 * ((t - 1.0) / 10.0).floor().max(0.0);
                    let tau = t - start;
                    if t >= 1.0 && tau < c as f64 / f && (start - 1.0) / 10.0 < 6.0 {
                        saw(tau)
                    } else {
                        0.0
                    }
                }
            }
        })
        .collect()
}

#[test]
fn table_8_rows() {
    let fs = 2000.0;
    let rows: [(Weighting, Option<u32>, [f64; 4]); 4] = [
        (Weighting::Wk, Some(1), [0.0299, 0.323, 0.0944, 0.0922]),
        (Weighting::Wk, Some(16), [0.115, 0.648, 0.363, 0.289]),
        (Weighting::Wk, None, [0.362, 1.15, 0.364, 0.363]),
        (Weighting::Wd, None, [0.059, 0.197, 0.0611, 0.0594]),
    ];
    for (w, cycles, printed) in rows {
        let x = sawtooth_record(fs, cycles);
        for (name, y) in
            [("exact", weight_exact(&x, fs, w).unwrap()), ("iir", weight_iir(&x, fs, w).unwrap())]
        {
            let m = compute_metrics(&y, fs, 1.0).unwrap();
            let got = [m.rms, m.vdv, m.mtvv_linear, m.mtvv_exponential];
            for (i, label) in ["rms", "vdv", "mtvv_linear", "mtvv_exponential"].iter().enumerate() {
                let rel = got[i] / printed[i] - 1.0;
                println!(
                    "{w} {cycles:?} {name} {label}: {:.5} vs {} ({:+.2} %)",
                    got[i],
                    printed[i],
                    100.0 * rel
                );
                let tol = if *label == "vdv" { 0.12 } else { 0.10 };
                assert!(rel.abs() <= tol, "{w} {cycles:?} {name} {label} outside the standard's tolerance");
                assert!(rel.abs() <= 0.005, "{w} {cycles:?} {name} {label}: {:+.2} %", 100.0 * rel);
            }
        }
    }
}
