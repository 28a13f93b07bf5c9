//! `ridelab compaction FILE`: the compaction meter values (CMV, RMV, the
//! harmonics) of a drum's measured vertical acceleration
//! ([`ridelab_signal::compaction`]) and, with the eccentric's angle and the
//! drum's masses, its contact, mode and `k_B`
//! ([`ridelab_signal::drum_contact`]; docs/compaction.md).

use super::read_args::ReadArgs;
use ridelab_comfort::csv_input::read_csv;
use ridelab_signal::compaction::{compaction_values, CompactionValues};
use ridelab_signal::drum_contact::{drum_contact, DrumChannels, DrumContact, DrumParameters};
use ridelab_study::compaction::MEASURED_DRUM_PLAUSIBLE;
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
    /// The column of the eccentric's angle, rad, increasing with the
    /// rotation, its force up when the angle is pi/2 (F = m_e e w^2 sin angle;
    /// wrapped angles are unwrapped). With it the drum's contact, mode and
    /// k_B are reported; needs --drum-mass, --eccentric-moment, --static-load.
    #[arg(long, value_name = "NAME", requires_all = ["drum_mass", "eccentric_moment", "static_load"])]
    eccentric_angle: Option<String>,
    /// The drum's mass m_d, kg (the mass the acceleration is measured on).
    #[arg(long, value_name = "KG", allow_negative_numbers = true, requires = "eccentric_angle")]
    drum_mass: Option<f64>,
    /// The eccentric moment m_e e, kg m.
    #[arg(long, value_name = "KG_M", allow_negative_numbers = true, requires = "eccentric_angle")]
    eccentric_moment: Option<f64>,
    /// The static load the soil carries, N: the drum's and the frame's weight (m_d + m_f) g.
    #[arg(long, value_name = "N", allow_negative_numbers = true, requires = "eccentric_angle")]
    static_load: Option<f64>,
    /// The column of the frame's vertical acceleration above the drum
    /// (m/s^2, up): its inertia enters the contact force, which matters
    /// once the drum jumps. Needs --frame-mass.
    #[arg(long, value_name = "NAME", requires_all = ["eccentric_angle", "frame_mass"])]
    frame_channel: Option<String>,
    /// The frame's mass m_f on the drum, kg (with --frame-channel).
    #[arg(long, value_name = "KG", allow_negative_numbers = true, requires = "frame_channel")]
    frame_mass: Option<f64>,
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
    /// The column of the eccentric's angle, if given.
    #[serde(skip_serializing_if = "Option::is_none")]
    eccentric_angle_channel: Option<String>,
    /// Contact, mode and k_B, with the eccentric's angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    drum: Option<DrumContact>,
    /// The drum's options outside their plausible ranges
    /// ([`ridelab_study::compaction::MEASURED_DRUM_PLAUSIBLE`]), also on stderr.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    warnings: Vec<String>,
}

/// A warning for each drum option outside its plausible range, naming the
/// option (`--drum-mass`), its value, the range and why.
fn implausible(p: &DrumParameters) -> Vec<String> {
    MEASURED_DRUM_PLAUSIBLE
        .iter()
        .filter_map(|r| {
            let v = (r.value)(p)?;
            let flag = match r.field {
                "drum_mass_kg" => "--drum-mass",
                "static_load_n" => "--static-load",
                "frame_mass_kg" => "--frame-mass",
                other => other,
            };
            (v.is_finite() && !(r.min..=r.max).contains(&v))
                .then(|| ridelab_model::plausible::warning("option", flag, v, r))
        })
        .collect()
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
    for (flag, v, unit) in [
        ("--drum-mass", args.drum_mass, "kg"),
        ("--eccentric-moment", args.eccentric_moment, "kg m"),
        ("--static-load", args.static_load, "N"),
        ("--frame-mass", args.frame_mass, "kg"),
    ] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
            crate::usage!("option {flag}: must be a positive number of {unit}, got {v}");
        }
    }
    let mut channels = vec![args.channel.clone()];
    channels.extend(args.eccentric_angle.clone());
    channels.extend(args.frame_channel.clone());
    args.read.options(channels)
}

/// Runs `ridelab compaction`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let read = prepare(&args)?;
    let signals = read_csv(&args.file, &read)?;
    let x = signals.require(&args.channel)?;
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
    let mut warnings = Vec::new();
    let drum = match &args.eccentric_angle {
        None => None,
        Some(name) => {
            let angle = signals.require(name)?;
            let p = DrumParameters {
                drum_mass_kg: args.drum_mass.expect("clap requires it"),
                eccentric_moment_kg_m: args.eccentric_moment.expect("clap requires it"),
                static_load_n: args.static_load.expect("clap requires it"),
                frame_mass_kg: args.frame_mass,
            };
            warnings = implausible(&p);
            let frame = args.frame_channel.as_ref().map(|f| signals.require(f)).transpose()?;
            let channels = DrumChannels {
                drum_acceleration: &x[k0..],
                eccentric_angle_rad: &angle[k0..],
                frame_acceleration: frame.map(|f| &f[k0..]),
            };
            Some(drum_contact(&channels, fs, values.fundamental_hz, &p).map_err(|e| {
                super::UsageError(format!(
                    "{}: channels `{}`, `{name}`: {e}",
                    args.file.display(),
                    args.channel
                ))
            })?)
        }
    };
    let report = CompactionFileReport {
        file: args.file.display().to_string(),
        channel: args.channel.clone(),
        sample_rate_hz: signals.sample_rate_hz,
        stats_start_s: args.stats_start,
        values,
        eccentric_angle_channel: args.eccentric_angle.clone(),
        drum,
        warnings,
    };
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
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
    if let Some(d) = &report.drum {
        let k_b = d
            .soil_stiffness_n_per_m
            .map_or("not defined out of contact".into(), |k| format!("{:.4e} N/m", k));
        println!(
            "  drum: {} ({} of {} cycles lose contact, contact {:.1} % of the time, least contact force {:.0} N); k_B {k_b}; displacement {:.3} mm, lag {:.3} rad",
            d.mode.words(),
            d.contact_loss_cycles,
            d.cycles,
            100.0 * d.contact_fraction,
            d.min_contact_force_n,
            1e3 * d.displacement_amplitude_m,
            d.phase_lag_rad
        );
    }
    Ok(())
}
