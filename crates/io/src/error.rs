//! Typed errors of the file layer.

use std::path::PathBuf;

/// Every error the file layer returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that is not usable as the input it should be (exit code 2): not HDF5, another
    /// schema, another stage, missing datasets.
    #[error("{0}")]
    Input(String),

    /// A checkpoint or result file could not be read or written (exit code 1).
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },

    /// A file of ours whose content does not match its recorded SHA-256 digest, or that has no
    /// digest where one is required (exit code 1): never used. `objects` names the datasets and
    /// attributes that differ (`/state/x`, `attribute `time` of /state`), empty without a digest.
    #[error("{}: {message}", path.display())]
    Untrusted { path: PathBuf, objects: Vec<String>, message: String },
}

impl Error {
    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::Io { path: path.into(), message: message.to_string() }
    }
}

/// Result type of the file layer.
pub type Result<T, E = Error> = std::result::Result<T, E>;
