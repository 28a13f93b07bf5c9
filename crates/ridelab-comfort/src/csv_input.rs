//! Reader for measured signals in CSV: a header row of channel names, then one row per
//! sample. The sample rate comes either from a time column (in s, strictly increasing and
//! uniform within 1 % of the mean step) or from a stated rate.

use std::path::{Path, PathBuf};

/// How the sample rate is found.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeBase {
    /// Use the named column as time in s.
    Column(String),
    /// Samples are uniform at this rate, Hz; no time column is read unless one named
    /// `t`, `time` or `time_s` exists (it is then dropped, not checked).
    SampleRate(f64),
    /// Use a column named `t`, `time` or `time_s` (case-insensitive).
    Auto,
}

/// A signal table read from CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvSignals {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Channel names (header cells, the time column excluded), in file order.
    pub names: Vec<String>,
    /// One vector of samples per channel, in the file's unit.
    pub channels: Vec<Vec<f64>>,
}

impl CsvSignals {
    /// Samples of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.channels[i].as_slice())
    }
}

/// Why a CSV file could not be read. Rows are 1-based file lines (the header is row 1).
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The file could not be opened or read.
    #[error("{file}: {cause}")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        cause: std::io::Error,
    },
    /// The file holds no header or no data row.
    #[error("{file}: file is empty (need a header row and at least two data rows)")]
    Empty {
        /// File.
        file: PathBuf,
    },
    /// A row has a different number of cells than the header.
    #[error("{file}: row {row} has {found} cells, the header has {expected}")]
    Ragged {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Cells in the header.
        expected: usize,
        /// Cells in this row.
        found: usize,
    },
    /// A cell is not a finite number.
    #[error("{file}: row {row}, column `{column}`: `{value}` is not a finite number")]
    NotNumeric {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Column name (control characters escaped).
        column: String,
        /// Cell text (control characters escaped, as shown to the user).
        value: String,
    },
    /// Time does not increase strictly.
    #[error("{file}: row {row}, column `{column}`: time {time} s does not increase (previous {previous} s)")]
    NonMonotonicTime {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Time column.
        column: String,
        /// Time here, s.
        time: f64,
        /// Previous time, s.
        previous: f64,
    },
    /// A time step differs from the mean step by more than 1 %.
    #[error("{file}: row {row}, column `{column}`: time step {step} s differs from the mean step {mean} s by more than 1 % (irregular sampling)")]
    IrregularTime {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Time column.
        column: String,
        /// Step ending at this row, s.
        step: f64,
        /// Mean step, s.
        mean: f64,
    },
    /// No time column was found and no sample rate was stated.
    #[error("{file}: no time column (t, time or time_s) and no sample rate given (option --sample-rate)")]
    NoTimeBase {
        /// File.
        file: PathBuf,
    },
    /// The named time column is not in the header.
    #[error("{file}: time column `{column}` not found in the header")]
    NoSuchColumn {
        /// File.
        file: PathBuf,
        /// Column asked for.
        column: String,
    },
    /// The stated sample rate is not positive and finite.
    #[error("option --sample-rate: must be positive and finite, got {0} Hz")]
    BadSampleRate(f64),
    /// The header has no channel besides time.
    #[error("{file}: no signal column besides time")]
    NoChannels {
        /// File.
        file: PathBuf,
    },
}

/// Reads `path` with the given time base.
pub fn read_csv(path: &Path, time: &TimeBase) -> Result<CsvSignals, CsvError> {
    let file = path.to_path_buf();
    if let TimeBase::SampleRate(fs) = time {
        if !(fs.is_finite() && *fs > 0.0) {
            return Err(CsvError::BadSampleRate(*fs));
        }
    }
    let io = |cause| CsvError::Io { file: file.clone(), cause };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(io(std::io::Error::other(
            "not a regular file (signals are read from a CSV file on disk)",
        )));
    }
    if meta.len() > MAX_SIGNAL_FILE_BYTES {
        return Err(io(std::io::Error::other(format!(
            "{} MB is larger than the {} MB a signal file may have; split the record into shorter files",
            meta.len() / 1_000_000,
            MAX_SIGNAL_FILE_BYTES / 1_000_000
        ))));
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    parse_csv(&text, path, time)
}

/// Largest measured-signal CSV read, bytes (1 GB: e.g. 8 h of 3 axes and
/// time at 1 kHz in 9 significant digits). The file is held in memory
/// while it is parsed.
pub const MAX_SIGNAL_FILE_BYTES: u64 = 1_000_000_000;

/// Parses CSV `text` with the given time base; `path` names it in errors.
pub fn parse_csv(text: &str, path: &Path, time: &TimeBase) -> Result<CsvSignals, CsvError> {
    let file = path.to_path_buf();
    if let TimeBase::SampleRate(fs) = time {
        if !(fs.is_finite() && *fs > 0.0) {
            return Err(CsvError::BadSampleRate(*fs));
        }
    }
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut records = rdr.records();
    let header: Vec<String> = match records.next() {
        None => return Err(CsvError::Empty { file }),
        Some(r) => r
            .map_err(|e| CsvError::Io { file: file.clone(), cause: std::io::Error::other(e.to_string()) })?
            .iter()
            .map(str::to_string)
            .collect(),
    };
    if header.iter().all(|h| h.is_empty()) {
        return Err(CsvError::Empty { file });
    }
    let is_time = |h: &str| matches!(h.to_ascii_lowercase().as_str(), "t" | "time" | "time_s");
    let time_col = match time {
        TimeBase::Column(name) => Some(
            header
                .iter()
                .position(|h| h == name)
                .ok_or(CsvError::NoSuchColumn { file: file.clone(), column: name.clone() })?,
        ),
        TimeBase::Auto | TimeBase::SampleRate(_) => header.iter().position(|h| is_time(h)),
    };
    if matches!(time, TimeBase::Auto) && time_col.is_none() {
        return Err(CsvError::NoTimeBase { file });
    }
    let names: Vec<String> =
        header.iter().enumerate().filter(|(i, _)| Some(*i) != time_col).map(|(_, h)| h.clone()).collect();
    if names.is_empty() {
        return Err(CsvError::NoChannels { file });
    }
    let mut channels = vec![Vec::new(); names.len()];
    let mut times = Vec::new();
    for (i, rec) in records.enumerate() {
        let row = i as u64 + 2;
        let rec = rec
            .map_err(|e| CsvError::Io { file: file.clone(), cause: std::io::Error::other(e.to_string()) })?;
        if rec.len() == 1 && rec.get(0) == Some("") {
            continue; // blank line
        }
        if rec.len() != header.len() {
            return Err(CsvError::Ragged { file, row, expected: header.len(), found: rec.len() });
        }
        let mut ch = 0;
        for (c, cell) in rec.iter().enumerate() {
            let v: f64 =
                cell.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| CsvError::NotNumeric {
                    file: file.clone(),
                    row,
                    column: header[c].escape_debug().to_string(),
                    value: cell.escape_debug().to_string(),
                })?;
            if Some(c) == time_col {
                times.push((row, v));
            } else {
                channels[ch].push(v);
                ch += 1;
            }
        }
    }
    if channels[0].len() < 2 {
        return Err(CsvError::Empty { file });
    }
    let sample_rate_hz = match (time, time_col) {
        (TimeBase::SampleRate(fs), _) => *fs,
        (_, Some(c)) => {
            let column = header[c].clone();
            for w in times.windows(2) {
                if w[1].1 <= w[0].1 {
                    return Err(CsvError::NonMonotonicTime {
                        file,
                        row: w[1].0,
                        column,
                        time: w[1].1,
                        previous: w[0].1,
                    });
                }
            }
            let n = times.len();
            let mean = (times[n - 1].1 - times[0].1) / (n - 1) as f64;
            for w in times.windows(2) {
                let step = w[1].1 - w[0].1;
                if (step - mean).abs() > 0.01 * mean {
                    return Err(CsvError::IrregularTime { file, row: w[1].0, column, step, mean });
                }
            }
            1.0 / mean
        }
        (_, None) => return Err(CsvError::NoTimeBase { file }),
    };
    Ok(CsvSignals { sample_rate_hz, names, channels })
}
