//! `ridelab study` on a vehicle that is not the preset
//! (`examples/vehicles/cab_chassis.toml`): points independent of the thread
//! count, shards merged equal to the whole, `--resume` without a point run
//! twice, an optimisation that keeps its constraint, a sensitivity study's
//! indices, and bad study files (exit code 2, the file, the key and the
//! reason, nothing written).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vehicle() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/vehicles/cab_chassis.toml")
        .display()
        .to_string()
}

struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("ridelab-study-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
    fn file(&self, name: &str, text: &str) -> String {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

fn ridelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab")
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn sweep() -> String {
    format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
mount = "soft"
[run]
duration_s = 3.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
values = [8000.0, 15000.0, 30000.0]
[[parameter]]
path = "mounts.variants.soft.elements.*.damping_n_s_per_m"
values = [500.0, 2000.0]
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
"#,
        vehicle()
    )
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

#[test]
fn points_do_not_depend_on_threads_shards_or_resume() {
    let s = Scratch::new("sweep");
    let f = s.file("sweep.toml", &sweep());
    let one = json(&ridelab(&["study", &f, "--json", "--threads", "1"]));
    let two = json(&ridelab(&["study", &f, "--json", "--threads", "2", "--out", &s.path("all")]));
    assert_eq!(one["points"], two["points"]);
    assert_eq!(one["points"].as_array().unwrap().len(), 6);
    assert_eq!(one["points"][0]["status"], "ok");
    assert!(one["points"][0]["responses"]["seat_heave"]["weighted_rms"].as_f64().unwrap() > 0.0);
    assert!(one["best"]["objective"].as_f64().is_some());
    for f in
        ["study.toml", "points.jsonl", "study.json", "report.html", "main_effect_0.svg", "interaction.svg"]
    {
        assert!(Path::new(&s.path("all")).join(f).is_file(), "{f}");
    }
    assert_eq!(lines(&Path::new(&s.path("all")).join("points.jsonl")), 6);
    // Two shards merged are the whole study.
    json(&ridelab(&["study", &f, "--json", "--shard", "1/2", "--out", &s.path("s1")]));
    json(&ridelab(&["study", &f, "--json", "--shard", "2/2", "--out", &s.path("s2")]));
    let merged = json(&ridelab(&["study", "merge", &s.path("s1"), &s.path("s2"), "--json"]));
    assert_eq!(merged["points"], one["points"]);
    assert_eq!(merged["complete"], true);
    // Merge refuses a missing point and a duplicated one.
    let o = ridelab(&["study", "merge", &s.path("s1")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("3 of 6 points missing"));
    let o = ridelab(&["study", "merge", &s.path("s1"), &s.path("s1")]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("a point is in two shards"));
    // Resuming the first shard's folder runs only the other half.
    let resumed = json(&ridelab(&["study", &f, "--json", "--out", &s.path("s1"), "--resume"]));
    assert_eq!(resumed["points"], one["points"]);
    assert_eq!(lines(&Path::new(&s.path("s1")).join("points.jsonl")), 6, "no point run twice");
    // A second run into a used folder is refused; so is resuming another study there.
    let o = ridelab(&["study", &f, "--out", &s.path("all")]);
    assert_eq!(o.status.code(), Some(2));
    let other = s.file("other.toml", &sweep().replace("[8000.0, 15000.0, 30000.0]", "[9000.0]"));
    let o = ridelab(&["study", &other, "--out", &s.path("all"), "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds another study"));
}

#[test]
fn an_optimisation_keeps_its_constraint_and_sensitivity_gives_indices() {
    let s = Scratch::new("opt");
    let text = format!(
        r#"[study]
kind = "optimise"
vehicle = "{}"
mount = "soft"
max_runs = 30
[run]
duration_s = 3.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
range = [4000.0, 30000.0]
scale = "log"
initial = 15000.0
[[parameter]]
path = "connection.seat_suspension.element.damping_n_s_per_m"
range = [200.0, 4000.0]
scale = "log"
initial = 600.0
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
[[constraint]]
element = "seat_suspension"
metric = "compression_std_m"
max = 0.005
"#,
        vehicle()
    );
    let f = s.file("opt.toml", &text);
    let r = json(&ridelab(&["study", &f, "--json"]));
    let best = &r["best"];
    // The start (15000 N/m, 600 N s/m) travels too far; softer and more damped
    // designs ride better: the best lies on the travel limit.
    let limit = 0.005;
    let travel = best["constraints"]["seat_suspension.compression_std_m"].as_f64().unwrap();
    assert!((0.95 * limit..=limit).contains(&travel), "the constraint is active at the best: {best}");
    let start = r["points"][0]["elements"]["seat_suspension"]["compression_std_m"].as_f64().unwrap();
    assert!(start > limit, "the start is infeasible: {start}");
    assert!(r["optimiser"].as_str().unwrap().starts_with("COBYLA"));
    let sens = text
        .replace("kind = \"optimise\"", "kind = \"sensitivity\"\nsamples = 8")
        .replace("max_runs = 30\n", "")
        .replace("initial = 15000.0\n", "")
        .replace("initial = 600.0\n", "");
    let sens = sens.split("[[constraint]]").next().unwrap().to_string();
    let f = s.file("sens.toml", &sens);
    let r = json(&ridelab(&["study", &f, "--json"]));
    assert_eq!(r["points"].as_array().unwrap().len(), 8 * (2 + 2));
    let idx = r["indices"].as_object().unwrap();
    assert_eq!(idx.len(), 2);
    for v in idx.values() {
        assert!(v["total"].as_f64().unwrap().is_finite() && v["total_conf"].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn bad_study_files_name_the_file_the_key_and_the_reason() {
    let s = Scratch::new("bad");
    let base = sweep();
    let cases: [(&str, String, &str); 7] = [
        (
            "kind",
            base.replace("kind = \"sweep\"", "kind = \"anneal\""),
            "study.kind: unknown variant `anneal`",
        ),
        (
            "path",
            base.replace("seat_suspension.element", "seat_suspenson.element"),
            "parameter[0].path: parameter path",
        ),
        ("type", base.replace("[8000.0, 15000.0, 30000.0]", "[\"stiff\"]"), "holds a number, got a string"),
        (
            "range",
            base.replace("kind = \"sweep\"", "kind = \"sensitivity\"")
                .replace("values = [8000.0, 15000.0, 30000.0]", "range = [5.0, 5.0]"),
            "parameter[0].range: [5, 5] is empty",
        ),
        (
            "response",
            base.replace("response = \"seat_heave\"", "response = \"seat\""),
            "objective[0]: no response `seat`",
        ),
        (
            "metric",
            base.replace("metric = \"weighted_rms\"", "metric = \"a_w\""),
            "objective[0]: unknown metric `a_w`",
        ),
        ("key", base.replace("[run]", "[run]\nduration = 3"), "run.duration: unknown field `duration`"),
    ];
    for (name, text, want) in cases {
        let f = s.file(&format!("{name}.toml"), &text);
        let out = s.path(&format!("out-{name}"));
        let o = ridelab(&["study", &f, "--out", &out]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&f) && err.contains(want), "{name}: wanted `{want}` and the file: {err}");
        assert!(!Path::new(&out).exists(), "{name}: bad input wrote {out}");
    }
}

/// A sweep whose points all break its constraint names no best point and
/// says why, in the JSON's `note` and the text (it printed the table and
/// nothing else, as if no constraint had been asked for).
#[test]
fn a_sweep_without_a_feasible_point_says_so() {
    let s = Scratch::new("infeasible");
    let text = format!(
        "{}[[constraint]]\nelement = \"seat_suspension\"\nmetric = \"compression_std_m\"\nmax = 1e-9\n",
        sweep()
    );
    let f = s.file("sweep.toml", &text);
    let r = json(&ridelab(&["study", &f, "--json"]));
    assert!(r["best"].is_null(), "{}", r["best"]);
    let expected = "no feasible point: of 6 points, 6 outside the constraints (seat_suspension.compression_std_m: 6 above its max 0.000000001)";
    assert_eq!(r["note"].as_str(), Some(expected));
    let o = ridelab(&["study", &f]);
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("note: {expected}")));
}

/// A study's points carry the plausibility warnings of their runs (they
/// reached only `simulate`): each point's `warnings`, and one line for the
/// study on stderr and in `plausibility_warning` naming the field and the
/// points, however many points warn.
#[test]
fn a_study_reaching_an_implausible_value_warns_once_naming_the_field_and_points() {
    let s = Scratch::new("plausible");
    let study = format!(
        r#"[study]
kind = "sweep"
vehicle = "{}"
[run]
duration_s = 2.0
settle_s = 1.0
sample_rate_hz = 256.0
accuracy_check = "off"
[[parameter]]
path = "run.speed_m_per_s"
values = [3.0, 500.0, 1000.0]
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
"#,
        vehicle()
    );
    let file = s.file("study.toml", &study);
    let o = ridelab(&["study", &file, "--json"]);
    let doc = json(&o);
    let points = doc["points"].as_array().unwrap();
    assert!(points[0].get("warnings").is_none(), "{}", points[0]);
    for p in &points[1..] {
        let w = p["warnings"].as_array().unwrap();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].as_str().unwrap().starts_with("run: `speed_m_per_s` = "), "{w:?}");
    }
    let want = "2 of 3 points have parameters outside their plausible ranges: run: `speed_m_per_s` in points 1, 2; the runs went on with them";
    assert!(
        doc["plausibility_warning"].as_str().unwrap().starts_with(want),
        "{}",
        doc["plausibility_warning"]
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(stderr.matches("warning: ").count(), 1, "{stderr}");
    assert!(stderr.contains(&format!("warning: {want}")), "{stderr}");
}
