//! Writes a file so that a reader never sees it half written: a temporary file in the same
//! folder, flushed to disk, then renamed over the target.

use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` atomically.
pub fn write_atomically(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    write(path, contents, true)
}

/// As [`write_atomically`] without waiting for the disk: a reader still never sees a half
/// written file, but a machine crash may lose it. For output that is cheap to make again and
/// written by the thousand (exported frames), where one flush per file would dominate.
pub fn write_atomically_unsynced(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    write(path, contents, false)
}

fn write(path: &Path, contents: &[u8], sync: bool) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // tempfile's own message names its random file name, which means nothing to a user.
    let mut tmp = tempfile::Builder::new()
        .prefix(".oprc-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| {
            let why = match e.kind() {
                std::io::ErrorKind::NotFound => "the folder does not exist".to_string(),
                kind => kind.to_string(),
            };
            std::io::Error::new(
                e.kind(),
                format!("cannot create a file in {}: {why}", dir.display()),
            )
        })?;
    tmp.write_all(contents)?;
    if sync {
        tmp.as_file().sync_all()?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
