//! `evaluate` with a seat and a floor channel reports SEAT and the seat's
//! transmissibility (issue 20, item 5; the numbers are checked against a
//! known seat in `crates/ridelab-comfort/tests/seat_transmission.rs`).

use std::process::Command;

#[test]
fn evaluate_reports_seat_from_a_seat_and_a_floor_channel() {
    let dir = std::env::temp_dir().join(format!("ridelab-cli-seat-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Floor: 1.5 Hz and 6 Hz tones; seat: 1.8x the first, 0.4x the second.
    let mut text = String::from("t,seat,floor\n");
    for k in 0..(60 * 256) {
        let t = k as f64 / 256.0;
        let (a, b) =
            ((2.0 * std::f64::consts::PI * 1.5 * t).sin(), (2.0 * std::f64::consts::PI * 6.0 * t).sin());
        text.push_str(&format!("{t},{:e},{:e}\n", 1.8 * a + 0.4 * b, a + b));
    }
    std::fs::write(dir.join("seat.csv"), text).unwrap();
    let run = |json: bool| {
        let mut args = vec!["evaluate", "seat.csv", "--channel", "seat=seat:z", "--channel", "floor=floor:z"];
        if json {
            args.push("--json");
        }
        let o = Command::new(env!("CARGO_BIN_EXE_ridelab")).current_dir(&dir).args(&args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let v: serde_json::Value = serde_json::from_str(&run(true)).unwrap();
    let t = &v["seat_transmission"];
    let seat_aw = v["channels"]["seat"]["weighted_rms"].as_f64().unwrap();
    let floor_aw = v["channels"]["floor"]["weighted_rms"].as_f64().unwrap();
    assert!((t["seat_factor"].as_f64().unwrap() - seat_aw / floor_aw).abs() < 1e-12);
    // The transmissibility's peak is at the 1.5 Hz tone, 1.8.
    assert!((t["resonance_hz"].as_f64().unwrap() - 1.5).abs() < 0.13, "{t}");
    assert!((t["transmissibility"].as_f64().unwrap() - 1.8).abs() < 0.02, "{t}");
    assert!(run(false).contains("seat (ISO 10326-1): SEAT"));
    let _ = std::fs::remove_dir_all(&dir);
}
