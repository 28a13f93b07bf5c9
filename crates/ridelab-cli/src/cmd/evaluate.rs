//! `ridelab evaluate FILE`: ISO 2631-1 evaluation of measured accelerations in a CSV file.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;

use super::read_args::ReadArgs;
use anyhow::Context;
use ridelab_comfort::assessment::{assess, EvaluationReport};
use ridelab_comfort::csv_input::ReadOptions;
use ridelab_comfort::iso2631_5::{assess_shocks, AnnexC, Sex, ShockAssessment, ShockOptions, WorkingLife};
use ridelab_comfort::judgement::DirectiveJudgement;
use ridelab_comfort::measurement::{evaluate_file, ChannelMap, Measurement, MeasurementError};
use ridelab_comfort::total_value::{Axis, ChannelPlace, Location};
use ridelab_comfort::{ChannelEvaluation, ComfortError, EvaluationOptions, Realisation, Weighting};

/// Arguments of `ridelab evaluate`.
#[derive(clap::Args)]
pub struct Args {
    /// Measurement file: a header row of channel names (units in brackets allowed,
    /// `az [m/s^2]`, `Z (g)`), optionally a units row, one row per sample; delimiter
    /// (`,` `;` tab), decimal mark, preamble and `#` comments detected. Values are
    /// converted to m/s² (rad/s² rotational).
    file: PathBuf,
    /// Daily exposure time for the health zone and A(8), h.
    #[arg(long, default_value_t = 8.0, value_name = "H", allow_negative_numbers = true)]
    exposure_hours: f64,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Write the PSD of every channel (CSV, units in the header) to this file.
    #[arg(long, value_name = "OUT.csv")]
    psd: Option<PathBuf>,
    /// ISO 2631-5 of the seat's z channel.
    #[command(flatten)]
    shocks: ShockArgs,
    /// How the file is read and evaluated.
    #[command(flatten)]
    pub measurement: MeasurementArgs,
}

/// ISO 2631-5 (repeated shocks) of the seat's z channel (shared by
/// `evaluate` and `exposure`).
#[derive(clap::Args, Clone, Debug)]
pub struct ShockArgs {
    /// Also evaluate the seat's z channel for repeated shocks to ISO 2631-5:2018:
    /// spine response peaks, acceleration dose D_z, daily dose D_zd for the
    /// daily exposure, and Annex C's compressive dose S_d, factor R and
    /// probability P (male and female).
    #[arg(long = "iso2631-5")]
    pub iso2631_5: bool,
    /// ISO 2631-5 Annex C: age at the start of exposure, years [default: 20].
    #[arg(long, value_name = "YEARS", requires = "iso2631_5", allow_negative_numbers = true)]
    start_age: Option<f64>,
    /// ISO 2631-5 Annex C: years of exposure [default: 20].
    #[arg(long, value_name = "N", requires = "iso2631_5")]
    exposure_years: Option<u32>,
    /// ISO 2631-5 Annex C: exposure days per year [default: 120, Annex C's example].
    #[arg(long, value_name = "N", requires = "iso2631_5", allow_negative_numbers = true)]
    days_per_year: Option<f64>,
    /// ISO 2631-5 Annex C: static compressive stress of the lumbar spine from
    /// gravity S_stat, MPa [default: 0.25, ISO 2631-5:2004 Annex B's constant].
    #[arg(long, value_name = "MPA", requires = "iso2631_5", allow_negative_numbers = true)]
    static_stress: Option<f64>,
}

impl ShockArgs {
    /// The checked working life, if --iso2631-5 is given (usage errors, exit code 2).
    pub fn working_life(&self) -> anyhow::Result<Option<WorkingLife>> {
        if !self.iso2631_5 {
            return Ok(None);
        }
        let d = WorkingLife::default();
        let working_life = WorkingLife {
            start_age_years: self.start_age.unwrap_or(d.start_age_years),
            exposure_years: self.exposure_years.unwrap_or(d.exposure_years),
            days_per_year: self.days_per_year.unwrap_or(d.days_per_year),
            static_stress_mpa: self.static_stress.unwrap_or(d.static_stress_mpa),
        };
        let b = working_life.start_age_years;
        if !(b.is_finite() && b >= 0.0) {
            crate::usage!("option --start-age: must be a number of years >= 0, got {b}");
        }
        if working_life.exposure_years == 0 {
            crate::usage!("option --exposure-years: must be at least 1");
        }
        let n = working_life.days_per_year;
        if !(n.is_finite() && n > 0.0 && n <= 366.0) {
            crate::usage!("option --days-per-year: must be more than 0 and at most 366, got {n}");
        }
        let s = working_life.static_stress_mpa;
        if !(s.is_finite() && s >= 0.0) {
            crate::usage!("option --static-stress: must be a number of MPa >= 0, got {s}");
        }
        // What is left to fail is the age Annex C's strength line reaches.
        if let Err(ComfortError::BadOption { reason, .. }) =
            ridelab_comfort::iso2631_5::r_factor(0.0, &working_life, Sex::Male)
        {
            let flags = if self.static_stress.is_some() {
                "options --start-age, --exposure-years and --static-stress"
            } else {
                "options --start-age and --exposure-years"
            };
            crate::usage!("{flags}: {reason}");
        }
        Ok(Some(working_life))
    }
}

/// The seat z channel's samples from the statistics start on, assessed to
/// ISO 2631-5 (errors name the file and the channel).
pub fn assess_seat_shocks(
    file: &std::path::Path,
    m: &Measurement,
    window: &EvaluationOptions,
    opts: &ShockOptions,
) -> Result<Option<ShockAssessment>, MeasurementError> {
    let Some((name, samples)) = m.seat_z() else { return Ok(None) };
    // The statistics start as ISO 2631-1's do: the user's, or after the spine filter's start-up.
    let opts =
        ShockOptions { stats_start_s: window.stats_start_s, skip_start_up: window.skip_start_up, ..*opts };
    assess_shocks(samples, m.sample_rate_hz, &opts).map(Some).map_err(|source| MeasurementError::Channel {
        file: file.to_path_buf(),
        name: name.to_string(),
        source,
    })
}

/// How a measurement file is read and its channels evaluated (shared by
/// `evaluate` and `exposure`).
#[derive(clap::Args, Clone, Debug)]
pub struct MeasurementArgs {
    /// Map a column to a location and axis, e.g. `az=seat:z`, `rx=seat:rx`, `bx=backrest:x`
    /// (locations: seat, backrest, feet (the seated person's total), floor (a standing
    /// person's, apart), seat_base (a seat's base for SEAT, in no total); axes: x, y, z,
    /// rx, ry, rz). Repeatable.
    #[arg(long = "channel", value_name = "NAME=LOCATION:AXIS")]
    channels: Vec<String>,
    /// How the file is read.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Integration time of the running r.m.s. behind MTVV, s (ISO 2631-1: 1 s;
    /// ISO 8041-1 also tests 0.125 s and 8 s).
    #[arg(long, default_value_t = 1.0, value_name = "S", allow_negative_numbers = true)]
    integration_time: f64,
    /// Statistics start at this time, s [default: after the weighting filter's
    /// start-up, 3.9 s for Wk and Wd (19.5 s for Wf), where the record is more
    /// than twice as long; else 0].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    stats_start: Option<f64>,
    /// Override the weighting a channel's axis implies, e.g. `az=Wb`; `Wf` (motion
    /// sickness), `Wm` (buildings, ISO 2631-2) and `band` (band-limiting only:
    /// unweighted values) are not judged for comfort, health or 2002/44/EC. Repeatable.
    #[arg(long = "weighting", value_name = "NAME=W")]
    weightings: Vec<String>,
    /// Weighting filter realisation: exact (frequency domain) or iir (causal).
    #[arg(long, default_value = "exact", value_name = "exact|iir")]
    realisation: String,
}

/// The checked options of a measurement, before the file is read.
pub struct Plan {
    /// The weighting filters' realisation.
    pub realisation: Realisation,
    /// How the file is read.
    pub read: ReadOptions,
    /// The channels mapped, each with its weighting.
    pub maps: Vec<ChannelMap>,
    /// The evaluation's options.
    pub options: EvaluationOptions,
}

/// Checks `evaluate`'s options (usage errors, exit code 2) before any file is read.
pub fn prepare(args: &Args) -> anyhow::Result<(Plan, Option<ShockOptions>)> {
    if let Err(reason) = ridelab_comfort::judgement::check_exposure_hours(args.exposure_hours) {
        crate::usage!("option --exposure-hours: {reason}");
    }
    let plan = args.measurement.plan()?;
    let shocks = match args.shocks.working_life()? {
        Some(working_life) => {
            let seat_z = ChannelPlace { location: Location::Seat, axis: Axis::Z };
            if !plan.maps.iter().any(|m| m.place == seat_z) {
                crate::usage!(
                    "option --iso2631-5: map the seat's vertical channel, e.g. --channel az=seat:z"
                );
            }
            Some(ShockOptions { exposure_hours: args.exposure_hours, working_life, ..Default::default() })
        }
        None => None,
    };
    Ok((plan, shocks))
}

impl MeasurementArgs {
    /// No option given (every value its default).
    pub fn is_default(&self) -> bool {
        self.channels.is_empty()
            && self.read.is_default()
            && self.weightings.is_empty()
            && self.realisation == "exact"
            && self.stats_start.is_none()
            && self.integration_time == 1.0
    }

    /// The checked plan of reading and evaluation.
    pub fn plan(&self) -> anyhow::Result<Plan> {
        let args = self;
        let Ok(realisation) = args.realisation.parse::<Realisation>() else {
            crate::usage!("option --realisation: `{}` is neither `exact` nor `iir`", args.realisation);
        };
        let mut overrides: BTreeMap<String, Weighting> = BTreeMap::new();
        for spec in &args.weightings {
            let Some((name, w)) = spec.rsplit_once('=') else {
                crate::usage!("option --weighting: `{spec}` is not NAME=W (e.g. az=Wb)");
            };
            let w: Weighting = w.parse().with_context(|| format!("option --weighting `{spec}`"))?;
            overrides.insert(name.trim().to_string(), w);
        }
        if args.channels.is_empty() {
            crate::usage!("option --channel: map at least one column, e.g. --channel az=seat:z");
        }
        let mut places = Vec::new();
        for spec in &args.channels {
            let Some((name, place)) = spec.rsplit_once('=') else {
                crate::usage!("option --channel: `{spec}` is not NAME=LOCATION:AXIS (e.g. az=seat:z)");
            };
            let place: ChannelPlace = place.parse().with_context(|| format!("option --channel `{spec}`"))?;
            places.push((name.trim().to_string(), place));
        }
        for name in overrides.keys() {
            if !places.iter().any(|(n, _)| n == name) {
                crate::usage!("option --weighting: `{name}` is not a channel given with --channel");
            }
        }
        for (i, (name, place)) in places.iter().enumerate() {
            if let Some((other, _)) = places[..i].iter().find(|(n, p)| p == place || n == name) {
                if other == name {
                    crate::usage!("option --channel: column `{name}` is mapped twice");
                }
                crate::usage!(
                "option --channel: `{other}` and `{name}` are both mapped to {place}; one channel per location and axis"
            );
            }
        }
        let read = args.read.options(places.iter().map(|(n, _)| n.clone()).collect())?;
        let mut maps = Vec::new();
        for (name, place) in places {
            let weighting = match overrides.get(&name) {
                Some(w) => *w,
                None => place.default_weighting().with_context(|| format!("option --channel `{name}`"))?,
            };
            maps.push(ChannelMap { name, place, weighting });
        }
        if !(args.integration_time.is_finite() && args.integration_time > 0.0) {
            crate::usage!(
                "option --integration-time: must be a positive number of seconds, got {}",
                args.integration_time
            );
        }
        let options = EvaluationOptions {
            realisation,
            stats_start_s: args.stats_start.unwrap_or(0.0),
            skip_start_up: args.stats_start.is_none(),
            integration_time_s: args.integration_time,
            ..Default::default()
        };
        Ok(Plan { realisation, read, maps, options })
    }
}

/// Runs `ridelab evaluate`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (Plan { realisation, read, maps, options }, shocks) = prepare(&args)?;
    let m = evaluate_file(&args.file, &read, &maps, &options)?;
    let iso2631_5 = match shocks {
        Some(opts) => assess_seat_shocks(&args.file, &m, &options, &opts)?,
        None => None,
    };
    let seat_transmission = m.seat_transmission().transpose().map_err(|source| {
        MeasurementError::Channel { file: args.file.clone(), name: "seat:z / floor:z".into(), source }
    })?;
    let seat_z_crest = m.channels.iter().any(|(_, p, e)| {
        *p == ChannelPlace { location: Location::Seat, axis: Axis::Z } && e.crest_factor_exceeded
    });
    let channels = m.channels;
    if let Some(path) = &args.psd {
        write_psd(path, &channels).with_context(|| format!("option --psd: writing {}", path.display()))?;
    }
    let report = EvaluationReport {
        file: args.file.display().to_string(),
        sample_rate_hz: m.sample_rate_hz,
        realisation,
        assessment: assess(channels, args.exposure_hours)?,
        iso2631_5,
        seat_transmission,
    };
    for w in report.assessment.warnings.iter().chain(report.iso2631_5.iter().flat_map(|s| &s.warnings)) {
        eprintln!("warning: {w}");
    }
    if seat_z_crest && !args.shocks.iso2631_5 {
        eprintln!("note: add --iso2631-5 to evaluate the seat's repeated shocks to ISO 2631-5");
    }
    if args.json {
        return emit(&format!("{}\n", serde_json::to_string_pretty(&report)?));
    }
    emit(&render(&report, &args.measurement.realisation)?)
}

fn render(report: &EvaluationReport, realisation: &str) -> anyhow::Result<String> {
    use std::fmt::Write as _;
    let a = &report.assessment;
    let mut r = String::new();
    writeln!(
        r,
        "{}: {} Hz, realisation {realisation}",
        report.file,
        sample_rate_text(report.sample_rate_hz)
    )?;
    for (name, c) in &a.channels {
        let e = &c.evaluation;
        let place = ChannelPlace { location: c.location, axis: c.axis };
        let unit = if c.axis.is_rotational() { "rad/s^2" } else { "m/s^2" };
        let vdv_unit = if c.axis.is_rotational() { "rad/s^1.75" } else { "m/s^1.75" };
        writeln!(
            r,
            "  {:<10} {:<11} {}  rms {:.4} {unit}  a_w {:.4} {unit}  VDV {:.4} {vdv_unit}  MTVV lin {:.4} exp {:.4} {unit}  crest {:.2}{}{}",
            name,
            place.to_string(),
            e.weighting,
            e.rms,
            e.weighted_rms,
            e.vdv,
            e.mtvv_linear,
            e.mtvv_exponential,
            e.crest_factor,
            if e.mtvv_ratio_exceeded { "  [MTVV/a_w > 1.5]" } else { "" },
            if e.vdv_ratio_exceeded { "  [VDV/(a_w T^1/4) > 1.75]" } else { "" },
        )?;
        if e.crest_factor_exceeded {
            writeln!(r, "      crest factor above 9: the basic r.m.s. method may underestimate")?;
        }
        for p in &e.peaks {
            writeln!(r, "      peak {:.3} Hz  {:.4e} ({unit})^2/Hz", p.frequency_hz, p.density)?;
        }
    }
    if let Some(c) = &a.comfort {
        writeln!(
            r,
            "  comfort (seated: seat, backrest, feet): total value {:.4} m/s^2: {}",
            c.total_value,
            c.words()
        )?;
    }
    if let Some(c) = &a.standing_comfort {
        writeln!(r, "  comfort (standing: floor): total value {:.4} m/s^2: {}", c.total_value, c.words())?;
    }
    if a.comfort.is_none() && a.standing_comfort.is_none() {
        writeln!(
            r,
            "  comfort: no channel judged for comfort (seat_base, Wf, Wm and band channels enter no total)"
        )?;
    }
    if let (Some(h), Some(d)) = (&a.health, &a.directive) {
        writeln!(
            r,
            "  health ({} h a day): {:.4} m/s^2 (caution zone {:.3} to {:.3} m/s^2{}): {}",
            h.exposure_hours,
            h.weighted_acceleration,
            h.lower_bound,
            h.upper_bound,
            if h.extrapolated { ", extrapolated below Figure B.1's 10 min" } else { "" },
            h.verdict(),
        )?;
        let level = ridelab_comfort::judgement::exposure_verdict;
        writeln!(
            r,
            "  2002/44/EC ({} h a day): A(8) {:.4} m/s^2 (axis {}; {}), {}; the action value (0.5 m/s^2) is reached after {}, the limit value (1.15 m/s^2) after {}",
            d.exposure_hours,
            d.a8,
            d.dominant_axis,
            a8_by_measured_axis(a, d),
            level(d.exceeds_action_value, d.exceeds_limit_value),
            super::hours_text(d.hours_to_action_value),
            super::hours_text(d.hours_to_limit_value)
        )?;
        if let (Some(v), Some(act), Some(lim)) =
            (d.daily_vdv, d.vdv_exceeds_action_value, d.vdv_exceeds_limit_value)
        {
            writeln!(
                r,
                "  2002/44/EC daily VDV {:.3} m/s^1.75, {}; 9.1 m/s^1.75 after {}, 21 m/s^1.75 after {}",
                v,
                level(act, lim),
                super::hours_text(d.hours_to_vdv_action_value.unwrap_or(f64::NAN)),
                super::hours_text(d.hours_to_vdv_limit_value.unwrap_or(f64::NAN))
            )?;
            if !h.basic_method_sufficient {
                writeln!(
                    r,
                    "  2002/44/EC: the basic r.m.s. method is not sufficient (ISO 2631-1 6.3.3), so A(8) may underestimate: judge the day by its daily VDV"
                )?;
            }
        }
    } else {
        writeln!(r, "  health / 2002/44/EC: no seat x, y or z channel with a health weighting (Wf channels count for motion sickness only)")?;
    }
    if let Some(s) = &report.iso2631_5 {
        render_shocks(&mut r, s)?;
    }
    if let Some(t) = &report.seat_transmission {
        writeln!(
            r,
            "  seat (ISO 10326-1): SEAT {:.3} (a_w of `{}` / `{}`); transmissibility peak {:.3} at {:.2} Hz (coherence {:.3}, {} s segments)",
            t.seat_factor, t.seat_channel, t.floor_channel, t.transmissibility, t.resonance_hz, t.coherence, t.segment_s
        )?;
    }
    Ok(r)
}

/// A sample rate to 6 significant digits (a rate from a time column is
/// rarely a round number in binary).
fn sample_rate_text(fs: f64) -> String {
    // Six significant digits; none after the point from 100 kHz on.
    let digits = 5usize.saturating_sub(fs.abs().log10().floor().max(0.0) as usize);
    let t = format!("{fs:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// Each seat axis measured with a judged weighting and its A(8), e.g.
/// `A(8) x 0.41, z 0.52 m/s^2`.
fn a8_by_measured_axis(a: &ridelab_comfort::assessment::Assessment, d: &DirectiveJudgement) -> String {
    let measured = |axis: Axis| {
        a.channels.values().any(|c| {
            c.location == Location::Seat && c.axis == axis && c.evaluation.weighting.judged_by_iso2631_1()
        })
    };
    let parts: Vec<String> =
        [(Axis::X, "x", d.a8_by_axis.x), (Axis::Y, "y", d.a8_by_axis.y), (Axis::Z, "z", d.a8_by_axis.z)]
            .into_iter()
            .filter(|(axis, _, _)| measured(*axis))
            .map(|(_, name, v)| format!("{name} {v:.4}"))
            .collect();
    format!("by axis {} m/s^2", parts.join(", "))
}

/// Annex C's outcome in words, for `evaluate` and `exposure`.
pub fn annex_c_text(life: &WorkingLife, c: &AnnexC) -> String {
    format!(
        "ISO 2631-5 Annex C (from age {} for {} years, {} days a year, S_stat {} MPa): S_d {:.3} MPa male, {:.3} MPa female; R {:.3} male, {:.3} female; probability of an adverse health effect {:.3} male, {:.3} female",
        life.start_age_years,
        life.exposure_years,
        life.days_per_year,
        life.static_stress_mpa,
        c.sd_mpa.male,
        c.sd_mpa.female,
        c.r_factor.male,
        c.r_factor.female,
        c.probability.male,
        c.probability.female
    )
}

fn render_shocks(r: &mut String, s: &ShockAssessment) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    writeln!(
        r,
        "  ISO 2631-5 (seat z, {} h a day): D_z {:.2} m/s^2 over {:.1} s ({} response peaks, largest {:.2} m/s^2, {:.1} effective shocks); daily dose D_zd {:.2} m/s^2{}",
        s.exposure_hours,
        s.dz_m_per_s2,
        s.measured_s,
        s.peaks,
        s.largest_peak_m_per_s2,
        s.effective_shocks,
        s.dzd_m_per_s2,
        if s.representative { "" } else { " (record not representative: see the warning)" }
    )?;
    let c = AnnexC { sd_mpa: s.sd_mpa, r_factor: s.r_factor, probability: s.probability };
    let scope = if s.scope.within { "" } else { " (outside the standard's scope)" };
    writeln!(r, "  {}{scope}", annex_c_text(&s.working_life, &c))?;
    Ok(())
}

/// Writes the PSD CSV atomically (`ridelab_io::write_atomic`: a killed or
/// failed write leaves the old file, or none).
fn write_psd(
    path: &std::path::Path,
    channels: &[(String, ChannelPlace, ChannelEvaluation)],
) -> anyhow::Result<()> {
    ridelab_io::write_atomic(path, |f| write_psd_csv(f, channels))
}

fn write_psd_csv(
    f: &mut dyn Write,
    channels: &[(String, ChannelPlace, ChannelEvaluation)],
) -> anyhow::Result<()> {
    let mut header = vec!["frequency [Hz]".to_string()];
    for (name, place, _) in channels {
        let unit = if place.axis.is_rotational() { "(rad/s^2)^2/Hz" } else { "(m/s^2)^2/Hz" };
        header.push(format!("{name} [{unit}]"));
    }
    writeln!(f, "{}", header.join(","))?;
    let n = channels.iter().map(|c| c.2.psd.frequency_hz.len()).min().unwrap_or(0);
    for k in 0..n {
        let mut row = vec![format!("{}", channels[0].2.psd.frequency_hz[k])];
        row.extend(channels.iter().map(|c| format!("{:e}", c.2.psd.density[k])));
        writeln!(f, "{}", row.join(","))?;
    }
    Ok(())
}

/// Writes to stdout; a closed pipe (e.g. `| head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

#[cfg(test)]
mod tests {
    use super::sample_rate_text;

    /// Six significant digits, trailing zeros dropped, and no panic however
    /// high the rate (it underflowed from 1 MHz on).
    #[test]
    fn sample_rate_text_keeps_six_digits_at_any_rate() {
        assert_eq!(sample_rate_text(512.0), "512");
        assert_eq!(sample_rate_text(1000.0 / 3.0), "333.333");
        assert_eq!(sample_rate_text(2.0e6), "2000000");
        assert_eq!(sample_rate_text(1.0e12), "1000000000000");
    }
}
