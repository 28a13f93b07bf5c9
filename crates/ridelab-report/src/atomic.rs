//! Atomic file writes: write a temporary sibling, then rename it into place.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::ReportError;

/// Counter that makes temporary names unique within one process (threads may
/// write figures in parallel).
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary sibling used while writing `path`: same directory (so the
/// rename stays on one file system), hidden, and unique per process and call.
fn temp_sibling(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Writes `bytes` to `path` atomically: readers see either the old file or the
/// complete new one, never a partial file. The parent directory must exist.
///
/// # Errors
/// [`ReportError::Io`] naming `path` if writing, syncing or renaming fails; the
/// temporary file is removed on failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let tmp = temp_sibling(path);
    let io_err = |source| ReportError::Io { path: path.to_path_buf(), source };
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(io_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_unique_and_hidden_siblings() {
        let p = Path::new("out/fig.svg");
        let a = temp_sibling(p);
        let b = temp_sibling(p);
        assert_ne!(a, b);
        assert_eq!(a.parent(), p.parent());
        assert!(a.file_name().unwrap().to_string_lossy().starts_with(".fig.svg.tmp-"));
    }
}
