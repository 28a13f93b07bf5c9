//! Append-only journals of newline-terminated records (a study's
//! `points.jsonl`): the one kind of file ridelab appends to rather than
//! writes whole (those go through [`crate::write_atomic`]).
//!
//! A record is one line, appended with a single `write` of the record and
//! its newline: a process killed while appending can therefore leave only
//! an unterminated last fragment, a *torn tail* (the operating system keeps
//! what was written; a kill loses nothing already appended). The data are
//! also synced to disk at most [`SYNC_INTERVAL`] apart and when the journal
//! is closed, so that a power cut loses at most that much (the lost records
//! are run again on resume) without a sync per record (a few ms each, as
//! much as a short point's run). [`read`] reports it and keeps it out of the records;
//! [`Journal::resume`] cuts the file back to the end of its last whole
//! record (`ftruncate` and `fsync`) before anything more is appended. The
//! cut removes only bytes after the last newline, so a second crash during
//! or after it leaves either the same torn file or the repaired one, and
//! a resume from either gives the same records.
//!
//! A whole (newline-terminated) line is never dropped here: whether it is
//! a valid record is the caller's to decide.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::Path;
use std::time::{Duration, Instant};

/// The longest time between two syncs of a journal's data to disk.
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// What a journal file holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Recorded {
    /// Each whole record: its 1-based line number and its text without the
    /// newline (and without a `\r` before it). Blank lines are left out.
    pub records: Vec<(usize, Vec<u8>)>,
    /// Bytes up to and including the last newline: the length the file is
    /// cut back to on resume.
    pub whole_len: u64,
    /// The unterminated fragment after the last newline, if any.
    pub torn: Option<TornTail>,
}

/// An unterminated last fragment: what a write cut short leaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TornTail {
    /// Its 1-based line number.
    pub line: usize,
    /// Its length, bytes.
    pub bytes: u64,
}

/// The records of `bytes`, the contents of a journal.
pub fn parse(bytes: &[u8]) -> Recorded {
    let mut records = Vec::new();
    let mut start = 0usize;
    let mut line = 0usize;
    while let Some(n) = bytes[start..].iter().position(|&b| b == b'\n') {
        line += 1;
        let mut text = &bytes[start..start + n];
        if let Some(t) = text.strip_suffix(b"\r") {
            text = t;
        }
        if !text.iter().all(u8::is_ascii_whitespace) {
            records.push((line, text.to_vec()));
        }
        start += n + 1;
    }
    let torn =
        (start < bytes.len()).then(|| TornTail { line: line + 1, bytes: (bytes.len() - start) as u64 });
    Recorded { records, whole_len: start as u64, torn }
}

/// The records of the journal at `path` (none when it does not exist).
/// Reads only; a torn tail is reported, not removed.
pub fn read(path: &Path) -> io::Result<Recorded> {
    match std::fs::read(path) {
        Ok(bytes) => Ok(parse(&bytes)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Recorded::default()),
        Err(e) => Err(e),
    }
}

/// A journal open for appending whole records.
#[derive(Debug)]
pub struct Journal {
    file: File,
    /// The file's length after the last whole record, bytes.
    len: u64,
    /// When the data were last synced to disk.
    synced: Instant,
    /// True when records were appended since.
    dirty: bool,
}

impl Journal {
    /// Opens the journal at `path` to append to it, creating it if needed,
    /// after cutting it back to `recorded.whole_len` (what [`read`] gave
    /// for it; a torn tail is removed) and syncing the cut to disk.
    pub fn resume(path: &Path, recorded: &Recorded) -> io::Result<Self> {
        let file = OpenOptions::new().create(true).append(true).open(path)?;
        let len = file.metadata()?.len();
        let read_len = recorded.whole_len + recorded.torn.map_or(0, |t| t.bytes);
        if len != read_len {
            // Only the torn tail that was read is cut, never a record
            // another process appended since.
            return Err(io::Error::other(format!(
                "{len} bytes long, {read_len} when it was read: another process is writing it"
            )));
        }
        if len != recorded.whole_len {
            file.set_len(recorded.whole_len)?;
            file.sync_all()?;
        }
        Ok(Self { file, len: recorded.whole_len, synced: Instant::now(), dirty: false })
    }

    /// Creates a new, empty journal at `path`; refuses (`AlreadyExists`)
    /// when there is a file there already.
    pub fn create(path: &Path) -> io::Result<Self> {
        let file = OpenOptions::new().create_new(true).append(true).open(path)?;
        Ok(Self { file, len: 0, synced: Instant::now(), dirty: false })
    }

    /// Appends `record` (one line, no newline in it) and its newline in a
    /// single write; syncs the data to disk if the last sync is
    /// [`SYNC_INTERVAL`] ago. On a failure the file is cut back to its
    /// length before the call (best effort: a fragment it cannot remove is
    /// a torn tail, removed on resume), so a later record never lands on a
    /// partial one.
    pub fn append(&mut self, record: &[u8]) -> io::Result<()> {
        if record.contains(&b'\n') {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, "a journal record holds a newline"));
        }
        let mut line = Vec::with_capacity(record.len() + 1);
        line.extend_from_slice(record);
        line.push(b'\n');
        let due = self.synced.elapsed() >= SYNC_INTERVAL;
        match self.file.write_all(&line).and_then(|()| if due { self.file.sync_data() } else { Ok(()) }) {
            Ok(()) => {
                self.len += line.len() as u64;
                if due {
                    self.synced = Instant::now();
                }
                self.dirty = !due;
                Ok(())
            }
            Err(e) => {
                let _ = self.file.set_len(self.len);
                Err(e)
            }
        }
    }
}

impl Journal {
    /// Syncs the records appended since the last sync to disk.
    pub fn sync(&mut self) -> io::Result<()> {
        if self.dirty {
            self.file.sync_data()?;
            self.synced = Instant::now();
            self.dirty = false;
        }
        Ok(())
    }
}

impl Drop for Journal {
    /// Syncs what is left to sync (an error here has no one to go to; call
    /// [`Journal::sync`] to see it).
    fn drop(&mut self) {
        let _ = self.sync();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("ridelab-io-journal-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn texts(r: &Recorded) -> Vec<String> {
        r.records.iter().map(|(_, t)| String::from_utf8(t.clone()).unwrap()).collect()
    }

    #[test]
    fn only_an_unterminated_last_fragment_is_torn() {
        let r = parse(b"{\"a\":1}\n\n  \ngarbage\r\n{\"b\"");
        assert_eq!(texts(&r), ["{\"a\":1}", "garbage"]);
        assert_eq!(r.records[1].0, 4, "line numbers count blank lines");
        assert_eq!(r.whole_len, 21);
        assert_eq!(r.torn, Some(TornTail { line: 5, bytes: 4 }));
        assert_eq!(parse(b"x\n").torn, None);
        assert_eq!(parse(b"").whole_len, 0);
    }

    /// A journal cut at every byte offset (a kill during any write), resumed
    /// and given the records from the first one it lacks, ends as the
    /// uninterrupted journal, byte for byte; resuming it again (a second
    /// crash right after the repair) changes nothing.
    #[test]
    fn a_journal_cut_at_any_byte_and_resumed_is_the_uninterrupted_one() {
        let d = scratch("cut");
        // Multi-byte UTF-8 too: a cut inside a character is a torn tail like any other.
        let records: Vec<String> =
            (0..7).map(|i| format!("{{\"index\":{i},\"status\":\"ok ± {}\"}}", "é".repeat(i))).collect();
        let full = d.join("full.jsonl");
        let mut j = Journal::create(&full).unwrap();
        for r in &records {
            j.append(r.as_bytes()).unwrap();
        }
        let whole = std::fs::read(&full).unwrap();
        assert_eq!(texts(&read(&full).unwrap()), records);
        for cut in 0..=whole.len() {
            let p = d.join("cut.jsonl");
            std::fs::write(&p, &whole[..cut]).unwrap();
            for _ in 0..2 {
                let r = read(&p).unwrap();
                Journal::resume(&p, &r).unwrap();
            }
            let r = read(&p).unwrap();
            assert_eq!(r.torn, None, "cut at {cut}");
            let kept = r.records.len();
            assert_eq!(texts(&r), records[..kept], "cut at {cut}: a whole prefix kept");
            let mut j = Journal::resume(&p, &r).unwrap();
            for rec in &records[kept..] {
                j.append(rec.as_bytes()).unwrap();
            }
            assert_eq!(std::fs::read(&p).unwrap(), whole, "cut at {cut}");
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_journal_that_grew_since_it_was_read_is_not_cut() {
        let d = scratch("grew");
        let p = d.join("j.jsonl");
        std::fs::write(&p, "a\nb").unwrap();
        let r = read(&p).unwrap();
        std::fs::write(&p, "a\nb\nc\n").unwrap();
        let e = Journal::resume(&p, &r).unwrap_err();
        assert_eq!(e.to_string(), "6 bytes long, 3 when it was read: another process is writing it");
        assert_eq!(std::fs::read(&p).unwrap(), b"a\nb\nc\n");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_record_with_a_newline_is_refused_and_nothing_is_written() {
        let d = scratch("newline");
        let p = d.join("j.jsonl");
        let mut j = Journal::create(&p).unwrap();
        assert_eq!(j.append(b"a\nb").unwrap_err().kind(), io::ErrorKind::InvalidInput);
        assert_eq!(std::fs::read(&p).unwrap(), b"");
        let _ = std::fs::remove_dir_all(&d);
    }
}
