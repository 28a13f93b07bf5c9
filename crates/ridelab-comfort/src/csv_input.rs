//! Reader for measured signals as instruments and spreadsheets export them.
//!
//! A file is a header row of column names, optionally a units row, then one
//! row per sample; before the header there may be a preamble (instrument,
//! date, ...) and anywhere `#` comment lines. The reader finds, unless told
//! ([`ReadOptions`]):
//!
//! - the **delimiter** (`,`, `;` or tab) and the **decimal mark** (`.`, or
//!   `,` where the delimiter is not a comma): the delimiter whose split gives
//!   the longest run of numeric rows with one cell count (ties: more
//!   columns, then the order `,` `;` tab);
//! - the **header**: the row just before that run, or the one before it when
//!   that row is a units row (every cell a unit, bare or in brackets); rows
//!   before the header are preamble;
//! - the **time column** by name (`t`, `time`, `zeit`, `timestamp`, with a
//!   unit as in `t_s`, `time (s)`, `Time [s]`, `t [ms]`), converted to s;
//! - each **channel's unit** from its header (`az [m/s^2]`, `Z (g)`) or the
//!   units row, converted to m/s^2 (`m/s^2`, `g` = 9.80665 m/s^2, `mm/s^2`,
//!   `cm/s^2`; `rad/s^2` for rotations), or from [`ReadOptions::units`].
//!
//! A request's or a command line's reading options in text, and their one
//! conversion to [`ReadOptions`], are [`ReadFields`].
//!
//! Cells are split by the `csv` crate (quotes, BOM and CRLF handled). Only
//! the time column and the channels asked for are read: an empty or
//! non-numeric cell elsewhere does not matter. A stated sample rate that
//! contradicts the file's time column is an error unless
//! [`ReadOptions::ignore_time_column`] says to use it anyway. Rows in errors
//! are 1-based lines of the file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod read_fields;
pub use read_fields::{ReadFieldError, ReadFields};

/// How the sample rate is found.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeBase {
    /// Use the named column as time (its header's unit, default s).
    Column(String),
    /// Samples are uniform at this rate, Hz. A time column found by name is
    /// checked against it (see [`ReadOptions::ignore_time_column`]).
    SampleRate(f64),
    /// Use the column found by name (`t`, `time`, `t_s`, `Time [s]`, ...).
    Auto,
}

/// The decimal mark of the numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Decimal {
    /// `0.5`.
    Point,
    /// `0,5` (only with a delimiter other than `,`).
    Comma,
}

/// A delimiter as a user spells it (`,`, `;`, `tab` or `\t`); the error
/// says what is accepted.
pub fn parse_delimiter(text: &str) -> Result<u8, String> {
    match text {
        "," => Ok(b','),
        ";" => Ok(b';'),
        "tab" | "\\t" | "\t" => Ok(b'\t'),
        other => Err(format!("`{other}` is not `,`, `;` or `tab`")),
    }
}

/// A decimal mark as a user spells it (`point` or `.`, `comma` or `,`).
pub fn parse_decimal(text: &str) -> Result<Decimal, String> {
    match text {
        "point" | "." => Ok(Decimal::Point),
        "comma" | "," => Ok(Decimal::Comma),
        other => Err(format!("`{other}` is neither `point` nor `comma`")),
    }
}

/// What the reader is told; everything else it detects.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Where the sample rate comes from. Default [`TimeBase::Auto`].
    pub time: TimeBase,
    /// With [`TimeBase::SampleRate`]: use the stated rate even where the
    /// file's time column says otherwise (the column is then not read).
    pub ignore_time_column: bool,
    /// The delimiter (`b','`, `b';'`, `b'\t'`), or detect.
    pub delimiter: Option<u8>,
    /// The decimal mark, or detect.
    pub decimal: Option<Decimal>,
    /// Lines skipped before detection starts.
    pub skip_rows: usize,
    /// Units by channel name, overriding the file's (`g`, `m/s^2`, ...).
    pub units: BTreeMap<String, String>,
    /// The channels to read (None: every column but time).
    pub channels: Option<Vec<String>>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            time: TimeBase::Auto,
            ignore_time_column: false,
            delimiter: None,
            decimal: None,
            skip_rows: 0,
            units: BTreeMap::new(),
            channels: None,
        }
    }
}

/// How the file was read.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Dialect {
    /// The delimiter.
    pub delimiter: char,
    /// The decimal mark.
    pub decimal: Decimal,
    /// The header's row (1-based line).
    pub header_row: u64,
    /// The units row, if any.
    pub units_row: Option<u64>,
    /// Rows before the header that were not comments (preamble).
    pub preamble_rows: usize,
    /// The time column as written in the header, if one was read.
    pub time_column: Option<String>,
}

/// A signal table read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvSignals {
    /// The file read (as given; errors name it).
    pub file: PathBuf,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Channel names (the header's names without their units), in file order.
    pub names: Vec<String>,
    /// Each channel's header cell as written (`az [m/s^2]`), in file order.
    pub headers: Vec<String>,
    /// One vector of samples per channel, converted to m/s^2 (rad/s^2).
    pub channels: Vec<Vec<f64>>,
    /// Each channel's unit as the file or the options gave it (`m/s^2` where none was given).
    pub units: Vec<String>,
    /// Every column of the header by name (read or not), in file order.
    pub columns: Vec<String>,
    /// How the file was read.
    pub dialect: Dialect,
    /// Each name of [`ReadOptions::channels`] with the index of the channel it resolved to.
    asked: Vec<(String, usize)>,
}

impl CsvSignals {
    /// Samples of the channel called `name`: a name the file was read for
    /// ([`ReadOptions::channels`]), or a channel's header text or name
    /// without its unit, as [`ReadOptions::channels`] resolves them. None if
    /// no channel read has that name, or more than one.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        let i = match self.asked.iter().find(|(n, _)| n == name) {
            Some(&(_, i)) => i,
            None => {
                let columns: Vec<Column<'_>> = (0..self.names.len())
                    .map(|i| Column {
                        header: &self.headers[i],
                        name: &self.names[i],
                        unit: Some(&self.units[i]),
                    })
                    .collect();
                match find_column(name, &columns) {
                    Lookup::Found(i) => i,
                    Lookup::Unknown | Lookup::Ambiguous(_) => return None,
                }
            }
        };
        Some(self.channels[i].as_slice())
    }

    /// Samples of the channel called `name` ([`CsvSignals::channel`]), or
    /// the error naming the file, the name and the channels read.
    pub fn require(&self, name: &str) -> Result<&[f64], CsvError> {
        self.channel(name).ok_or_else(|| CsvError::NoSuchChannel {
            option: "--channel",
            file: self.file.clone(),
            column: name.to_string(),
            columns: self.headers.join(", "),
        })
    }
}

/// A column of a header as [`find_column`] sees it.
struct Column<'a> {
    /// The header cell as written (`az [m/s^2]`).
    header: &'a str,
    /// Its name without the unit (`az`).
    name: &'a str,
    /// Its unit from the header or the units row (`m/s^2`), if any.
    unit: Option<&'a str>,
}

/// What a name given for a column matched.
enum Lookup {
    /// One column, by index.
    Found(usize),
    /// None.
    Unknown,
    /// Several (indices), at the first rule that matched any.
    Ambiguous(Vec<usize>),
}

/// A unit as compared between a name given and a header: no spaces, lower
/// case, `²` as `^2`.
fn unit_key(unit: &str) -> String {
    unit.chars().filter(|c| !c.is_whitespace()).collect::<String>().to_lowercase().replace('²', "^2")
}

/// The column that `name` denotes, by the first of these rules that
/// matches any column: the header cell as written (`az [m/s^2]`); the name
/// without its unit (`az`); the name with its unit (`az[m/s^2]` or
/// `az (m/s^2)` for a header `az [m/s^2]`, or a header `az` over a units
/// row `m/s^2`). More than one column at that rule is ambiguous; a cell
/// without a name is never matched.
fn find_column(name: &str, columns: &[Column<'_>]) -> Lookup {
    let name = name.trim();
    let (bare, unit) = split_unit(name);
    let unit = unit.map(|u| unit_key(&u));
    let rules: [&dyn Fn(&Column<'_>) -> bool; 3] = [&|c| c.header == name, &|c| c.name == name, &|c| {
        unit.is_some() && c.name == bare && c.unit.map(unit_key) == unit
    }];
    for rule in rules {
        let hits: Vec<usize> =
            (0..columns.len()).filter(|&i| !columns[i].header.is_empty() && rule(&columns[i])).collect();
        match hits.len() {
            0 => continue,
            1 => return Lookup::Found(hits[0]),
            _ => return Lookup::Ambiguous(hits),
        }
    }
    Lookup::Unknown
}

/// The largest acceleration sample the reader takes, m/s^2 or rad/s^2: its
/// fourth power summed over a billion samples (the VDV) stays finite. A
/// larger one is a wrong unit or a corrupt cell.
pub const MAX_SAMPLE_MAGNITUDE: f64 = 1e70;

/// Why a file could not be read. Rows are 1-based file lines.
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
    /// No run of numeric rows under a header was found.
    #[error("{file}: {reason}")]
    Dialect {
        /// File.
        file: PathBuf,
        /// What was found and the option that would help.
        reason: String,
    },
    /// A row has a different number of cells than the header.
    #[error("{file}: row {row} has {found} cells, the header (row {header_row}) has {expected}")]
    Ragged {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// The header's row.
        header_row: u64,
        /// Cells in the header.
        expected: usize,
        /// Cells in this row.
        found: usize,
    },
    /// A cell is not a finite number.
    #[error("{file}: row {row}, column `{column}`: `{value}` is not a finite number{hint}")]
    NotNumeric {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Column name (control characters escaped).
        column: String,
        /// Cell text (control characters escaped, as shown to the user).
        value: String,
        /// A suggestion, with its leading separator, or empty.
        hint: String,
    },
    /// A sample too large for the statistics: its fourth power (the VDV's),
    /// summed over a long record, would overflow.
    #[error("{file}: row {row}, column `{column}`: `{value}` is {converted:e} {unit}, beyond the {MAX_SAMPLE_MAGNITUDE:e} {unit} the statistics can hold (the VDV sums fourth powers); check the column's unit")]
    TooLarge {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Column name (control characters escaped).
        column: String,
        /// Cell text (control characters escaped, as shown to the user).
        value: String,
        /// The value in SI units.
        converted: f64,
        /// The SI unit, m/s^2 or rad/s^2.
        unit: &'static str,
    },
    /// A unit is not one the reader converts.
    #[error(
        "{file}: column `{column}`: unit `{unit}` is not known ({known}); state it with --unit {column}=UNIT"
    )]
    Unit {
        /// File.
        file: PathBuf,
        /// Column.
        column: String,
        /// The unit text.
        unit: String,
        /// The units known for this kind of column.
        known: &'static str,
    },
    /// Time does not increase strictly.
    #[error("{file}: row {row}, column `{column}`: time {} s does not increase (previous {} s)", to_ns(*.time), to_ns(*.previous))]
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
    /// A time step differs from the typical (median) step by more than 1 %.
    #[error("{file}: row {row}, column `{column}`: time step {} s (from the row before) differs from the typical step {} s by more than 1 % (a gap or irregular sampling)", to_ns(*.step), to_ns(*.typical))]
    IrregularTime {
        /// File.
        file: PathBuf,
        /// Row.
        row: u64,
        /// Time column.
        column: String,
        /// Step ending at this row, s.
        step: f64,
        /// The median step, s.
        typical: f64,
    },
    /// The stated sample rate contradicts the time column.
    #[error("{file}: --sample-rate {stated} Hz contradicts the time column `{column}`, which says {found:.6} Hz; drop --sample-rate, or add --ignore-time-column to use {stated} Hz")]
    RateContradiction {
        /// File.
        file: PathBuf,
        /// Time column.
        column: String,
        /// The stated rate, Hz.
        stated: f64,
        /// The time column's rate, Hz.
        found: f64,
    },
    /// No time column was found and no sample rate was stated.
    #[error("{file}: no time column (a header such as t, time, t_s, `time (s)`, `Time [s]` or `t [ms]`; columns: {columns}) and no sample rate given; name it with --time-column or give --sample-rate")]
    NoTimeBase {
        /// File.
        file: PathBuf,
        /// The header's columns.
        columns: String,
    },
    /// The named time column is not in the header.
    #[error("{file}: time column `{column}` not found in the header (columns: {columns})")]
    NoSuchColumn {
        /// File.
        file: PathBuf,
        /// Column asked for.
        column: String,
        /// The header's columns.
        columns: String,
    },
    /// The stated sample rate is not positive and finite.
    #[error("option --sample-rate: must be positive and finite, got {0} Hz")]
    BadSampleRate(f64),
    /// A channel asked for is not a column of the file.
    #[error("option {option}: column `{column}` is not in {file} (columns: {columns})")]
    NoSuchChannel {
        /// The option that named it (`--channel`, `--unit`).
        option: &'static str,
        /// File.
        file: PathBuf,
        /// The channel asked for.
        column: String,
        /// The file's columns as written in its header (time excluded).
        columns: String,
    },
    /// A channel asked for names more than one column of the file.
    #[error("option {option}: column `{column}` is ambiguous in {file}: it matches columns {matches} (columns: {columns})")]
    AmbiguousChannel {
        /// The option that named it (`--channel`, `--unit`, `--time-column`).
        option: &'static str,
        /// File.
        file: PathBuf,
        /// The channel asked for.
        column: String,
        /// The columns it matches, by number (1-based) and header text,
        /// and how to name one of them.
        matches: String,
        /// The file's columns as written in its header.
        columns: String,
    },
    /// The header has no channel besides time.
    #[error("{file}: no signal column besides time")]
    NoChannels {
        /// File.
        file: PathBuf,
    },
}

/// A time, s, rounded to 1 ns for messages (a step is a difference of two
/// decimal times: 0.05 - 0.02 is 0.030000000000000002 in binary).
fn to_ns(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

/// Largest measured-signal file read, bytes (1 GB: e.g. 8 h of 3 axes and
/// time at 1 kHz in 9 significant digits). The file is held in memory
/// while it is parsed.
pub const MAX_SIGNAL_FILE_BYTES: u64 = 1_000_000_000;

/// Standard gravity, m/s^2 (the unit `g`).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Lines examined to detect the dialect.
const DETECT_LINES: usize = 400;

/// Reads `path`.
pub fn read_csv(path: &Path, opts: &ReadOptions) -> Result<CsvSignals, CsvError> {
    let file = path.to_path_buf();
    check_rate(opts)?;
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
    let bytes = std::fs::read(path).map_err(io)?;
    if let Some(text) = utf16_text(&bytes) {
        return parse_csv(&text, path, opts);
    }
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let bytes = e.into_bytes();
            let control = bytes.iter().filter(|&&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n')).count();
            if control > bytes.len() / 100 {
                return Err(io(std::io::Error::other("stream did not contain valid UTF-8")));
            }
            // Instruments still write Latin-1 (`m/s²` as 0xB2): read it as such.
            bytes.iter().map(|&b| b as char).collect()
        }
    };
    parse_csv(&text, path, opts)
}

/// The text of a file that starts with a UTF-16 byte-order mark (`FF FE`
/// little-endian, `FE FF` big-endian, as spreadsheets on Windows save
/// "Unicode text"), or None for any other file. A file is read as UTF-16
/// only where it decodes whole (an even byte count, no unpaired surrogate)
/// to text mostly of ASCII, as a table of numbers is: other bytes that
/// happen to start with a mark are left to the UTF-8 reader's checks.
fn utf16_text(bytes: &[u8]) -> Option<String> {
    let little = match bytes {
        [0xFF, 0xFE, ..] => true,
        [0xFE, 0xFF, ..] => false,
        _ => return None,
    };
    let body = &bytes[2..];
    if body.len() % 2 == 1 {
        return None;
    }
    let units = body.chunks_exact(2).map(|p| {
        let pair = [p[0], p[1]];
        if little {
            u16::from_le_bytes(pair)
        } else {
            u16::from_be_bytes(pair)
        }
    });
    let text: String = char::decode_utf16(units).collect::<Result<_, _>>().ok()?;
    let ascii = text.chars().filter(char::is_ascii).count();
    (10 * ascii >= 9 * text.chars().count()).then_some(text)
}

fn check_rate(opts: &ReadOptions) -> Result<(), CsvError> {
    match opts.time {
        TimeBase::SampleRate(fs) if !(fs.is_finite() && fs > 0.0) => Err(CsvError::BadSampleRate(fs)),
        _ => Ok(()),
    }
}

/// One line of the file: its 1-based number and its cells.
struct Line {
    row: u64,
    cells: Vec<String>,
}

/// Parses `text`; `path` names it in errors.
pub fn parse_csv(text: &str, path: &Path, opts: &ReadOptions) -> Result<CsvSignals, CsvError> {
    let file = path.to_path_buf();
    check_rate(opts)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // A CR alone ends a line too (old Mac and some loggers' files): made a
    // LF, byte for byte, so offsets and rows stay those of the file.
    let lf_text;
    let text = if text.as_bytes().windows(2).any(|w| w[0] == b'\r' && w[1] != b'\n') || text.ends_with('\r') {
        let b = text.as_bytes();
        lf_text = text
            .char_indices()
            .map(|(i, c)| if c == '\r' && b.get(i + 1) != Some(&b'\n') { '\n' } else { c })
            .collect::<String>();
        lf_text.as_str()
    } else {
        text
    };
    // Lines to detect from: after --skip-rows, comments and blank lines dropped.
    let mut offsets = Vec::new();
    let mut start = 0usize;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        offsets.push((i as u64 + 1, start, l));
        start += l.len();
    }
    let candidates: Vec<(u64, usize, &str)> = offsets
        .iter()
        .skip(opts.skip_rows)
        .filter(|(_, _, l)| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        })
        .take(DETECT_LINES)
        .copied()
        .collect();
    if candidates.is_empty() {
        return Err(CsvError::Empty { file });
    }
    let delimiters: Vec<u8> = match opts.delimiter {
        Some(d) => vec![d],
        None => vec![b',', b';', b'\t'],
    };
    // Strict rows (every cell a number) first; a text column (an event
    // log, notes) breaks every strict run, so rows where most cells are
    // numbers count too when that gives a run more than twice as long.
    let (mut strict, mut relaxed): (Option<Detected>, Option<Detected>) = (None, None);
    for d in delimiters {
        let lines: Vec<Line> =
            candidates.iter().map(|(row, _, l)| Line { row: *row, cells: split_line(l, d) }).collect();
        let decimal = opts.decimal.unwrap_or_else(|| detect_decimal(&lines, d));
        for (mode, best) in [(Rows::Strict, &mut strict), (Rows::Mostly, &mut relaxed)] {
            if let Some(found) = detect(&lines, d, decimal, mode) {
                if best.as_ref().is_none_or(|b| (found.run, found.width) > (b.run, b.width)) {
                    *best = Some(found);
                }
            }
        }
    }
    let best = match (strict, relaxed) {
        (Some(s), Some(r)) if r.run > 2 * s.run => Some(r),
        (None, r) => r,
        (s, _) => s,
    };
    let Some(det) = best else {
        if candidates.len() <= 1 {
            return Err(CsvError::Empty { file });
        }
        return Err(CsvError::Dialect {
            file,
            reason: "found no header row followed by rows of numbers; if the file has a preamble the reader does not see past, give --skip-rows N; if its delimiter or decimal mark is unusual, give --delimiter and --decimal".into(),
        });
    };
    let Some(header_idx) = det.header else {
        return Err(CsvError::Dialect {
            file,
            reason: format!(
                "the rows of numbers start at row {} with no header row of column names above them; add a header (e.g. `t,az`)",
                det.first_data_row
            ),
        });
    };
    let header_line = &candidates[header_idx];
    let header = split_line(header_line.2, det.delimiter);
    let units_line = det.units.map(|i| split_line(candidates[i].2, det.delimiter));
    let parsed: Vec<(String, Option<String>)> = header.iter().map(|h| split_unit(h)).collect();
    let columns_text = header.iter().filter(|h| !h.is_empty()).cloned().collect::<Vec<_>>().join(", ");
    let unit_of = |c: usize| -> Option<String> {
        parsed[c].1.clone().or_else(|| {
            units_line
                .as_ref()
                .and_then(|u| u.get(c))
                .map(|u| strip_brackets(u).to_string())
                .filter(|u| !u.is_empty())
        })
    };
    // Names given for columns resolve by `find_column` over every named column.
    let unit_texts: Vec<Option<String>> = (0..header.len()).map(unit_of).collect();
    let columns: Vec<Column<'_>> = (0..header.len())
        .map(|c| Column { header: &header[c], name: &parsed[c].0, unit: unit_texts[c].as_deref() })
        .collect();
    let resolve =
        |option: &'static str, name: &str, listed: &dyn Fn(usize) -> bool| -> Result<usize, CsvError> {
            let listed_text = || {
                (0..header.len())
                    .filter(|&c| listed(c) && !header[c].is_empty())
                    .map(|c| header[c].clone())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            match find_column(name, &columns) {
                Lookup::Found(c) => Ok(c),
                Lookup::Unknown if option == "--time-column" => Err(CsvError::NoSuchColumn {
                    file: file.clone(),
                    column: name.to_string(),
                    columns: columns_text.clone(),
                }),
                Lookup::Unknown => Err(CsvError::NoSuchChannel {
                    option,
                    file: file.clone(),
                    column: name.to_string(),
                    columns: listed_text(),
                }),
                Lookup::Ambiguous(hits) => {
                    let same_text = hits.iter().all(|&c| header[c] == header[hits[0]]);
                    let list: Vec<String> =
                        hits.iter().map(|&c| format!("{} `{}`", c + 1, header[c])).collect();
                    let matches = match list.split_last() {
                        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
                        _ => list.join(""),
                    };
                    Err(CsvError::AmbiguousChannel {
                        option,
                        file: file.clone(),
                        column: name.to_string(),
                        matches: format!(
                            "{matches}; {}",
                            if same_text {
                                "the header repeats this name: rename one of the columns in the file"
                            } else {
                                "give the whole header text"
                            }
                        ),
                        columns: columns_text.clone(),
                    })
                }
            }
        };
    // The time column.
    let found_time = parsed.iter().position(|(n, u)| is_time_name(n, u.as_deref()));
    let time_col = match &opts.time {
        TimeBase::Column(name) => Some(resolve("--time-column", name, &|_| true)?),
        TimeBase::SampleRate(_) if opts.ignore_time_column => None,
        _ => found_time,
    };
    if matches!(opts.time, TimeBase::Auto) && time_col.is_none() {
        return Err(CsvError::NoTimeBase { file, columns: columns_text });
    }
    let time_factor = match time_col {
        Some(c) => {
            let unit = unit_of(c)
                .or_else(|| parsed[c].0.to_ascii_lowercase().strip_suffix("_ms").map(|_| "ms".into()));
            time_unit_factor(unit.as_deref()).ok_or_else(|| CsvError::Unit {
                file: file.clone(),
                column: parsed[c].0.clone(),
                unit: unit.clone().unwrap_or_default(),
                known: "s, ms, us, min",
            })?
        }
        None => 1.0,
    };
    // The channels: every named column but time (and a time column ignored), or those asked for.
    let skip_col = |c: usize| Some(c) == time_col || (opts.ignore_time_column && Some(c) == found_time);
    let mut wanted: Vec<usize> = Vec::new();
    if (0..header.len()).all(|c| skip_col(c) || header[c].is_empty()) {
        return Err(CsvError::NoChannels { file });
    }
    let mut asked_cols: Vec<(String, usize)> = Vec::new();
    match &opts.channels {
        Some(list) => {
            for name in list {
                let c = resolve("--channel", name, &|c| !skip_col(c))?;
                asked_cols.push((name.clone(), c));
                if !wanted.contains(&c) {
                    wanted.push(c);
                }
            }
        }
        None => wanted = (0..header.len()).filter(|&c| !skip_col(c) && !header[c].is_empty()).collect(),
    }
    // Units stated by name, by column.
    let mut stated_units: BTreeMap<usize, String> = BTreeMap::new();
    for (name, unit) in &opts.units {
        let c = resolve("--unit", name, &|c| !skip_col(c))?;
        stated_units.insert(c, unit.clone());
    }
    wanted.sort_unstable();
    if wanted.is_empty() {
        return Err(CsvError::NoChannels { file });
    }
    let mut factors = Vec::new();
    let mut units = Vec::new();
    for &c in &wanted {
        let name = &parsed[c].0;
        let unit = stated_units.get(&c).cloned().or_else(|| unit_of(c)).or_else(|| suffix_unit(name));
        let factor = match &unit {
            None => 1.0,
            Some(u) => accel_unit_factor(u).ok_or_else(|| CsvError::Unit {
                file: file.clone(),
                column: name.clone(),
                unit: u.clone(),
                known: "m/s^2, g, mm/s^2, cm/s^2, rad/s^2",
            })?,
        };
        factors.push(factor);
        units.push(unit.unwrap_or_else(|| "m/s^2".into()));
    }
    // The data, from the first data row on.
    let data_start = candidates[det.first_idx].1;
    let line_starts: Vec<usize> = offsets.iter().map(|&(_, start, _)| start).collect();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .delimiter(det.delimiter)
        .comment(Some(b'#'))
        .from_reader(&text.as_bytes()[data_start..]);
    let mut channels = vec![Vec::new(); wanted.len()];
    let mut times = Vec::new();
    let comma_hint = det.delimiter != b',' && det.decimal == Decimal::Point;
    for rec in rdr.records() {
        let rec = rec
            .map_err(|e| CsvError::Io { file: file.clone(), cause: std::io::Error::other(e.to_string()) })?;
        let row = record_line(
            text.as_bytes(),
            data_start + rec.position().map_or(0, |p| p.byte() as usize),
            &line_starts,
        );
        if rec.iter().all(|c| c.is_empty()) {
            continue; // blank line
        }
        if rec.len() != header.len() {
            return Err(CsvError::Ragged {
                file,
                row,
                header_row: header_line.0,
                expected: header.len(),
                found: rec.len(),
            });
        }
        let cell = |c: usize| -> Result<f64, CsvError> {
            let text = &rec[c];
            parse_number(text, det.decimal).ok_or_else(|| CsvError::NotNumeric {
                file: file.clone(),
                row,
                column: header[c].escape_debug().to_string(),
                value: text.escape_debug().to_string(),
                hint: if comma_hint && text.contains(',') {
                    "; the file may use a decimal comma: --decimal comma".into()
                } else {
                    String::new()
                },
            })
        };
        // A number the unit's factor takes out of range (`1e308` g) is
        // refused here, at its row, not later as an infinite sample.
        let converted = |c: usize, factor: f64, unit: &str| -> Result<f64, CsvError> {
            let v = cell(c)? * factor;
            if v.is_finite() {
                return Ok(v);
            }
            Err(CsvError::NotNumeric {
                file: file.clone(),
                row,
                column: header[c].escape_debug().to_string(),
                value: rec[c].escape_debug().to_string(),
                hint: format!(" once converted to {unit} (x {factor})"),
            })
        };
        if let Some(c) = time_col {
            times.push((row, converted(c, time_factor, "s")?));
        }
        for (k, &c) in wanted.iter().enumerate() {
            let unit = if units[k] == "rad/s^2" { "rad/s^2" } else { "m/s^2" };
            let v = converted(c, factors[k], unit)?;
            if v.abs() > MAX_SAMPLE_MAGNITUDE {
                return Err(CsvError::TooLarge {
                    file: file.clone(),
                    row,
                    column: header[c].escape_debug().to_string(),
                    value: rec[c].escape_debug().to_string(),
                    converted: v,
                    unit,
                });
            }
            channels[k].push(v);
        }
    }
    if channels[0].len() < 2 {
        return Err(CsvError::Empty { file });
    }
    let time_column = time_col.map(|c| header[c].clone());
    let sample_rate_hz = match (&opts.time, time_col) {
        (TimeBase::SampleRate(fs), None) => *fs,
        (time, Some(c)) => {
            let found = rate_of(&times, &file, &header[c])?;
            match time {
                TimeBase::SampleRate(fs) if (fs / found - 1.0).abs() > 1e-3 => {
                    return Err(CsvError::RateContradiction {
                        file,
                        column: header[c].clone(),
                        stated: *fs,
                        found,
                    });
                }
                TimeBase::SampleRate(fs) => *fs,
                _ => found,
            }
        }
        (_, None) => return Err(CsvError::NoTimeBase { file, columns: columns_text }),
    };
    let names = wanted.iter().map(|&c| parsed[c].0.clone()).collect();
    let headers = wanted.iter().map(|&c| header[c].clone()).collect();
    let asked = asked_cols
        .into_iter()
        .map(|(n, c)| (n, wanted.iter().position(|&w| w == c).expect("every column asked for is read")))
        .collect();
    let dialect = Dialect {
        delimiter: det.delimiter as char,
        decimal: det.decimal,
        header_row: header_line.0,
        units_row: det.units.map(|i| candidates[i].0),
        preamble_rows: header_idx,
        time_column,
    };
    let columns = parsed.into_iter().map(|(n, _)| n).filter(|n| !n.is_empty()).collect();
    Ok(CsvSignals { file, sample_rate_hz, names, headers, channels, units, columns, dialect, asked })
}

/// The 1-based line of `text` on which the record read from byte `at` on
/// starts. The `csv` crate's own line count is where it began reading,
/// which is before the blank and comment lines it skips, and on the line
/// before after a CRLF; so the line is found from the bytes: past line
/// breaks and whole `#` comment lines, then by the lines' start offsets.
fn record_line(text: &[u8], mut at: usize, line_starts: &[usize]) -> u64 {
    loop {
        while at < text.len() && matches!(text[at], b'\r' | b'\n') {
            at += 1;
        }
        let line_start = at == 0 || text[at - 1] == b'\n';
        if at < text.len() && text[at] == b'#' && line_start {
            while at < text.len() && text[at] != b'\n' {
                at += 1;
            }
            continue;
        }
        break;
    }
    line_starts.partition_point(|&s| s <= at) as u64
}

/// The sample rate of a time column: strictly increasing, uniform within 1 %.
fn rate_of(times: &[(u64, f64)], file: &Path, column: &str) -> Result<f64, CsvError> {
    let file = file.to_path_buf();
    let column = column.to_string();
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
    // Steps are judged against the median step, which a gap or a few
    // irregular steps do not move (the mean would, and flag the regular
    // steps instead of the gap).
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1].1 - w[0].1).collect();
    let mid = steps.len() / 2;
    let typical = *steps.select_nth_unstable_by(mid, f64::total_cmp).1;
    for w in times.windows(2) {
        let step = w[1].1 - w[0].1;
        if (step - typical).abs() > 0.01 * typical {
            return Err(CsvError::IrregularTime { file, row: w[1].0, column, step, typical });
        }
    }
    let n = times.len();
    Ok((n - 1) as f64 / (times[n - 1].1 - times[0].1))
}

/// The result of detection with one delimiter (indices into the candidate lines).
struct Detected {
    delimiter: u8,
    decimal: Decimal,
    /// Rows in the longest run of numeric rows.
    run: usize,
    /// Their cell count.
    width: usize,
    first_idx: usize,
    first_data_row: u64,
    header: Option<usize>,
    units: Option<usize>,
}

fn split_line(line: &str, delimiter: u8) -> Vec<String> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .delimiter(delimiter)
        .from_reader(line.as_bytes());
    match rdr.records().next() {
        Some(Ok(r)) => r.iter().map(str::to_string).collect(),
        _ => vec![line.trim().to_string()],
    }
}

fn parse_number(cell: &str, decimal: Decimal) -> Option<f64> {
    let t = cell.trim();
    let v: f64 = match decimal {
        Decimal::Point => t.parse().ok()?,
        Decimal::Comma if t.contains('.') => return None,
        Decimal::Comma => t.replace(',', ".").parse().ok()?,
    };
    v.is_finite().then_some(v)
}

/// Which rows count as rows of numbers in detection.
#[derive(Clone, Copy, PartialEq)]
enum Rows {
    /// Every non-empty cell a number.
    Strict,
    /// At least one number, and no fewer numbers than other non-empty cells.
    Mostly,
}

fn is_numeric_row(cells: &[String], decimal: Decimal) -> bool {
    is_data_row(cells, decimal, Rows::Strict)
}

fn is_data_row(cells: &[String], decimal: Decimal, mode: Rows) -> bool {
    let numbers = cells.iter().filter(|c| parse_number(c, decimal).is_some()).count();
    let text = cells.iter().filter(|c| !c.is_empty()).count() - numbers;
    match mode {
        Rows::Strict => numbers > 0 && text == 0,
        Rows::Mostly => numbers > 0 && numbers >= text,
    }
}

fn detect_decimal(lines: &[Line], delimiter: u8) -> Decimal {
    if delimiter == b',' {
        return Decimal::Point;
    }
    let comma = lines.iter().filter(|l| is_numeric_row(&l.cells, Decimal::Comma)).count();
    let point = lines.iter().filter(|l| is_numeric_row(&l.cells, Decimal::Point)).count();
    if comma > point {
        Decimal::Comma
    } else {
        Decimal::Point
    }
}

fn detect(lines: &[Line], delimiter: u8, decimal: Decimal, mode: Rows) -> Option<Detected> {
    // The longest run of consecutive numeric rows of one width.
    let (mut best, mut i) = (None::<(usize, usize, usize)>, 0);
    while i < lines.len() {
        if !is_data_row(&lines[i].cells, decimal, mode) {
            i += 1;
            continue;
        }
        let w = lines[i].cells.len();
        let mut j = i;
        while j < lines.len() && lines[j].cells.len() == w && is_data_row(&lines[j].cells, decimal, mode) {
            j += 1;
        }
        if best.is_none_or(|(_, len, _)| j - i > len) {
            best = Some((i, j - i, w));
        }
        i = j;
    }
    let (first, run, width) = best?;
    // The header is the nearest row above the run without a number in it;
    // rows between hold numbers and are data with a fault (a bad cell, a
    // wrong cell count), which the parse then reports by row.
    let names_row = |k: usize| lines[k].cells.iter().all(|c| parse_number(c, decimal).is_none());
    let above = (0..first).rev().find(|&k| names_row(k));
    let (header, units) = match above {
        Some(k)
            if k > 0
                && is_units_row(&lines[k].cells)
                && names_row(k - 1)
                && !is_units_row(&lines[k - 1].cells) =>
        {
            (Some(k - 1), Some(k))
        }
        other => (other, None),
    };
    let first_idx = units.or(header).map_or(first, |k| k + 1);
    Some(Detected {
        delimiter,
        decimal,
        run,
        width,
        first_idx,
        first_data_row: lines[first].row,
        header,
        units,
    })
}

fn is_units_row(cells: &[String]) -> bool {
    cells.iter().any(|c| !c.is_empty())
        && cells.iter().all(|c| {
            let u = strip_brackets(c);
            u.is_empty() || accel_unit_factor(u).is_some() || time_unit_factor(Some(u)).is_some()
        })
}

fn strip_brackets(s: &str) -> &str {
    let t = s.trim();
    for (open, close) in [('[', ']'), ('(', ')'), ('{', '}')] {
        if let Some(inner) = t.strip_prefix(open).and_then(|r| r.strip_suffix(close)) {
            return inner.trim();
        }
    }
    t
}

/// A header cell's name and its unit in brackets (`Time [s]`, `az (m/s^2)`), if any.
pub fn split_unit(cell: &str) -> (String, Option<String>) {
    let t = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(body) = t.strip_suffix(close) {
            if let Some(i) = body.rfind(open) {
                let name = body[..i].trim();
                if !name.is_empty() {
                    return (name.to_string(), Some(body[i + 1..].trim().to_string()));
                }
            }
        }
    }
    (t.to_string(), None)
}

fn is_time_name(name: &str, unit: Option<&str>) -> bool {
    let n = name.to_ascii_lowercase();
    let bare = matches!(n.as_str(), "t" | "time" | "zeit" | "timestamp" | "temps" | "tiempo");
    let suffixed = ["t_s", "time_s", "t_ms", "time_ms"].contains(&n.as_str());
    (bare || suffixed) && unit.is_none_or(|u| time_unit_factor(Some(u)).is_some())
}

fn time_unit_factor(unit: Option<&str>) -> Option<f64> {
    match unit.map(|u| u.trim().to_ascii_lowercase()).as_deref() {
        None | Some("") | Some("s") | Some("sec") | Some("seconds") => Some(1.0),
        Some("ms") => Some(1e-3),
        Some("us") | Some("µs") | Some("μs") => Some(1e-6),
        Some("min") => Some(60.0),
        _ => None,
    }
}

/// The factor that converts a value in `unit` to m/s^2 (rad/s^2 for `rad/s^2`).
pub fn accel_unit_factor(unit: &str) -> Option<f64> {
    let u: String = unit.trim().to_lowercase().chars().filter(|c| !c.is_whitespace()).collect();
    match u.replace('²', "^2").as_str() {
        "m/s^2" | "m/s2" | "m/s/s" | "ms^-2" | "ms-2" | "rad/s^2" | "rad/s2" => Some(1.0),
        "g" | "gn" | "g0" => Some(STANDARD_GRAVITY),
        "mm/s^2" | "mm/s2" => Some(1e-3),
        "cm/s^2" | "cm/s2" => Some(1e-2),
        _ => None,
    }
}

/// A unit written into a column's name (`az_m_per_s2`, as ridelab writes them).
fn suffix_unit(name: &str) -> Option<String> {
    let n = name.to_ascii_lowercase();
    if n.ends_with("_m_per_s2") {
        Some("m/s^2".into())
    } else if n.ends_with("_rad_per_s2") {
        Some("rad/s^2".into())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, opts: &ReadOptions) -> Result<CsvSignals, CsvError> {
        parse_csv(text, Path::new("m.csv"), opts)
    }

    #[test]
    fn units_convert_to_si() {
        for (u, f) in
            [("m/s^2", 1.0), ("m/s²", 1.0), ("m/s2", 1.0), ("g", 9.80665), ("mm/s^2", 1e-3), ("m s-2", 1.0)]
        {
            assert_eq!(accel_unit_factor(u), Some(f), "{u}");
        }
        assert_eq!(accel_unit_factor("furlong"), None);
        assert_eq!(split_unit("Time [s]"), ("Time".into(), Some("s".into())));
        assert_eq!(split_unit("az (m/s^2)"), ("az".into(), Some("m/s^2".into())));
        assert_eq!(split_unit("az"), ("az".into(), None));
    }

    #[test]
    fn the_units_row_and_preamble_are_found() {
        let text = "Instrument;HVM200\nDate;2026-01-05\nTime;Z\ns;m/s^2\n0,000;0,5\n0,001;0,25\n0,002;-0,5\n";
        let s = read(text, &ReadOptions::default()).unwrap();
        assert_eq!(s.dialect.delimiter, ';');
        assert_eq!(s.dialect.decimal, Decimal::Comma);
        assert_eq!((s.dialect.header_row, s.dialect.units_row, s.dialect.preamble_rows), (3, Some(4), 2));
        assert_eq!(s.names, vec!["Z"]);
        assert_eq!(s.channels[0], vec![0.5, 0.25, -0.5]);
        assert!((s.sample_rate_hz - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn a_contradicting_sample_rate_is_an_error_unless_overridden() {
        let text = "t,az\n0,1\n0.001,2\n0.002,3\n";
        let opts = ReadOptions { time: TimeBase::SampleRate(500.0), ..Default::default() };
        let e = read(text, &opts).unwrap_err().to_string();
        assert!(
            e.contains("--sample-rate 500 Hz contradicts the time column `t`") && e.contains("1000"),
            "{e}"
        );
        let s = read(text, &ReadOptions { ignore_time_column: true, ..opts }).unwrap();
        assert_eq!(s.sample_rate_hz, 500.0);
        assert_eq!(s.names, vec!["az"]);
    }

    #[test]
    fn unmapped_columns_are_not_read() {
        let text = "t,az,notes\n0,1,\n0.001,2,bad\n0.002,3,\n";
        let opts = ReadOptions { channels: Some(vec!["az".into()]), ..Default::default() };
        assert_eq!(read(text, &opts).unwrap().channels, vec![vec![1.0, 2.0, 3.0]]);
        // Read whole, the file's empty cell is an error that names it.
        let e = read(text, &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("row 2, column `notes`: `` is not a finite number"), "{e}");
    }

    /// A gap in a time column is reported at the row after it, against the
    /// typical step: the mean of a record with a gap is off, and judging
    /// by it flagged the regular step at row 3 instead.
    #[test]
    fn a_time_gap_is_reported_at_its_row() {
        let text = "t,az\n0,0.1\n0.01,0.2\n0.02,0.1\n0.05,0.0\n0.06,0.1\n";
        let e = read(text, &ReadOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: row 5, column `t`: time step 0.03 s (from the row before) differs from the typical step 0.01 s by more than 1 % (a gap or irregular sampling)"
        );
        // A comment line and a blank line above the gap count as rows of the file.
        let text = "# logger\nt,az\n0,0.1\n\n0.01,0.2\n# pause\n0.02,0.1\n0.05,0.0\n0.06,0.1\n";
        let e = read(text, &ReadOptions::default()).unwrap_err();
        assert!(matches!(e, CsvError::IrregularTime { row: 8, .. }), "{e}");
        // CRLF line ends: a bad cell at its own row.
        let e = read("t,az\r\n0,1\r\n0.01,2\r\n0.02,x\r\n", &ReadOptions::default()).unwrap_err();
        assert!(matches!(e, CsvError::NotNumeric { row: 4, .. }), "{e}");
        // Time going back: the row where it does.
        let text = "t,az\n0,0.1\n0.01,0.2\n\n0.005,0.1\n";
        let e = read(text, &ReadOptions::default()).unwrap_err();
        assert!(matches!(e, CsvError::NonMonotonicTime { row: 5, .. }), "{e}");
    }

    #[test]
    fn errors_name_the_row_column_and_fix() {
        let e =
            read("t;az\n0;0.5\n0.5;1.5\n1;0,5\n1.5;2\n", &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("row 4, column `az`: `0,5`") && e.contains("--decimal comma"), "{e}");
        let e = read("1,2\n3,4\n", &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("no header row"), "{e}");
        let e = read("x,az\n0,1\n1,2\n", &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("no time column") && e.contains("columns: x, az"), "{e}");
        let e = read("t [h],az\n0,1\n1,2\n", &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.contains("no time column"), "{e}");
    }

    /// A file saved as UTF-16 (with its byte-order mark, either order) is
    /// read as the same text: it was refused as "stream did not contain
    /// valid UTF-8", naming no encoding.
    #[test]
    fn utf16_files_read_as_their_text() {
        let text = "\u{feff}t,az [m/s\u{b2}]\n0,0.5\n0.001,0.25\n0.002,-0.5\n";
        let dir = std::env::temp_dir().join(format!("ridelab-utf16-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes) in [
            ("le.csv", text.encode_utf16().flat_map(u16::to_le_bytes).collect::<Vec<u8>>()),
            ("be.csv", text.encode_utf16().flat_map(u16::to_be_bytes).collect()),
        ] {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            let s = read_csv(&p, &ReadOptions::default()).unwrap();
            assert_eq!(
                (s.headers.clone(), s.channels.clone()),
                (vec!["az [m/s\u{b2}]".to_string()], vec![vec![0.5, 0.25, -0.5]]),
                "{name}"
            );
        }
        // Bytes that start with a mark but are no UTF-16 text are refused as before.
        let p = dir.join("garbage.csv");
        std::fs::write(&p, [0xFF, 0xFE, 0x00, 0x41, 0x80, 0x0A, 0xC3, 0x28, 0x0A, 0x01]).unwrap();
        let e = read_csv(&p, &ReadOptions::default()).unwrap_err().to_string();
        assert!(e.ends_with("stream did not contain valid UTF-8"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Lines ended by a CR alone are lines, with their rows: such a file
    /// was "empty (need a header row and at least two data rows)".
    #[test]
    fn cr_only_line_ends_are_line_ends() {
        let s = read("t,az\r0,1\r0.01,2\r0.02,3\r", &ReadOptions::default()).unwrap();
        assert_eq!(s.channels, vec![vec![1.0, 2.0, 3.0]]);
        let e = read("t,az\r0,1\r0.01,2\r0.02,x\r", &ReadOptions::default()).unwrap_err();
        assert!(matches!(e, CsvError::NotNumeric { row: 4, .. }), "{e}");
    }

    /// A finite number that its unit's factor makes infinite (`1e308` g,
    /// `1e307` min) is refused at its row and column: it was an infinite
    /// sample reported by index ("sample 5 is not finite"), or a time that
    /// "does not increase" at the wrong row.
    #[test]
    fn a_number_out_of_range_once_converted_names_its_row() {
        let e = read("t,az [g]\n0,1\n0.01,1e308\n0.02,3\n", &ReadOptions::default()).unwrap_err();
        assert_eq!(e.to_string(), "m.csv: row 3, column `az [g]`: `1e308` is not a finite number once converted to m/s^2 (x 9.80665)");
        // Finite but beyond what the VDV's fourth powers can sum: refused at its row.
        let big = "t,az\n0,0\n0.01,1e200\n0.02,0\n";
        let e = read(big, &ReadOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: row 3, column `az`: `1e200` is 1e200 m/s^2, beyond the 1e70 m/s^2 the statistics can hold (the VDV sums fourth powers); check the column's unit"
        );
        let e = read("t [min],az\n1e307,1\n1.1e307,2\n1.2e307,3\n", &ReadOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.csv: row 2, column `t [min]`: `1e307` is not a finite number once converted to s (x 60)"
        );
    }
}
