//! One measured record written in the dialects instruments and spreadsheets
//! export (issue 19): every dialect must read back to the same samples and
//! give the same weighted r.m.s. (Wk) to 1e-9, relative.

use ridelab_comfort::csv_input::{parse_csv, ReadOptions, TimeBase, STANDARD_GRAVITY};
use ridelab_comfort::{evaluate_channel, EvaluationOptions, Weighting};
use std::path::Path;

const FS: f64 = 400.0;

/// A seeded record: 4 Hz and 11 Hz tones and a linear-congruential noise, m/s^2.
fn record() -> (Vec<f64>, Vec<f64>) {
    let n = 12000;
    let mut state: u64 = 17;
    let t: Vec<f64> = (0..n).map(|k| k as f64 / FS).collect();
    let az = t
        .iter()
        .map(|&t| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let noise = ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            0.6 * (2.0 * std::f64::consts::PI * 4.0 * t).sin()
                + 0.2 * (2.0 * std::f64::consts::PI * 11.0 * t).cos()
                + 0.3 * noise
        })
        .collect();
    (t, az)
}

fn rows(t: &[f64], az: &[f64], f: impl Fn(f64, f64) -> String) -> String {
    t.iter().zip(az).map(|(&t, &a)| f(t, a) + "\n").collect()
}

fn comma(x: f64) -> String {
    format!("{x:e}").replace('.', ",")
}

fn a_w(samples: &[f64], fs: f64) -> f64 {
    evaluate_channel(samples, fs, Weighting::Wk, &EvaluationOptions::default()).unwrap().weighted_rms
}

#[test]
fn every_dialect_gives_the_same_weighted_rms() {
    let (t, az) = record();
    let reference = a_w(&az, FS);
    let g = STANDARD_GRAVITY;
    let dialects: Vec<(&str, &str, String)> = vec![
        ("plain", "az", "t,az\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{a:e}"))),
        (
            "semicolon, decimal comma, Time [s];X;Y;Z",
            "Z",
            "Time [s];X;Y;Z\n".to_string()
                + &rows(&t, &az, |t, a| format!("{};0,1;0,2;{}", comma(t), comma(a))),
        ),
        (
            "preamble",
            "Z",
            "Instrument;HVM200\nSerial;12345\nTime [s];X;Y;Z\n".to_string()
                + &rows(&t, &az, |t, a| format!("{};0,1;0,2;{}", comma(t), comma(a))),
        ),
        (
            "comment block",
            "az",
            "# exported by a logger\n# channel az: seat, z\nt,az\n".to_string()
                + &rows(&t, &az, |t, a| format!("{t:e},{a:e}")),
        ),
        (
            "units row",
            "az",
            "time,az,ax\ns,m/s^2,m/s^2\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{a:e},0.0")),
        ),
        ("tab", "az", "t\taz\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e}\t{a:e}"))),
        ("t_s", "az", "t_s,az\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{a:e}"))),
        ("time (s)", "az", "time (s),az\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{a:e}"))),
        ("t [ms]", "az", "t [ms],az\n".to_string() + &rows(&t, &az, |t, a| format!("{:e},{a:e}", t * 1e3))),
        (
            "BOM and CRLF",
            "az",
            "\u{feff}t,az\r\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{a:e}\r")),
        ),
        (
            "quoted",
            "az",
            "\"t\",\"az\"\n".to_string() + &rows(&t, &az, |t, a| format!("\"{t:e}\",\"{a:e}\"")),
        ),
        ("in g", "az", "t,az [g]\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{:e}", a / g))),
        (
            "in mm/s^2",
            "az",
            "t,az (mm/s^2)\n".to_string() + &rows(&t, &az, |t, a| format!("{t:e},{:e}", a * 1e3)),
        ),
        (
            "an empty cell in an unmapped column",
            "az",
            "t,az,note\n".to_string()
                + &rows(&t, &az, |t, a| format!("{t:e},{a:e},{}", if t == 0.5 { "" } else { "ok" })),
        ),
    ];
    for (label, channel, text) in &dialects {
        let opts = ReadOptions { channels: Some(vec![channel.to_string()]), ..Default::default() };
        let s = parse_csv(text, Path::new("m.csv"), &opts).unwrap_or_else(|e| panic!("{label}: {e}"));
        assert_eq!(s.names, vec![channel.to_string()], "{label}");
        assert!((s.sample_rate_hz / FS - 1.0).abs() < 1e-9, "{label}: {} Hz", s.sample_rate_hz);
        let got = a_w(s.channel(channel).unwrap(), s.sample_rate_hz);
        assert!((got / reference - 1.0).abs() < 1e-9, "{label}: a_w {got} against {reference}");
    }
    // A file without a time column, with the rate stated.
    let text = "az\n".to_string() + &rows(&t, &az, |_, a| format!("{a:e}"));
    let opts = ReadOptions { time: TimeBase::SampleRate(FS), ..Default::default() };
    let s = parse_csv(&text, Path::new("m.csv"), &opts).unwrap();
    assert!((a_w(&s.channels[0], s.sample_rate_hz) / reference - 1.0).abs() < 1e-9);
}
