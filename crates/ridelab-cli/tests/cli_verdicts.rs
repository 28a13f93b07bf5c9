//! Verdicts of issue 31 through the command line (docs/bad-input.md,
//! "Verdicts"): the seated total without the floor, the seat's base for
//! SEAT, the health verdict by the VDV with shocks, the day's exposure
//! judged by its VDV with a crest warning, the simulated operator judged by
//! the same assessment with its warnings.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridelab-cli-verdicts-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ridelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).current_dir(dir).args(args).output().unwrap()
}

fn ok(dir: &Path, args: &[&str]) -> (String, String) {
    let o = ridelab(dir, args);
    let (out, err) =
        (String::from_utf8_lossy(&o.stdout).to_string(), String::from_utf8_lossy(&o.stderr).to_string());
    assert!(o.status.success(), "{args:?}: {err}");
    (out, err)
}

/// A file of columns `names` at 256 Hz over `seconds`, each from `f(t)`.
fn write_csv(dir: &Path, file: &str, names: &[&str], seconds: f64, f: impl Fn(f64) -> Vec<f64>) {
    let mut text = format!("t,{}\n", names.join(","));
    for k in 0..(seconds * 256.0) as usize {
        let t = k as f64 / 256.0;
        let row: Vec<String> = f(t).iter().map(|v| format!("{v:e}")).collect();
        text.push_str(&format!("{t},{}\n", row.join(",")));
    }
    std::fs::write(dir.join(file), text).unwrap();
}

/// A 4 Hz sine on the seat and the same on the floor: the seated person's
/// total is the seat's a_w alone (it read 0.966 against 0.683), the floor
/// makes the standing person's; mapped as `seat_base:z` it is SEAT's input
/// and in no total.
#[test]
fn the_floor_is_not_in_the_seated_total_and_the_seat_base_has_its_place() {
    let dir = scratch("floor");
    let sine = |t: f64| (2.0 * std::f64::consts::PI * 4.0 * t).sin();
    write_csv(&dir, "s.csv", &["seat", "base"], 120.0, |t| vec![sine(t), sine(t)]);
    for (base, standing) in [("floor", true), ("seat_base", false)] {
        let channel = format!("base={base}:z");
        let (out, _) =
            ok(&dir, &["evaluate", "s.csv", "--channel", "seat=seat:z", "--channel", &channel, "--json"]);
        let v: Value = serde_json::from_str(&out).unwrap();
        let seat = v["channels"]["seat"]["weighted_rms"].as_f64().unwrap();
        assert_eq!(v["total_value"]["comfort"].as_f64().unwrap(), seat, "{base}");
        assert_eq!(v["total_value"]["standing"].as_f64().is_some(), standing, "{base}");
        assert!((v["seat_transmission"]["seat_factor"].as_f64().unwrap() - 1.0).abs() < 1e-9, "{base}");
        assert_eq!(v["seat_transmission"]["floor_channel"], "base");
        let (text, _) = ok(&dir, &["evaluate", "s.csv", "--channel", "seat=seat:z", "--channel", &channel]);
        assert!(text.contains("comfort (seated: seat, backrest, feet): total value"), "{text}");
        assert_eq!(text.contains("comfort (standing: floor)"), standing, "{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Three shocks on a weak background: `evaluate` judges health by the VDV
/// and says so; `exposure` of the same file warns of the crest factor and
/// gives the day's verdict by its VDV.
#[test]
fn shocks_are_judged_by_the_vdv_in_evaluate_and_exposure() {
    let dir = scratch("shocks");
    write_csv(&dir, "shocks.csv", &["az"], 120.0, |t| {
        let tau = t % 40.0 - 20.0;
        let shock =
            if (0.0..0.05).contains(&tau) { 20.0 * (std::f64::consts::PI * tau / 0.05).sin() } else { 0.0 };
        vec![0.05 * (2.0 * std::f64::consts::PI * 5.0 * t).sin() + shock]
    });
    let (text, err) = ok(&dir, &["evaluate", "shocks.csv", "--channel", "az=seat:z"]);
    assert!(text.contains("above the caution zone (health risks likely) by the VDV"), "{text}");
    assert!(err.contains("warning: health: above the caution zone"), "{err}");
    let (json, _) = ok(&dir, &["evaluate", "shocks.csv", "--channel", "az=seat:z", "--json"]);
    let v: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["health"]["governed_by"], "vdv");
    assert_eq!(v["health"]["rms_zone"], "below");
    let (text, err) =
        ok(&dir, &["exposure", "--operation", "compacting=shocks.csv:8", "--channel", "az=seat:z"]);
    assert!(err.contains("warning: operation `compacting`: the seat's crest factor"), "{err}");
    assert!(text.contains("verdict by the daily VDV"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run whose statistics window is 6 samples: the operator's verdict comes
/// with the warnings a measured record of that length gets (it read "above
/// the limit value" without a word).
#[test]
fn the_simulated_operator_is_warned_of_a_short_window() {
    let dir = scratch("operator");
    let (out, err) = ok(&dir, &["simulate", "--duration", "3", "--settle", "2.99", "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let warnings = v["operator"]["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().any(|w| w.as_str().unwrap().contains("the statistics window is 0.010 s")),
        "{warnings:?}"
    );
    assert!(err.contains("warning: operator: channel `"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
