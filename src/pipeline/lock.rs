//! One run per directory: an advisory lock on `DIR/.mpscreep.lock`, held by `run` and `resume`
//! (and so by every sweep job) for the whole pipeline. The kernel releases it when the
//! process ends, however it ends (kill -9 included), so a stale lock file never blocks a
//! later run; the file itself is left in place and only names the last holder.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The lock file of a run directory.
pub const LOCK_FILE: &str = ".mpscreep.lock";

/// The held lock (released on drop).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
    path: PathBuf,
}

impl RunLock {
    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Takes the lock of run directory `dir` (which must exist) without waiting. When another
/// process holds it, the error names that process (its pid and start time, as it wrote them).
pub fn lock_run_dir(dir: &Path) -> Result<RunLock> {
    let path = dir.join(LOCK_FILE);
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| Error::io(&path, format!("cannot open the run directory's lock file: {e}")))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let holder = holder.trim();
            return Err(Error::Input(format!(
                "{}: the run directory is in use by another mpscreep run ({}); wait for it to end or stop it \
                 (the lock, {}, is released when that process ends)",
                dir.display(),
                if holder.is_empty() { "holder unknown".to_string() } else { holder.to_string() },
                path.display()
            )));
        }
        Err(TryLockError::Error(e)) => return Err(Error::io(&path, format!("cannot lock the run directory: {e}"))),
    }
    let stamp = format!("pid {}, started {}", std::process::id(), super::now_rfc3339());
    let written = file.set_len(0).and_then(|_| file.seek(SeekFrom::Start(0))).and_then(|_| writeln!(file, "{stamp}"));
    written.map_err(|e| Error::io(&path, format!("cannot write the lock file: {e}")))?;
    Ok(RunLock { _file: file, path })
}
