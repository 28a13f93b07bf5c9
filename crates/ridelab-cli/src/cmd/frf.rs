//! `ridelab frf`: frequency responses of the linearised vehicle from each
//! input (terrain under each ground contact, each load's force, and each
//! track with the wheelbase delay) to the vehicle's responses; a CSV and a
//! magnitude plot per output into `--out DIR` (the typed result is
//! [`ridelab_study::linear_report::FrfReport`]; `--json` prints it).

use super::linearisation_args::LinearisationArgs;
use anyhow::Context;
use ridelab_model::frf::{default_outputs, frf_with, log_frequencies};
use ridelab_report::{write_figure, Figure, FigureKind, LinePlot, Scale, Series};
use ridelab_study::linear_report::FrfReport;
use std::path::PathBuf;

/// Arguments of `ridelab frf`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: LinearisationArgs,
    /// Output directory (created if missing): frf.csv and one plot per output.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 0.1, value_name = "HZ", allow_negative_numbers = true)]
    f_min: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 60.0, value_name = "HZ", allow_negative_numbers = true)]
    f_max: f64,
    /// Number of frequencies (logarithmically spaced).
    #[arg(long, default_value_t = 400, value_name = "N")]
    points: usize,
    /// Travel speed for the wheelbase delay of the per-track responses, m/s.
    #[arg(long, default_value_t = 0.83, value_name = "M_PER_S", allow_negative_numbers = true)]
    speed: f64,
    /// Also print the responses as JSON on stdout (magnitude and phase per
    /// output, input and frequency), instead of the list of files written.
    #[arg(long)]
    json: bool,
}

/// Runs `ridelab frf`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (vehicle, asm) = args.model.assemble()?;
    if !(args.f_min.is_finite() && args.f_min > 0.0) {
        crate::usage!("--f-min: must be a finite number of Hz > 0, got {}", args.f_min);
    }
    if !(args.f_max.is_finite() && args.f_max > args.f_min) {
        crate::usage!("--f-max: must be finite and above --f-min ({} Hz), got {}", args.f_min, args.f_max);
    }
    if !(2..=100_000).contains(&args.points) {
        crate::usage!("--points: must be between 2 and 100000, got {}", args.points);
    }
    if !(args.speed.is_finite() && args.speed > 0.0) {
        crate::usage!("--speed: must be a finite number of m/s > 0, got {}", args.speed);
    }
    let outputs = default_outputs(&vehicle);
    if outputs.is_empty() {
        crate::usage!("the vehicle defines no responses: nothing to compute");
    }
    let freqs = log_frequencies(args.f_min, args.f_max, args.points);
    let (lin, lin_text) = args.model.choose(&asm)?;
    let r = frf_with(&asm, &outputs, &freqs, &lin)?;
    let report = FrfReport::new(&asm, &r, args.speed, &lin_text)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let csv_path = args.out.join("frf.csv");
    ridelab_io::write_atomic::<anyhow::Error>(&csv_path, |w| Ok(report.write_csv(w)?))
        .with_context(|| format!("writing {}", csv_path.display()))?;
    // One magnitude plot per output and input unit (terrain m; force N).
    let mut written = vec![csv_path.display().to_string()];
    for (o, out) in report.outputs.iter().enumerate() {
        for unit in ["m", "N"] {
            let series: Vec<Series> = report
                .inputs
                .iter()
                .enumerate()
                .filter(|(_, inp)| inp.unit == unit)
                .map(|(i, inp)| Series::new(inp.name.clone(), freqs.clone(), report.magnitude[o][i].clone()))
                .collect();
            if series.is_empty() {
                continue;
            }
            let what = if unit == "m" { "terrain" } else { "force" };
            let fig = Figure {
                file_stem: format!("frf_{}_{what}", out.name),
                kind: FigureKind::Line(LinePlot {
                    title: format!(
                        "{}: response to {what} ({})",
                        out.name,
                        asm.mount.as_deref().unwrap_or("default")
                    ),
                    x_label: "Frequency (Hz)".into(),
                    y_label: format!("|H| (({})/{unit})", out.unit),
                    x_scale: Scale::Log10,
                    y_scale: Scale::Log10,
                    x_range: Some((args.f_min, args.f_max)),
                    series,
                }),
            };
            let wf = write_figure(&fig, &args.out).with_context(|| format!("plot {}", fig.file_stem))?;
            written.push(format!("{} (and .png)", wf.svg_path.display()));
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "ridelab frf: {} ({}), {} inputs x {} outputs at {} frequencies {}-{} Hz",
        asm.name,
        asm.mount.as_deref().unwrap_or("default mounts"),
        report.inputs.len(),
        report.outputs.len(),
        freqs.len(),
        args.f_min,
        args.f_max
    );
    for w in written {
        println!("  wrote {w}");
    }
    Ok(())
}
