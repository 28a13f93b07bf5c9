//! `ridelab fit`: the model's parameters fitted to a measured record
//! (docs/fit.md). Lowers its flags into a
//! [`ridelab_study::fit::FitRequest`], runs it and renders the
//! [`ridelab_study::fit::FitReport`] (text, `--json`, `--out DIR`).

use super::scenario_flags::lift;
use super::vehicle_args::VehicleArgs;
use anyhow::Context;
use ridelab_study::fit::{self, ChannelMapping, FitError, FitParameter, FitReport, FitRequest};
use std::path::PathBuf;

/// Arguments of `ridelab fit`.
#[derive(clap::Args)]
pub struct Args {
    /// The measured file (any dialect `evaluate` reads: a header of channel names with
    /// units, a time column or --measured-sample-rate); values in m/s^2 (or with their
    /// units in the header). Its time zero is the run's; its own sample rate.
    #[arg(long, value_name = "FILE")]
    measured: PathBuf,
    /// The measured file's sample rate, Hz, where it has no time column.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    measured_sample_rate: Option<f64>,
    /// Name of the measured file's time column, if the reader does not recognise it
    /// (its unit from the header, default s).
    #[arg(long, value_name = "NAME")]
    measured_time_column: Option<String>,
    /// The measured file's delimiter: `,`, `;`, `tab` (default: detected).
    #[arg(long, value_name = "CHAR")]
    measured_delimiter: Option<String>,
    /// The measured file's decimal mark: `point` or `comma` (default: detected).
    #[arg(long, value_name = "point|comma")]
    measured_decimal: Option<String>,
    /// Lines of the measured file to skip before the reader looks for the header.
    #[arg(long, value_name = "N", default_value_t = 0)]
    measured_skip_rows: usize,
    /// A measured column's unit where the file does not state it or states it wrongly:
    /// `m/s^2`, `g` (9.80665 m/s^2), `mm/s^2`, `cm/s^2` (repeatable).
    #[arg(long = "measured-unit", value_name = "COLUMN=UNIT")]
    measured_units: Vec<String>,
    /// A measured column and the vehicle's acceleration response it is compared with,
    /// e.g. `az=seat_heave` (repeatable).
    #[arg(long = "channel", value_name = "COLUMN=RESPONSE", required = true)]
    channels: Vec<String>,
    /// A parameter to fit and its range, in its unit: PATH as --set takes it, e.g.
    /// `connection."seat suspension".element.stiffness_n_per_m=8000:30000` (repeatable;
    /// a positive range is searched on a log scale).
    #[arg(long = "param", value_name = "PATH=LO:HI", required = true)]
    params: Vec<String>,
    /// The band of the objective, Hz: the one-third-octave bands whose centres lie in it.
    #[arg(long, value_name = "LO:HI", default_value = "0.5:20")]
    band: String,
    /// Starting points screened (a seeded Latin hypercube plus the box's centre; default
    /// 2 per parameter).
    #[arg(long, value_name = "N")]
    starts: Option<usize>,
    /// Levenberg-Marquardt runs from the best N starts.
    #[arg(long, value_name = "N", default_value_t = 2)]
    refine: usize,
    /// Seed of the starting points.
    #[arg(long, value_name = "N", default_value_t = 0)]
    start_seed: u64,
    /// Most runs of the whole fit.
    #[arg(long, value_name = "N", default_value_t = 240)]
    max_runs: usize,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    threads: Option<usize>,
    #[command(flatten)]
    vehicle: VehicleArgs,
    /// The mount variant (default: the vehicle's default).
    #[arg(long, value_name = "KIND")]
    mount: Option<String>,
    #[command(flatten)]
    run: super::run_args::RunArgs,
    /// Write fit.json, the overlays (SVG, PNG) and report.html into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the fit as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// A fit's input error as the flags' user reads it (exit code 2).
pub fn lift_fit(e: FitError) -> anyhow::Error {
    let usage = |m: String| anyhow::Error::new(super::UsageError(m));
    match e {
        FitError::Scenario(s) => lift(*s),
        FitError::UnknownParameter { path, source } => match *source {
            ridelab_study::scenario::ScenarioError::Path(p) => usage(format!("--param: {p}")),
            other => lift(other).context(format!("--param {path}")),
        },
        FitError::Range { field: "parameters", what, lo, hi, reason } => {
            usage(format!("--param {what}={lo}:{hi}: {reason}"))
        }
        FitError::Range { field: "band_hz", lo, hi, reason, .. } => {
            usage(format!("--band {lo}:{hi}: {reason}"))
        }
        FitError::Duplicate { path } => usage(format!("--param {path}: given twice")),
        e @ (FitError::UnknownResponse { .. } | FitError::NotAcceleration { .. }) => usage(format!("--{e}")),
        e @ (FitError::TooShort { .. } | FitError::NoBands { .. } | FitError::MeasuredChannel { .. }) => {
            usage(format!("--measured {e}"))
        }
        FitError::Measured(c) => anyhow::Error::new(c).context("--measured"),
        FitError::Syntax { field, text, expected } if field.starts_with("measured_read.") => {
            let flag = match field {
                "measured_read.time_column" => "--measured-time-column",
                "measured_read.delimiter" => "--measured-delimiter",
                "measured_read.decimal" => "--measured-decimal",
                _ => "--measured-unit",
            };
            usage(format!("{flag}: `{text}` is not {expected}"))
        }
        e @ (FitError::Syntax { .. } | FitError::Missing { .. } | FitError::Range { .. }) => {
            usage(e.to_string())
        }
        e @ (FitError::BaseRun(_) | FitError::NoStart(_)) => anyhow::Error::new(e),
    }
}

/// `--measured-unit COLUMN=UNIT` options by column.
fn measured_units(specs: &[String]) -> anyhow::Result<std::collections::BTreeMap<String, String>> {
    let mut units = std::collections::BTreeMap::new();
    for spec in specs {
        let Some((name, unit)) = spec.rsplit_once('=') else {
            crate::usage!("--measured-unit `{spec}`: expected COLUMN=UNIT (e.g. az=g)");
        };
        units.insert(name.trim().to_string(), unit.trim().to_string());
    }
    Ok(units)
}

/// The fit request these flags ask for.
pub fn request(args: &Args) -> anyhow::Result<FitRequest> {
    let mut channels = Vec::new();
    for c in &args.channels {
        match c.parse::<ChannelMapping>() {
            Ok(m) => channels.push(m),
            Err(_) => crate::usage!("--channel `{c}`: expected COLUMN=RESPONSE (e.g. az=seat_heave)"),
        }
    }
    let mut parameters = Vec::new();
    for p in &args.params {
        match p.parse::<FitParameter>() {
            Ok(m) => parameters.push(m),
            Err(_) => crate::usage!(
                "--param `{p}`: expected PATH=LO:HI (e.g. connection.tyre.element.stiffness_n_per_m=1e5:4e5)"
            ),
        }
    }
    let band = match fit::request::parse_band(&args.band) {
        Ok(b) => b,
        Err(_) => crate::usage!("--band `{}`: expected LO:HI in Hz (e.g. 0.5:20)", args.band),
    };
    if let Some(fs) = args.measured_sample_rate {
        if !(fs.is_finite() && fs > 0.0) {
            crate::usage!("--measured-sample-rate: must be a rate in Hz above 0, got {fs}");
        }
    }
    let mut req = FitRequest::new(
        args.run.scenario(&args.vehicle, args.mount.clone())?,
        args.measured.clone(),
        channels,
        parameters,
    );
    req.measured_sample_rate_hz = args.measured_sample_rate;
    req.measured_read = ridelab_comfort::csv_input::ReadFields {
        time_column: args.measured_time_column.clone(),
        delimiter: args.measured_delimiter.clone(),
        decimal: args.measured_decimal.clone(),
        skip_rows: args.measured_skip_rows,
        units: measured_units(&args.measured_units)?,
    };
    req.band_hz = band;
    req.starts = args.starts;
    req.refine = args.refine;
    req.seed = args.start_seed;
    req.max_runs = args.max_runs;
    Ok(req)
}

/// Checks the flags and reads the measurement (usage and input errors, exit code 2).
pub fn prepare(args: &Args) -> anyhow::Result<fit::PreparedFit> {
    if args.threads == Some(0) {
        crate::usage!("--threads: must be at least 1");
    }
    if args.refine == 0 {
        crate::usage!("--refine: must be at least 1");
    }
    fit::prepare(&request(args)?).map_err(lift_fit)
}

/// Runs `ridelab fit`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let pf = prepare(&args)?;
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("--threads")?;
    }
    let report = fit::run(&pf).map_err(lift_fit)?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let doc = serde_json::to_value(&report)?;
    if let Some(dir) = &args.out {
        fit::figures::write_outputs(dir, &doc, &report)
            .with_context(|| format!("--out {}", dir.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_text(&report);
    }
    Ok(())
}

fn print_text(r: &FitReport) {
    println!(
        "fit of `{}` to {} ({} Hz), window {} to {} s",
        r.vehicle, r.measured, r.measured_sample_rate_hz, r.window_s[0], r.window_s[1]
    );
    println!("{:<60} {:>14} {:>30}  identifiable", "parameter", "value", "95 % interval");
    for path in &r.parameter_order {
        let p = &r.parameters[path];
        let ci = p.ci95.map_or("-".to_string(), |[lo, hi]| format!("[{lo:.5e}, {hi:.5e}]"));
        println!("{path:<60} {:>14.6e} {ci:>30}  {}", p.value, if p.identifiable { "yes" } else { "NO" });
    }
    for c in &r.channels {
        let used: Vec<String> =
            c.bands.iter().filter(|b| b.used).map(|b| format!("{:.3}", b.centre_hz)).collect();
        println!(
            "{} = {}: bands used (Hz) {}; a_w measured {:.4}, before {:.4}, after {:.4} m/s^2",
            c.column,
            c.response,
            used.join(" "),
            c.measured_rms_m_per_s2,
            c.before_rms_m_per_s2,
            c.after_rms_m_per_s2
        );
    }
    println!(
        "band residual r.m.s.: {:.2} dB before, {:.2} dB after; {} runs in {:.1} s",
        r.rms_band_residual_before_db, r.rms_band_residual_after_db, r.runs, r.wall_time_s
    );
}
