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
}
