//! A study's journal (`points.jsonl`) after a kill at any byte: resumed
//! (once, or again after a second kill during the resumed run), it holds
//! exactly the points of the uninterrupted run and the study's summary is
//! the uninterrupted one, value for value; `merge` reads it. A whole line
//! that is not a point, a point recorded twice and another study's points
//! are errors naming the file and the line, never dropped; a resumed
//! optimisation that does not replay its journal is refused.
//!
//! The oracle is the same study run uninterrupted (a point depends only on
//! the study and its index, so an interrupted and resumed run must give the
//! same values bit for bit).

use rand::{RngExt, SeedableRng};
use ridelab_study::design::journal::{self, JournalError, PointJournal};
use ridelab_study::design::spec::StudyFile;
use ridelab_study::design::{self, Point, RunOptions, Study, StudyError, StudyReport};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn vehicle() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/cab_chassis.toml")
}

fn sweep(stiffness: &str) -> Study {
    let text = format!(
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
values = {stiffness}
[[parameter]]
path = "mounts.variants.soft.elements.*.damping_n_s_per_m"
values = [500.0, 2000.0]
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
"#,
        vehicle().display()
    );
    let file = StudyFile::from_toml_str(&text, Path::new("sweep.toml")).unwrap();
    Study::new(file, "sweep.toml").unwrap()
}

struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("ridelab-journal-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// What `ridelab study --out` does with its journal: a new one, or on
/// resume the recorded points read, checked and the torn tail cut off
/// before the first new point is appended.
fn run_into(study: &Study, path: &Path, resume: bool) -> Result<StudyReport, String> {
    let (done, j) = if resume {
        let r = journal::read(path).map_err(|e| e.to_string())?;
        journal::check(study, path, &r).map_err(|e| e.to_string())?;
        let j = PointJournal::resume(path, &r).map_err(|e| e.to_string())?;
        (r.into_points(), j)
    } else {
        (Vec::new(), PointJournal::create(path).map_err(|e| e.to_string())?)
    };
    let j = Mutex::new(j);
    let cb = |p: &Point| j.lock().unwrap().append(p).unwrap();
    design::run(study, &RunOptions { done, on_point: Some(&cb), ..Default::default() })
        .map_err(|e| e.to_string())
}

fn sorted(mut points: Vec<Point>) -> Vec<Point> {
    points.sort_by_key(|p| p.index);
    points
}

/// The byte offset after `n` whole lines and `frac` of the next one.
fn into_line(bytes: &[u8], n: usize, frac: f64) -> usize {
    let ends: Vec<usize> =
        bytes.iter().enumerate().filter(|(_, &b)| b == b'\n').map(|(i, _)| i + 1).collect();
    let start = if n == 0 { 0 } else { ends[n - 1] };
    start + ((ends[n] - start) as f64 * frac) as usize
}

#[test]
fn a_journal_killed_at_random_bytes_resumes_to_the_uninterrupted_points() {
    let s = Scratch::new("kill");
    let study = sweep("[8000.0, 15000.0, 30000.0]");
    let full_path = s.0.join("full.jsonl");
    let whole = run_into(&study, &full_path, false).unwrap();
    assert!(whole.complete);
    let full = std::fs::read(&full_path).unwrap();
    let expected = sorted(journal::read(&full_path).unwrap().into_points());
    assert_eq!(expected, whole.points, "the journal holds the run's points");
    assert_eq!(expected.len(), 6);

    // The issue's case first (3 whole lines and half of the 4th, resumed
    // twice), then seeded random offsets; every third is killed again
    // during the resumed run.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let mut cuts = vec![(into_line(&full, 3, 0.5), true)];
    cuts.extend((0..24).map(|k| (rng.random_range(0..=full.len()), k % 3 == 0)));
    for (cut, again) in cuts {
        let p = s.0.join("cut.jsonl");
        std::fs::write(&p, &full[..cut]).unwrap();
        let first = run_into(&study, &p, true).unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert_eq!(first.points, whole.points, "cut at {cut}: the resumed run's points");
        if again {
            // A second kill, at a random byte of the repaired and continued journal.
            let now = std::fs::read(&p).unwrap();
            let second = rng.random_range(0..=now.len());
            std::fs::write(&p, &now[..second]).unwrap();
        }
        let last = run_into(&study, &p, true).unwrap_or_else(|e| panic!("cut at {cut}, resumed again: {e}"));
        let recorded = journal::read(&p).unwrap();
        assert_eq!(recorded.torn, None, "cut at {cut}");
        assert_eq!(sorted(recorded.into_points()), expected, "cut at {cut}: the journal's points");
        // The summary, value for value (best point, objective, completeness).
        assert_eq!(
            serde_json::to_value(&last).unwrap(),
            serde_json::to_value(&whole).unwrap(),
            "cut at {cut}"
        );
        let merged = design::merge(&study, vec![journal::read(&p).unwrap().into_points()]).unwrap();
        assert_eq!(merged.points, whole.points, "cut at {cut}: merge");
    }
}

#[test]
fn a_whole_line_that_is_not_a_point_is_an_error_naming_the_file_and_line() {
    let s = Scratch::new("bad");
    let study = sweep("[8000.0]");
    let p = s.0.join("points.jsonl");
    run_into(&study, &p, false).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // A torn line continued by a whole point (what resuming used to leave) is a whole line.
    let glued = format!("{}\n{}{}\n", lines[0], &lines[1][..40], lines[1]);
    std::fs::write(&p, &glued).unwrap();
    let e = journal::read(&p).unwrap_err();
    assert!(matches!(e, JournalError::NotAPoint { line: 2, .. }), "{e}");
    assert!(e.to_string().starts_with(&format!("{}: line 2, column ", p.display())), "{e}");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), glued, "nothing cut");
    assert!(run_into(&study, &p, true).is_err());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), glued, "resume refuses and cuts nothing");

    // A point recorded twice.
    std::fs::write(&p, format!("{}\n{}\n{}\n", lines[0], lines[1], lines[0])).unwrap();
    let e = journal::read(&p).unwrap_err();
    // The points are written as they finish (in parallel): line 1 holds either one.
    let first: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    let first_index = first["index"].as_u64().expect("a point's index") as usize;
    assert!(matches!(e, JournalError::Twice { line: 3, first: 1, index, .. } if index == first_index), "{e}");

    // Another study's points (other parameter values at the same index).
    std::fs::write(&p, format!("{}\n", lines[1])).unwrap();
    let other = sweep("[9000.0]");
    let r = journal::read(&p).unwrap();
    let e = journal::check(&other, &p, &r).unwrap_err();
    assert!(matches!(e, JournalError::Foreign { line: 1, .. }), "{e}");
    assert!(e.to_string().contains("another study's points"), "{e}");
}

/// An optimisation's points are not known in advance: a recorded point
/// that the optimiser does not ask for at its index (another study's
/// journal) is refused when it is replayed, not taken for the one asked for.
#[test]
fn a_resumed_optimisation_refuses_points_it_did_not_ask_for() {
    let s = Scratch::new("opt");
    let text = |initial: f64| {
        format!(
            r#"[study]
kind = "optimise"
vehicle = "{}"
mount = "soft"
max_runs = 3
[run]
duration_s = 3.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
range = [8000.0, 30000.0]
initial = {initial}
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
"#,
            vehicle().display()
        )
    };
    let study =
        |t: String| Study::new(StudyFile::from_toml_str(&t, Path::new("o.toml")).unwrap(), "o.toml").unwrap();
    let a = study(text(10000.0));
    let p = s.0.join("points.jsonl");
    let whole = run_into(&a, &p, false).unwrap();
    // The same study resumed replays every point without a run.
    let resumed = run_into(&a, &p, true).unwrap();
    assert_eq!(resumed.points, whole.points);
    let b = study(text(20000.0));
    let e = design::run(&b, &RunOptions { done: whole.points.clone(), ..Default::default() }).unwrap_err();
    assert!(matches!(e, StudyError::Replayed { index: 0 }), "{e}");
}

/// `merge` (also the Python package's summary of gathered points) names the
/// point it finds twice, and whether in one shard or in two.
#[test]
fn merge_names_a_point_found_twice() {
    let study = sweep("[8000.0]");
    let points = design::run(&study, &RunOptions::default()).unwrap().points;
    let e = design::merge(&study, vec![points.clone(), points.clone()]).unwrap_err();
    assert_eq!(e.to_string(), "point 0 is in two shards (shards 1 and 2)");
    let twice = vec![points[1].clone(), points[0].clone(), points[1].clone()];
    let e = design::merge(&study, vec![twice]).unwrap_err();
    assert_eq!(e.to_string(), "point 1 is twice in shard 1");
}

/// A fit resumed from its own journal replays every recorded point without
/// running one and gives the same report; a fit that starts elsewhere
/// refuses that journal instead of running its points again under the
/// recorded indices (which recorded a point twice).
#[test]
fn a_resumed_fit_replays_its_own_journal_and_refuses_another() {
    let text = |initial: f64| {
        format!(
            r#"[study]
kind = "fit"
vehicle = "{}"
mount = "soft"
max_runs = 4
[run]
duration_s = 3.0
settle_s = 1.0
sample_rate_hz = 256.0
speed_m_per_s = 3.0
[[parameter]]
path = "connection.seat_suspension.element.stiffness_n_per_m"
range = [6000.0, 30000.0]
initial = {initial}
[[objective]]
response = "seat_heave"
metric = "weighted_rms"
target = 0.5
"#,
            vehicle().display()
        )
    };
    let study =
        |t: String| Study::new(StudyFile::from_toml_str(&t, Path::new("f.toml")).unwrap(), "f.toml").unwrap();
    let a = study(text(20000.0));
    let whole = design::run(&a, &RunOptions::default()).unwrap();
    assert!(whole.points.len() >= 2, "{} points", whole.points.len());
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let cb = |_: &Point| {
        ran.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    };
    let opts = RunOptions { done: whole.points.clone(), on_point: Some(&cb), ..Default::default() };
    let resumed = design::run(&a, &opts).unwrap();
    assert_eq!(ran.into_inner(), 0, "no point run again");
    assert_eq!(serde_json::to_value(&resumed).unwrap(), serde_json::to_value(&whole).unwrap());
    let b = study(text(10000.0));
    let e = design::run(&b, &RunOptions { done: whole.points.clone(), ..Default::default() }).unwrap_err();
    assert!(matches!(e, StudyError::Replayed { index: 0 }), "{e}");
}
