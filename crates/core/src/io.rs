//! Atomic file output: the one writer every crate uses for results and checkpoints.
//!
//! A reader (or a resumed run) sees either the old file or the complete new one, never a
//! partial write: the bytes go to a temporary sibling `.<name>.tmp-<pid>-<n><suffix>`, are
//! flushed to disk, and the temporary file is renamed over the target (rename is atomic on
//! POSIX within one directory); the directory is then fsynced, best effort, so the rename itself
//! survives a crash.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes the temporary files of threads of one process writing into one directory.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically (see the module docs). The directory must exist. On
/// failure the temporary file is removed and `path` is untouched; the error names the path.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, "", |tmp| {
        let mut file = OpenOptions::new().write(true).open(tmp)?;
        file.write_all(bytes)
    })
}

/// Atomic output for writers that need a path of their own (an image encoder that picks the
/// format from the extension): `write` writes the temporary file it is given, whose name ends
/// in `suffix`; the file is then fsynced and renamed over `path` as in [`write_atomic`].
pub fn write_atomic_with(path: impl AsRef<Path>, suffix: &str, write: impl FnOnce(&Path) -> io::Result<()>) -> io::Result<()> {
    let path = path.as_ref();
    let tmp = temp_sibling(path, suffix)?;
    OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| with_path(e, &tmp, "create"))?;
    let written = write(&tmp).and_then(|()| File::open(&tmp)?.sync_all());
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(with_path(e, &tmp, "write"));
    }
    if let Err(e) = fs::rename(&tmp, path) {
        let _ = fs::remove_file(&tmp);
        return Err(with_path(e, path, "rename onto"));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// The temporary sibling of `path`: `.<name>.tmp-<pid>-<n><suffix>` in the same directory.
fn temp_sibling(path: &Path, suffix: &str) -> io::Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, format!("{}: the path has no file name", path.display())))?;
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}{suffix}", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// The same error with the operation and the path in its message (once).
fn with_path(e: io::Error, path: &Path, op: &str) -> io::Error {
    io::Error::new(e.kind(), format!("cannot {op} {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("peristalsis-core-io-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        write_atomic(&path, b"old").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        let left: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left.len(), 1, "{left:?}");
        // A failing writer leaves the old file and no temporary behind.
        let err = write_atomic_with(&path, ".png", |_| Err(io::Error::other("encoder failed"))).unwrap_err();
        assert!(err.to_string().contains("encoder failed"), "{err}");
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        // A directory that does not exist is an error naming the path.
        let err = write_atomic(dir.join("missing/out.txt"), b"x").unwrap_err();
        assert!(err.to_string().contains("missing"), "{err}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
