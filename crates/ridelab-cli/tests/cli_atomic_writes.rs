//! Files ridelab writes whole are written atomically (ridelab-io's
//! `write_atomic`): a run killed while it writes one leaves the file as it
//! was, never a part of the new one. The kill is the file-size limit
//! (`ulimit -f`: SIGXFSZ once a file passes 1 KiB), so it lands inside the
//! write, every time.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn evaluate_psd_killed_while_written_keeps_the_old_file() {
    let dir = std::env::temp_dir().join(format!("ridelab-atomic-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad-input/signal.csv");
    std::fs::copy(&data, dir.join("signal.csv")).unwrap();
    // The whole PSD file is several KiB (so the limit cuts it).
    let o = Command::new(env!("CARGO_BIN_EXE_ridelab"))
        .args(["evaluate", "signal.csv", "--channel", "az=seat:z", "--psd", "whole.csv"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::metadata(dir.join("whole.csv")).unwrap().len() > 4096);
    std::fs::write(dir.join("psd.csv"), "old\n").unwrap();
    let o = Command::new("sh")
        .args(["-c", r#"ulimit -f 2; exec "$0" "$@""#])
        .arg(env!("CARGO_BIN_EXE_ridelab"))
        .args(["evaluate", "signal.csv", "--channel", "az=seat:z", "--psd", "psd.csv"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(!o.status.success(), "the size limit stops the write");
    assert_eq!(std::fs::read_to_string(dir.join("psd.csv")).unwrap(), "old\n", "the old file, untouched");
    std::fs::remove_dir_all(&dir).ok();
}
