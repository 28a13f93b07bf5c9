//! Black-box tests of `ridelab compare`: the JSON document, determinism
//! across thread counts, repetition over seeds, calibration of the roughness
//! scale, the files of `--out DIR` and the errors of bad input (exit code 2).
//!
//! Runs are kept short (2 s simulated, statistics from 1 s, 256 Hz) and use
//! two mounts where the full set is not needed, so the file stays fast in a
//! debug build.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Short-run options shared by every run.
const SHORT: [&str; 6] = ["--duration", "2", "--settle", "1", "--sample-rate", "256"];

/// Every mount kind of the jiao2020 preset, in the paper's order.
const ALL_KINDS: [&str; 5] = ["tri", "pi", "hi", "ahi", "hpi"];

/// The three responses the paper reports.
const RESPONSES: [&str; 3] = ["seat_heave", "cab_pitch", "cab_roll"];

/// An empty scratch directory under the system temp dir, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("ridelab-cli-compare-{}-{n}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Scratch(dir)
    }

    fn path(&self) -> &Path {
        &self.0
    }

    /// Names of the entries of the directory, sorted.
    fn entries(&self) -> Vec<String> {
        list_dir(&self.0)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn list_dir(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("read {}: {e}", dir.display()))
        .map(|e| e.expect("dir entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Runs `ridelab compare` with the short-run options and `args`, in `cwd`.
fn compare_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .arg("compare")
        .args(SHORT)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn ridelab")
}

/// Runs `ridelab compare` in a fresh scratch directory.
fn compare(args: &[&str]) -> Output {
    let cwd = Scratch::new("cwd");
    compare_in(cwd.path(), args)
}

fn describe(args: &[&str], out: &Output) -> String {
    format!(
        "ridelab compare {} {}\nexit: {:?}\nstdout:\n{}\nstderr:\n{}",
        SHORT.join(" "),
        args.join(" "),
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Runs `ridelab compare --json` with `args` in `cwd`, expects success, parses stdout.
fn compare_json_in(cwd: &Path, args: &[&str]) -> Value {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let out = compare_in(cwd, &all);
    assert!(out.status.success(), "{}", describe(&all, &out));
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", describe(&all, &out)))
}

fn compare_json(args: &[&str]) -> Value {
    let cwd = Scratch::new("cwd");
    compare_json_in(cwd.path(), args)
}

/// The number at the dotted `path` of `v`; panics naming the path if absent.
fn num(v: &Value, path: &str) -> f64 {
    let mut cur = v;
    for key in path.split('.') {
        cur = cur.get(key).unwrap_or_else(|| panic!("JSON has no `{path}` (missing `{key}`)"));
    }
    cur.as_f64().unwrap_or_else(|| panic!("`{path}` is not a number: {cur}"))
}

fn assert_rel(actual: f64, expected: f64, rel: f64, what: &str) {
    let err = (actual - expected).abs() / expected.abs();
    assert!(err <= rel, "{what}: {actual} vs expected {expected} (relative error {err:e} > {rel:e})");
}

/// Every numeric leaf of `v` as (path, value), skipping keys containing `wall_time`.
fn numeric_leaves(v: &Value, path: &str, out: &mut Vec<(String, f64)>) {
    match v {
        Value::Number(n) => out.push((path.to_string(), n.as_f64().expect("finite number"))),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                numeric_leaves(x, &format!("{path}[{i}]"), out);
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                if !k.contains("wall_time") {
                    numeric_leaves(x, &format!("{path}.{k}"), out);
                }
            }
        }
        _ => {}
    }
}

/// Asserts that the numeric leaves of `a` and `b` (wall times aside) are the
/// same, bit for bit, and that there are at least `min_leaves` of them.
fn assert_same_numbers(a: &Value, b: &Value, min_leaves: usize, what: &str) {
    let (mut la, mut lb) = (Vec::new(), Vec::new());
    numeric_leaves(a, "", &mut la);
    numeric_leaves(b, "", &mut lb);
    let paths = |l: &[(String, f64)]| l.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(paths(&la), paths(&lb), "{what}: different keys");
    assert!(la.len() >= min_leaves, "{what}: only {} numbers, expected >= {min_leaves}", la.len());
    for ((p, x), (_, y)) in la.iter().zip(&lb) {
        assert!(x.to_bits() == y.to_bits(), "{what}: `{p}` differs: {x:e} vs {y:e}");
    }
}

#[test]
fn json_has_every_mount_reductions_published_values_and_gap() {
    let kinds = ALL_KINDS.join(",");
    let doc = compare_json(&["--mounts", &kinds]);
    assert_eq!(doc["complete"], Value::Bool(true), "complete: {}", doc["complete"]);
    assert_eq!(doc["baseline"], "tri");
    for kind in ALL_KINDS {
        for r in RESPONSES {
            let v = num(&doc, &format!("mounts.{kind}.{r}.weighted_rms"));
            assert!(v.is_finite() && v > 0.0, "mounts.{kind}.{r}.weighted_rms = {v}");
        }
    }
    let tri = num(&doc, "mounts.tri.seat_heave.weighted_rms");
    let hpi = num(&doc, "mounts.hpi.seat_heave.weighted_rms");
    assert_rel(
        num(&doc, "reductions.hpi.seat_heave.weighted_rms_percent"),
        100.0 * (1.0 - hpi / tri),
        1e-9,
        "reductions.hpi.seat_heave.weighted_rms_percent",
    );
    // The baseline against itself: no change.
    assert_eq!(num(&doc, "reductions.tri.seat_heave.weighted_rms_percent"), 0.0);
    // The preset's published values (the paper's Table 5), carried by the preset.
    assert_eq!(num(&doc, "published.weighted_rms.tri.seat_heave"), 0.65);
    assert_eq!(num(&doc, "published.weighted_rms.hpi.seat_heave"), 0.42);
    assert_eq!(num(&doc, "gap.weighted_rms.tri.seat_heave.ours"), tri);
    assert_eq!(num(&doc, "gap.weighted_rms.tri.seat_heave.published"), 0.65);
    assert_eq!(num(&doc, "gap.weighted_rms.hpi.seat_heave.ours"), hpi);
    assert_eq!(num(&doc, "gap.weighted_rms.hpi.seat_heave.published"), 0.42);
    // The published reductions (hpi against tri), ours computed against tri.
    let reds = doc["gap"]["reductions"].as_array().expect("gap.reductions");
    let rms = reds.iter().find(|r| r["statistic"] == "weighted_rms").expect("a weighted_rms reduction");
    assert_eq!((rms["mount"].as_str(), rms["baseline"].as_str()), (Some("hpi"), Some("tri")));
    assert_eq!(num(rms, "percent.seat_heave.published"), 35.4);
    assert_rel(num(rms, "percent.seat_heave.ours"), 100.0 * (1.0 - hpi / tri), 1e-9, "our hpi reduction");
}

/// The preset's default comparison is calibrated to its published target
/// (tri's seat a_w, 0.65 m/s^2 in the paper's Table 5) and says so in its
/// first line; `--no-calibrate` gives the vehicle's terrain at scale 1, and
/// any terrain option turns the default off.
#[test]
fn preset_compare_is_calibrated_by_default_and_says_so_first() {
    let doc = compare_json(&["--mounts", "tri,hpi"]);
    assert_rel(num(&doc, "mounts.tri.seat_heave.weighted_rms"), 0.65, 0.005, "calibrated tri seat a_w");
    assert_eq!(doc["calibration"]["mount"], "tri");
    assert_eq!(doc["calibration"]["response"], "seat_heave");
    assert!(doc["calibration"]["origin"].as_str().unwrap().contains("published"), "{}", doc["calibration"]);
    let out = compare(&["--mounts", "tri,hpi"]);
    assert!(out.status.success(), "{}", describe(&["--mounts", "tri,hpi"], &out));
    let text = String::from_utf8_lossy(&out.stdout);
    let first = text.lines().next().unwrap_or("");
    assert!(first.starts_with("ridelab compare: jiao2020, calibrated: roughness scale"), "{first}");
    for off in [&["--no-calibrate"][..], &["--roughness-scale", "1"][..]] {
        let d = compare_json(&[&["--mounts", "tri,hpi"][..], off].concat());
        assert!(d["calibration"].is_null(), "{off:?}: {}", d["calibration"]);
        let v = num(&d, "mounts.tri.seat_heave.weighted_rms");
        assert!(v > 2.0, "{off:?}: the uncalibrated tri seat a_w is several times 0.65, got {v}");
    }
    let out = compare(&["--mounts", "tri,hpi", "--no-calibrate"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.lines().next().unwrap_or("").contains("uncalibrated"), "{text}");
}

#[test]
fn one_and_two_threads_give_identical_numbers() {
    let base = ["--mounts", "tri,hi,hpi", "--seed", "3"];
    let one = compare_json(&[&base[..], &["--threads", "1"]].concat());
    let two = compare_json(&[&base[..], &["--threads", "2"]].concat());
    assert_same_numbers(&one["mounts"], &two["mounts"], 3 * 40, "mounts, --threads 1 vs 2");
    assert_same_numbers(&one["reductions"], &two["reductions"], 3 * 3 * 3, "reductions, --threads 1 vs 2");
}

#[test]
fn seeds_differ_and_seeds_block_is_the_mean_of_single_seed_runs() {
    // Uncalibrated: a calibration per single-seed run would rescale each seed.
    let mounts = ["--mounts", "tri,hpi", "--no-calibrate"];
    let s7 = compare_json(&[&mounts[..], &["--seed", "7"]].concat());
    let s8 = compare_json(&[&mounts[..], &["--seed", "8"]].concat());
    let both = compare_json(&[&mounts[..], &["--seed", "7", "--seeds", "2"]].concat());
    for kind in ["tri", "hpi"] {
        let key = format!("mounts.{kind}.seat_heave.weighted_rms");
        let (a, b) = (num(&s7, &key), num(&s8, &key));
        assert_ne!(a, b, "{key}: --seed 7 and --seed 8 give the same value");
        // `--seeds N` repeats over seeds SEED .. SEED+N-1: here 7 and 8.
        assert_rel(
            num(&both, &format!("seeds.spread.{kind}.seat_heave.weighted_rms.mean")),
            (a + b) / 2.0,
            1e-12,
            &format!("seeds.spread.{kind}.seat_heave.weighted_rms.mean"),
        );
    }
    assert_eq!(both["seeds"]["seeds"], serde_json::json!([7, 8]));
    assert!(s7.get("seeds").is_none(), "a single seed has no `seeds` block");
    // The reported comparison of a repeated run is the first seed's.
    assert_same_numbers(&both["mounts"], &s7["mounts"], 2 * 40, "mounts, --seeds 2 vs --seed 7");
}

#[test]
fn calibration_hits_the_target() {
    let doc = compare_json(&["--mounts", "tri,hpi", "--calibrate", "seat_heave.weighted_rms=0.3"]);
    let value = num(&doc, "calibration.value");
    assert_rel(value, 0.3, 0.005, "calibration.value");
    assert!(num(&doc, "calibration.scale") > 0.0, "calibration.scale: {}", doc["calibration"]);
    assert_eq!(num(&doc, "calibration.target"), 0.3);
    let tri = num(&doc, "mounts.tri.seat_heave.weighted_rms");
    assert_rel(tri, 0.3, 0.005, "mounts.tri.seat_heave.weighted_rms after calibration");
    // The calibrated run of all mounts is the calibration's last run of the baseline.
    assert_eq!(tri, value, "mounts.tri.seat_heave.weighted_rms vs calibration.value");
    assert_eq!(doc["complete"], Value::Bool(true));
}

#[test]
fn unreachable_calibration_target_fails() {
    let args = ["--mounts", "tri,hpi", "--calibrate", "seat_heave.weighted_rms=1e-6"];
    let out = compare(&args);
    assert!(!out.status.success(), "{}", describe(&args, &out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unreachable"), "{}", describe(&args, &out));
}

#[test]
fn malformed_calibration_is_a_usage_error() {
    let args = ["--mounts", "tri,hpi", "--calibrate", "foo"];
    let out = compare(&args);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&args, &out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--calibrate"), "{}", describe(&args, &out));
}

#[test]
fn out_dir_holds_json_figures_and_offline_report_only() {
    let cwd = Scratch::new("out");
    let args = ["--mounts", "tri,hpi", "--out", "results"];
    let out = compare_in(cwd.path(), &args);
    assert!(out.status.success(), "{}", describe(&args, &out));
    assert_eq!(cwd.entries(), vec!["results".to_string()], "files outside --out");
    let dir = cwd.path().join("results");
    let files = list_dir(&dir);
    let mut expected = vec!["comparison.json".to_string(), "report.html".to_string()];
    for stem in ["psd", "time_history", "rms_seat_heave", "rms_cab_pitch", "rms_cab_roll"] {
        expected.push(format!("{stem}.svg"));
        expected.push(format!("{stem}.png"));
    }
    for f in &expected {
        assert!(files.contains(f), "{f} missing from --out: {files:?}");
        let len = std::fs::metadata(dir.join(f)).expect("stat").len();
        assert!(len > 0, "{f} is empty");
    }
    assert!(!files.iter().any(|f| f.ends_with(".partial")), "leftover partial files: {files:?}");
    for f in &files {
        let ext = Path::new(f).extension().and_then(|e| e.to_str()).unwrap_or("");
        assert!(["json", "html", "svg", "png"].contains(&ext), "unexpected file {f} in --out");
        if ext == "png" {
            let bytes = std::fs::read(dir.join(f)).expect("read png");
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{f} is not a PNG");
        }
    }

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("comparison.json")).expect("read json"))
            .expect("comparison.json is JSON");
    assert_eq!(json["complete"], Value::Bool(true));
    let html = std::fs::read_to_string(dir.join("report.html")).expect("read report.html");
    assert!(!html.contains("http://") && !html.contains("https://"), "report.html refers to the network");
    for kind in ["tri", "hpi"] {
        let v = num(&json, &format!("mounts.{kind}.seat_heave.weighted_rms"));
        let printed = format!("{v:.4}");
        assert!(html.contains(&printed), "report.html lacks {kind} seat heave a_w {printed} (JSON: {v})");
    }
}

#[test]
fn without_out_nothing_is_written() {
    let cwd = Scratch::new("no-out");
    let doc = compare_json_in(cwd.path(), &["--mounts", "tri,hpi"]);
    assert_eq!(doc["complete"], Value::Bool(true));
    assert_eq!(cwd.entries(), Vec::<String>::new(), "compare without --out wrote files");
}

#[test]
fn bad_input_is_a_usage_error_naming_the_option() {
    let quick = ["--duration", "2", "--settle", "1", "--mounts", "tri,hpi"];
    let cases: [(Vec<&str>, &[&str]); 5] = [
        (vec!["--duration", "2", "--settle", "1", "--mounts", "tri,xyz"], &["--mounts", "xyz"]),
        ([&quick[..], &["--baseline", "nope"]].concat(), &["--baseline", "nope"]),
        ([&quick[..], &["--seeds", "0"]].concat(), &["--seeds"]),
        ([&quick[..], &["--threads", "0"]].concat(), &["--threads"]),
        (vec!["--mounts", "tri,hpi", "--settle", "5", "--duration", "2"], &["--settle"]),
    ];
    for (args, needles) in cases {
        // Not through `compare_in`: the cases give `--settle` and `--duration` themselves.
        let cwd = Scratch::new("bad");
        let out = Command::new(env!("CARGO_BIN_EXE_ridelab"))
            .arg("compare")
            .args(["--sample-rate", "256"])
            .args(&args)
            .current_dir(cwd.path())
            .output()
            .expect("spawn ridelab");
        let what = format!(
            "ridelab compare --sample-rate 256 {}\nexit: {:?}\nstderr:\n{}",
            args.join(" "),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(out.status.code(), Some(2), "{what}");
        let err = String::from_utf8_lossy(&out.stderr);
        for n in needles {
            assert!(err.contains(n), "message does not name `{n}`: {what}");
        }
        assert_eq!(cwd.entries(), Vec::<String>::new(), "bad input wrote files: {what}");
    }
}

/// `compare` carries the plausibility warnings `simulate` gives (they
/// reached only `simulate`): the run options' once, a variant's own
/// parameter prefixed with its variant, on stderr and in `--json`'s
/// `warnings`; a plausible comparison has none.
#[test]
fn compare_warns_of_implausible_parameters_once_and_per_variant() {
    let cab = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml");
    let cab = cab.display().to_string();
    let orifice = "mounts.variants.hydraulic.elements.mount_fl.orifice_damping_n_s2_per_m2=2e7";
    let args = ["--vehicle", &cab, "--speed", "1000", "--set", orifice, "--accuracy-check", "off"];
    let out = compare(&args);
    assert!(out.status.success(), "{}", describe(&args, &out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let speed = "warning: run: `speed_m_per_s` = 1000 m/s is outside the plausible range 0..70 m/s (";
    let variant = "warning: mount `hydraulic`: connection `mount_fl`: `orifice_damping_n_s2_per_m2` = 20000000 N s^2/m^2 is outside the plausible range 0..10000000 N s^2/m^2 (";
    assert_eq!(stderr.matches(speed).count(), 1, "{stderr}");
    assert_eq!(stderr.matches(variant).count(), 1, "{stderr}");
    let doc = compare_json(&args);
    let w: Vec<&str> = doc["warnings"].as_array().unwrap().iter().map(|w| w.as_str().unwrap()).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].starts_with(&speed["warning: ".len()..]), "{w:?}");
    assert!(w[1].starts_with(&variant["warning: ".len()..]), "{w:?}");
    let quiet = compare_json(&["--vehicle", &cab, "--accuracy-check", "off"]);
    assert!(quiet.get("warnings").is_none(), "{}", quiet["warnings"]);
}
