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
        let samples = signals.channel(&m.name).expect("the reader refuses a missing channel");
        let eval =
            evaluate_channel(samples, signals.sample_rate_hz, m.weighting, opts).map_err(|source| {
                MeasurementError::Channel { file: path.to_path_buf(), name: m.name.clone(), source }
            })?;
        channels.push((m.name.clone(), m.place, eval));
    }
    Ok(Measurement { sample_rate_hz: signals.sample_rate_hz, channels, signals })
}

impl Measurement {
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
        for (j, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
            let seat = ChannelPlace { location: Location::Seat, axis };
            if let Some((_, _, e)) =
                self.channels.iter().find(|(_, p, e)| *p == seat && e.weighting.judged_by_iso2631_1())
            {
                a_w[j] = e.weighted_rms;
                vdv[j] = e.vdv;
                measured_s = Some(e.duration_s);
            }
        }
        Some(Operation {
            name: name.to_string(),
            hours,
            a_w_m_per_s2: a_w,
            vdv_m_per_s1_75: vdv,
            measured_s: measured_s?,
        })
    }
}
