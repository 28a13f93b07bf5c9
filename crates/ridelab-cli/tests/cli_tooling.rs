//! What people expect of a CLI (issue 37): shell completions and man pages
//! generated from the parser, `--json` on `terrain` and `preset list`, and
//! `study --help` listing every built-in study.

use std::path::PathBuf;
use std::process::{Command, Output};

fn ridelab(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_ridelab")).args(args).output().expect("spawn ridelab");
    assert!(
        out.status.success(),
        "ridelab {args:?}: exit {:?}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Every subcommand's name, from `ridelab --help`'s command list.
fn subcommands() -> Vec<String> {
    let help = String::from_utf8(ridelab(&["--help"]).stdout).unwrap();
    let list = help.split("Commands:").nth(1).expect("a command list").split("Options:").next().unwrap();
    let names: Vec<String> = list
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(String::from)
        .collect();
    assert!(names.len() >= 12 && names.iter().any(|n| n == "simulate"), "{names:?}");
    names
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ridelab-tooling-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The completion scripts of bash, zsh and fish name every subcommand.
#[test]
fn completions_name_every_subcommand() {
    let names = subcommands();
    for shell in ["bash", "zsh", "fish"] {
        let script = String::from_utf8(ridelab(&["completions", shell]).stdout).unwrap();
        for n in &names {
            assert!(script.contains(n.as_str()), "{shell} completions lack `{n}`");
        }
    }
    let bad = Command::new(env!("CARGO_BIN_EXE_ridelab")).args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

/// `man` prints ridelab(1); `man --out DIR` writes one page per subcommand,
/// each with its NAME section.
#[test]
fn man_pages_cover_every_subcommand() {
    let page = String::from_utf8(ridelab(&["man"]).stdout).unwrap();
    assert!(page.contains(".TH ridelab 1") && page.contains(".SH NAME"), "{page}");
    let dir = scratch("man");
    ridelab(&["man", "--out", dir.to_str().unwrap()]);
    for n in subcommands() {
        let p = dir.join(format!("ridelab-{n}.1"));
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let name_line = text.split(".SH NAME\n").nth(1).and_then(|t| t.lines().next()).unwrap_or_default();
        assert!(name_line.starts_with(&format!("ridelab\\-{}", n.replace('-', "\\-"))), "{n}: {name_line}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `preset list --json` lists the same presets as the text listing, with
/// their mounts and seats.
#[test]
fn preset_list_json_matches_the_text_listing() {
    let text = String::from_utf8(ridelab(&["preset", "list"]).stdout).unwrap();
    let json: serde_json::Value =
        serde_json::from_slice(&ridelab(&["preset", "list", "--json"]).stdout).unwrap();
    let list = json.as_array().unwrap();
    assert_eq!(list.len(), text.lines().count());
    for (entry, line) in list.iter().zip(text.lines()) {
        let name = entry["name"].as_str().unwrap();
        assert!(line.starts_with(&format!("{name}\t")), "{line}");
        let mounts: Vec<&str> =
            entry["mounts"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
        assert!(line.ends_with(&format!("mounts: {}", mounts.join(", "))), "{line}");
    }
    let jiao = list.iter().find(|e| e["name"] == "jiao2020").unwrap();
    assert_eq!(jiao["mounts"], serde_json::json!(["tri", "pi", "hi", "ahi", "hpi"]));
    assert!(jiao["seats"].as_array().unwrap().iter().any(|s| s == "suspension"));
}

/// `terrain --json` describes the file it wrote: as many samples as the CSV
/// has rows, its first and last x, and with `--check` the same check as the
/// text (the r.m.s. of each track about its mean equals the CSV's).
#[test]
fn terrain_json_describes_the_written_profile() {
    let dir = scratch("terrain");
    let out = dir.join("t.csv");
    let o = ridelab(&["terrain", "--length", "40", "--out", out.to_str().unwrap(), "--check", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<f64>> =
        csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(json["samples"].as_u64().unwrap() as usize, rows.len());
    assert_eq!(json["x_first_m"].as_f64().unwrap(), rows[0][0]);
    assert_eq!(json["x_last_m"].as_f64().unwrap(), rows[rows.len() - 1][0]);
    let n = rows.len() as f64;
    let rms = |c: usize| {
        let mean = rows.iter().map(|r| r[c]).sum::<f64>() / n;
        (rows.iter().map(|r| (r[c] - mean).powi(2)).sum::<f64>() / n).sqrt()
    };
    let check = &json["check"];
    for (track, col) in [("left", 1), ("right", 2)] {
        let got = check["rms_m"][track].as_f64().unwrap();
        assert!((got - rms(col)).abs() <= 1e-9 * rms(col), "{track}: {got} vs {}", rms(col));
    }
    assert!(!check["bands"]["left"].as_array().unwrap().is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

/// `study --help` lists every built-in study by name.
#[test]
fn study_help_lists_every_builtin_study() {
    let help = String::from_utf8(ridelab(&["study", "--help"]).stdout).unwrap();
    for name in ridelab_study::design::builtin::names() {
        assert!(help.contains(&format!("{name}: ")), "study --help lacks `{name}`:\n{help}");
    }
}

/// A newcomer finds a command's code in one step from its name, and
/// ARCHITECTURE.md's map matches the folders: every subcommand has its file
/// `crates/ridelab-cli/src/cmd/<name>.rs` (`-` as `_`), and every workflow
/// folder of `crates/ridelab-study/src/` and every file in it is named in
/// ARCHITECTURE.md.
#[test]
fn every_command_has_its_file_and_the_map_names_every_workflow_file() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    for n in subcommands() {
        let file = root.join(format!("crates/ridelab-cli/src/cmd/{}.rs", n.replace('-', "_")));
        assert!(file.is_file(), "`ridelab {n}` has no {}", file.display());
    }
    let map = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let src = root.join("crates/ridelab-study/src");
    let mut folders = 0;
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        if !path.is_dir() {
            continue;
        }
        folders += 1;
        let folder = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            map.contains(&format!("`{folder}/`")),
            "ARCHITECTURE.md does not name the folder `{folder}/`"
        );
        for file in std::fs::read_dir(&path).unwrap() {
            let name = file.unwrap().file_name().to_string_lossy().into_owned();
            let module = name.trim_end_matches(".rs");
            let named = if name == "mod.rs" {
                map.contains(&format!("study::{folder}"))
            } else {
                map.contains(&format!("`{name}`")) || map.contains(&format!("`{module}`"))
            };
            assert!(named, "ARCHITECTURE.md does not name {folder}/{name}");
        }
    }
    assert!(folders >= 8, "{folders} workflow folders");
}
