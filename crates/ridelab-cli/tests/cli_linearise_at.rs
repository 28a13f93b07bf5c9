//! `--linearise-at RUN.json` from a real short run: `ridelab simulate`
//! writes each element's response level, `ridelab modes` (and `frf`,
//! `simulate --method spectral`) read it back; the per-connection
//! linearisation echoed in the JSON is recomputed here from the run's
//! numbers (Gaussian contact probability by quadrature, independent of the
//! library's erfc); bad files give exit code 2 naming the file and field.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn ok(args: &[&str]) -> String {
    let o = ridelab(args);
    assert!(o.status.success(), "ridelab {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-cli-linat-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Phi(x) by the composite Simpson rule of the normal density on [-12, x].
fn phi(x: f64) -> f64 {
    let (a, n) = (-12.0, 20_000);
    let h = (x - a) / n as f64;
    let pdf = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let s: f64 = (0..=n)
        .map(|k| {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * pdf(a + k as f64 * h)
        })
        .sum();
    s * h / 3.0
}

fn min_zeta(v: &Value) -> f64 {
    v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["damping_ratio"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn modes_linearised_at_a_real_hpi_run() {
    let dir = temp("hpi");
    let d = dir.to_str().unwrap();
    ok(&["simulate", "--mount", "hpi", "--duration", "6", "--settle", "1", "--out", d]);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let elements = summary["elements"].as_object().unwrap();
    // Every translational connection of the preset has its level (the torsional joint is linear).
    assert_eq!(elements.len(), 12, "{:?}", elements.keys().collect::<Vec<_>>());
    for (name, e) in elements {
        assert!(e["velocity_rms_m_per_s"].as_f64().unwrap() > 0.0, "{name}");
        assert!(e["compression_std_m"].as_f64().unwrap() > 0.0, "{name}");
    }
    // Tangent: the surge-pipe modes are nearly undamped; at the run's level they are damped.
    let tangent: Value = serde_json::from_str(&ok(&["modes", "--mount", "hpi", "--json"])).unwrap();
    let at: Value =
        serde_json::from_str(&ok(&["modes", "--mount", "hpi", "--json", "--linearise-at", d])).unwrap();
    assert!(min_zeta(&tangent) < 1e-3);
    assert!(min_zeta(&at) > 0.02, "{}", min_zeta(&at));
    assert!(at["linearisation"].as_str().unwrap().contains("E[F*v]/E[v^2]"));
    // The linearisation used, connection by connection, from the run's numbers.
    let by = at["linearisation_by_connection"].as_object().unwrap();
    let mut seen = (0, 0);
    for (name, l) in by {
        let e = &elements[name];
        match e["kind"].as_str().unwrap() {
            "hydro_pneumatic" => {
                assert_eq!(l["velocity_rms_m_per_s"], e["velocity_rms_m_per_s"], "{name}");
                assert_eq!(l["contact_probability"].as_f64(), Some(1.0));
                seen.0 += 1;
            }
            "bekker_tyre" => {
                let (m, s) =
                    (e["compression_mean_m"].as_f64().unwrap(), e["compression_std_m"].as_f64().unwrap());
                let p = l["contact_probability"].as_f64().unwrap();
                assert!((p - phi(m / s)).abs() < 1e-9, "{name}: {p} vs {}", phi(m / s));
                assert!((p - e["contact_probability_gaussian"].as_f64().unwrap()).abs() < 1e-12);
                seen.1 += 1;
            }
            k => panic!("{name}: a {k} element needs no level"),
        }
    }
    assert_eq!(seen, (4, 2), "4 HPI mounts and 2 tyres linearised at their levels");
    // The run's stdout JSON works as well as the --out directory, and frf / spectral accept it.
    let json_path = dir.join("run.json");
    let stdout = ok(&["simulate", "--mount", "hpi", "--duration", "6", "--settle", "1", "--json"]);
    std::fs::write(&json_path, &stdout).unwrap();
    let j = json_path.to_str().unwrap();
    let again: Value =
        serde_json::from_str(&ok(&["modes", "--mount", "hpi", "--json", "--linearise-at", j])).unwrap();
    assert_eq!(again["modes"], at["modes"], "same run, same linearisation");
    let frf_dir = dir.join("frf");
    ok(&["frf", "--mount", "hpi", "--out", frf_dir.to_str().unwrap(), "--points", "8", "--linearise-at", j]);
    let spec: Value = serde_json::from_str(&ok(&[
        "simulate",
        "--mount",
        "hpi",
        "--method",
        "spectral",
        "--json",
        "--linearise-at",
        j,
    ]))
    .unwrap();
    assert!(spec["responses"]["seat_heave"]["weighted_rms"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let o = ridelab(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "ridelab {}: {err}", args.join(" "));
    for n in needles {
        assert!(err.contains(n), "ridelab {}: `{n}` not in: {err}", args.join(" "));
    }
}

#[test]
fn bad_run_files_name_the_file_and_the_field() {
    let dir = temp("bad");
    let run = dir.join("run.json");
    let r = run.to_str().unwrap();
    let write = |v: &Value| std::fs::write(&run, serde_json::to_string(v).unwrap()).unwrap();
    fails_with(&["modes", "--mount", "hpi", "--linearise-at", r], &[r, "cannot read"]);
    std::fs::write(&run, "{ not json").unwrap();
    fails_with(&["modes", "--mount", "hpi", "--linearise-at", r], &[r, "not JSON"]);
    let name = {
        let v: Value = serde_json::from_str(&ok(&["modes", "--mount", "hpi", "--json"])).unwrap();
        v["vehicle"].as_str().unwrap().to_string()
    };
    write(&serde_json::json!({ "vehicle": name, "mount": "hpi" }));
    fails_with(&["modes", "--mount", "hpi", "--linearise-at", r], &[r, "missing field `elements`"]);
    // A level without its fields: the path and the field.
    write(&serde_json::json!({ "vehicle": name, "mount": "hpi", "elements": {
        "cab mount 1 (front left)": { "compression_mean_m": 0.0 } } }));
    fails_with(
        &["modes", "--mount", "hpi", "--linearise-at", r],
        &[r, "elements.cab mount 1 (front left): missing field `velocity_rms_m_per_s`"],
    );
    // A connection without a level.
    write(&serde_json::json!({ "vehicle": name, "mount": "hpi", "elements": {} }));
    fails_with(
        &["modes", "--mount", "hpi", "--linearise-at", r],
        &[r, "missing field `elements.cab mount 1 (front left).velocity_rms_m_per_s`"],
    );
    write(&serde_json::json!({ "vehicle": name, "mount": "tri", "elements": {} }));
    fails_with(&["modes", "--mount", "hpi", "--linearise-at", r], &[r, "mount kind `tri`, not `hpi`"]);
    write(&serde_json::json!({ "vehicle": "other", "elements": {} }));
    fails_with(&["modes", "--mount", "hpi", "--linearise-at", r], &[r, "vehicle `other`"]);
    fails_with(&["modes", "--velocity-rms", "0.1", "--linearise-at", r], &["exclude each other"]);
    fails_with(
        &["simulate", "--duration", "1", "--settle", "0", "--linearise-at", r],
        &["only used with --method spectral"],
    );
    assert!(!Path::new(r).with_extension("partial").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
