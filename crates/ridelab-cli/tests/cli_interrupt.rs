//! Ctrl-C in `ridelab compare`: the process exits with 130, writes
//! comparison.json and report.html marked incomplete with the interrupted
//! mounts listed, and leaves no file that looks complete.
#![cfg(unix)]

use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn sigint_during_compare_keeps_finished_mounts_and_marks_the_rest() {
    let dir = std::env::temp_dir().join(format!("ridelab-cli-interrupt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // Long enough (3600 s simulated per mount; a release build runs 600 s of
    // both mounts in under 3 s) that the runs are still going; uncalibrated,
    // so that the signal finds the mounts running, not the calibration.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args([
            "compare",
            "--mounts",
            "tri,hpi",
            "--duration",
            "3600",
            "--threads",
            "1",
            "--no-calibrate",
            "--out",
        ])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start ridelab");
    std::thread::sleep(Duration::from_secs(3));
    assert!(child.try_wait().unwrap().is_none(), "compare ended before the signal");
    // SAFETY: sending SIGINT to the child we started; kill has no memory effects.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(rc, 0, "kill(SIGINT)");
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "compare did not stop after SIGINT");
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(130), "exit status {status:?}; stderr: {stderr}");
    assert!(stderr.contains("interrupted by Ctrl-C"), "{stderr}");

    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("comparison.json")).expect("comparison.json"))
            .unwrap();
    assert_eq!(doc["complete"], Value::Bool(false));
    assert_eq!(doc["interrupted_by"], "Ctrl-C (SIGINT)");
    let interrupted: Vec<&str> =
        doc["interrupted"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert!(!interrupted.is_empty(), "{doc}");
    // Every mount is either finished, failed or interrupted, exactly once.
    for m in ["tri", "hpi"] {
        let n = [doc["mounts"].get(m).is_some(), doc["failed"].get(m).is_some(), interrupted.contains(&m)]
            .iter()
            .filter(|b| **b)
            .count();
        assert_eq!(n, 1, "mount {m}: {doc}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    assert!(html.contains("Incomplete") && html.contains("Interrupted (Ctrl-C)"), "report not marked");
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".partial"), "left behind: {name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
