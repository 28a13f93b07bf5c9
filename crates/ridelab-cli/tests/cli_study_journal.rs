//! `ridelab study --resume` after a kill (issue 31, item 1): the journal
//! `points.jsonl` cut at a byte (a kill during a write: 3 whole lines and
//! half of the 4th, then seeded offsets), resumed twice, holds exactly the
//! points of the uninterrupted run, `study merge` reads it, and the
//! summary is the uninterrupted one; a real `kill -9` of a running study,
//! resumed, gives the same. The oracle is the uninterrupted run of the same
//! study.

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
        let d = std::env::temp_dir().join(format!("ridelab-journal-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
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

/// The journal's points, sorted by index (each line parsed).
fn points(dir: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("points.jsonl")).unwrap();
    assert!(text.ends_with('\n'), "the journal ends in a whole line");
    let mut v: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    v.sort_by_key(|p| p["index"].as_u64().unwrap());
    v
}

/// A copy of the uninterrupted --out folder with its journal cut at `cut` bytes.
fn cut_copy(s: &Scratch, full: &Path, name: &str, cut: usize) -> String {
    let d = s.path(name);
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    std::fs::copy(full.join("study.toml"), d.join("study.toml")).unwrap();
    let bytes = std::fs::read(full.join("points.jsonl")).unwrap();
    std::fs::write(d.join("points.jsonl"), &bytes[..cut]).unwrap();
    d.display().to_string()
}

/// The report without the fields that name the run's folder.
fn summary(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("study");
    v
}

#[test]
fn resume_after_a_kill_cuts_the_torn_line_and_gives_the_uninterrupted_points() {
    let s = Scratch::new("resume");
    let f = s.path("sweep.toml");
    std::fs::write(&f, sweep()).unwrap();
    let f = f.display().to_string();
    let full = s.path("full");
    let whole = json(&ridelab(&["study", &f, "--json", "--out", &full.display().to_string()]));
    let expected = points(&full);
    assert_eq!(expected.len(), 6);
    let bytes = std::fs::read(full.join("points.jsonl")).unwrap();
    let ends: Vec<usize> =
        bytes.iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i + 1).collect();

    // The issue's case (3 whole lines and half of the 4th), then seeded
    // offsets (a fixed linear congruential sequence), each resumed twice.
    let mut cuts = vec![ends[2] + (ends[3] - ends[2]) / 2];
    let mut x: u64 = 31;
    for _ in 0..4 {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        cuts.push((x >> 33) as usize % bytes.len());
    }
    for cut in cuts {
        let d = cut_copy(&s, &full, "cut", cut);
        let torn = !bytes[..cut].is_empty() && bytes[cut - 1] != b'\n';
        // `merge` only reads: it notes the torn line, leaves it out, refuses
        // the missing points and leaves the file as it was.
        let o = ridelab(&["study", "merge", &d]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "cut at {cut}: {stderr}");
        assert!(stderr.contains("points missing"), "cut at {cut}: {stderr}");
        assert_eq!(
            stderr.contains("is cut short") && stderr.contains("left out"),
            torn,
            "cut at {cut}: {stderr}"
        );
        assert_eq!(std::fs::read(Path::new(&d).join("points.jsonl")).unwrap(), bytes[..cut], "cut at {cut}");
        let o = ridelab(&["study", &f, "--json", "--out", &d, "--resume"]);
        let first = json(&o);
        assert_eq!(first["points"], whole["points"], "cut at {cut}: first resume");
        let again = json(&ridelab(&["study", &f, "--json", "--out", &d, "--resume"]));
        assert_eq!(summary(again), summary(whole.clone()), "cut at {cut}: second resume");
        assert_eq!(points(Path::new(&d)), expected, "cut at {cut}: no point lost, none run twice");
        let merged = json(&ridelab(&["study", "merge", &d, "--json"]));
        assert_eq!(merged["points"], whole["points"], "cut at {cut}: merge");
        // The first resume said what it cut off.
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(stderr.contains("is cut short"), torn, "cut at {cut}: {stderr}");
    }
}

/// A real `kill -9` while points are being written (the study's points on
/// one thread, the kill once two lines are in the journal), then `--resume`:
/// the same points as the uninterrupted run. Where the kill lands varies
/// from run to run; the assertion holds wherever it lands.
#[test]
fn a_study_killed_with_sigkill_resumes_to_the_uninterrupted_points() {
    let s = Scratch::new("sigkill");
    let f = s.path("sweep.toml");
    std::fs::write(&f, sweep()).unwrap();
    let f = f.display().to_string();
    let full = s.path("full");
    let whole =
        json(&ridelab(&["study", &f, "--json", "--threads", "1", "--out", &full.display().to_string()]));
    let killed = s.path("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["study", &f, "--threads", "1", "--out", &killed.display().to_string()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let journal = killed.join("points.jsonl");
    let start = std::time::Instant::now();
    while std::fs::read(&journal).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count()) < 2 {
        assert!(start.elapsed().as_secs() < 120, "the study wrote no points");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let k = killed.display().to_string();
    let resumed = json(&ridelab(&["study", &f, "--json", "--out", &k, "--resume"]));
    assert_eq!(resumed["points"], whole["points"]);
    assert_eq!(points(&killed), points(&full));
}

/// A point's text may hold any character (a failed point's error, a
/// connection's name); a kill can cut the last line inside one. That is a
/// torn line like any other: cut off, its point run again, the other lines
/// read (the journal is not refused as "not UTF-8").
#[test]
fn a_line_torn_inside_a_character_is_cut_off_like_any_other() {
    let s = Scratch::new("utf8");
    let f = s.path("sweep.toml");
    std::fs::write(&f, sweep()).unwrap();
    let f = f.display().to_string();
    let full = s.path("full");
    let whole = json(&ridelab(&["study", &f, "--json", "--out", &full.display().to_string()]));
    let text = std::fs::read_to_string(full.join("points.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // The second line as a failed point whose error reads "über", cut after
    // the first byte of the "ü".
    let failed = lines[1].replace(r#""status":"ok""#, r#""status":"failed: über""#);
    let cut = failed.find('ü').unwrap() + 1;
    let d = s.path("cut");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::copy(full.join("study.toml"), d.join("study.toml")).unwrap();
    let mut bytes = format!("{}\n", lines[0]).into_bytes();
    bytes.extend_from_slice(&failed.as_bytes()[..cut]);
    std::fs::write(d.join("points.jsonl"), &bytes).unwrap();
    let d = d.display().to_string();
    let resumed = json(&ridelab(&["study", &f, "--json", "--out", &d, "--resume"]));
    assert_eq!(resumed["points"], whole["points"]);
    assert_eq!(points(Path::new(&d)), points(&full));
}

/// A write that fails (here the file-size limit with SIGXFSZ ignored, so
/// that the write returns an error, as on a full disk) stops the study with
/// exit code 1 and a message naming the journal; the partial line is cut
/// back off and nothing more is appended, so the journal holds whole points
/// only, and `--resume` (without the limit) completes the study.
#[test]
fn a_failed_write_leaves_whole_points_only_and_resume_completes_the_study() {
    let s = Scratch::new("efbig");
    let f = s.path("sweep.toml");
    std::fs::write(&f, sweep()).unwrap();
    let f = f.display().to_string();
    let full = s.path("full");
    let whole = json(&ridelab(&["study", &f, "--json", "--out", &full.display().to_string()]));
    let d = s.path("limited").display().to_string();
    let o = Command::new("sh")
        .args(["-c", r#"trap '' XFSZ; ulimit -f 8; exec "$0" "$@""#])
        .arg(env!("CARGO_BIN_EXE_ridelab"))
        .args(["study", &f, "--out", &d])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("points.jsonl: cannot write: File too large"), "{stderr}");
    assert!(stderr.contains("the points written so far are kept (--resume continues)"), "{stderr}");
    let kept = points(Path::new(&d));
    assert!(!kept.is_empty() && kept.len() < 6, "{} whole points kept", kept.len());
    let resumed = json(&ridelab(&["study", &f, "--json", "--out", &d, "--resume"]));
    assert_eq!(resumed["points"], whole["points"]);
    assert_eq!(points(Path::new(&d)), points(&full));
}
