//! A column named by its header text with the unit (`--channel "az [m/s^2]=seat:z"`)
//! panicked in `evaluate`, `exposure` (`--operation` and day files) and
//! `compaction` (issue 31, item 13). Each command must read it, and give the
//! same numbers as with the bare name `az`.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn json(args: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !stderr.contains("panicked"), "ridelab {}: {stderr}", args.join(" "));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("ridelab {}: {e}", args.join(" ")))
}

/// A scratch directory with `units.csv`: 60 s at 512 Hz of a 4 Hz and a
/// 35 Hz sine in `az [m/s^2]`, and `day.toml`, a day file naming the column with its unit.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridelab-column-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("t [s],az [m/s^2],ax [g]\n");
    for k in 0..60 * 512 {
        let t = k as f64 / 512.0;
        let az = (2.0 * std::f64::consts::PI * 4.0 * t).sin()
            + 0.5 * (2.0 * std::f64::consts::PI * 35.0 * t).sin();
        text.push_str(&format!("{t},{az},{}\n", 0.01 * az));
    }
    std::fs::write(dir.join("units.csv"), text).unwrap();
    for (name, channel) in [("day_unit.toml", "az [m/s^2]"), ("day_bare.toml", "az")] {
        let day = format!("[[operation]]\nname = \"a\"\nhours = 4\nfile = \"units.csv\"\nchannels = [\"{channel}=seat:z\"]\n");
        std::fs::write(dir.join(name), day).unwrap();
    }
    dir
}

#[test]
fn a_channel_named_with_its_unit_reads_in_every_command() {
    let dir = scratch();
    let file = dir.join("units.csv").display().to_string();
    for (unit, bare) in [("az [m/s^2]", "az"), ("ax [g]", "ax")] {
        let (u, b) = (format!("{unit}=seat:z"), format!("{bare}=seat:z"));
        let with = json(&["evaluate", &file, "--channel", &u, "--iso2631-5", "--json"]);
        let without = json(&["evaluate", &file, "--channel", &b, "--iso2631-5", "--json"]);
        let a_w =
            |v: &Value, name: &str| v["assessment"]["channels"][name]["evaluation"]["weighted_rms"].clone();
        assert_eq!(a_w(&with, unit), a_w(&without, bare), "evaluate {unit}");
        assert_eq!(with["iso2631_5"]["dz_m_per_s2"], without["iso2631_5"]["dz_m_per_s2"], "{unit}");

        let op = format!("a={file}:4");
        let with = json(&["exposure", "--operation", &op, "--channel", &u, "--json"]);
        let without = json(&["exposure", "--operation", &op, "--channel", &b, "--json"]);
        assert_eq!(with["a8_m_per_s2"], without["a8_m_per_s2"], "exposure {unit}");
        assert!(with["a8_m_per_s2"].as_f64().unwrap() > 0.0, "{with}");

        let with = json(&["compaction", &file, "--channel", unit, "--frequency", "35", "--json"]);
        let without = json(&["compaction", &file, "--channel", bare, "--frequency", "35", "--json"]);
        assert_eq!(with["harmonics"], without["harmonics"], "compaction {unit}");
    }
    let day = |name: &str| json(&["exposure", "--day", &dir.join(name).display().to_string(), "--json"]);
    let (with, without) = (day("day_unit.toml"), day("day_bare.toml"));
    assert_eq!(with["a8_m_per_s2"], without["a8_m_per_s2"], "day file");
    let _ = std::fs::remove_dir_all(&dir);
}
