//! `ridelab compaction FILE` and `compaction` in `simulate --json` (issue
//! 21): a double-jump run of `examples/vehicles/drum_frame.toml` (not the
//! preset) written with `--out`, its drum acceleration column read back by
//! `compaction`, which must give the run's own CMV and RMV; the fundamental
//! found in the file; `--soil-contact` on the preset; the drum's contact,
//! mode and k_B from the file's drum and frame accelerations and the
//! eccentric's angle, against the run's own.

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
    // On its rough default ground the preset's bilateral soil pulls the drum
    // down part of the time: in tension, never lifted, so no lift-off mode.
    // The unilateral soil lets it go instead and is never in tension.
    let bilateral = json(&["simulate", "--duration", "10", "--json"]);
    let unilateral = json(&["simulate", "--duration", "10", "--soil-contact", "unilateral", "--json"]);
    assert_eq!(bilateral["scenario"]["soil_contact"], Value::Null);
    assert_eq!(unilateral["scenario"]["soil_contact"], "unilateral");
    let (b, u) = (&bilateral["compaction"], &unilateral["compaction"]);
    assert_eq!((b["soil_can_lift"].as_bool(), u["soil_can_lift"].as_bool()), (Some(false), Some(true)));
    assert_eq!((num(&b["contact_fraction"]), b["contact_loss_cycles"].as_u64()), (1.0, Some(0)));
    assert_eq!(b["mode"], "contact");
    assert!(num(&b["tension_fraction"]) > 0.0 && b["tension_cycles"].as_u64() > Some(0), "{b}");
    assert!(num(&u["contact_fraction"]) < 1.0 && num(&u["tension_fraction"]) == 0.0, "{u}");
    assert_ne!(u["mode"], "contact");
    // The unilateral soil cannot pull, so its drum acceleration carries a 2f
    // harmonic the bilateral (linear) soil barely has.
    assert!(num(&unilateral["compaction"]["cmv"]) > 10.0 * num(&bilateral["compaction"]["cmv"]));
}

/// `drum_frame.toml` at soil stiffness `k` (N/m) and eccentric moment `me`
/// (kg m), 10 s, written with `--out` to `dir`, with the eccentric's angle
/// (the simulation's `30 Hz * 2 pi t`, wrapped as an encoder gives it)
/// added as the column `theta_rad` of `with_angle.csv`. Returns the run's
/// `compaction` and the file's path.
fn drum_frame_file(dir: &Path, k: f64, me: f64) -> (Value, PathBuf) {
    let out = dir.display().to_string();
    let run = json(&[
        "simulate",
        "--vehicle",
        &repo("examples/vehicles/drum_frame.toml"),
        "--set",
        &format!("connection.soil.element.*_stiffness_n_per_m={k}"),
        "--eccentric-moment",
        &format!("{me}"),
        "--duration",
        "10",
        "--settle",
        "5",
        "--accuracy-check",
        "off",
        "--out",
        &out,
        "--json",
    ]);
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let mut csv = format!("{},theta_rad\n", lines.next().unwrap());
    for line in lines {
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        let theta = (2.0 * std::f64::consts::PI * 30.0 * t).rem_euclid(2.0 * std::f64::consts::PI);
        csv.push_str(&format!("{line},{theta:e}\n"));
    }
    let file = dir.join("with_angle.csv");
    std::fs::write(&file, csv).unwrap();
    (run["compaction"].clone(), file)
}

fn file_drum(file: &Path, me: f64, frame: bool) -> Value {
    let file = file.display().to_string();
    let me = format!("{me}");
    let mut args = vec![
        "compaction",
        &file,
        "--channel",
        "z_d_ddot_m_per_s2",
        "--stats-start",
        "5",
        "--frequency",
        "30",
        "--eccentric-angle",
        "theta_rad",
        "--drum-mass",
        "3000",
        "--eccentric-moment",
        &me,
        "--static-load",
        "78480",
    ];
    if frame {
        args.extend(["--frame-channel", "z_f_ddot_m_per_s2", "--frame-mass", "5000"]);
    }
    args.push("--json");
    json(&args)["drum"].clone()
}

#[test]
fn a_measured_drum_gives_the_runs_contact_mode_and_soil_stiffness() {
    let dir: PathBuf = std::env::temp_dir().join(format!("ridelab-drum-contact-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // In contact: Ammann's k_B from the file equals the run's (the same
    // formula on the same fundamental and phase, now from the angle channel).
    let (sim, file) = drum_frame_file(&dir.join("contact"), 50e6, 3.0);
    let drum = file_drum(&file, 3.0, true);
    assert_eq!((sim["mode"].as_str(), drum["mode"].as_str()), (Some("contact"), Some("contact")));
    let (a, b) = (num(&drum["soil_stiffness_n_per_m"]), num(&sim["soil_stiffness_n_per_m"]));
    assert!((a / b - 1.0).abs() < 1e-6, "k_B {a} vs {b}");
    assert_eq!(num(&drum["contact_fraction"]), 1.0);
    // Partial uplift and double jump: with the frame channel the soil force
    // is the run's own (0 in flight to round-off), so the contact fraction
    // differs only by the samples below the 1 % threshold.
    for (k, me, mode) in [(100e6, 3.0, "partial_uplift"), (100e6, 5.0, "double_jump")] {
        let (sim, file) = drum_frame_file(&dir.join(mode), k, me);
        let drum = file_drum(&file, me, true);
        assert_eq!((sim["mode"].as_str(), drum["mode"].as_str()), (Some(mode), Some(mode)));
        assert_eq!(sim["period"], drum["period"]);
        let (a, b) = (num(&drum["contact_fraction"]), num(&sim["contact_fraction"]));
        assert!((a - b).abs() < 0.01, "{mode}: contact fraction {a} vs {b}");
        assert!(num(&drum["min_contact_force_n"]).abs() < 1e-3, "{mode}: {}", drum["min_contact_force_n"]);
        assert_eq!(drum["soil_stiffness_n_per_m"], Value::Null);
        // Without the frame channel the mode still holds, but once the
        // drum jumps the frame's inertia is no longer small.
        let rough = file_drum(&file, me, false);
        assert_eq!(rough["mode"].as_str(), Some(mode));
        if mode == "double_jump" {
            assert!(num(&rough["contact_fraction"]) > b + 0.05, "{}", rough["contact_fraction"]);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A drum mass in tonnes typed as kg and a static load in kN typed as N
/// warn on stderr and in the JSON, naming the option, its value and the
/// range; the analysis still runs (the options had no plausible ranges).
#[test]
fn a_drum_mass_or_static_load_off_by_a_unit_warns_naming_the_option() {
    let dir = std::env::temp_dir().join(format!("ridelab-drum-plausible-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fs = 1024.0;
    let mut csv = String::from("t_s,az,theta_rad\n");
    for k in 0..(4.0 * fs) as usize {
        let t = k as f64 / fs;
        let phase = 2.0 * std::f64::consts::PI * 30.0 * t;
        csv.push_str(&format!("{t:e},{:e},{:e}\n", 20.0 * phase.sin(), phase));
    }
    let file = dir.join("drum.csv");
    std::fs::write(&file, csv).unwrap();
    let file = file.display().to_string();
    let mut args = vec![
        "compaction",
        &file,
        "--channel",
        "az",
        "--frequency",
        "30",
        "--eccentric-angle",
        "theta_rad",
        "--drum-mass",
        "3000000",
        "--eccentric-moment",
        "3",
        "--static-load",
        "78.48",
    ];
    let o = ridelab(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    for want in [
        "warning: option: `--drum-mass` = 3000000 kg is outside the plausible range 1..100000 kg (",
        "warning: option: `--static-load` = 78.48 N is outside the plausible range 1000..2000000 N (",
    ] {
        assert!(stderr.contains(want), "{want} not in {stderr}");
    }
    args.push("--json");
    let doc = json(&args);
    let w = doc["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].as_str().unwrap().contains("`--drum-mass`"), "{w:?}");
    // Plausible values: no warning.
    args[9] = "3000";
    args[13] = "78480";
    let o = ridelab(&args[..args.len() - 1]);
    assert!(o.status.success() && !String::from_utf8_lossy(&o.stderr).contains("warning"));
    let _ = std::fs::remove_dir_all(&dir);
}
