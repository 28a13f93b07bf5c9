//! The README runs (issue 16, item 7): every `ridelab` command in the
//! README's `sh` blocks (the main job, given there as `cargo run --release
//! -p ridelab-cli -- compare`, and the tour) is run, in order, by the
//! binary under test, from a scratch directory that holds a copy of
//! `examples/` (the inputs the README uses). Each must succeed without a
//! panic; `> FILE` redirects its output as a shell would. The `cargo` build,
//! test and bench commands and the Python peers are not `ridelab` commands
//! and are run by CI itself or documented as benchmarks.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The main job's spelling in the README.
const CARGO_RUN: &str = "cargo run --release -p ridelab-cli -- ";

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `ridelab` commands of the README's `sh` blocks (without `ridelab`),
/// in order, comments removed.
fn commands(readme: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        // A comment starts at a `#` after whitespace.
        let code = match t.find(" #") {
            Some(i) => t[..i].trim(),
            None => t,
        };
        if let Some(rest) = code.strip_prefix("ridelab ") {
            out.push(rest.to_string());
        } else if let Some(rest) = code.strip_prefix(CARGO_RUN) {
            out.push(rest.to_string());
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn every_ridelab_command_of_the_readme_runs() {
    let readme = std::fs::read_to_string(repo().join("README.md")).expect("README.md");
    let cmds = commands(&readme);
    // The ones the README is about must be among them (the extraction works).
    for needle in [
        "compare",
        "simulate --mount hpi --out run1",
        "modes --mount hpi --linearise-at run1",
        "evaluate examples/meas.csv",
    ] {
        assert!(
            cmds.iter().any(|c| c.starts_with(needle)),
            "no README command starts with `{needle}`: {cmds:?}"
        );
    }
    let dir = std::env::temp_dir().join(format!("ridelab-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&repo().join("examples"), &dir.join("examples"));
    let mut failures = Vec::new();
    for cmd in &cmds {
        let words: Vec<&str> = cmd.split_whitespace().collect();
        let (args, redirect) = match words.iter().position(|w| *w == ">") {
            Some(i) => (&words[..i], words.get(i + 1).copied()),
            None => (&words[..], None),
        };
        let out =
            Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).current_dir(&dir).output().expect("spawn");
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() || stderr.contains("panicked") {
            failures.push(format!("ridelab {cmd}: exit {:?}\n{stderr}", out.status.code()));
            continue;
        }
        if let Some(file) = redirect {
            std::fs::write(dir.join(file), &out.stdout).unwrap();
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} of {} README commands failed:\n{}",
        failures.len(),
        cmds.len(),
        failures.join("\n")
    );
}

#[test]
fn the_extraction_reads_sh_blocks_only_and_drops_comments() {
    let text = "```sh\nridelab simulate --json   # a comment\ncargo build\n```\n```\nridelab not-run\n```\n```sh\ncargo run --release -p ridelab-cli -- compare # main\n```\n";
    assert_eq!(commands(text), ["simulate --json", "compare"]);
}
