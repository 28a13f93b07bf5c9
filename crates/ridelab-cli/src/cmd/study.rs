//! `ridelab study FILE.toml`: a design study (sweep, sensitivity,
//! optimisation) over any value of the vehicle file or the run
//! ([`ridelab_study::design`]); `ridelab study merge DIR...`: the points of
//! its shards as one study.
//!
//! `--out DIR` gets `study.toml` (the study as read, its vehicle path made
//! absolute), `points.jsonl` (one JSON object per finished point, each
//! appended as one line in a single write as it finishes, in the order they
//! finish, synced to disk at most a second apart and at the end; pandas
//! reads it with `read_json(path, lines=True)`, polars with `read_ndjson`;
//! [`design::journal`]) and, at the end,
//! `study.json` (what `--json` prints), `report.html` and its figures.
//! `--resume` continues a study in its `--out` folder without running a
//! point twice: a torn last line (a kill during a write) is cut off the
//! file and its point runs again; any other line that is not one of the
//! study's points is an error naming the file and the line.

use anyhow::Context;
use ridelab_study::design::journal::{self, PointJournal, RecordedPoints};
use ridelab_study::design::spec::StudyFile;
use ridelab_study::design::{self, Point, RunOptions, Study, StudyError, StudyReport};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::Mutex;

/// Arguments of `ridelab study`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// `merge DIR...`: one study from its shards' --out folders.
    #[command(subcommand)]
    merge: Option<MergeCommand>,
    /// The study file (TOML; docs/studies.md).
    #[arg(value_name = "FILE.toml", conflicts_with = "builtin")]
    file: Option<PathBuf>,
    // A built-in study instead of a file; the help lists them all.
    #[arg(long, value_name = "NAME", help = "A built-in study instead of a file", long_help = builtin_help())]
    builtin: Option<String>,
    /// With --builtin: print its study file instead of running it.
    #[arg(long, requires = "builtin")]
    export: bool,
    /// Print the study's result as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Write study.toml, points.jsonl (each point as it finishes), study.json and
    /// report.html (with its figures) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Points do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Continue the study in --out DIR: its finished points are kept, not run again (a torn
    /// last line of points.jsonl, from a kill, is cut off and its point run again).
    #[arg(long, requires = "out")]
    resume: bool,
    /// Run the K-th of N slices of the points (1-based; points i with i mod N = K-1),
    /// e.g. from a Slurm job array: --shard $((SLURM_ARRAY_TASK_ID+1))/32.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
}

/// `ridelab study merge`.
#[derive(clap::Subcommand)]
enum MergeCommand {
    /// Merge the --out folders of a study's shards; refuses a missing or duplicated point.
    Merge {
        /// The shards' --out folders.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Print the merged result as JSON (as `study --json` does).
        #[arg(long)]
        json: bool,
        /// Also write the merged study.json into DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

/// `--builtin`'s long help: every built-in study with its summary.
fn builtin_help() -> String {
    let mut help =
        String::from("A built-in study instead of a file (`--builtin NAME --export` prints its file):");
    for name in ridelab_study::design::builtin::names() {
        let summary = ridelab_study::design::builtin::summary(name).unwrap_or_default();
        help.push_str(&format!("\n  {name}: {summary}"));
    }
    help
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}` is not K/N with 1 <= K <= N (e.g. 3/8)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Reads and checks a study file (bad input: exit code 2).
fn load(path: &Path) -> anyhow::Result<Study> {
    let what = "a study file is a few kB of TOML";
    let text = match ridelab_io::read_text(path, ridelab_io::MAX_INPUT_TEXT_BYTES, what) {
        Ok(t) => t,
        Err(e) => crate::usage!("{}: cannot read the study file: {e}", path.display()),
    };
    load_text(&text, path)
}

fn load_text(text: &str, path: &Path) -> anyhow::Result<Study> {
    let label = path.display().to_string();
    let file = StudyFile::from_toml_str(text, path).map_err(usage)?;
    Study::new(file, &label).map_err(usage)
}

fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(super::UsageError(e.to_string()))
}

/// The points of `DIR/points.jsonl`, checked against `study` (bad input:
/// exit code 2); a torn last line is reported (`what` it means here) and
/// left out.
fn read_points(study: &Study, dir: &Path, what: &str) -> anyhow::Result<RecordedPoints> {
    let path = dir.join(journal::FILE);
    let recorded = journal::read(&path).map_err(usage)?;
    journal::check(study, &path, &recorded).map_err(usage)?;
    if let Some(t) = recorded.torn {
        eprintln!(
            "note: {}: line {} is cut short ({} bytes: a write interrupted by a kill or a crash); {what}",
            path.display(),
            t.line,
            t.bytes
        );
    }
    Ok(recorded)
}

/// The study recorded in an --out folder.
fn recorded_study(dir: &Path) -> anyhow::Result<Study> {
    let path = dir.join("study.toml");
    if !path.is_file() {
        crate::usage!("{}: no study.toml: not the --out folder of a study", dir.display());
    }
    load(&path)
}

/// Runs `ridelab study`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(MergeCommand::Merge { dirs, json, out }) = args.merge {
        return merge(&dirs, json, out.as_deref());
    }
    let (study, file) = match (&args.file, &args.builtin) {
        (Some(f), _) => (load(f)?, f.clone()),
        (None, Some(name)) => {
            let Some(text) = ridelab_study::design::builtin::by_name(name) else {
                crate::usage!(
                    "--builtin: no built-in study `{name}`; there are: {}",
                    ridelab_study::design::builtin::names().join(", ")
                );
            };
            if args.export {
                print!("{text}");
                return Ok(());
            }
            let label = PathBuf::from(format!("<builtin {name}>"));
            (load_text(text, &label)?, label)
        }
        (None, None) => {
            crate::usage!("ridelab study: give a study file (FILE.toml), --builtin NAME or `merge DIR...`")
        }
    };
    let file = &file;
    if let Some(n) = args.threads {
        if n == 0 {
            crate::usage!("--threads: must be at least 1");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("--threads")?;
    }
    let mut done = Vec::new();
    let mut resumed = None;
    if let Some(dir) = &args.out {
        let points = dir.join(journal::FILE);
        if args.resume {
            let recorded = recorded_study(dir)?;
            if recorded.file != study.file {
                crate::usage!("--resume: {} holds another study than {}", dir.display(), file.display());
            }
            resumed = Some(read_points(&study, dir, "cut off, its point runs again")?);
        } else if points.exists() {
            crate::usage!(
                "--out {}: already holds a study's points; --resume to continue it, or choose another folder",
                dir.display()
            );
        }
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
        let toml_text = study.file.to_toml_string().context("the study as TOML")?;
        let path = dir.join("study.toml");
        ridelab_io::write_atomic::<anyhow::Error>(&path, |w| Ok(w.write_all(toml_text.as_bytes())?))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    // The journal: on resume its torn tail is cut off (and the cut synced)
    // before the first new point is appended.
    let writer = match (&args.out, resumed) {
        (Some(dir), Some(recorded)) => {
            let j = PointJournal::resume(&dir.join(journal::FILE), &recorded)?;
            done = recorded.into_points();
            Some(Mutex::new(j))
        }
        (Some(dir), None) => Some(Mutex::new(PointJournal::create(&dir.join(journal::FILE))?)),
        (None, _) => None,
    };
    let failed_write: Mutex<Option<String>> = Mutex::new(None);
    let cancel = super::long_run::ctrl_c_flag()?;
    let planned = study.design().len();
    let total = planned.max(study.file.study.max_runs.unwrap_or(0)) as u64;
    let bar = super::long_run::progress_bar(total, done.len() as u64, "points");
    let on_point = |p: &Point| {
        bar.inc(1);
        if let Some(w) = &writer {
            let mut j = w.lock().expect("the points file");
            let mut failed = failed_write.lock().expect("flag");
            // After a failed write nothing more is appended: the journal
            // keeps whole points only.
            if failed.is_none() {
                if let Err(e) = j.append(p) {
                    *failed = Some(e.to_string());
                    cancel.store(true, Ordering::SeqCst);
                }
            }
        }
    };
    let opts =
        RunOptions { done, shard: args.shard, on_point: Some(&on_point), cancel: Some(cancel.clone()) };
    let report = design::run(&study, &opts).map_err(|e| match (&e, &args.out) {
        // A resumed optimisation or fit that does not replay its journal.
        (StudyError::Replayed { .. }, Some(dir)) => {
            usage(format!("{}: {e}", dir.join(journal::FILE).display()))
        }
        _ => usage(e),
    })?;
    bar.finish_and_clear();
    if let Some(w) = writer {
        let mut j = w.into_inner().expect("the points file");
        let mut failed = failed_write.lock().expect("flag");
        if let (None, Err(e)) = (&*failed, j.sync()) {
            *failed = Some(e.to_string());
        }
    }
    if let Some(e) = failed_write.lock().expect("flag").take() {
        anyhow::bail!("{e}; the points written so far are kept (--resume continues)");
    }
    finish(&study, &report, args.json, args.out.as_deref())?;
    if cancel.load(Ordering::SeqCst) {
        return Err(anyhow::Error::new(super::Interrupted(format!(
            "study interrupted by Ctrl-C: {} of {} points finished{}",
            report.points.len(),
            report.planned,
            if args.out.is_some() { " and were written; --resume continues" } else { "" }
        ))));
    }
    Ok(())
}

fn merge(dirs: &[PathBuf], json: bool, out: Option<&Path>) -> anyhow::Result<()> {
    let study = recorded_study(&dirs[0])?;
    let mut shards = Vec::new();
    // Each point's journal and line, to name both when a point is in two shards.
    let mut seen: std::collections::BTreeMap<usize, (PathBuf, usize)> = Default::default();
    for d in dirs {
        if recorded_study(d)?.file != study.file {
            crate::usage!("merge: {} holds another study than {}", d.display(), dirs[0].display());
        }
        let recorded =
            read_points(&study, d, "left out (`study --resume` in that folder runs its point again)")?;
        let path = d.join(journal::FILE);
        for (line, p) in &recorded.points {
            if let Some((first, first_line)) = seen.insert(p.index, (path.clone(), *line)) {
                crate::usage!(
                    "merge: {}: line {line}: point {} is also in {} (line {first_line}): a point is in two shards",
                    path.display(),
                    p.index,
                    first.display()
                );
            }
        }
        shards.push(recorded.into_points());
    }
    let report = design::merge(&study, shards).map_err(usage)?;
    finish(&study, &report, json, out)
}

/// Writes study.json, report.html and its figures (with --out; the report
/// runs the baseline once more) and prints the result.
fn finish(study: &Study, report: &StudyReport, json: bool, out: Option<&Path>) -> anyhow::Result<()> {
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
        let path = dir.join("study.json");
        ridelab_io::write_atomic::<anyhow::Error>(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, report)?;
            Ok(writeln!(w)?)
        })
        .with_context(|| format!("writing {}", path.display()))?;
        let baseline = study.baseline();
        design::report::write_report(report, baseline.ok().then_some(&baseline), dir)
            .with_context(|| format!("writing {}", dir.join("report.html").display()))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(report)?);
    } else {
        print_human(report);
    }
    for w in report.plausibility_warning.iter().chain(&report.accuracy_warning) {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn print_human(r: &StudyReport) {
    let f = &r.study;
    let failed = r.points.iter().filter(|p| !p.ok()).count();
    println!(
        "ridelab study: {:?}, {} of {} points{}{}",
        r.kind,
        r.points.len(),
        r.planned,
        if failed > 0 { format!(", {failed} failed") } else { String::new() },
        if r.complete { "" } else { " (incomplete)" }
    );
    let quantities: Vec<_> =
        f.objective.iter().map(|o| &o.quantity).chain(f.constraint.iter().map(|c| &c.quantity)).collect();
    if r.points.len() <= 40 {
        let mut header: Vec<String> = vec!["#".into()];
        header.extend(f.parameter.iter().map(|p| p.path.clone()));
        header.extend(quantities.iter().map(|q| q.key()));
        println!("  {}", header.join("  "));
        for p in &r.points {
            let mut row = vec![p.index.to_string()];
            row.extend(
                f.parameter.iter().map(|q| p.parameters.get(&q.path).map_or("-".into(), |v| v.to_string())),
            );
            row.extend(quantities.iter().map(|q| p.value(q).map_or("-".into(), |v| format!("{v:.5}"))));
            if !p.ok() {
                row.push(format!("FAILED: {}", p.status));
            }
            let flags: Vec<&str> = p.accuracy_flags().iter().map(|v| v.name()).collect();
            if !flags.is_empty() {
                row.push(format!("ACCURACY: {}", flags.join(", ")));
            }
            println!("  {}", row.join("  "));
        }
    }
    if let Some(b) = &r.best {
        println!("best (point {}): objective {:.6}", b.index, b.objective);
        for (k, v) in &b.parameters {
            println!("  {k} = {v}");
        }
        for (k, v) in &b.constraints {
            println!("  constraint {k} = {v:.6}");
        }
    }
    if let Some(idx) = &r.indices {
        println!("Sobol indices of {} (95 % bootstrap half-widths):", f.objective[0].quantity.key());
        for (k, s) in idx {
            println!(
                "  {k}: first order {:.3} ± {:.3}, total {:.3} ± {:.3}",
                s.first_order, s.first_order_conf, s.total, s.total_conf
            );
        }
    }
    if let Some(fit) = &r.fit {
        println!(
            "fit: rms relative residual {:.3e} after {} steps ({})",
            fit.rms_relative_residual, fit.iterations, fit.stopped
        );
        for (k, v) in &fit.residuals {
            println!(
                "  {k}: {:.6} against the target {:.6} ({:+.3} %)",
                v.value,
                v.target,
                100.0 * v.relative
            );
        }
        match &fit.standard_errors {
            Some(se) => {
                for (k, v) in se {
                    println!("  standard error of {k}: {v:.4e}");
                }
            }
            None => println!(
                "  standard errors: not estimable (as many targets as parameters, or a singular Jacobian)"
            ),
        }
    }
    if let Some(n) = &r.note {
        println!("note: {n}");
    }
    if let Some(o) = &r.optimiser {
        println!("optimiser: {o}");
    }
}
