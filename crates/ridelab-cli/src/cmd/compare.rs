//! `ridelab compare`: every mount variant of a vehicle on the same ground,
//! in parallel; tables of its responses, beside the values the vehicle file
//! publishes (`[published]`) if any; figures and report.html in `--out DIR`;
//! calibration of the roughness scale (`--calibrate`, or by default to the
//! published value the vehicle names in `published.calibrate_to`).

use super::vehicle_args::VehicleArgs;
use anyhow::Context;
use ridelab_model::Assembly;
use ridelab_study::calibrate::{calibrate_scale, Calibration, CalibrationTarget, Metric};
use ridelab_study::compare::{compare, run_mount, run_mounts, CompareSpec, Comparison};
use ridelab_study::compare_report::{self, ReportContext};
use ridelab_terrain::Profile;
use serde_json::json;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Arguments of `ridelab compare`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    vehicle: VehicleArgs,
    /// Mount kinds to compare, comma-separated (default: all of the vehicle's, jiao2020: tri,pi,hi,ahi,hpi).
    #[arg(long, value_delimiter = ',', value_name = "KINDS")]
    mounts: Option<Vec<String>>,
    /// Baseline of the reductions and of --calibrate (default: the vehicle's default mount, jiao2020: tri).
    #[arg(long, value_name = "KIND")]
    baseline: Option<String>,
    /// Repeat over N terrain realisations (seeds SEED .. SEED+N-1) and report mean and spread.
    #[arg(long, default_value_t = 1, value_name = "N", allow_negative_numbers = true)]
    seeds: u64,
    #[command(flatten)]
    run: super::run_args::RunArgs,
    /// Calibrate the roughness scale so that the baseline's RESPONSE.METRIC equals VALUE
    /// (metrics: rms, weighted_rms, vdv, mtvv), e.g. `seat_heave.weighted_rms=0.65`.
    #[arg(long, value_name = "RESPONSE.METRIC=VALUE", conflicts_with = "no_calibrate")]
    calibrate: Option<String>,
    /// Do not calibrate by default: a vehicle that names a published calibration target
    /// (`published.calibrate_to`; the preset: tri's seat a_w of the paper's Table 5) is
    /// otherwise calibrated to it when no terrain option is given.
    #[arg(long)]
    no_calibrate: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    threads: Option<usize>,
    /// Write comparison.json, figures (SVG, PNG) and report.html into DIR (nothing is written without it).
    /// On Ctrl-C the mounts that finished are written, marked incomplete, and the exit code is 130.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the comparison as JSON on stdout.
    #[arg(long)]
    json: bool,
}

fn parse_calibration(s: &str) -> anyhow::Result<CalibrationTarget> {
    match s.parse::<CalibrationTarget>() {
        Ok(t) => Ok(t),
        Err(e) => crate::usage!("--calibrate `{s}`: {e}"),
    }
}

/// The calibration to make, as (target, mount, origin): `--calibrate` on the
/// baseline, or by default the vehicle's published target
/// (`published.calibrate_to`) when no terrain option changes the vehicle's
/// default terrain and `--no-calibrate` is not given; None otherwise.
fn choose_calibration(
    args: &Args,
    vehicle: &ridelab_model::VehicleFile,
    baseline: &str,
) -> anyhow::Result<Option<(CalibrationTarget, String, String)>> {
    if let Some(s) = args.calibrate.as_deref() {
        return Ok(Some((parse_calibration(s)?, baseline.to_string(), "--calibrate".into())));
    }
    let t = &args.run.terrain;
    let default_terrain = t.terrain.is_none()
        && t.terrain_csv.is_none()
        && t.terrain_band.is_none()
        && t.roughness_scale.is_none()
        && t.track_coherence.is_none();
    if args.no_calibrate || !default_terrain {
        return Ok(None);
    }
    let Some(p) = &vehicle.published else { return Ok(None) };
    let Some((mount, response, value)) = p.calibration_target() else { return Ok(None) };
    let target = CalibrationTarget { response: response.to_string(), metric: Metric::WeightedRms, value };
    Ok(Some((target, mount.to_string(), "the published value; --no-calibrate for scale 1".into())))
}

/// Runs `ridelab compare`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(n) = args.threads {
        if n == 0 {
            crate::usage!("--threads: must be at least 1");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("--threads")?;
    }
    let (mut vehicle, label) = args.vehicle.load()?;
    args.run.apply_eccentric(&mut vehicle)?;
    let kinds = vehicle.mount_kinds();
    if kinds.is_empty() {
        crate::usage!(
            "{}: this vehicle defines no mount kinds ([mounts]); nothing to compare",
            label.display()
        );
    }
    let mounts = args.mounts.clone().unwrap_or_else(|| kinds.clone());
    for m in &mounts {
        if !kinds.contains(m) {
            crate::usage!("--mounts: unknown mount kind `{m}`; this vehicle has: {}", kinds.join(", "));
        }
    }
    let baseline = args.baseline.clone().unwrap_or_else(|| kinds[0].clone());
    if !kinds.contains(&baseline) {
        crate::usage!("--baseline: unknown mount kind `{baseline}`; this vehicle has: {}", kinds.join(", "));
    }
    args.run.check()?;
    if args.seeds == 0 {
        crate::usage!("--seeds: must be at least 1");
    }
    if args.seeds > 1 && args.run.terrain.terrain_csv.is_some() {
        crate::usage!("--seeds: a CSV terrain has one realisation; drop --seeds or --terrain-csv");
    }
    let calibration = choose_calibration(&args, &vehicle, &baseline)?;
    let default_terrain = vehicle.default_terrain();
    let base_spec = args.run.terrain.spec(&default_terrain)?;
    let asm = Assembly::new(&vehicle, Some(&baseline), &label)?;
    let range = asm.terrain_range_m(args.run.speed, args.run.duration);
    if let Some((lo, hi)) = range {
        args.run.check_terrain_memory(&default_terrain, lo, hi)?;
    }
    // Ctrl-C sets the flag: running mounts stop, finished ones are kept and
    // written, marked incomplete (exit code 130). A second Ctrl-C exits at once.
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let flag = cancel.clone();
        ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        })
        .context("cannot install the Ctrl-C handler")?;
    }
    let spec = CompareSpec {
        mounts: mounts.clone(),
        run: args.run.config(),
        settle_s: args.run.settle,
        evaluation: Default::default(),
        keep_series: args.out.is_some(),
        // The figures show the first 5 s of the statistics window: keep only those.
        series_window_s: Some((args.run.settle, (args.run.settle + 5.0).min(args.run.duration))),
        cancel: Some(cancel.clone()),
        accuracy_check: args.run.accuracy_check(),
    };
    // The terrain of seed k (scale 1 relative to the options; calibration rescales it).
    let profile_for = |k: u64| -> anyhow::Result<Option<Profile>> {
        let Some((lo, hi)) = range else { return Ok(None) };
        if args.run.terrain.terrain_csv.is_some() {
            return Ok(Some(args.run.terrain.build_profile(&default_terrain, lo, hi)?));
        }
        let mut s = base_spec;
        s.seed = base_spec.seed.wrapping_add(k);
        Ok(Some(ridelab_terrain::generate(&s, lo, hi)?))
    };
    let wall = std::time::Instant::now();
    let mut calibrated: Option<Calibration> = None;
    let mut scale = 1.0;
    if let Some((t, cal_mount, _)) = &calibration {
        let p0 = profile_for(0)?;
        let mut single = spec.clone();
        single.keep_series = false;
        let c = calibrate_scale(t.value, 1e-4, 12, |s| {
            let p = match &p0 {
                Some(p) => Some(p.clone().scaled(s).map_err(|e| e.to_string())?),
                None => None,
            };
            let r = run_mount(&vehicle, &label, cal_mount, p.as_ref(), &single).map_err(|e| e.to_string())?;
            t.metric_of(&r)
        })
        .map_err(|e| {
            if cancel.load(Ordering::SeqCst) {
                anyhow::Error::new(super::Interrupted(
                    "calibration interrupted by Ctrl-C; nothing written".into(),
                ))
            } else {
                anyhow::Error::new(e).context("--calibrate")
            }
        })?;
        scale = c.scale;
        calibrated = Some(c);
    }
    let bar = progress_bar((mounts.len() as u64) * args.seeds);
    let mut comparisons: Vec<Comparison> = Vec::new();
    for k in 0..args.seeds {
        let p = profile_for(k)?.map(|p| p.scaled(scale)).transpose()?;
        let on_done = |m: &str, ok: bool| {
            bar.inc(1);
            bar.set_message(format!("{m} {}", if ok { "done" } else { "FAILED" }));
        };
        let results = run_mounts(&vehicle, &label, p.as_ref(), &spec, &on_done);
        comparisons.push(compare(results, &baseline, &vehicle.responses, vehicle.published.as_ref()));
        if cancel.load(Ordering::SeqCst) {
            break;
        }
    }
    let interrupted = cancel.load(Ordering::SeqCst);
    bar.finish_and_clear();
    for (k, c) in comparisons.iter().enumerate() {
        for (m, r) in &c.mounts {
            for w in &r.warnings {
                let seed = if args.seeds > 1 {
                    format!(" (seed {})", base_spec.seed.wrapping_add(k as u64))
                } else {
                    String::new()
                };
                eprintln!("warning: mount {m}{seed}: {w}");
            }
        }
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let first = &comparisons[0];
    let seeds_block = (args.seeds > 1).then(|| {
        json!({
            "seeds": (0..args.seeds).map(|k| base_spec.seed.wrapping_add(k)).collect::<Vec<_>>(),
            "spread": ridelab_study::seeds::spread(&comparisons),
        })
    });
    let terrain_json = if args.run.terrain.terrain_csv.is_some() {
        args.run.terrain.describe(&default_terrain)
    } else {
        let mut s = base_spec;
        s.scale *= scale;
        json!({"summary": super::terrain_describe::summary(&s), "spec": s})
    };
    let mut doc = serde_json::to_value(first)?;
    let obj = doc.as_object_mut().expect("a comparison is an object");
    obj.insert("ridelab_version".into(), json!(env!("CARGO_PKG_VERSION")));
    obj.insert("vehicle".into(), json!(vehicle.vehicle.name));
    obj.insert(
        "config".into(),
        json!({
            "duration_s": args.run.duration, "speed_m_per_s": args.run.speed, "sample_rate_hz": args.run.sample_rate,
            "settle_s": args.run.settle, "rtol": args.run.tolerance().rtol, "atol": args.run.tolerance().atol,
            "loads": super::run_args::RunArgs::loads_json(&vehicle),
            "terrain": terrain_json,
        }),
    );
    obj.insert("calibration".into(), json!(calibrated));
    if let (Some(cal), Some((t, m, origin))) = (&mut obj.get_mut("calibration"), &calibration) {
        if let Some(o) = cal.as_object_mut() {
            o.insert("mount".into(), json!(m));
            o.insert("response".into(), json!(t.response));
            o.insert("metric".into(), json!(t.metric.key()));
            o.insert("origin".into(), json!(origin));
        }
    }
    if let Some(s) = &seeds_block {
        obj.insert("seeds".into(), s.clone());
    }
    obj.insert("wall_time_s".into(), json!(wall_s));
    if interrupted {
        // Also when a later seed was cut short: the spread covers only the seeds done.
        obj.insert("complete".into(), json!(false));
        obj.insert("interrupted_by".into(), json!("Ctrl-C (SIGINT)"));
        obj.insert("seeds_completed".into(), json!(comparisons.iter().filter(|c| c.complete).count()));
    }
    if let Some(dir) = &args.out {
        let cal = calibrated.as_ref().zip(calibration.as_ref());
        write_outputs(dir, &doc, first, &args, &vehicle, cal, &terrain_json)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_tables(
            first,
            &doc,
            calibrated.as_ref().zip(calibration.as_ref()),
            &vehicle,
            seeds_block.as_ref(),
        );
    }
    if interrupted {
        return Err(anyhow::Error::new(super::Interrupted(format!(
            "comparison interrupted by Ctrl-C: {} of {} mounts finished{}; interrupted: {}",
            first.mounts.len(),
            first.order.len(),
            if args.out.is_some() { " and were written, marked incomplete" } else { "" },
            if first.interrupted.is_empty() {
                "(a later seed)".to_string()
            } else {
                first.interrupted.join(", ")
            }
        ))));
    }
    if !first.complete {
        anyhow::bail!(
            "comparison incomplete: {} of {} mounts failed ({})",
            first.failed.len(),
            first.order.len(),
            first.failed.iter().map(|(m, e)| format!("{m}: {e}")).collect::<Vec<_>>().join("; ")
        );
    }
    Ok(())
}

fn progress_bar(n: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} runs {msg}",
        )
        .expect("valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// The calibration made: its result and (target, mount, origin).
type Calibrated<'a> = Option<(&'a Calibration, &'a (CalibrationTarget, String, String))>;

/// One line on the calibration (or its absence), for the screen and the report.
fn calibration_line(cal: Calibrated<'_>, vehicle: &ridelab_model::VehicleFile) -> Option<String> {
    match cal {
        Some((c, (t, mount, origin))) => Some(format!(
            "calibrated: roughness scale {:.5} makes {mount}'s {}.{} {:.4} ({origin}; {} runs, residual {:+.3} %)",
            c.scale,
            t.response,
            t.metric.key(),
            c.value,
            c.iterates.len(),
            c.relative_residual_percent
        )),
        None => vehicle.published.as_ref().and_then(|p| p.calibrate_to.as_ref()).map(|_| {
            "uncalibrated: the vehicle's terrain as given (the published values come from a model tuned to a measurement; without --no-calibrate or a terrain option, compare calibrates to them)".to_string()
        }),
    }
}

fn write_outputs(
    dir: &std::path::Path,
    doc: &serde_json::Value,
    c: &Comparison,
    args: &Args,
    vehicle: &ridelab_model::VehicleFile,
    calibration: Calibrated<'_>,
    terrain: &serde_json::Value,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
    let path = dir.join("comparison.json");
    ridelab_io::write_atomic::<anyhow::Error>(&path, |w| {
        serde_json::to_writer_pretty(&mut *w, doc)?;
        Ok(writeln!(w)?)
    })
    .with_context(|| format!("writing {}", path.display()))?;
    let t0 = args.run.settle;
    let window = (t0, (t0 + 5.0).min(args.run.duration));
    // No mount finished (all failed or interrupted): no figure to draw.
    let figures =
        if c.mounts.is_empty() { Vec::new() } else { compare_report::write_figures(c, dir, window)? };
    let notes = calibration_line(calibration, vehicle)
        .into_iter()
        .map(|l| format!("{}{}", l[..1].to_uppercase(), &l[1..]))
        .collect();
    let parameters = vec![
        ("vehicle".to_string(), vehicle.vehicle.name.clone()),
        ("mounts".into(), c.order.join(", ")),
        ("duration".into(), format!("{} s", args.run.duration)),
        ("speed".into(), format!("{} m/s", args.run.speed)),
        ("sample rate".into(), format!("{} Hz", args.run.sample_rate)),
        ("statistics window".into(), format!("{} s to {} s", args.run.settle, args.run.duration)),
        ("terrain".into(), terrain["summary"].as_str().unwrap_or("").to_string()),
        ("integrator".into(), args.run.integrator_description()),
        ("seeds".into(), args.seeds.to_string()),
    ];
    let mut provenance = vec![("vehicle source".to_string(), vehicle.vehicle.source.clone())];
    if let Some(p) = &vehicle.published {
        provenance.push(("published values".into(), p.source.clone()));
    }
    provenance.push((
        "weighting".into(),
        "ISO 2631-1:1997 / ISO 8041-1 weightings as each response names them, exact frequency-domain realisation".into(),
    ));
    let ctx = ReportContext {
        parameters,
        provenance,
        notes,
        version: env!("CARGO_PKG_VERSION").into(),
        vehicle: vehicle.vehicle.name.clone(),
    };
    compare_report::write_report(c, figures, &ctx, dir)?;
    Ok(())
}

fn print_tables(
    c: &Comparison,
    doc: &serde_json::Value,
    calibration: Calibrated<'_>,
    vehicle: &ridelab_model::VehicleFile,
    seeds: Option<&serde_json::Value>,
) {
    let cfg = &doc["config"];
    let vehicle_name = doc["vehicle"].as_str().unwrap_or("?");
    match calibration_line(calibration, vehicle) {
        Some(line) => println!("ridelab compare: {vehicle_name}, {line}"),
        None => println!("ridelab compare: {vehicle_name}"),
    }
    println!(
        "  on {}, {} s at {} m/s, statistics from {} s",
        cfg["terrain"]["summary"].as_str().unwrap_or("?"),
        cfg["duration_s"],
        cfg["speed_m_per_s"],
        cfg["settle_s"]
    );
    let tables = std::iter::once(compare_report::weighted_rms_table(c))
        .chain(compare_report::published_reductions_table(c))
        .chain([compare_report::resonance_table(c), compare_report::details_table(c)]);
    for t in tables {
        println!();
        println!("{}", t.caption);
        print_table(&t.header, &t.rows);
    }
    if let Some(s) = seeds {
        println!();
        println!("Spread over seeds {}: weighted r.m.s. mean ± std", s["seeds"]);
        if let Some(m) = s["spread"].as_object() {
            for kind in &c.order {
                if let Some(per) = m.get(kind).and_then(|v| v.as_object()) {
                    let cells: Vec<String> = per
                        .iter()
                        .map(|(r, v)| {
                            format!(
                                "{r} {:.4} ± {:.4}",
                                v["weighted_rms"]["mean"].as_f64().unwrap_or(f64::NAN),
                                v["weighted_rms"]["std"].as_f64().unwrap_or(f64::NAN)
                            )
                        })
                        .collect();
                    println!("  {kind:<6} {}", cells.join("   "));
                }
            }
        }
    }
    for (m, e) in &c.failed {
        println!("FAILED {m}: {e}");
    }
    for m in &c.interrupted {
        println!("INTERRUPTED {m}: stopped by Ctrl-C before it finished");
    }
}

fn print_table(header: &[String], rows: &[Vec<String>]) {
    let n = header.len();
    let width: Vec<usize> = (0..n)
        .map(|j| rows.iter().map(|r| r[j].len()).chain([header[j].chars().count()]).max().unwrap_or(0))
        .collect();
    let line = |cells: &[String]| {
        let s: Vec<String> =
            cells.iter().enumerate().map(|(j, c)| format!("{c:>w$}", w = width[j])).collect();
        println!("  {}", s.join("  "));
    };
    line(header);
    for r in rows {
        line(r);
    }
}
