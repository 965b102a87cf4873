//! Writes a file so that a reader never sees it half written: a temporary file in the same
//! folder, then renamed over the target. A process killed mid-write leaves either the old file
//! or the new one, never a truncated one. There is no fsync: it would cost a disk flush per
//! file (most of the time of writing a 10 000-map dataset) to guard against power loss, which
//! is not what these files need.

use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` atomically.
pub fn write_atomically(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let mut tmp = temp_file_beside(path, ".tmp")?;
    tmp.write_all(contents)?;
    make_ordinary(tmp.as_file())?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// tempfile creates its files private (0600); a finished output is an ordinary file,
/// rw-r--r--, whatever wrote it.
pub fn make_ordinary(file: &std::fs::File) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        file.set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    #[cfg(not(unix))]
    let _ = file;
    Ok(())
}

/// A new temporary file (name ending in `suffix`) in the folder of `path`, to be renamed onto
/// it when complete. Its error names the folder, not the random name.
pub fn temp_file_beside(path: &Path, suffix: &str) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    tempfile::Builder::new()
        .prefix(".oprc-")
        .suffix(suffix)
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
        })
}
