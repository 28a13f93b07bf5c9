//! A run's time series as CSV, written as the run produces it
//! ([`CsvSink`], a [`SampleSink`]).
//!
//! Columns: `time_s`, then for each DOF `NAME_UNIT`, `NAME_dot_UNIT_per_s`
//! and `NAME_ddot_UNIT_per_s2` (displacement, velocity, acceleration; UNIT
//! `m` or `rad`). Values in `{:e}` notation.

use ridelab_model::{Assembly, RunConfig, RunError, SampleSink};
use std::io::Write;

/// Bytes per value [`csv_size_estimate`] assumes (`{:e}` of an f64 and a comma).
pub const CSV_BYTES_PER_VALUE: f64 = 24.0;

/// Estimated size of the CSV of a run, bytes: a time column and three
/// columns per DOF, [`CSV_BYTES_PER_VALUE`] per value.
pub fn csv_size_estimate(asm: &Assembly, config: &RunConfig) -> f64 {
    ridelab_model::run::sample_count(config) as f64 * csv_columns(asm) as f64 * CSV_BYTES_PER_VALUE
}

/// Number of CSV columns of a run of `asm`.
pub fn csv_columns(asm: &Assembly) -> usize {
    1 + 3 * asm.n_dof()
}

/// Writes each sample as a CSV row as the run produces it. A write failure
/// stops the run with [`RunError::Sink`]; the I/O error is kept
/// ([`CsvSink::take_error`]).
pub struct CsvSink<'a> {
    w: &'a mut dyn Write,
    n: usize,
    error: Option<std::io::Error>,
}

impl<'a> CsvSink<'a> {
    /// Writes the header line.
    pub fn new(w: &'a mut dyn Write, asm: &Assembly) -> std::io::Result<Self> {
        let unit = |base: &str, suffix: &str| match (base, suffix) {
            ("m", "") => "m".to_string(),
            ("rad", "") => "rad".to_string(),
            (b, "d") => format!("{b}_per_s"),
            (b, _) => format!("{b}_per_s2"),
        };
        let mut header = vec!["time_s".to_string()];
        for (name, base) in asm.dof_names.iter().zip(&asm.dof_units) {
            header.push(format!("{name}_{}", unit(base, "")));
            header.push(format!("{name}_dot_{}", unit(base, "d")));
            header.push(format!("{name}_ddot_{}", unit(base, "dd")));
        }
        writeln!(w, "{}", header.join(","))?;
        Ok(Self { w, n: asm.n_dof(), error: None })
    }

    /// The write error that stopped the run, if any.
    pub fn take_error(&mut self) -> Option<std::io::Error> {
        self.error.take()
    }

    fn row(&mut self, t: f64, y: &[f64], dy: &[f64]) -> std::io::Result<()> {
        let n = self.n;
        write!(self.w, "{t}")?;
        for d in 0..n {
            write!(self.w, ",{:e},{:e},{:e}", y[d], y[n + d], dy[n + d])?;
        }
        writeln!(self.w)
    }
}

impl SampleSink for CsvSink<'_> {
    fn push(&mut self, t_s: f64, y: &[f64], dy: &[f64]) -> Result<(), RunError> {
        self.row(t_s, y, dy).map_err(|e| {
            let reason = format!("writing the time series: {e}");
            self.error = Some(e);
            RunError::Sink { reason }
        })
    }
}
