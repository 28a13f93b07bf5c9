//! SEAT and the seat's transmissibility from a seat and a floor channel of
//! one file (issue 20, item 5): a floor signal of EN ISO 7096 class EM5
//! through a known seat (base-excited SDOF, f_n = 2 Hz, ζ = 0.2) applied
//! exactly in the frequency domain, so that the true transmissibility is
//! `|H(f)| = |(1 + 2jζr) / (1 − r² + 2jζr)|`, `r = f/f_n`.

use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use ridelab_comfort::csv_input::ReadOptions;
use ridelab_comfort::measurement::{evaluate_file, ChannelMap};
use ridelab_comfort::total_value::{Axis, ChannelPlace, Location};
use ridelab_comfort::{EvaluationOptions, Weighting};

const FN_HZ: f64 = 2.0;
const ZETA: f64 = 0.2;

fn h(f: f64) -> Complex64 {
    let r = f / FN_HZ;
    let j = Complex64::new(0.0, 1.0);
    (1.0 + 2.0 * j * ZETA * r) / (1.0 - r * r + 2.0 * j * ZETA * r)
}

/// `x` through `h`, circularly, by one FFT of the whole record.
fn through_seat(x: &[f64], fs: f64) -> Vec<f64> {
    let n = x.len();
    let mut planner = RealFftPlanner::<f64>::new();
    let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let mut input = x.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut input, &mut spec).unwrap();
    for (k, c) in spec.iter_mut().enumerate() {
        *c *= h(k as f64 * fs / n as f64);
    }
    spec[0].im = 0.0;
    if n % 2 == 0 {
        let last = spec.len() - 1;
        spec[last].im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut spec, &mut out).unwrap();
    out.into_iter().map(|v| v / n as f64).collect()
}

fn measurement(
    floor: &[f64],
    seat: &[f64],
    fs: f64,
    name: &str,
) -> ridelab_comfort::measurement::Measurement {
    let path = std::env::temp_dir().join(format!("ridelab-seat-{name}-{}.csv", std::process::id()));
    let mut text = String::from("t,seat,floor\n");
    for (k, (s, f)) in seat.iter().zip(floor).enumerate() {
        text.push_str(&format!("{},{s:e},{f:e}\n", k as f64 / fs));
    }
    std::fs::write(&path, text).unwrap();
    let maps = [
        ChannelMap {
            name: "seat".into(),
            place: ChannelPlace { location: Location::Seat, axis: Axis::Z },
            weighting: Weighting::Wk,
        },
        ChannelMap {
            name: "floor".into(),
            place: ChannelPlace { location: Location::Floor, axis: Axis::Z },
            weighting: Weighting::Wk,
        },
    ];
    let m = evaluate_file(&path, &ReadOptions::default(), &maps, &EvaluationOptions::default()).unwrap();
    let _ = std::fs::remove_file(&path);
    m
}

#[test]
fn the_transmissibility_peak_is_the_seats() {
    let fs = 256.0;
    let class = ridelab_signal::iso7096::class_by_name("EM5").unwrap();
    let floor = ridelab_signal::iso7096::synthesise(&class, fs, 600.0, 3).unwrap();
    let seat = through_seat(&floor, fs);
    let t = measurement(&floor, &seat, fs, "random").seat_transmission().unwrap().unwrap();
    // The true peak, on a fine grid, and the estimate within one bin of it.
    let (f_peak, h_peak) = (1..20_000)
        .map(|i| i as f64 * 1e-3)
        .map(|f| (f, h(f).norm()))
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let bin = 1.0 / t.segment_s;
    assert!((t.resonance_hz - f_peak).abs() <= bin, "{} vs {f_peak} Hz (bin {bin})", t.resonance_hz);
    assert!((t.transmissibility / h(t.resonance_hz).norm() - 1.0).abs() < 0.02, "{t:?}");
    assert!((t.transmissibility / h_peak - 1.0).abs() < 0.03, "{} vs {h_peak}", t.transmissibility);
    // Noise-free, the coherence falls short of 1 only by what a segment's
    // edges cut off: the seat's response to floor motion before the segment
    // (its impulse response decays in 1/(ζ ω_n) = 0.4 s, against 8 s
    // segments; measured 0.979).
    assert!(t.coherence > 0.95, "{}", t.coherence);
}

#[test]
fn seat_of_a_sine_is_the_transmissibility_at_its_frequency() {
    // 2.5 Hz for 120 s: both channels have the same Wk factor, so SEAT = |H(2.5 Hz)|.
    let fs = 256.0;
    let floor: Vec<f64> = (0..(120.0 * fs) as usize)
        .map(|k| (2.0 * std::f64::consts::PI * 2.5 * k as f64 / fs).sin())
        .collect();
    let seat = through_seat(&floor, fs);
    let t = measurement(&floor, &seat, fs, "sine").seat_transmission().unwrap().unwrap();
    assert!((t.seat_factor / h(2.5).norm() - 1.0).abs() < 1e-3, "{} vs {}", t.seat_factor, h(2.5).norm());
}
