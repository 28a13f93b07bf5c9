//! `ridelab exposure`: the operator's working day from several operations
//! (measured files, or a day file with measured and simulated operations):
//! A(8) per axis and the Directive's basis, the daily VDV, the action and
//! limit values and the hours to each ([`ridelab_comfort::exposure`]).

use super::evaluate::{assess_seat_shocks, MeasurementArgs, ShockArgs};
use anyhow::Context;
use ridelab_comfort::csv_input::CsvError;
use ridelab_comfort::exposure::{daily_exposure, DailyExposure, Operation};
use ridelab_comfort::iso2631_5::{daily_shock_dose, DoseCondition, ShockOptions};
use ridelab_comfort::measurement::{evaluate_file, MeasurementError};
use ridelab_report::{BarChart, BarGroup, Figure, FigureKind, HtmlReport, Section, Table};
use ridelab_study::exposure_day::{DayError, DayFile};
use std::path::{Path, PathBuf};

/// Arguments of `ridelab exposure`.
#[derive(clap::Args)]
pub struct Args {
    /// An operation measured in a file and its daily duration, `NAME=FILE:HOURS`, e.g.
    /// `compacting=day1.csv:5` (repeatable); every file's columns are mapped with
    /// --channel and read with the reading options below.
    #[arg(long = "operation", value_name = "NAME=FILE:HOURS")]
    operations: Vec<String>,
    /// A day file (TOML) of measured and simulated operations instead of --operation
    /// (docs/exposure.md).
    #[arg(long, value_name = "DAY.toml", conflicts_with = "operations")]
    day: Option<PathBuf>,
    /// How the files are read and evaluated (with --operation).
    #[command(flatten)]
    measurement: MeasurementArgs,
    /// ISO 2631-5 over the day's operations (Formula 5; with --operation).
    #[command(flatten)]
    shocks: ShockArgs,
    /// Print the day's exposure as JSON.
    #[arg(long)]
    json: bool,
    /// Write exposure.json, the figure (SVG, PNG) and report.html into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// One `--operation NAME=FILE:HOURS`.
fn parse_operation(spec: &str) -> anyhow::Result<(String, PathBuf, f64)> {
    let usage = || {
        super::UsageError(format!(
            "option --operation: `{spec}` is not NAME=FILE:HOURS (e.g. compacting=day1.csv:5)"
        ))
    };
    let (name, rest) = spec.split_once('=').ok_or_else(usage)?;
    let (file, hours) = rest.rsplit_once(':').ok_or_else(usage)?;
    let hours: f64 = hours.trim().parse().map_err(|_| usage())?;
    if name.trim().is_empty() || file.is_empty() {
        return Err(usage().into());
    }
    if let Err(reason) = ridelab_comfort::judgement::check_exposure_hours(hours) {
        return Err(super::UsageError(format!("option --operation `{spec}`: {reason}")).into());
    }
    Ok((name.trim().to_string(), PathBuf::from(file), hours))
}

/// Checks the options before any file is read.
pub fn prepare(args: &Args) -> anyhow::Result<()> {
    match (&args.day, args.operations.is_empty()) {
        (None, true) => {
            crate::usage!("give the day's operations: --operation NAME=FILE:HOURS ... or --day DAY.toml")
        }
        (Some(_), _) if !args.measurement.is_default() => {
            crate::usage!("--day: each operation of a day file states its own channels and reading options")
        }
        (Some(_), _) if args.shocks.iso2631_5 => {
            crate::usage!("option --iso2631-5: works on measured files given with --operation (a day file's simulated operations keep no record)")
        }
        (Some(_), _) => Ok(()),
        (None, false) => {
            args.measurement.plan()?;
            args.shocks.working_life()?;
            for spec in &args.operations {
                parse_operation(spec)?;
            }
            Ok(())
        }
    }
}

fn lift_day(e: DayError) -> anyhow::Error {
    if e.input {
        anyhow::Error::new(super::UsageError(e.to_string()))
    } else {
        anyhow::Error::msg(e.to_string())
    }
}

/// Each operation's ISO 2631-5 condition, by name.
type ShockConditions = Vec<(String, DoseCondition)>;

/// The operations of the day, and with --iso2631-5 each one's shock dose.
/// The third: the warnings of a day file's simulated runs.
fn operations(args: &Args) -> anyhow::Result<(Vec<Operation>, ShockConditions, Vec<String>)> {
    if let Some(path) = &args.day {
        let what = "a day file is a few kB of TOML";
        let text = ridelab_io::read_text(path, ridelab_io::MAX_INPUT_TEXT_BYTES, what)
            .map_err(|e| super::UsageError(format!("--day {}: cannot read: {e}", path.display())))?;
        let day = DayFile::from_toml_str(&text, path).map_err(lift_day)?;
        let base = path.parent().unwrap_or(Path::new("."));
        // Progress on stderr, only on a terminal: simulated operations take a while.
        let bar = super::long_run::progress_bar(day.operation.len() as u64, 0, "operations");
        let mut warnings = Vec::new();
        let ops = day.operations_with_progress(&path.display().to_string(), base, |k, w| {
            bar.set_position(k as u64);
            warnings.extend_from_slice(w);
        });
        bar.finish_and_clear();
        return Ok((ops.map_err(lift_day)?, Vec::new(), warnings));
    }
    let plan = args.measurement.plan()?;
    let working_life = args.shocks.working_life()?;
    let mut shocks = Vec::new();
    let mut ops = Vec::new();
    let mut used = std::collections::BTreeSet::new();
    for spec in &args.operations {
        let (name, file, hours) = parse_operation(spec)?;
        // The files of a day may hold different channels: a mapped column a
        // file lacks is skipped there (one that no file has is an error below).
        let mut maps = plan.maps.clone();
        let mut read = plan.read.clone();
        let m = loop {
            match evaluate_file(&file, &read, &maps, &plan.options) {
                Err(MeasurementError::Read(CsvError::NoSuchChannel {
                    option: "--channel", column, ..
                })) if maps.len() > 1 && maps.iter().any(|m| m.name == column) => {
                    maps.retain(|m| m.name != column);
                    read.units.remove(&column);
                }
                other => break other?,
            }
        };
        used.extend(maps.iter().map(|m| m.name.clone()));
        let op = m.operation(&name, hours).ok_or_else(|| {
            super::UsageError(format!(
                "operation `{name}` ({}): no seat x, y or z channel with a health weighting (map one with --channel az=seat:z)",
                file.display()
            ))
        })?;
        if let Some(working_life) = working_life {
            let opts = ShockOptions { exposure_hours: hours, working_life, ..Default::default() };
            let s = assess_seat_shocks(&file, &m, &plan.options, &opts)?.ok_or_else(|| {
                super::UsageError(format!(
                    "operation `{name}` ({}): option --iso2631-5 needs a channel mapped to seat:z in every file",
                    file.display()
                ))
            })?;
            for w in &s.warnings {
                eprintln!("warning: operation `{name}`: {w}");
            }
            let daily_s = hours * 3600.0;
            shocks.push((
                name.clone(),
                DoseCondition { dz_m_per_s2: s.dz_m_per_s2, measured_s: s.measured_s, daily_s },
            ));
        }
        ops.push(op);
    }
    if let Some(m) = plan.maps.iter().find(|m| !used.contains(&m.name)) {
        crate::usage!("option --channel: column `{}` is in none of the operations' files", m.name);
    }
    Ok((ops, shocks, Vec::new()))
}

/// Runs `ridelab exposure`.
pub fn run(args: Args) -> anyhow::Result<()> {
    prepare(&args)?;
    let (ops, shocks, run_warnings) = operations(&args)?;
    let mut day = daily_exposure(&ops).map_err(|e| super::UsageError(e.to_string()))?;
    // A simulated operation's run warnings (implausible parameters, accuracy) first.
    day.warnings.splice(0..0, run_warnings);
    if let Some(life) = args.shocks.working_life()? {
        day.iso2631_5 = Some(daily_shock_dose(&shocks, &life).map_err(|e| super::UsageError(e.to_string()))?);
    }
    if let Some(dir) = &args.out {
        write_out(&day, dir).with_context(|| format!("--out {}", dir.display()))?;
    }
    for w in &day.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&day)?);
    } else {
        print!("{}", render(&day));
    }
    Ok(())
}

use super::hours_text;

/// The day in words and a table.
pub fn render(d: &DailyExposure) -> String {
    let mut r = String::new();
    r.push_str(&format!("working day of {:.2} h, {} operations\n", d.hours, d.operations.len()));
    r.push_str(&format!(
        "  {:<16} {:>6} {:>23} {:>26} {:>24}\n",
        "operation", "hours", "a_w x/y/z (m/s^2)", "partial A(8) x/y/z (m/s^2)", "VDV x/y/z (m/s^1.75)"
    ));
    for o in &d.operations {
        let (a, p, v) = (&o.a_w_m_per_s2, &o.partial_a8_m_per_s2, &o.vdv_m_per_s1_75);
        r.push_str(&format!(
            "  {:<16} {:>6.2} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.3} {:>8.3} {:>7.2} {:>7.2} {:>7.2}\n",
            o.name, o.hours, a.x, a.y, a.z, p.x, p.y, p.z, v.x, v.y, v.z
        ));
    }
    let v = &d.values;
    let a8 = &d.a8_by_axis;
    r.push_str(&format!(
        "  A(8) {:.3} m/s^2 on axis {} (x {:.3}, y {:.3}, z {:.3}), dominated by `{}`\n",
        d.a8_m_per_s2, d.dominant_axis, a8.x, a8.y, a8.z, d.dominant_operation
    ));
    let verdict = |exceeds_limit: bool, exceeds_action: bool| {
        ridelab_comfort::judgement::exposure_verdict(exceeds_action, exceeds_limit)
    };
    r.push_str(&format!(
        "  A(8): {} (action {} m/s^2 after {} of this mix, limit {} m/s^2 after {})\n",
        verdict(d.exceeds_limit_value, d.exceeds_action_value),
        v.a8_action_m_per_s2,
        hours_text(d.hours_to_action_value),
        v.a8_limit_m_per_s2,
        hours_text(d.hours_to_limit_value)
    ));
    r.push_str(&format!(
        "  daily VDV {:.2} m/s^1.75: {} (action {} m/s^1.75 after {}, limit {} m/s^1.75 after {})\n",
        d.vdv_m_per_s1_75,
        verdict(d.vdv_exceeds_limit_value, d.vdv_exceeds_action_value),
        v.vdv_action_m_per_s1_75,
        hours_text(d.hours_to_vdv_action_value),
        v.vdv_limit_m_per_s1_75,
        hours_text(d.hours_to_vdv_limit_value)
    ));
    if d.governed_by == ridelab_comfort::exposure::ExposureBasis::Vdv {
        r.push_str("  verdict by the daily VDV: ISO 2631-1's basic (r.m.s.) method is not sufficient for some operation (crest factor above 9 or a ratio of 6.3.3 exceeded), so A(8) may underestimate\n");
    }
    if let Some(s) = &d.iso2631_5 {
        r.push_str(&format!(
            "  ISO 2631-5 daily dose D_zd {:.2} m/s^2 (Formula 5 over {} operations), dominated by `{}`\n",
            s.dzd_m_per_s2,
            s.operations.len(),
            s.dominant_operation
        ));
        r.push_str(&format!("  {}\n", super::evaluate::annex_c_text(&s.working_life, &s.annex_c)));
    }
    r
}

fn write_out(d: &DailyExposure, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).context("cannot create the directory")?;
    let json = dir.join("exposure.json");
    ridelab_io::write_atomic::<anyhow::Error>(&json, |w| {
        serde_json::to_writer_pretty(&mut *w, d)?;
        Ok(writeln!(w)?)
    })
    .with_context(|| format!("writing {}", json.display()))?;
    let mut categories: Vec<String> = d.operations.iter().map(|o| o.name.clone()).collect();
    categories.push("day".into());
    let axis = |f: &dyn Fn(&ridelab_comfort::exposure::ByAxis) -> f64, day: f64| -> Vec<Option<f64>> {
        d.operations
            .iter()
            .map(|o| Some(f(&o.partial_a8_m_per_s2)))
            .chain(std::iter::once(Some(day)))
            .collect()
    };
    let chart = BarChart {
        title: "Daily exposure: partial A(8) by operation and the day's A(8) per axis".into(),
        y_label: "A(8) (m/s²; x, y with k = 1.4)".into(),
        categories,
        groups: vec![
            BarGroup::new("x", axis(&|a| a.x, d.a8_by_axis.x)),
            BarGroup::new("y", axis(&|a| a.y, d.a8_by_axis.y)),
            BarGroup::new("z", axis(&|a| a.z, d.a8_by_axis.z)),
        ],
        lines: vec![
            ("action value".into(), d.values.a8_action_m_per_s2),
            ("limit value".into(), d.values.a8_limit_m_per_s2),
        ],
    };
    let fig = Figure { file_stem: "a8_by_operation".into(), kind: FigureKind::Bar(chart) };
    let written = ridelab_report::write_figure(&fig, dir)?;
    let rows = d
        .operations
        .iter()
        .map(|o| {
            let (a, p, v) = (&o.a_w_m_per_s2, &o.partial_a8_m_per_s2, &o.vdv_m_per_s1_75);
            vec![
                o.name.clone(),
                format!("{:.2}", o.hours),
                format!("{:.3} / {:.3} / {:.3}", a.x, a.y, a.z),
                format!("{:.3} / {:.3} / {:.3}", p.x, p.y, p.z),
                format!("{:.2} / {:.2} / {:.2}", v.x, v.y, v.z),
            ]
        })
        .collect();
    let report = HtmlReport {
        title: "ridelab exposure: the working day".into(),
        subtitle: format!("{} operations, {:.2} h", d.operations.len(), d.hours),
        incomplete: None,
        parameters: vec![
            ("A(8) action / limit value".into(), "0.5 / 1.15 m/s²".into()),
            ("VDV action / limit value".into(), "9.1 / 21 m/s^1.75".into()),
            ("basis".into(), "the highest of 1.4 a_wx, 1.4 a_wy, a_wz (2002/44/EC Annex A)".into()),
        ],
        provenance: vec![("command".into(), std::env::args().collect::<Vec<_>>().join(" "))],
        sections: vec![Section {
            heading: "Daily exposure".into(),
            paragraphs: render(d)
                .lines()
                .map(str::trim)
                .filter(|l| {
                    l.starts_with("A(8)")
                        || l.starts_with("daily VDV")
                        || l.starts_with("verdict by")
                        || l.starts_with("ISO 2631-5")
                })
                .map(str::to_string)
                .collect(),
            tables: vec![Table {
                caption: "Operations".into(),
                header: vec![
                    "operation".into(),
                    "hours".into(),
                    "a_w x / y / z (m/s²)".into(),
                    "partial A(8) x / y / z (m/s²)".into(),
                    "VDV x / y / z (m/s^1.75)".into(),
                ],
                rows,
            }],
            figures: vec![written],
        }],
        version: env!("CARGO_PKG_VERSION").into(),
    };
    ridelab_report::write_html(&report, &dir.join("report.html"))?;
    Ok(())
}
