//! The one atomic writer of the workspace: every file mpscreep writes (the HDF5 stage files,
//! frames and checkpoints through [`crate::hdf5::atomic_write`], `creep.h5`, `results.vtkhdf`,
//! `scene.yaml`, `history.csv`, the files of a sweep's workflow) goes through [`write_with`]:
//!
//! 1. write everything into `<path>.tmp-<pid>` in the same directory (same file system, so the
//!    rename is atomic);
//! 2. fsync the temporary file;
//! 3. rename it over `<path>` (a reader sees the old file or the new one, never half a file);
//! 4. fsync the directory, so that the rename survives a power loss.
//!
//! A failure before the rename (an error, a panic) removes the temporary file and leaves an
//! earlier `<path>` untouched; a crash leaves at worst a stale `<path>.tmp-<pid>`, which a
//! continued run removes.

use std::fs;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Removes the temporary file unless disarmed (also on a panic of the writer closure).
struct TmpGuard {
    path: PathBuf,
    armed: bool,
}

impl Drop for TmpGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// The temporary name of `path`: `<path>.tmp-<pid>`.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `path` atomically: `write` creates and fills the temporary file whose path it is
/// given (and closes it); then it is fsynced, renamed over `path` and the directory fsynced.
/// The temporary file is removed when `write` or a later step fails.
pub fn write_with<E: From<Error>>(path: &Path, write: impl FnOnce(&Path) -> std::result::Result<(), E>) -> std::result::Result<(), E> {
    let tmp = tmp_path(path);
    let mut guard = TmpGuard { path: tmp.clone(), armed: true };
    write(&tmp)?;
    let fail = |what: &str, e: &dyn std::fmt::Display| Error::io(path, format!("{what}: {e}"));
    fs::File::open(&tmp).and_then(|f| f.sync_all()).map_err(|e| fail(&format!("cannot fsync {}", tmp.display()), &e))?;
    fs::rename(&tmp, path).map_err(|e| fail(&format!("cannot rename {} over it", tmp.display()), &e))?;
    guard.armed = false;
    // The rename is done; a failed directory fsync only weakens durability after power loss.
    fs::File::open(parent_dir(path)).and_then(|d| d.sync_all()).map_err(|e| fail("cannot fsync the directory", &e))?;
    Ok(())
}

/// Writes a plain file (text or bytes) atomically, as [`write_with`].
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    write_with(path, |tmp| fs::write(tmp, bytes.as_ref()).map_err(|e| Error::io(path, format!("cannot write {}: {e}", tmp.display()))))
}
