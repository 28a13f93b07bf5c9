//! `ridelab compaction FILE` and `compaction` in `simulate --json` (issue
//! 21): a double-jump run of `examples/vehicles/drum_frame.toml` (not the
//! preset) written with `--out`, its drum acceleration column read back by
//! `compaction`, which must give the run's own CMV and RMV; the fundamental
//! found in the file; `--soil-contact` on the preset.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn json(args: &[&str]) -> Value {
    let o = ridelab(args);
    assert!(o.status.success(), "ridelab {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path).display().to_string()
}

#[test]
fn a_run_written_out_and_read_back_gives_its_own_cmv() {
    let dir: PathBuf = std::env::temp_dir().join(format!("ridelab-compaction-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.display().to_string();
    let vehicle = repo("examples/vehicles/drum_frame.toml");
    let run = json(&[
        "simulate",
        "--vehicle",
        &vehicle,
        "--set",
        "connection.soil.element.plastic_stiffness_n_per_m=100e6",
        "--set",
        "connection.soil.element.elastic_stiffness_n_per_m=100e6",
        "--eccentric-moment",
        "5",
        "--duration",
        "10",
        "--settle",
        "5",
        "--out",
        &out,
        "--json",
    ]);
    let c = &run["compaction"];
    assert_eq!(c["mode"], "double_jump");
    let csv = dir.join("timeseries.csv").display().to_string();
    let args = [
        "compaction",
        csv.as_str(),
        "--channel",
        "z_d_ddot_m_per_s2",
        "--stats-start",
        "5",
        "--sample-rate",
        "512",
        "--ignore-time-column",
        "--frequency",
        "30",
        "--json",
    ];
    let file = json(&args);
    for key in ["cmv", "rmv", "a_f", "a_2f", "a_half_f"] {
        let (a, b) = (num(&file[key]), num(&c["drum_acceleration"][key]));
        assert!((a / b - 1.0).abs() < 1e-9, "{key}: {a} vs {b}");
    }
    // Without --frequency: found in the file, close enough that CMV agrees to 1e-4.
    let found =
        json(&["compaction", csv.as_str(), "--channel", "z_d_ddot_m_per_s2", "--stats-start", "5", "--json"]);
    assert_eq!(found["fundamental_found"], true);
    assert!((num(&found["fundamental_hz"]) - 30.0).abs() < 1e-4, "{}", found["fundamental_hz"]);
    assert!((num(&found["cmv"]) / num(&c["cmv"]) - 1.0).abs() < 1e-4);
    // Text.
    let o = ridelab(&args[..args.len() - 1]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("CMV 17.") && text.contains("RMV 0.59"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn soil_contact_lets_the_preset_drum_lift_off() {
    // On its rough default ground the preset's soil is unloaded part of the
    // time either way (a bilateral soil that pulls carries no load).
    let bilateral = json(&["simulate", "--duration", "10", "--json"]);
    let unilateral = json(&["simulate", "--duration", "10", "--soil-contact", "unilateral", "--json"]);
    assert_eq!(bilateral["scenario"]["soil_contact"], Value::Null);
    assert_eq!(unilateral["scenario"]["soil_contact"], "unilateral");
    let fb = num(&bilateral["compaction"]["contact_fraction"]);
    let fu = num(&unilateral["compaction"]["contact_fraction"]);
    assert!(fb < 1.0 && fu < 1.0, "{fb} {fu}");
    // The unilateral soil cannot pull, so its drum acceleration carries a 2f
    // harmonic the bilateral (linear) soil barely has.
    assert!(num(&unilateral["compaction"]["cmv"]) > 10.0 * num(&bilateral["compaction"]["cmv"]));
}
