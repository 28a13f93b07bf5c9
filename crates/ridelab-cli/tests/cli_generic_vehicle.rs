//! Every command on vehicles that are not the preset (issue 16): the
//! cab-and-chassis machine with three mount variants
//! (`examples/vehicles/cab_chassis.toml`) through `simulate`, `compare`
//! (text, `--json`, `--out`), `modes`, `frf` and `--linearise-at`; the
//! comparison is driven by the vehicle's own responses and variants, cites
//! no publication, and its numbers equal `simulate --mount`'s (also on the
//! preset). A vehicle without `[mounts]` gets a clear answer from
//! `compare`, and a `--baseline` that is not a variant names the variants.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SHORT: [&str; 8] = ["--duration", "4", "--settle", "1", "--sample-rate", "256", "--speed", "3"];

fn example(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/vehicles")
        .join(file)
        .to_string_lossy()
        .into_owned()
}

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn ok(args: &[&str]) -> String {
    let o = ridelab(args);
    assert!(
        o.status.success(),
        "ridelab {}\nexit {:?}\n{}",
        args.join(" "),
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("UTF-8")
}

fn json(args: &[&str]) -> Value {
    let text = ok(args);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-generic-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The weighted r.m.s. and r.m.s. of every response of `compare`'s mount
/// `m` equal those of `simulate --mount m` on the same inputs, bit for bit
/// (`compare_only`: options of `compare` alone, e.g. `--no-calibrate`).
fn assert_compare_equals_simulate(vehicle: &[&str], compare_only: &[&str], mounts: &[&str]) {
    let list = mounts.join(",");
    let cmp = json(&[&["compare", "--json", "--mounts", &list][..], vehicle, &SHORT, compare_only].concat());
    for m in mounts {
        let sim = json(&[&["simulate", "--json", "--mount", m][..], vehicle, &SHORT].concat());
        let responses = sim["responses"].as_object().expect("responses");
        assert!(!responses.is_empty());
        for (name, r) in responses {
            for stat in ["rms", "weighted_rms"] {
                let (a, b) = (&cmp["mounts"][m][name][stat], &r[stat]);
                assert_eq!(a, b, "{m} {name}.{stat}: compare {a}, simulate {b}");
            }
        }
    }
}

#[test]
fn simulate_and_compare_run_on_a_cab_and_chassis_machine() {
    let v = example("cab_chassis.toml");
    let vehicle = ["--vehicle", v.as_str()];
    let sim = json(&[&["simulate", "--json", "--mount", "hydraulic"][..], &vehicle, &SHORT].concat());
    assert_eq!(sim["mount"], "hydraulic");
    assert!(sim["responses"]["cab_roll"]["weighted_rms"].as_f64().unwrap() > 0.0);
    // Text: its own responses and variants, no published columns.
    let text = ok(&[&["compare"][..], &vehicle, &SHORT].concat());
    assert!(text.lines().next().unwrap() == "ridelab compare: cab_chassis", "{text}");
    for needle in
        ["Seat heave a_w (m/s²)", "Cab roll a_w (rad/s²)", "rubber", "soft", "hydraulic", "vs rubber"]
    {
        assert!(text.contains(needle), "text lacks `{needle}`:\n{text}");
    }
    for absent in ["paper", "published", "Table", "gap", "calibrated"] {
        assert!(!text.contains(absent), "text has `{absent}`:\n{text}");
    }
    // JSON: reductions against the baseline, no published block, no gaps.
    let doc = json(&[&["compare", "--json", "--baseline", "soft"][..], &vehicle, &SHORT].concat());
    assert_eq!(doc["baseline"], "soft");
    assert!(doc.get("published").is_none() && doc.get("gap").is_none(), "{}", doc["gap"]);
    let names: Vec<&str> =
        doc["responses"].as_array().unwrap().iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["seat_heave", "cab_pitch", "cab_roll"]);
    assert_eq!(doc["reductions"]["soft"]["seat_heave"]["rms_percent"], 0.0);
    assert!(doc["reductions"]["rubber"]["seat_heave"]["weighted_rms_percent"].as_f64().is_some());
    // --out: figures of its responses and a report that cites no paper.
    let dir = scratch("out");
    let out = dir.join("cmp");
    ok(&[&["compare", "--out", out.to_str().unwrap()][..], &vehicle, &SHORT].concat());
    for f in ["comparison.json", "report.html", "psd.svg", "time_history.png", "rms_cab_roll.svg"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("cab_chassis"), "the report names the vehicle");
    for absent in ["Jiao", "paper", "Table 5"] {
        assert!(!html.contains(absent), "report.html has `{absent}`");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_numbers_equal_simulate_on_a_vehicle_and_on_the_preset() {
    let v = example("cab_chassis.toml");
    assert_compare_equals_simulate(&["--vehicle", v.as_str()], &[], &["rubber", "hydraulic"]);
    assert_compare_equals_simulate(&[], &["--no-calibrate"], &["tri", "hpi"]);
}

#[test]
fn modes_frf_and_linearise_at_run_on_the_vehicle() {
    let v = example("cab_chassis.toml");
    let vehicle = ["--vehicle", v.as_str()];
    let modes = json(&[&["modes", "--json", "--mount", "hydraulic"][..], &vehicle].concat());
    assert!(modes["modes"].as_array().is_some_and(|m| !m.is_empty()), "{modes}");
    let dir = scratch("lin");
    let run = dir.join("run");
    ok(&[&["simulate", "--mount", "hydraulic", "--out", run.to_str().unwrap()][..], &vehicle, &SHORT]
        .concat());
    let lin = json(
        &[
            &["modes", "--json", "--mount", "hydraulic", "--linearise-at", run.to_str().unwrap()][..],
            &vehicle,
        ]
        .concat(),
    );
    assert!(
        lin["linearisation_by_connection"].as_object().is_some_and(|m| m.contains_key("mount_fl")),
        "{lin}"
    );
    let frf = dir.join("frf");
    ok(&[
        &["frf", "--mount", "hydraulic", "--points", "8", "--out", frf.to_str().unwrap()][..],
        &vehicle,
        &["--linearise-at", run.to_str().unwrap()],
    ]
    .concat());
    let csv = std::fs::read_to_string(frf.join("frf.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8, "a header and 8 frequencies");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_without_mounts_or_with_a_bad_baseline_says_why() {
    let v = example("pitch_plane_car.toml");
    let o = ridelab(&[&["compare", "--vehicle", v.as_str()][..], &SHORT].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("[mounts]") && !err.contains("panicked"), "{err}");
    let c = example("cab_chassis.toml");
    let o = ridelab(&[&["compare", "--vehicle", c.as_str(), "--baseline", "stiff"][..], &SHORT].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("`stiff`") && err.contains("rubber, soft, hydraulic"), "{err}");
}

/// `simulate --method spectral` carries the plausibility warnings the
/// time-domain run gives (it had none): on stderr and in `--json`'s
/// `warnings`, naming the field.
#[test]
fn the_spectral_method_warns_of_an_implausible_speed() {
    let args =
        ["simulate", "--vehicle", &example("cab_chassis.toml"), "--method", "spectral", "--speed", "1000"];
    let o = ridelab(&[&args[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = "run: `speed_m_per_s` = 1000 m/s is outside the plausible range 0..70 m/s (";
    assert!(String::from_utf8_lossy(&o.stderr).contains(&format!("warning: {want}")));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(doc["warnings"][0].as_str().unwrap().starts_with(want), "{}", doc["warnings"]);
}
