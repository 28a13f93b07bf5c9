//! Black-box tests of `ridelab modes` and `ridelab frf`: outputs, units and
//! usage errors (exit 2).

use serde_json::Value;
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn ok(args: &[&str]) -> String {
    let o = ridelab(args);
    assert!(o.status.success(), "ridelab {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn modes_json_has_the_spec_frequencies_shapes_and_energy_shares() {
    let v: Value = serde_json::from_str(&ok(&["modes", "--mount", "tri", "--json"])).unwrap();
    let modes = v["modes"].as_array().unwrap();
    let f: Vec<f64> = modes.iter().map(|m| m["frequency_hz"].as_f64().unwrap()).collect();
    assert!((f[0] - 1.76).abs() < 0.02 && (f[8] - 16.3).abs() < 0.2, "{f:?}");
    for m in modes {
        assert!(m["damping_ratio"].as_f64().unwrap() > 0.0);
        assert_eq!(m["shape"].as_object().unwrap().len(), 11);
        let share: f64 = m["energy_share"].as_object().unwrap().values().map(|x| x.as_f64().unwrap()).sum();
        assert!((share - 1.0).abs() < 1e-9);
    }
    let first = v["first_order"].as_array().unwrap();
    assert!(first.iter().all(|x| x["time_constant_s"].as_f64().unwrap() > 0.0));
    let text = ok(&["modes", "--mount", "hpi"]);
    assert!(text.contains("cab pitch") && text.contains("first-order"), "{text}");
}

#[test]
fn velocity_rms_damps_the_hpi_surge_modes() {
    let zeta = |args: &[&str]| -> f64 {
        let v: Value = serde_json::from_str(&ok(args)).unwrap();
        v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["damping_ratio"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min)
    };
    assert!(zeta(&["modes", "--mount", "hpi", "--json"]) < 1e-3);
    assert!(zeta(&["modes", "--mount", "hpi", "--json", "--velocity-rms", "0.05"]) > 0.02);
}

#[test]
fn modes_and_frf_usage_errors_exit_2() {
    for args in [
        &["modes", "--mount", "nope"][..],
        &["frf", "--mount", "tri", "--out", "unused-dir", "--f-min", "0"],
        &["frf", "--out", "unused-dir", "--f-min", "10", "--f-max", "5"],
        &["frf", "--out", "unused-dir", "--points", "1"],
        &["frf", "--out", "unused-dir", "--speed", "-1"],
        &["modes", "--velocity-rms", "-0.1"],
        &["frf", "--out", "unused-dir", "--velocity-rms", "nan"],
    ] {
        let o = ridelab(args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "ridelab {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(!std::path::Path::new("unused-dir").exists());
}

#[test]
fn frf_writes_a_csv_with_units_and_plots() {
    let dir = std::env::temp_dir().join(format!("ridelab-cli-frf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    ok(&["frf", "--mount", "tri", "--out", d, "--points", "20", "--f-min", "0.5", "--f-max", "40"]);
    let text = std::fs::read_to_string(dir.join("frf.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header[0], "frequency [Hz]");
    // 3 outputs x (4 contacts + eccentric + 2 tracks) x (magnitude, phase).
    assert_eq!(header.len(), 1 + 3 * 7 * 2, "{header:?}");
    assert!(header.contains(&"seat_heave / terrain under rear tyre left magnitude [(m/s^2)/m]".to_string()));
    assert!(header.contains(&"cab_pitch / force drum eccentric magnitude [(rad/s^2)/N]".to_string()));
    let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 20);
    for r in &rows {
        assert!(r.iter().all(|x| x.parse::<f64>().unwrap().is_finite()));
    }
    assert!(dir.join("frf_seat_heave_terrain.svg").exists() && dir.join("frf_cab_roll_force.png").exists());
    assert!(!dir.join("frf.csv.partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `modes` and `frf` warn of a vehicle's parameters outside their
/// plausible ranges as a run does (they reached only `simulate`): a
/// chassis of 5200 t typed as kg names the body, the field and the range.
#[test]
fn modes_and_frf_warn_of_an_implausible_body_mass() {
    let dir = std::env::temp_dir().join(format!("ridelab-modes-plausible-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cab =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml");
    let text = std::fs::read_to_string(cab).unwrap();
    assert!(text.contains("mass_kg = 5200.0"));
    let file = dir.join("heavy.toml");
    std::fs::write(&file, text.replace("mass_kg = 5200.0", "mass_kg = 5.2e9")).unwrap();
    let file = file.display().to_string();
    let want =
        "warning: body `chassis`: `mass_kg` = 5200000000 kg is outside the plausible range 1..100000 kg (";
    let out = dir.join("frf").display().to_string();
    for args in [vec!["modes", "--vehicle", &file, "--json"], vec!["frf", "--vehicle", &file, "--out", &out]]
    {
        let o = ridelab(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success() && stderr.contains(want), "{}: {stderr}", args[0]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
