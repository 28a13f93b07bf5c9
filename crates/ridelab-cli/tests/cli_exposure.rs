//! `ridelab exposure` (issue 19, item 2): a working day of measured files
//! and of a simulated run on a vehicle that is not the preset, held to an
//! independent re-computation of 2002/44/EC's formulas from `evaluate`'s
//! and `simulate`'s own a_w and VDV; the text, JSON and `--out` outputs;
//! bad input.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ridelab(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).current_dir(dir).args(args).output().expect("spawn ridelab")
}

fn json(dir: &Path, args: &[&str]) -> Value {
    let o = ridelab(dir, args);
    assert!(o.status.success(), "ridelab {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-exposure-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 60 s seat record at 256 Hz: z tones and, with `x`, a fore-aft tone.
fn write_record(path: &Path, z: f64, x: Option<f64>) {
    let mut s = String::from(if x.is_some() { "t,az,ax\n" } else { "t,az\n" });
    for k in 0..(60 * 256) {
        let t = k as f64 / 256.0;
        let az = z * (2.0 * std::f64::consts::PI * 4.0 * t).sin()
            + 0.3 * z * (2.0 * std::f64::consts::PI * 9.0 * t).cos();
        match x {
            Some(a) => {
                s.push_str(&format!("{t},{az:e},{:e}\n", a * (2.0 * std::f64::consts::PI * 1.5 * t).sin()))
            }
            None => s.push_str(&format!("{t},{az:e}\n")),
        }
    }
    std::fs::write(path, s).unwrap();
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn measured_operations_follow_the_directive() {
    let dir = scratch("measured");
    write_record(&dir.join("compact.csv"), 0.8, Some(0.5));
    write_record(&dir.join("travel.csv"), 1.2, None);
    let ev = |f: &str, ch: &[&str]| {
        let mut args = vec!["evaluate", f, "--json"];
        for c in ch {
            args.extend(["--channel", c]);
        }
        json(&dir, &args)
    };
    let c = ev("compact.csv", &["az=seat:z", "ax=seat:x"]);
    let t = ev("travel.csv", &["az=seat:z"]);
    let day = json(
        &dir,
        &[
            "exposure",
            "--operation",
            "compacting=compact.csv:5",
            "--operation",
            "travel=travel.csv:1.5",
            "--channel",
            "az=seat:z",
            "--channel",
            "ax=seat:x",
            "--json",
        ],
    );
    // evaluate's a_w and VDV, put through the Directive by hand.
    let (czw, cxw) = (num(&c["channels"]["az"]["weighted_rms"]), num(&c["channels"]["ax"]["weighted_rms"]));
    let tzw = num(&t["channels"]["az"]["weighted_rms"]);
    let a8z = ((czw * czw * 5.0 + tzw * tzw * 1.5) / 8.0).sqrt();
    let a8x = 1.4 * cxw * (5.0f64 / 8.0).sqrt();
    let (a8, axis) = if a8x > a8z { (a8x, "x") } else { (a8z, "z") };
    assert!((num(&day["a8_m_per_s2"]) / a8 - 1.0).abs() < 1e-12, "{day}");
    assert_eq!(day["dominant_axis"], axis);
    assert!((num(&day["a8_by_axis"]["z"]) / a8z - 1.0).abs() < 1e-12);
    assert!((num(&day["a8_by_axis"]["x"]) / a8x - 1.0).abs() < 1e-12);
    // Each VDV scaled from its statistics window (the record after the
    // weighting's start-up) to the operation's hours.
    let vdv = |doc: &Value, hours: f64| {
        let az = &doc["channels"]["az"];
        num(&az["vdv"]) * (hours * 3600.0 / num(&az["duration_s"])).powf(0.25)
    };
    let vz = (vdv(&c, 5.0).powi(4) + vdv(&t, 1.5).powi(4)).powf(0.25);
    assert!((num(&day["vdv_by_axis"]["z"]) / vz - 1.0).abs() < 1e-9, "{} vs {vz}", day["vdv_by_axis"]["z"]);
    assert_eq!(day["operations"].as_array().unwrap().len(), 2);
    assert_eq!(day["exceeds_action_value"], Value::Bool(a8 > 0.5));
    // Hours to the action value at this mix: A(8) grows as the square root of the day.
    assert!((num(&day["hours_to_action_value"]) - 6.5 * (0.5 / a8).powi(2)).abs() < 1e-9);
    // The text says it in words; --out writes the files.
    let o = ridelab(
        &dir,
        &["exposure", "--operation", "compacting=compact.csv:5", "--channel", "az=seat:z", "--out", "day"],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("A(8)") && text.contains("action value"), "{text}");
    for f in ["exposure.json", "report.html", "a8_by_operation.svg", "a8_by_operation.png"] {
        assert!(dir.join("day").join(f).is_file(), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_day_file_with_a_simulated_operation_on_another_vehicle() {
    let dir = scratch("day");
    write_record(&dir.join("loading.csv"), 0.7, None);
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml");
    std::fs::write(
        dir.join("day.toml"),
        format!(
            "[[operation]]\nname = \"loading\"\nhours = 4.0\nfile = \"loading.csv\"\nchannels = [\"az=seat:z\"]\n\n\
             [[operation]]\nname = \"travel\"\nhours = 2.0\nseat = {{ z = \"seat_heave\" }}\n\
             [operation.simulate]\nvehicle = {{ file = '{}' }}\nmount = \"soft\"\nduration_s = 6.0\nsettle_s = 1.0\nspeed_m_per_s = 3.0\n",
            vehicle.display()
        ),
    )
    .unwrap();
    let day = json(&dir, &["exposure", "--day", "day.toml", "--json"]);
    let sim = json(
        &dir,
        &[
            "simulate",
            "--vehicle",
            &vehicle.to_string_lossy(),
            "--mount",
            "soft",
            "--duration",
            "6",
            "--settle",
            "1",
            "--speed",
            "3",
            "--json",
        ],
    );
    let seat = &sim["responses"]["seat_heave"];
    let travel = &day["operations"][1];
    assert_eq!(travel["name"], "travel");
    assert_eq!(num(&travel["a_w_m_per_s2"]["z"]), num(&seat["weighted_rms"]));
    let vdv = num(&seat["vdv"]) * (2.0 * 3600.0 / 5.0f64).powf(0.25);
    assert!((num(&travel["vdv_m_per_s1_75"]["z"]) / vdv - 1.0).abs() < 1e-12);
    let ev = json(&dir, &["evaluate", "loading.csv", "--channel", "az=seat:z", "--json"]);
    let lz = num(&ev["channels"]["az"]["weighted_rms"]);
    let a8 = ((lz * lz * 4.0 + num(&seat["weighted_rms"]).powi(2) * 2.0) / 8.0).sqrt();
    assert!((num(&day["a8_m_per_s2"]) / a8 - 1.0).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_names_the_file_the_key_and_the_reason() {
    let dir = scratch("bad");
    write_record(&dir.join("m.csv"), 0.5, None);
    std::fs::write(dir.join("typo.toml"), "[[operation]]\nname = \"a\"\nhours = 2.0\nfille = \"m.csv\"\n")
        .unwrap();
    std::fs::write(dir.join("both.toml"), "[[operation]]\nname = \"a\"\nhours = 2.0\n").unwrap();
    std::fs::write(
        dir.join("hours.toml"),
        "[[operation]]\nname = \"a\"\nhours = 30.0\nfile = \"m.csv\"\nchannels = [\"az=seat:z\"]\n",
    )
    .unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["exposure", "--channel", "az=seat:z"], "give the day's operations"),
        (&["exposure", "--operation", "a=m.csv", "--channel", "az=seat:z"], "is not NAME=FILE:HOURS"),
        (&["exposure", "--operation", "a=m.csv:2"], "option --channel: map at least one column"),
        (&["exposure", "--operation", "a=nope.csv:2", "--channel", "az=seat:z"], "nope.csv"),
        (&["exposure", "--operation", "a=m.csv:2", "--channel", "az=feet:z"], "no seat x, y or z channel"),
        (&["exposure", "--day", "typo.toml"], "typo.toml: operation[0].fille: unknown field `fille`"),
        (&["exposure", "--day", "both.toml"], "both.toml: operation[0]: give either `file`"),
        (
            &["exposure", "--day", "hours.toml"],
            "hours.toml: operation[0].hours: must be in (0, 24] h, got 30",
        ),
        (
            &["exposure", "--day", "typo.toml", "--channel", "az=seat:z"],
            "--day: each operation of a day file",
        ),
    ];
    for (args, want) in cases {
        let o = ridelab(&dir, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}: wrote to stdout");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A day file's simulated operation carries its run's plausibility
/// warnings (they reached only `simulate`): on stderr and in the day's
/// `warnings`, naming the operation and the field.
#[test]
fn a_day_files_implausible_simulated_operation_warns_naming_it_and_the_field() {
    let dir = scratch("day-plausible");
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml");
    std::fs::write(
        dir.join("day.toml"),
        format!(
            "[[operation]]\nname = \"travel\"\nhours = 2.0\nseat = {{ z = \"seat_heave\" }}\n\
             [operation.simulate]\nvehicle = {{ file = '{}' }}\nduration_s = 3.0\nsettle_s = 1.0\nspeed_m_per_s = 1000.0\naccuracy_check = \"off\"\n",
            vehicle.display()
        ),
    )
    .unwrap();
    let o = ridelab(&dir, &["exposure", "--day", "day.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want =
        "operation `travel`: run: `speed_m_per_s` = 1000 m/s is outside the plausible range 0..70 m/s (";
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains(&format!("warning: {want}")), "{stderr}");
    let day: Value = serde_json::from_slice(&o.stdout).unwrap();
    let w: Vec<&str> = day["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert!(w.iter().any(|w| w.starts_with(want)), "{w:?}");
    std::fs::remove_dir_all(&dir).ok();
}
