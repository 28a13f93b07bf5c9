//! A working day as data: operations measured (a file and its channels)
//! or simulated (a run request), each with its daily duration, turned into
//! the day's exposure ([`ridelab_comfort::exposure::daily_exposure`]).
//!
//! A day file (TOML; keys with units):
//!
//! ```toml
//! [[operation]]
//! name = "compacting"
//! hours = 5.0
//! file = "compacting.csv"                  # relative to the day file
//! channels = ["az=seat:z", "ax=seat:x", "ay=seat:y"]
//! # sample_rate_hz, time_column, delimiter (",", ";", "tab"), decimal ("point", "comma"),
//! # skip_rows, units = { az = "g" }: as `ridelab evaluate`'s options
//!
//! [[operation]]
//! name = "travel"
//! hours = 1.0
//! seat = { z = "seat_heave" }              # the responses that are the seat's axes
//! [operation.simulate]                     # a run request (docs/library.md)
//! vehicle = { preset = "jiao2020" }
//! mount = "hpi"
//! duration_s = 60.0
//! ```
//!
//! A simulated operation's seat axes are the responses `seat` names; by
//! default z is the vehicle's first Wk-weighted response and x, y are not
//! simulated (0). Its VDV is over the run's statistics window
//! (`duration_s - settle_s`), scaled to the operation's hours.

use crate::scenario::{Scenario, VehicleSource};
use ridelab_comfort::csv_input::{ReadFieldError, ReadFields};
use ridelab_comfort::exposure::Operation;
use ridelab_comfort::measurement::{evaluate_file, ChannelMap};
use ridelab_comfort::total_value::ChannelPlace;
use ridelab_comfort::EvaluationOptions;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A day file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DayFile {
    /// The operations of the day.
    pub operation: Vec<DayOperation>,
}

/// One operation of a day file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DayOperation {
    /// Its name.
    pub name: String,
    /// Daily duration, h.
    pub hours: f64,
    /// A measurement file (relative to the day file).
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// The file's channels, `NAME=LOCATION:AXIS`.
    #[serde(default)]
    pub channels: Vec<String>,
    /// The file's sample rate, Hz (default: its time column).
    #[serde(default)]
    pub sample_rate_hz: Option<f64>,
    /// The file's time column (default: found by name).
    #[serde(default)]
    pub time_column: Option<String>,
    /// The file's delimiter: `,`, `;` or `tab` (default: detected).
    #[serde(default)]
    pub delimiter: Option<String>,
    /// The file's decimal mark: `point` or `comma` (default: detected).
    #[serde(default)]
    pub decimal: Option<String>,
    /// Lines skipped before the header is looked for.
    #[serde(default)]
    pub skip_rows: usize,
    /// Channel units by name, each a channel of `channels` (`g`, `m/s^2`,
    /// ...). These reading fields are checked as
    /// [`ridelab_comfort::csv_input::ReadFields`] checks them.
    #[serde(default)]
    pub units: BTreeMap<String, String>,
    /// A run request instead of a file.
    #[serde(default)]
    pub simulate: Option<Scenario>,
    /// A simulated operation's seat axes: response names by axis `x`, `y`, `z`.
    #[serde(default)]
    pub seat: BTreeMap<String, String>,
}

/// Why a day could not be evaluated; `field` is a key path such as `operation[1].file`.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {reason}")]
pub struct DayError {
    /// The day file.
    pub file: String,
    /// The key.
    pub field: String,
    /// What is wrong.
    pub reason: String,
    /// Whether the input is at fault (exit code 2) rather than a run (1).
    pub input: bool,
}

impl DayFile {
    /// Reads a day file; errors name the file and the key.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, DayError> {
        let shown = file.display().to_string();
        let de = toml::Deserializer::parse(text).map_err(|e| DayError {
            file: shown.clone(),
            field: "(syntax)".into(),
            reason: e.message().to_string(),
            input: true,
        })?;
        serde_path_to_error::deserialize(de).map_err(|e| DayError {
            file: shown,
            field: e.path().to_string(),
            reason: e.into_inner().message().to_string(),
            input: true,
        })
    }

    /// The day's operations, each measured file evaluated and each run
    /// made; relative paths are relative to `base_dir`.
    pub fn operations(&self, label: &str, base_dir: &Path) -> Result<Vec<Operation>, DayError> {
        self.operations_with_progress(label, base_dir, |_, _| {})
    }

    /// [`DayFile::operations`], calling `done(k, warnings)` after the
    /// `k`-th operation (1-based) is evaluated, for a progress display and
    /// its warnings: a simulated operation's run's
    /// ([`crate::run_report::RunReport::warnings`], its parameters outside
    /// their plausible ranges, and the solver's), each starting with
    /// `` operation `NAME`: ``.
    pub fn operations_with_progress(
        &self,
        label: &str,
        base_dir: &Path,
        mut done: impl FnMut(usize, &[String]),
    ) -> Result<Vec<Operation>, DayError> {
        if self.operation.is_empty() {
            return Err(DayError {
                file: label.into(),
                field: "operation".into(),
                reason: "a day needs at least one [[operation]]".into(),
                input: true,
            });
        }
        let mut out = Vec::with_capacity(self.operation.len());
        for (i, o) in self.operation.iter().enumerate() {
            let (op, warnings) = o.evaluate(label, i, base_dir)?;
            let warnings: Vec<String> =
                warnings.iter().map(|w| format!("operation `{}`: {w}", o.name)).collect();
            out.push(op);
            done(i + 1, &warnings);
        }
        Ok(out)
    }
}

impl DayOperation {
    /// The operation, and a simulated one's run's warnings.
    fn evaluate(&self, label: &str, i: usize, base_dir: &Path) -> Result<(Operation, Vec<String>), DayError> {
        let err = |key: &str, reason: String, input: bool| DayError {
            file: label.into(),
            field: format!("operation[{i}]{}{key}", if key.is_empty() { "" } else { "." }),
            reason,
            input,
        };
        if let Err(reason) = ridelab_comfort::judgement::check_exposure_hours(self.hours) {
            return Err(err("hours", reason, true));
        }
        match (&self.file, &self.simulate) {
            (Some(_), Some(_)) | (None, None) => {
                Err(err("", "give either `file` (a measurement) or `simulate` (a run request)".into(), true))
            }
            (Some(file), None) => Ok((self.measured(&base_dir.join(file), &err)?, Vec::new())),
            (None, Some(s)) => self.simulated(s, base_dir, &err),
        }
    }

    fn measured(
        &self,
        path: &Path,
        err: &dyn Fn(&str, String, bool) -> DayError,
    ) -> Result<Operation, DayError> {
        if self.channels.is_empty() {
            return Err(err(
                "channels",
                "a measured operation needs its channels, e.g. [\"az=seat:z\"]".into(),
                true,
            ));
        }
        let mut maps = Vec::new();
        for (k, spec) in self.channels.iter().enumerate() {
            let Some((name, place)) = spec.rsplit_once('=') else {
                return Err(err(
                    &format!("channels[{k}]"),
                    format!("`{spec}` is not NAME=LOCATION:AXIS"),
                    true,
                ));
            };
            let place: ChannelPlace =
                place.parse().map_err(|e| err(&format!("channels[{k}]"), format!("`{spec}`: {e}"), true))?;
            let weighting =
                place.default_weighting().map_err(|e| err(&format!("channels[{k}]"), e.to_string(), true))?;
            maps.push(ChannelMap { name: name.trim().into(), place, weighting });
        }
        let fields = ReadFields {
            time_column: self.time_column.clone(),
            delimiter: self.delimiter.clone(),
            decimal: self.decimal.clone(),
            skip_rows: self.skip_rows,
            units: self.units.clone(),
        };
        let names = maps.iter().map(|m| m.name.clone()).collect();
        let read = fields.options(self.sample_rate_hz, Some(names)).map_err(|e| match e {
            ReadFieldError::TimeColumnAndRate { .. } => {
                err("sample_rate_hz", "and `time_column` exclude each other".into(), true)
            }
            ReadFieldError::Delimiter { reason, .. } => err("delimiter", reason, true),
            e @ (ReadFieldError::Decimal { .. } | ReadFieldError::CommaWithCommaDelimiter) => {
                err("decimal", e.to_string(), true)
            }
            ReadFieldError::UnitNotAChannel { name } => {
                err("units", format!("`{name}` is not one of the operation's channels"), true)
            }
            e @ ReadFieldError::UnknownUnit { .. } => err("units", e.to_string(), true),
        })?;
        let m = evaluate_file(path, &read, &maps, &EvaluationOptions::default())
            .map_err(|e| err("file", crate::error_chain(&e), true))?;
        m.operation(&self.name, self.hours)
            .ok_or_else(|| err("channels", "no seat x, y or z channel with a health weighting".into(), true))
    }

    fn simulated(
        &self,
        s: &Scenario,
        base_dir: &Path,
        err: &dyn Fn(&str, String, bool) -> DayError,
    ) -> Result<(Operation, Vec<String>), DayError> {
        let mut s = s.clone();
        if let VehicleSource::File(p) = &s.vehicle {
            s.vehicle = VehicleSource::File(base_dir.join(p));
        }
        if let Some(csv) = &s.terrain.csv {
            s.terrain.csv = Some(base_dir.join(csv));
        }
        let prepared = s.prepare().map_err(|e| err("simulate", crate::error_chain(&e), true))?;
        let responses = &prepared.vehicle.responses;
        let mut seat: [Option<String>; 3] = [None, None, None];
        for (axis, name) in &self.seat {
            let j = match axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => {
                    return Err(err(&format!("seat.{other}"), "the seat's axes are x, y and z".into(), true))
                }
            };
            if !responses.iter().any(|r| &r.name == name) {
                let names: Vec<&str> = responses.iter().map(|r| r.name.as_str()).collect();
                return Err(err(
                    &format!("seat.{axis}"),
                    format!("no response `{name}`; the vehicle has: {}", names.join(", ")),
                    true,
                ));
            }
            seat[j] = Some(name.clone());
        }
        if seat.iter().all(Option::is_none) {
            seat[2] = responses.iter().find(|r| r.weighting.as_deref() == Some("Wk")).map(|r| r.name.clone());
        }
        if seat.iter().all(Option::is_none) {
            return Err(err(
                "seat",
                "the vehicle has no Wk-weighted response; name the seat's with seat = { z = \"...\" }".into(),
                true,
            ));
        }
        let report = crate::simulate::run(&prepared, None)
            .map_err(|e| err("simulate", crate::error_chain(&e), false))?;
        let mut a_w = [0.0; 3];
        let mut vdv = [0.0; 3];
        let mut crest = [0.0; 3];
        let mut sufficient = true;
        for (j, name) in seat.iter().enumerate() {
            let Some(name) = name else { continue };
            let r = &report.responses[name];
            let (Some(a), Some(v)) = (r.weighted_rms, r.vdv) else {
                return Err(err(
                    &format!("seat.{}", ["x", "y", "z"][j]),
                    format!("response `{name}` is not frequency-weighted"),
                    true,
                ));
            };
            a_w[j] = a;
            vdv[j] = v;
            crest[j] = r.crest_factor.unwrap_or(0.0);
            sufficient &= r.basic_method_sufficient.unwrap_or(true);
        }
        let warnings = report.warnings.iter().chain(&report.solver.warnings).cloned().collect();
        let op = Operation {
            name: self.name.clone(),
            hours: self.hours,
            a_w_m_per_s2: a_w,
            vdv_m_per_s1_75: vdv,
            measured_s: s.duration_s - s.settle_s,
            crest_factor: crest,
            basic_method_sufficient: sufficient,
        };
        Ok((op, warnings))
    }
}
