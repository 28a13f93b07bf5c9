//! Output files: written to a temporary name, renamed when complete.

use anyhow::Context;
use std::io::Write;
use std::path::Path;

/// Writes `path` through `fill`, atomically: `PATH.partial` first, renamed
/// over `path` only when `fill` succeeded and the data are flushed.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = std::path::PathBuf::from(tmp);
    let result = (|| -> anyhow::Result<()> {
        let f = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut bw = std::io::BufWriter::new(f);
        fill(&mut bw)?;
        bw.flush()?;
        bw.get_ref().sync_all().ok();
        Ok(())
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e.context(format!("writing {}", path.display())))
        }
    }
}
