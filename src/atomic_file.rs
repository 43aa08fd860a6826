//! Atomic file writes, for everything a user saves (worlds, exported PNGs and GIFs): the bytes
//! go to a temporary file beside the target, are flushed to disk, then renamed over it, so a
//! crash or a full disk never leaves a half-written file under the real name.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary file `write` uses for `path`: `.NAME.tmpPID` in the same directory (a rename
/// is only atomic within one file system).
pub fn temp_path(path: &Path) -> std::io::Result<PathBuf> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    Ok(dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Writes `bytes` to `path` atomically; on failure the temporary file is removed and `path`
/// is left as it was.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_path(path)?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Fails now, not after minutes of work, when `write(path, ..)` could not even create its
/// temporary file (missing directory, no permission). Leaves nothing behind.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let tmp = temp_path(path)?;
    std::fs::File::create(&tmp)?;
    std::fs::remove_file(&tmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_and_failures_leave_nothing() {
        let dir = std::env::temp_dir().join(format!("dpna-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.txt");
        write(&path, b"one").unwrap();
        write(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        check_writable(&path).unwrap();
        let missing = dir.join("no-such-dir").join("b.txt");
        assert!(write(&missing, b"x").is_err());
        assert!(check_writable(&missing).is_err());
        // Only the written file is left: no temporary files.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).ok();
    }
}
