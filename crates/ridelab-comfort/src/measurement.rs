//! A measurement file evaluated: its mapped channels read
//! ([`crate::csv_input`]) and each evaluated to ISO 2631-1
//! ([`crate::evaluate_channel`]), ready for [`crate::assessment::assess`]
//! or a day's exposure ([`crate::exposure`]).

use crate::csv_input::{read_csv, CsvError, CsvSignals, ReadOptions};
use crate::exposure::Operation;
use crate::total_value::{Axis, ChannelPlace, Location};
use crate::{evaluate_channel, ChannelEvaluation, ComfortError, EvaluationOptions, Weighting};
use std::path::{Path, PathBuf};

/// A column of the file, where it was measured and its weighting.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelMap {
    /// The column's name.
    pub name: String,
    /// Location and axis.
    pub place: ChannelPlace,
    /// The weighting applied.
    pub weighting: Weighting,
}

/// Why a measurement could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum MeasurementError {
    /// The file could not be read.
    #[error(transparent)]
    Read(#[from] CsvError),
    /// A channel could not be evaluated.
    #[error("{file}: channel `{name}`: {source}")]
    Channel {
        /// File.
        file: PathBuf,
        /// Channel.
        name: String,
        /// Cause.
        #[source]
        source: ComfortError,
    },
}

/// An evaluated measurement.
#[derive(Debug, Clone)]
pub struct Measurement {
    /// Its sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Each mapped channel with its place and evaluation, in the order mapped.
    pub channels: Vec<(String, ChannelPlace, ChannelEvaluation)>,
    /// The mapped columns as read (m/s², rad/s²) and how the file was read
    /// (`signals.dialect`).
    pub signals: CsvSignals,
}

/// Reads `path` (only the mapped columns) and evaluates each mapped channel.
pub fn evaluate_file(
    path: &Path,
    read: &ReadOptions,
    maps: &[ChannelMap],
    opts: &EvaluationOptions,
) -> Result<Measurement, MeasurementError> {
    let read = ReadOptions { channels: Some(maps.iter().map(|m| m.name.clone()).collect()), ..read.clone() };
    let signals = read_csv(path, &read)?;
    let mut channels = Vec::new();
    for m in maps {
        let samples = signals.require(&m.name)?;
        let eval =
            evaluate_channel(samples, signals.sample_rate_hz, m.weighting, opts).map_err(|source| {
                MeasurementError::Channel { file: path.to_path_buf(), name: m.name.clone(), source }
            })?;
        channels.push((m.name.clone(), m.place, eval));
    }
    Ok(Measurement { sample_rate_hz: signals.sample_rate_hz, channels, signals })
}

/// The seat's vertical transmission from its floor (ISO 10326-1): what
/// `evaluate` reports as `seat_transmission` for a file with a `seat:z` and a
/// `seat_base:z` (or `floor:z`) channel of the same weighting.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeatTransmission {
    /// The seat channel.
    pub seat_channel: String,
    /// The seat's base (platform) channel: `seat_base:z`, or `floor:z` where
    /// no `seat_base:z` is mapped.
    pub floor_channel: String,
    /// SEAT `= a_w(seat z) / a_w(floor z)`, both with the channels' (same)
    /// weighting (Wk by default, as ISO 10326-1 asks), dimensionless.
    pub seat_factor: f64,
    /// Frequency of the largest transmissibility between 0.5 Hz and 20 Hz
    /// where the floor has input ([`SEAT_MIN_INPUT`]) and the coherence is
    /// at least [`SEAT_MIN_COHERENCE`], Hz.
    pub resonance_hz: f64,
    /// The transmissibility `|H1| = |G_xy / G_xx|` there (floor to seat), dimensionless.
    pub transmissibility: f64,
    /// The coherence there, 0..1.
    pub coherence: f64,
    /// Welch segment length of the estimate, s (resolution its inverse).
    pub segment_s: f64,
}

/// The band in which the transmissibility's peak is looked for, Hz.
pub const SEAT_RESONANCE_BAND_HZ: (f64, f64) = (0.5, 20.0);
/// The peak is looked for only where the floor's auto-spectrum is at least
/// this share of its largest bin (ridelab's bound)...
pub const SEAT_MIN_INPUT: f64 = 1e-4;
/// ... and the coherence at least this (ridelab's bound).
pub const SEAT_MIN_COHERENCE: f64 = 0.5;

/// SEAT and the seat's transmissibility from evaluated channels (name,
/// place, evaluation) whose samples (m/s², at `fs` Hz) `samples` gives by
/// name: None unless there are a `seat:z` channel and a base channel of the
/// same weighting judged by ISO 2631-1 (Wk by default): `seat_base:z`, or
/// `floor:z` where no `seat_base:z` is mapped. What `evaluate`
/// reports as `seat_transmission`, for a file or for arrays.
pub fn seat_transmission_of<'a>(
    channels: &[(String, ChannelPlace, ChannelEvaluation)],
    samples: impl Fn(&str) -> Option<&'a [f64]>,
    fs: f64,
) -> Option<Result<SeatTransmission, ComfortError>> {
    let find = |location: Location| {
        let place = ChannelPlace { location, axis: Axis::Z };
        channels.iter().find(|(_, p, _)| *p == place)
    };
    // The seat's base: a `seat_base:z` channel, or else a `floor:z` one (the
    // floor the seat stands on, as files before `seat_base` mapped it).
    let ((seat, _, es), (floor, _, ef)) =
        (find(Location::Seat)?, find(Location::SeatBase).or_else(|| find(Location::Floor))?);
    if es.weighting != ef.weighting || !es.weighting.judged_by_iso2631_1() {
        return None;
    }
    let k0 = crate::first_sample_at(es.stats_start_s, fs);
    let (y, x) = (&samples(seat)?[k0..], &samples(floor)?[k0..]);
    let eight_s = (8.0 * fs) as usize;
    let m = if x.len() >= 4 * eight_s { eight_s } else { (x.len() / 4).max(16) };
    let m = 1usize << (usize::BITS - 1 - m.leading_zeros());
    let t = match ridelab_signal::transfer::transfer_h1(x, y, fs, m) {
        Ok(t) => t,
        Err(e) => return Some(Err(e.into())),
    };
    let (band_lo, band_hi) = SEAT_RESONANCE_BAND_HZ;
    let k = (0..t.frequency_hz.len())
        .filter(|&k| t.frequency_hz[k] >= band_lo && t.frequency_hz[k] <= band_hi)
        .filter(|&k| t.input_relative[k] >= SEAT_MIN_INPUT && t.coherence[k] >= SEAT_MIN_COHERENCE)
        .max_by(|&a, &b| t.magnitude[a].total_cmp(&t.magnitude[b]))?;
    Some(Ok(SeatTransmission {
        seat_channel: seat.clone(),
        floor_channel: floor.clone(),
        seat_factor: if ef.weighted_rms > 0.0 { es.weighted_rms / ef.weighted_rms } else { f64::INFINITY },
        resonance_hz: t.frequency_hz[k],
        transmissibility: t.magnitude[k],
        coherence: t.coherence[k],
        segment_s: m as f64 / fs,
    }))
}

impl Measurement {
    /// SEAT and the seat's transmissibility, if the file has a `seat:z` and a
    /// `seat_base:z` (or `floor:z`) channel of the same weighting (over the statistics window;
    /// [`seat_transmission_of`]).
    pub fn seat_transmission(&self) -> Option<Result<SeatTransmission, ComfortError>> {
        seat_transmission_of(&self.channels, |name| self.signals.channel(name), self.sample_rate_hz)
    }

    /// The samples (m/s²) of the channel mapped to the seat's z axis, with
    /// its name: the input of ISO 2631-5 ([`crate::iso2631_5`]).
    pub fn seat_z(&self) -> Option<(&str, &[f64])> {
        let seat_z = ChannelPlace { location: Location::Seat, axis: Axis::Z };
        let (name, _, _) = self.channels.iter().find(|(_, p, _)| *p == seat_z)?;
        Some((name, self.signals.channel(name)?))
    }

    /// This measurement as an operation of `hours` h of the day: the seat's
    /// x, y and z channels with a health weighting (Wd, Wd, Wk or another
    /// the user chose; not Wf or band) give a_w and VDV, 0 where absent.
    /// `None` if it has no such seat channel.
    pub fn operation(&self, name: &str, hours: f64) -> Option<Operation> {
        let mut a_w = [0.0; 3];
        let mut vdv = [0.0; 3];
        let mut measured_s = None;
        let mut crest = [0.0; 3];
        let mut sufficient = true;
        for (j, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
            let seat = ChannelPlace { location: Location::Seat, axis };
            if let Some((_, _, e)) =
                self.channels.iter().find(|(_, p, e)| *p == seat && e.weighting.judged_by_iso2631_1())
            {
                a_w[j] = e.weighted_rms;
                vdv[j] = e.vdv;
                crest[j] = e.crest_factor;
                sufficient &= e.basic_method_sufficient;
                measured_s = Some(e.duration_s);
            }
        }
        Some(Operation {
            name: name.to_string(),
            hours,
            a_w_m_per_s2: a_w,
            vdv_m_per_s1_75: vdv,
            measured_s: measured_s?,
            crest_factor: crest,
            basic_method_sufficient: sufficient,
        })
    }
}
