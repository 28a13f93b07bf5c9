//! `ridelab compaction FILE`: the compaction meter values (CMV, RMV, the
//! harmonics) of a drum's measured vertical acceleration
//! ([`ridelab_signal::compaction`]; docs/compaction.md).

use super::read_args::ReadArgs;
use ridelab_comfort::csv_input::read_csv;
use ridelab_signal::compaction::{compaction_values, CompactionValues};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `ridelab compaction`.
#[derive(clap::Args)]
pub struct Args {
    /// Measurement file holding the drum's vertical acceleration, read as
    /// `ridelab evaluate` reads one (units converted to m/s^2).
    file: PathBuf,
    /// The column of the drum's vertical acceleration.
    #[arg(long, value_name = "NAME")]
    channel: String,
    /// The excitation frequency, Hz (default: found between 20 and 60 Hz).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    frequency: Option<f64>,
    /// The analysis starts at this time, s (a start-up before it is left out).
    #[arg(long, default_value_t = 0.0, value_name = "S", allow_negative_numbers = true)]
    stats_start: f64,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// How the file is read.
    #[command(flatten)]
    read: ReadArgs,
}

/// What `ridelab compaction --json` prints.
#[derive(Serialize)]
struct CompactionFileReport {
    /// The file read.
    file: String,
    /// Its column.
    channel: String,
    /// Its sample rate, Hz.
    sample_rate_hz: f64,
    /// The analysis start, s.
    stats_start_s: f64,
    /// CMV, RMV and the harmonics (m/s^2).
    #[serde(flatten)]
    values: CompactionValues,
}

/// Checks the options before the file is read.
pub fn prepare(args: &Args) -> anyhow::Result<ridelab_comfort::csv_input::ReadOptions> {
    if let Some(f) = args.frequency {
        if !(f.is_finite() && f > 0.0) {
            crate::usage!("option --frequency: must be a positive number of Hz, got {f}");
        }
    }
    if !(args.stats_start.is_finite() && args.stats_start >= 0.0) {
        crate::usage!("option --stats-start: must be a time >= 0 s, got {}", args.stats_start);
    }
    args.read.options(vec![args.channel.clone()])
}

/// Runs `ridelab compaction`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let read = prepare(&args)?;
    let signals = read_csv(&args.file, &read)?;
    let x = signals.channel(&args.channel).expect("the reader refuses a missing channel");
    let fs = signals.sample_rate_hz;
    let k0 = ridelab_comfort::first_sample_at(args.stats_start, fs);
    if k0 >= x.len() {
        crate::usage!(
            "{}: {} samples at {fs} Hz end before --stats-start {} s",
            args.file.display(),
            x.len(),
            args.stats_start
        );
    }
    let values = compaction_values(&x[k0..], fs, args.frequency).map_err(|e| {
        super::UsageError(format!("{}: channel `{}`: {e}", args.file.display(), args.channel))
    })?;
    let report = CompactionFileReport {
        file: args.file.display().to_string(),
        channel: args.channel.clone(),
        sample_rate_hz: signals.sample_rate_hz,
        stats_start_s: args.stats_start,
        values,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let v = &report.values;
    println!(
        "{} `{}`: {} Hz, fundamental {:.4} Hz ({}), {} periods of f/2",
        report.file,
        report.channel,
        report.sample_rate_hz,
        v.fundamental_hz,
        if v.fundamental_found { "found between 20 and 60 Hz" } else { "given" },
        v.periods
    );
    println!("  CMV {:.3} (300 A_2f/A_f), RMV {:.4} (A_f/2 / A_f)", v.cmv, v.rmv);
    for h in &v.harmonics {
        println!("  {:>4} f  {:>9.3} Hz  amplitude {:.5} m/s^2", h.order, h.frequency_hz, h.amplitude);
    }
    Ok(())
}
