//! A study's journal, `points.jsonl` in its `--out` folder: one [`Point`]
//! per line, appended as each point finishes ([`ridelab_io::journal`]: one
//! write per line, synced to disk at most a second apart), read back to
//! resume or merge a study.
//!
//! Reading it back: a whole line that is not a point, or a point recorded
//! twice, is an error naming the file and the line (nothing is dropped in
//! silence); only an unterminated last fragment, what a kill during a write
//! leaves, is a torn tail. [`PointJournal::resume`] cuts it off the file
//! (and syncs the cut) before the first new point is appended, so that the
//! point it held runs again and lands on a line of its own.

use super::{check_point, Point, Study, StudyError};
use crate::design::spec::StudyKind;
use ridelab_io::journal::{self, Journal, Recorded, TornTail};
use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

/// The journal's file name in a study's `--out` folder.
pub const FILE: &str = "points.jsonl";

/// Errors of reading or writing a study's journal.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The journal.
        path: PathBuf,
        /// Cause.
        source: io::Error,
    },
    /// A whole line is not a point.
    #[error(
        "{path}: line {line}, column {column}: not a point: {reason} (a whole line, not a torn write; \
         remove it and --resume runs its point again)"
    )]
    NotAPoint {
        /// The journal.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column where parsing stopped.
        column: usize,
        /// Why it is not a point.
        reason: String,
    },
    /// The same point is on two lines.
    #[error(
        "{path}: line {line}: point {index} again (first on line {first}); remove both lines and \
         --resume runs it again"
    )]
    Twice {
        /// The journal.
        path: PathBuf,
        /// 1-based line of the second one.
        line: usize,
        /// 1-based line of the first one.
        first: usize,
        /// The point's index.
        index: usize,
    },
    /// A point is not this study's.
    #[error("{path}: line {line}: {source}")]
    Foreign {
        /// The journal.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Why.
        source: StudyError,
    },
    /// The file cannot be repaired or written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The journal.
        path: PathBuf,
        /// Cause.
        source: io::Error,
    },
}

/// The points a journal holds.
#[derive(Debug, Clone, Default)]
pub struct RecordedPoints {
    /// Each point with its 1-based line, in the order they were written.
    pub points: Vec<(usize, Point)>,
    /// The torn tail (left out of `points`), if any.
    pub torn: Option<TornTail>,
    /// The raw journal (its whole length, for the repair).
    raw: Recorded,
}

impl RecordedPoints {
    /// The points alone, in the order they were written.
    pub fn into_points(self) -> Vec<Point> {
        self.points.into_iter().map(|(_, p)| p).collect()
    }
}

/// Reads the journal at `path` (no file: no points). Refuses a whole line
/// that is not a point and a point recorded twice; reports a torn tail and
/// leaves it out. Reads only.
pub fn read(path: &Path) -> Result<RecordedPoints, JournalError> {
    let raw = journal::read(path).map_err(|source| JournalError::Read { path: path.into(), source })?;
    let mut points = Vec::with_capacity(raw.records.len());
    let mut first_line: BTreeMap<usize, usize> = BTreeMap::new();
    for (line, text) in &raw.records {
        let p: Point = serde_json::from_slice(text).map_err(|e| JournalError::NotAPoint {
            path: path.into(),
            line: *line,
            column: e.column(),
            reason: without_position(&e),
        })?;
        if let Some(&first) = first_line.get(&p.index) {
            return Err(JournalError::Twice { path: path.into(), line: *line, first, index: p.index });
        }
        first_line.insert(p.index, *line);
        points.push((*line, p));
    }
    Ok(RecordedPoints { points, torn: raw.torn, raw })
}

/// serde_json's message without its " at line L column C" (the journal's
/// line is named instead; a record is one line).
fn without_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&suffix).map_or(text.clone(), str::to_string)
}

/// Refuses a recorded point that is not `study`'s, naming the line. A
/// sweep's or a sensitivity study's points are checked against the design
/// here; an optimisation's and a fit's, whose points are not known in
/// advance, when they are replayed.
pub fn check(study: &Study, path: &Path, recorded: &RecordedPoints) -> Result<(), JournalError> {
    if matches!(study.file.study.kind, StudyKind::Optimise | StudyKind::Fit) {
        return Ok(());
    }
    let design = study.design();
    for (line, p) in &recorded.points {
        check_point(study, &design, p).map_err(|source| JournalError::Foreign {
            path: path.into(),
            line: *line,
            source,
        })?;
    }
    Ok(())
}

/// A study's journal open for appending points.
#[derive(Debug)]
pub struct PointJournal {
    path: PathBuf,
    journal: Journal,
}

impl PointJournal {
    /// Creates the journal of a new study at `path` (refused when a file
    /// is there).
    pub fn create(path: &Path) -> Result<Self, JournalError> {
        let journal =
            Journal::create(path).map_err(|source| JournalError::Write { path: path.into(), source })?;
        Ok(Self { path: path.into(), journal })
    }

    /// Opens the journal `recorded` was read from to append to it: its torn
    /// tail, if any, is cut off first (and the cut synced), so the file
    /// ends at its last whole point.
    pub fn resume(path: &Path, recorded: &RecordedPoints) -> Result<Self, JournalError> {
        let journal = Journal::resume(path, &recorded.raw)
            .map_err(|source| JournalError::Write { path: path.into(), source })?;
        Ok(Self { path: path.into(), journal })
    }

    /// Appends one point as one line (a single write).
    pub fn append(&mut self, p: &Point) -> Result<(), JournalError> {
        let line = serde_json::to_vec(p).expect("a point serialises");
        self.journal.append(&line).map_err(|source| JournalError::Write { path: self.path.clone(), source })
    }

    /// Syncs the points appended since the last sync to disk (appending
    /// syncs at most [`ridelab_io::journal::SYNC_INTERVAL`] apart; closing
    /// the journal syncs too, without a word on an error).
    pub fn sync(&mut self) -> Result<(), JournalError> {
        self.journal.sync().map_err(|source| JournalError::Write { path: self.path.clone(), source })
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
