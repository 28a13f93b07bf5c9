//! `ridelab simulate`: one vehicle, one terrain, one run.

use super::vehicle_args::VehicleArgs;
use anyhow::Context;
use ridelab_model::Assembly;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `ridelab simulate`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    vehicle: VehicleArgs,
    /// Mount kind (a variant of the vehicle's element sets; jiao2020: tri, pi, hi, ahi, hpi).
    #[arg(long, value_name = "KIND")]
    mount: Option<String>,
    #[command(flatten)]
    run: super::run_args::RunArgs,
    /// `time`: integrate in time (exact for the nonlinear model). `spectral`: response
    /// PSDs and r.m.s. from the FRF of the model linearised about equilibrium and the
    /// terrain PSD, no integration (exact for linear elements in the long-run limit).
    #[arg(long, value_enum, default_value_t = Method::Time)]
    method: Method,
    /// With `--method spectral`: linearise the |v|^beta dampers statistically for a
    /// Gaussian relative velocity of this r.m.s., m/s (default: tangent at rest).
    #[arg(long, value_name = "M_PER_S", allow_negative_numbers = true)]
    velocity_rms: Option<f64>,
    /// With `--method spectral`: linearise each amplitude-dependent element at its
    /// response level in a time-domain run (the summary of `ridelab simulate --json`
    /// or `--out DIR`); see `ridelab modes --help` for the formula.
    #[arg(long, value_name = "RUN.json")]
    linearise_at: Option<PathBuf>,
    /// Write the time series (CSV, units in the header; streamed to disk as the run
    /// goes) and summary.json into DIR. Without it only statistics are kept, in
    /// memory that does not grow with --duration.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Largest time-series file --out may write, MB (10^6 bytes). A run whose
    /// timeseries.csv would be larger (estimated at 24 bytes per value) is refused
    /// before it starts, with the size it would need.
    #[arg(long, value_name = "MB", default_value_t = 2000.0, allow_negative_numbers = true)]
    max_output_mb: f64,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// How `simulate` computes the responses.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Time integration of the nonlinear model.
    Time,
    /// Frequency-domain response of the linearised model.
    Spectral,
}

fn run_spectral(args: &Args, vehicle: &ridelab_model::VehicleFile, asm: &Assembly) -> anyhow::Result<()> {
    let spec = args.run.terrain.spec(&vehicle.default_terrain())?;
    let (lin, lin_text) = super::linearise_at::choose(args.velocity_rms, args.linearise_at.as_deref(), asm)?;
    let wall = std::time::Instant::now();
    let r = ridelab_study::spectral::spectral_response(vehicle, asm, &spec, args.run.speed, 4000, &lin)?;
    let summary = json!({
        "ridelab_version": env!("CARGO_PKG_VERSION"),
        "vehicle": asm.name,
        "mount": asm.mount.clone().or_else(|| vehicle.mounts.as_ref().map(|m| m.default.clone())),
        "config": {
            "method": "spectral",
            "speed_m_per_s": args.run.speed,
            "linearisation": lin_text,
            "linearisation_by_connection": super::linearise_at::to_json(asm, &lin),
            "terrain": args.run.terrain.describe(&vehicle.default_terrain()),
            "loads": super::run_args::RunArgs::loads_json(vehicle),
        },
        "responses": r.responses,
        "method": r.method,
        "wall_time_s": wall.elapsed().as_secs_f64(),
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "ridelab simulate --method spectral: vehicle {}, mount {}",
            asm.name,
            summary["mount"].as_str().unwrap_or("-")
        );
        println!("  {}", r.method);
        println!(
            "  {:<14} {:>12} {:>12} {:>12} {:>12} {:>10}",
            "response", "rms", "weighted", "terrain rms", "drum rms", "unit"
        );
        for (name, v) in &r.responses {
            println!(
                "  {:<14} {:>12.5} {:>12.5} {:>12.5} {:>12.5} {:>10}",
                name,
                v.rms,
                v.weighted_rms.unwrap_or(f64::NAN),
                v.terrain_rms,
                v.eccentric_rms,
                v.unit
            );
        }
    }
    Ok(())
}

/// Every check `run` makes before it starts work: loads the vehicle, applies
/// the eccentric options, assembles the mount and validates the run, terrain
/// and method options (usage and input errors, exit code 2). Cheap and
/// bounded: it generates no terrain, reads no terrain file and integrates
/// nothing.
pub fn prepare(args: &Args) -> anyhow::Result<(ridelab_model::VehicleFile, Assembly)> {
    let (mut vehicle, label) = args.vehicle.load()?;
    args.run.apply_eccentric(&mut vehicle)?;
    let asm = Assembly::new(&vehicle, args.mount.as_deref(), &label)?;
    args.run.check()?;
    if args.method == Method::Spectral {
        if args.run.terrain.terrain_csv.is_some() {
            crate::usage!("--method spectral needs a terrain PSD (--terrain ...), not --terrain-csv");
        }
        if args.out.is_some() {
            crate::usage!("--method spectral writes no time series; drop --out");
        }
        super::linearise_at::linearisation(args.velocity_rms)?;
    } else if args.velocity_rms.is_some() {
        crate::usage!("--velocity-rms: only used with --method spectral");
    } else if args.linearise_at.is_some() {
        crate::usage!("--linearise-at: only used with --method spectral");
    }
    if args.run.terrain.terrain_csv.is_none() {
        args.run.terrain.spec(&vehicle.default_terrain())?;
    }
    Ok((vehicle, asm))
}

/// Runs `ridelab simulate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (vehicle, asm) = prepare(&args)?;
    if args.method == Method::Spectral {
        return run_spectral(&args, &vehicle, &asm);
    }
    let default_terrain = vehicle.default_terrain();
    let terrain = match asm.terrain_range_m(args.run.speed, args.run.duration) {
        Some((lo, hi)) => {
            args.run.check_terrain_memory(&default_terrain, lo, hi)?;
            Some(args.run.terrain.build_profile(&default_terrain, lo, hi)?)
        }
        None => None,
    };
    let config = args.run.config();
    if !(args.max_output_mb.is_finite() && args.max_output_mb > 0.0) {
        crate::usage!("--max-output-mb: must be a finite number of MB > 0, got {}", args.max_output_mb);
    }
    if args.out.is_some() {
        let bytes = csv_size_estimate(&asm, &config);
        if bytes > args.max_output_mb * 1e6 {
            crate::usage!(
                "--out: timeseries.csv would need about {} MB ({} samples x {} columns at about 24 bytes per value); the limit is --max-output-mb {} MB. Shorten --duration, lower --sample-rate, drop --out (statistics only), or raise --max-output-mb",
                if bytes >= 1e8 { format!("{:.0}", bytes / 1e6) } else { format!("{:.2}", bytes / 1e6) },
                ridelab_model::run::sample_count(&config),
                1 + 3 * asm.n_dof(),
                args.max_output_mb
            );
        }
    }
    let settings = ridelab_study::EvaluationSettings::default();
    let mut stats = ridelab_study::stream::StreamingEvaluation::new(
        &asm,
        &vehicle.responses,
        &config,
        args.run.settle,
        &settings,
        None,
    )?;
    let mut levels = ridelab_study::element_levels::ElementLevels::new(
        &asm,
        terrain.as_ref(),
        args.run.speed,
        args.run.settle,
    );
    let wall = std::time::Instant::now();
    let run = |sink: &mut dyn ridelab_model::SampleSink| {
        ridelab_model::simulate_into(&asm, terrain.as_ref(), &config, sink)
    };
    let out = match &args.out {
        None => run(&mut ridelab_study::stream::Tee(&mut stats, &mut levels)),
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
            let mut result = None;
            let csv_path = dir.join("timeseries.csv");
            ridelab_io::write_atomic::<anyhow::Error>(&csv_path, |w| {
                let mut csv = CsvSink::new(w, &asm)?;
                let mut both = ridelab_study::stream::Tee(&mut levels, &mut csv);
                let r = run(&mut ridelab_study::stream::Tee(&mut stats, &mut both));
                if let Some(e) = csv.error.take() {
                    return Err(anyhow::Error::new(e).context("writing the time series"));
                }
                let failed = r.is_err();
                result = Some(r);
                if failed {
                    // Leave no complete-looking file behind.
                    anyhow::bail!("the run failed");
                }
                Ok(())
            })
            .with_context(|| format!("writing {}", csv_path.display()))
            .or_else(|e| {
                if result.as_ref().is_some_and(|r| r.is_err()) {
                    Ok(())
                } else {
                    Err(e)
                }
            })?;
            result.expect("the time series writer ran")
        }
    };
    let out = match out {
        Err(ridelab_model::RunError::Sink { .. }) => match stats.finish() {
            Err(e) => return Err(e.into()),
            Ok(_) => anyhow::bail!("the statistics failed"),
        },
        other => other?,
    };
    let wall_s = wall.elapsed().as_secs_f64();
    let (responses, _, _) = stats.finish()?;
    let checked = ridelab_study::accuracy::CheckedRun {
        asm: &asm,
        responses: &vehicle.responses,
        profile: terrain.as_ref(),
        config: &config,
        settle_s: args.run.settle,
        evaluation: &settings,
        cancel: None,
    };
    let accuracy =
        ridelab_study::accuracy::check(args.run.accuracy_check(), &checked, &out.stats, &responses);
    let mut warnings = out.warnings.clone();
    warnings.extend(accuracy.warning());
    // Each element's response level (for `--linearise-at`).
    let elements = levels.finish()?.into_iter().map(|l| (l.connection.clone(), l)).collect();
    let n = asm.n_dof();
    let equilibrium = (0..n).map(|i| (asm.dof_names[i].clone(), out.equilibrium.state[i])).collect();
    let internal = asm
        .state_names
        .iter()
        .enumerate()
        .map(|(j, (s, _))| (s.clone(), out.equilibrium.state[2 * n + j]))
        .collect();
    let tol = args.run.tolerance();
    let report = ridelab_study::run_report::RunReport {
        ridelab_version: env!("CARGO_PKG_VERSION").into(),
        vehicle: asm.name.clone(),
        mount: asm.mount.clone().or_else(|| vehicle.mounts.as_ref().map(|m| m.default.clone())),
        config: json!({
            "duration_s": args.run.duration,
            "speed_m_per_s": args.run.speed,
            "sample_rate_hz": args.run.sample_rate,
            "settle_s": args.run.settle,
            "terrain": args.run.terrain.describe(&default_terrain),
            "loads": super::run_args::RunArgs::loads_json(&vehicle),
        }),
        equilibrium,
        equilibrium_internal_states: internal,
        equilibrium_newton_iterations: out.equilibrium.iterations,
        responses,
        elements,
        elements_note: ridelab_study::run_report::ELEMENTS_NOTE.into(),
        solver: ridelab_study::run_report::SolverReport {
            integrator: match args.run.integrator {
                super::run_args::IntegratorChoice::Exponential => "exponential",
                super::run_args::IntegratorChoice::Dopri5 => "dopri5",
            }
            .into(),
            method: args.run.integrator_description(),
            rtol: tol.rtol,
            atol: tol.atol,
            stats: out.stats,
            stats_note: ridelab_study::run_report::STATS_NOTE.into(),
            accuracy,
            accuracy_note: ridelab_study::run_report::ACCURACY_NOTE.into(),
            warnings: warnings.clone(),
            wall_time_s: wall_s,
            timing_note: ridelab_study::run_report::TIMING_NOTE.into(),
            timing: (&out.timing).into(),
        },
    };
    let summary = serde_json::to_value(&report)?;
    if let Some(dir) = &args.out {
        let path = dir.join("summary.json");
        ridelab_io::write_atomic::<anyhow::Error>(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, &summary)?;
            Ok(writeln!(w)?)
        })
        .with_context(|| format!("writing {}", path.display()))?;
    }
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_human(&summary);
    }
    Ok(())
}

use std::io::Write;

/// Estimated size of timeseries.csv, bytes: a time column and three columns
/// per DOF, about 24 bytes per value (`{:e}` of an f64 and a comma).
fn csv_size_estimate(asm: &Assembly, config: &ridelab_model::RunConfig) -> f64 {
    ridelab_model::run::sample_count(config) as f64 * (1 + 3 * asm.n_dof()) as f64 * 24.0
}

/// Writes each sample as a CSV row as the run produces it.
struct CsvSink<'a> {
    w: &'a mut dyn Write,
    n: usize,
    error: Option<std::io::Error>,
}

impl<'a> CsvSink<'a> {
    fn new(w: &'a mut dyn Write, asm: &Assembly) -> anyhow::Result<Self> {
        let unit = |base: &str, suffix: &str| match (base, suffix) {
            ("m", "") => "m".to_string(),
            ("rad", "") => "rad".to_string(),
            (b, "d") => format!("{b}_per_s"),
            (b, _) => format!("{b}_per_s2"),
        };
        let mut header = vec!["time_s".to_string()];
        for (name, base) in asm.dof_names.iter().zip(&asm.dof_units) {
            header.push(format!("{name}_{}", unit(base, "")));
            header.push(format!("{name}_dot_{}", unit(base, "d")));
            header.push(format!("{name}_ddot_{}", unit(base, "dd")));
        }
        writeln!(w, "{}", header.join(","))?;
        Ok(Self { w, n: asm.n_dof(), error: None })
    }

    fn row(&mut self, t: f64, y: &[f64], dy: &[f64]) -> std::io::Result<()> {
        let n = self.n;
        write!(self.w, "{t}")?;
        for d in 0..n {
            write!(self.w, ",{:e},{:e},{:e}", y[d], y[n + d], dy[n + d])?;
        }
        writeln!(self.w)
    }
}

impl ridelab_model::SampleSink for CsvSink<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), ridelab_model::RunError> {
        self.row(t_s, y, dy).map_err(|e| {
            let reason = format!("writing the time series: {e}");
            self.error = Some(e);
            ridelab_model::RunError::Sink { reason }
        })
    }
}

fn print_human(s: &serde_json::Value) {
    println!(
        "ridelab simulate: vehicle {}, mount {}",
        s["vehicle"].as_str().unwrap_or("?"),
        s["mount"].as_str().unwrap_or("-")
    );
    let c = &s["config"];
    println!(
        "  {} s at {} m/s, terrain {}, sampled at {} Hz, statistics from {} s",
        c["duration_s"],
        c["speed_m_per_s"],
        c["terrain"]["summary"].as_str().unwrap_or("?"),
        c["sample_rate_hz"],
        c["settle_s"]
    );
    println!(
        "  {:<14} {:>8} {:>12} {:>12} {:>9} {:>10}",
        "response", "dof", "rms", "weighted", "weighting", "unit"
    );
    if let Some(r) = s["responses"].as_object() {
        for (name, v) in r {
            println!(
                "  {:<14} {:>8} {:>12.5} {:>12.5} {:>9} {:>10}",
                name,
                v["dof"].as_str().unwrap_or(""),
                v["rms"].as_f64().unwrap_or(f64::NAN),
                v["weighted_rms"].as_f64().unwrap_or(f64::NAN),
                v["weighting"].as_str().unwrap_or("-"),
                v["unit"].as_str().unwrap_or("")
            );
        }
    }
    let sv = &s["solver"];
    println!(
        "  solver: {} steps ({} rejected), {} RHS evaluations, {:.3} s wall",
        sv["steps"],
        sv["rejected"],
        sv["rhs_evaluations"],
        sv["wall_time_s"].as_f64().unwrap_or(0.0)
    );
    if let Some(w) = sv["warnings"].as_array().filter(|w| !w.is_empty()) {
        println!("  warnings: {} (on stderr)", w.len());
    }
}
