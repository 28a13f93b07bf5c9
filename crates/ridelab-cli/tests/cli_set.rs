//! `--set PATH=VALUE` on `simulate`, `compare`, `modes` and `frf`, on a
//! vehicle that is not the preset (`examples/vehicles/cab_chassis.toml`),
//! and its bad input (exit code 2, the path and the nearest keys named,
//! nothing written).

use std::path::PathBuf;
use std::process::{Command, Output};

fn vehicle() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/vehicles/cab_chassis.toml")
        .display()
        .to_string()
}

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

const SHORT: [&str; 8] = ["--duration", "4", "--settle", "1", "--sample-rate", "256", "--speed", "3"];
const STIFF: &str = "connection.seat_suspension.element.stiffness_n_per_m=30000";

#[test]
fn set_changes_simulate_and_compare_alike() {
    let v = vehicle();
    let base: Vec<&str> =
        ["simulate", "--vehicle", &v, "--mount", "soft", "--json"].into_iter().chain(SHORT).collect();
    let plain = json(&ridelab(&base));
    let edited_args: Vec<&str> = base.iter().copied().chain(["--set", STIFF]).collect();
    let edited = json(&ridelab(&edited_args));
    let a_w = |d: &serde_json::Value| d["responses"]["seat_heave"]["weighted_rms"].as_f64().unwrap();
    assert_ne!(a_w(&plain), a_w(&edited));
    // The summary's scenario carries the edited vehicle inline.
    assert!(edited["scenario"]["vehicle"]["inline"].is_object());
    // compare with the same edit gives the same number for the same variant.
    let cmp: Vec<&str> = ["compare", "--vehicle", &v, "--mounts", "rubber,soft", "--json", "--set", STIFF]
        .into_iter()
        .chain(SHORT)
        .collect();
    let c = json(&ridelab(&cmp));
    assert_eq!(c["mounts"]["soft"]["seat_heave"]["weighted_rms"].as_f64().unwrap(), a_w(&edited));
}

#[test]
fn set_changes_modes_and_frf() {
    let v = vehicle();
    let modes = |extra: &[&str]| {
        let args: Vec<&str> =
            ["modes", "--vehicle", &v, "--json"].iter().copied().chain(extra.iter().copied()).collect();
        json(&ridelab(&args))["modes"][0]["frequency_hz"].as_f64().unwrap()
    };
    let (soft, stiff) = (modes(&[]), modes(&["--set", STIFF]));
    assert!(stiff > soft, "a stiffer seat raises the first mode: {soft} -> {stiff} Hz");
    let dir = std::env::temp_dir().join(format!("ridelab-cli-set-{}", std::process::id()));
    let d = dir.display().to_string();
    let o = ridelab(&["frf", "--vehicle", &v, "--out", &d, "--points", "20", "--json", "--set", STIFF]);
    let f = json(&o);
    assert_eq!(f["frequencies_hz"].as_array().unwrap().len(), 20);
    assert!(dir.join("frf.csv").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_edits_are_usage_errors_naming_the_path() {
    let v = vehicle();
    let cases: [(&[&str], &[&str]); 5] = [
        (
            &["simulate", "--set", "connection.seat_suspenson.element.stiffness_n_per_m=1"],
            &["--set", "no key `seat_suspenson` at `connection`", "nearest: seat_suspension"],
        ),
        (
            &["simulate", "--set", "connection.seat_suspension.element.stiffness_n_per_m=soft"],
            &["holds a number, got a string"],
        ),
        (
            &["simulate", "--set", "connection.seat_suspension.element.stiffness_n_per_m=-1"],
            &[
                "with connection.seat_suspension.element.stiffness_n_per_m=-1",
                "must be finite and >= 0, got -1",
            ],
        ),
        (
            &["simulate", "--set", "run.terrain.seed=2.5"],
            &["terrain.seed: invalid type: floating point `2.5`, expected u64"],
        ),
        (&["modes", "--set", "run.terrain.scale=2"], &["`run.` paths apply to simulate and compare only"]),
    ];
    for (args, needles) in cases {
        let all: Vec<&str> = args.iter().copied().chain(["--vehicle", &v]).collect();
        let o = ridelab(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: stderr lacks `{n}`: {err}");
        }
    }
}
