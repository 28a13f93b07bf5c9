//! How a measurement file is read (shared by `evaluate`, `exposure` and
//! `compaction`): the time base, the dialect options and the channels'
//! units, lowered through [`ReadFields`] into [`ReadOptions`].

use ridelab_comfort::csv_input::{ReadFieldError, ReadFields, ReadOptions};
use std::collections::BTreeMap;

/// The reading options of a measurement file.
#[derive(clap::Args, Clone, Debug)]
pub struct ReadArgs {
    /// Sample rate, Hz, when the file has no time column (t, time, t_s, `time (s)`,
    /// `Time [s]`, `t [ms]`, ...); checked against one if it has.
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub sample_rate: Option<f64>,
    /// Name of the time column, if the reader does not recognise it (its unit from
    /// the header, default s).
    #[arg(long, value_name = "NAME")]
    time_column: Option<String>,
    /// With --sample-rate: use that rate even where the file's time column says
    /// otherwise (the time column is then not read). Without it, a stated rate
    /// that contradicts the time column is an error.
    #[arg(long, requires = "sample_rate")]
    ignore_time_column: bool,
    /// The file's delimiter: `,`, `;`, `tab` (default: detected).
    #[arg(long, value_name = "CHAR")]
    delimiter: Option<String>,
    /// The file's decimal mark: `point` or `comma` (default: detected).
    #[arg(long, value_name = "point|comma")]
    decimal: Option<String>,
    /// Lines to skip before the reader looks for the header (a preamble it does not see past).
    #[arg(long, value_name = "N", default_value_t = 0)]
    skip_rows: usize,
    /// A channel's unit where the file does not state it or states it wrongly:
    /// `m/s^2`, `g` (9.80665 m/s^2), `mm/s^2`, `cm/s^2`, `rad/s^2` (repeatable).
    #[arg(long = "unit", value_name = "NAME=UNIT")]
    units: Vec<String>,
}

impl ReadArgs {
    /// No option given (every value its default).
    pub fn is_default(&self) -> bool {
        self.sample_rate.is_none()
            && self.time_column.is_none()
            && !self.ignore_time_column
            && self.delimiter.is_none()
            && self.decimal.is_none()
            && self.skip_rows == 0
            && self.units.is_empty()
    }

    /// The checked reading options for the columns `channels` (usage errors,
    /// exit code 2, before the file is read): [`ReadFields::options`], its
    /// errors spelled as these flags.
    pub fn options(&self, channels: Vec<String>) -> anyhow::Result<ReadOptions> {
        let mut units = BTreeMap::new();
        for spec in &self.units {
            let Some((name, unit)) = spec.rsplit_once('=') else {
                crate::usage!("option --unit: `{spec}` is not NAME=UNIT (e.g. az=g)");
            };
            units.insert(name.trim().to_string(), unit.trim().to_string());
        }
        let fields = ReadFields {
            time_column: self.time_column.clone(),
            delimiter: self.delimiter.clone(),
            decimal: self.decimal.clone(),
            skip_rows: self.skip_rows,
            units,
        };
        match fields.options(self.sample_rate, Some(channels)) {
            Ok(read) => Ok(ReadOptions { ignore_time_column: self.ignore_time_column, ..read }),
            Err(e) => crate::usage!("{}", flag_message(&e)),
        }
    }
}

/// A reading option's error as these flags spell it.
fn flag_message(e: &ReadFieldError) -> String {
    match e {
        ReadFieldError::TimeColumnAndRate { .. } => {
            "options --time-column and --sample-rate exclude each other".into()
        }
        ReadFieldError::Delimiter { reason, .. } => format!("option --delimiter: {reason}"),
        ReadFieldError::Decimal { reason, .. } => format!("option --decimal: {reason}"),
        ReadFieldError::CommaWithCommaDelimiter => {
            "options --decimal comma and --delimiter , exclude each other".into()
        }
        ReadFieldError::UnitNotAChannel { name } => {
            format!("option --unit: `{name}` is not a channel given with --channel")
        }
        ReadFieldError::UnknownUnit { name, unit } => {
            format!("option --unit `{name}={unit}`: unit `{unit}` is not one of m/s^2, g, mm/s^2, cm/s^2, rad/s^2")
        }
    }
}
