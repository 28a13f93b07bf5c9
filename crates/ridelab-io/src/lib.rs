//! File output shared by the ridelab crates.
//!
//! [`write_atomic`]: every file ridelab writes (time series, summaries,
//! terrain profiles, figures, reports) goes through it, so that a reader
//! sees either the old file or the complete new one, and a run that fails
//! or is interrupted while writing leaves no partial file behind. The
//! temporary sibling comes from the `tempfile` crate (unique name in the
//! same directory, removed if it is not persisted).
//!
//! [`journal`]: the one kind of file ridelab appends to instead (a study's
//! `points.jsonl`): whole lines, each in one write, and a torn
//! last line cut off on resume.
//!
//! [`read_text`]: the one way ridelab reads a small text input (a study
//! file, a day file, a run's summary): at most a bound of bytes, so an
//! endless input such as `/dev/zero` is refused instead of filling memory.
#![deny(missing_docs)]

pub mod journal;

use std::io::{self, Write};
use std::path::Path;

/// Writes `path` through `fill`, atomically: into a temporary file in the
/// same directory (so the rename stays on one file system), buffered,
/// flushed and synced, then renamed over `path`. If `fill` or any step
/// fails, the temporary file is removed and `path` is left as it was.
/// The parent directory must exist.
///
/// `E` is the caller's error type: any that an [`io::Error`] converts into
/// (`io::Error` itself, `anyhow::Error`, a crate's own error enum).
pub fn write_atomic<E: From<io::Error>>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), E>,
) -> Result<(), E> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()))
        .suffix(".partial")
        .tempfile_in(dir)
        .map_err(without_temp_path)?;
    let mut w = io::BufWriter::new(tmp);
    fill(&mut w)?;
    w.flush()?;
    let tmp = w.into_inner().map_err(|e| e.into_error())?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// `tempfile` appends the temporary file's (random) name to its errors
/// (`... at path "..."`); the caller names the file it writes, so the OS
/// error's own text is kept, with its kind.
fn without_temp_path(e: io::Error) -> io::Error {
    let text = e.to_string();
    match text.split_once(" at path \"") {
        Some((cause, _)) => io::Error::new(e.kind(), cause.to_string()),
        None => e,
    }
}

/// The most ridelab reads of a small text input with [`read_text`]
/// (16 MiB, as for a vehicle file; these files are a few kB).
pub const MAX_INPUT_TEXT_BYTES: u64 = 16 << 20;

/// Reads the UTF-8 text of `path`, at most `max_bytes` of it: a larger
/// file, or an endless one (`/dev/zero`, a pipe that never closes its
/// end), is refused with an error saying so once `max_bytes + 1` bytes are
/// read, instead of being read into memory without bound. `what` says what
/// the file should hold (`a study file is a few kB of TOML`), for that
/// error. Text that is not UTF-8 is an [`io::ErrorKind::InvalidData`] error
/// naming the offset of the first bad byte.
pub fn read_text(path: &Path, max_bytes: u64, what: &str) -> io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.take(max_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(io::Error::other(format!("larger than {}; {what}", size_text(max_bytes))));
    }
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// A byte count as MiB where it is a whole number of them, else in bytes.
fn size_text(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes % (1 << 20) == 0 {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("ridelab-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_complete_write_replaces_the_file_and_leaves_nothing_else() {
        let d = scratch("ok");
        let p = d.join("out.csv");
        std::fs::write(&p, "old").unwrap();
        write_atomic::<io::Error>(&p, |w| w.write_all(b"new contents")).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new contents");
        assert_eq!(entries(&d), ["out.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_removes_the_temporary_one() {
        let d = scratch("fail");
        let p = d.join("out.csv");
        std::fs::write(&p, "old").unwrap();
        let r = write_atomic::<io::Error>(&p, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("the run failed"))
        });
        assert_eq!(r.unwrap_err().to_string(), "the run failed");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(entries(&d), ["out.csv"]);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_missing_directory_is_an_error_and_writes_nothing() {
        let d = scratch("missing");
        let p = d.join("no/such/dir/out.csv");
        let e = write_atomic::<io::Error>(&p, |w| w.write_all(b"x")).unwrap_err();
        // The OS error alone: no temporary name in the message.
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
        assert!(!e.to_string().contains("partial"), "{e}");
        assert_eq!(entries(&d), Vec::<String>::new());
        let _ = std::fs::remove_dir_all(&d);
    }

    /// An endless input is refused after the bound, not read into memory
    /// without end; a file within the bound is read whole; bad UTF-8 names
    /// its offset.
    #[test]
    fn read_text_is_bounded() {
        let e = read_text(Path::new("/dev/zero"), 1 << 20, "a study file is a few kB of TOML").unwrap_err();
        assert_eq!(e.to_string(), "larger than 1 MiB; a study file is a few kB of TOML");
        let d = scratch("read_text");
        let p = d.join("a.toml");
        std::fs::write(&p, "x = 1\n").unwrap();
        assert_eq!(read_text(&p, 6, "").unwrap(), "x = 1\n");
        assert_eq!(read_text(&p, 5, "small").unwrap_err().to_string(), "larger than 5 bytes; small");
        std::fs::write(&p, b"ab\xffc").unwrap();
        let e = read_text(&p, 100, "").unwrap_err();
        assert_eq!(
            (e.kind(), e.to_string()),
            (io::ErrorKind::InvalidData, "not UTF-8 text (invalid byte at offset 2)".into())
        );
    }
}
