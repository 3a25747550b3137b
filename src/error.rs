//! Typed errors of the library (thiserror). Each carries the details a user needs to act:
//! the file and key of a bad input, the stage and iteration of a numerical failure, the
//! path of a broken file. `main` maps them to exit codes: [`Error::exit_code`].

use std::path::PathBuf;

/// A bad scene value: the file, the key path (`material.E`, `boundary[2].edge`) and what was
/// expected. Printed as one line: `scene.yaml: material.E: expected a number > 0 (MPa), got -5`.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {key}: {message}", file.display())]
pub struct SceneError {
    /// The scene file (or `<--set>` for a command-line override).
    pub file: PathBuf,
    /// Dotted key path, with list indices in brackets.
    pub key: String,
    /// What was expected and what was found.
    pub message: String,
}

/// An error of a sweep file or of one of its points.
#[derive(Debug, Clone, thiserror::Error)]
pub enum SweepError {
    /// A bad key of the sweep file (the file, the key path and what was expected):
    /// `alpha_band.yaml: axes[0].values: expected a non-empty list of values`.
    #[error(transparent)]
    Key(#[from] SceneError),
    /// A point whose scene does not validate, or whose scene cannot give a gathered quantity:
    /// `alpha_band.yaml: point material.creep.alpha=-1: <--set>: ...`.
    #[error("{}: point {point}: {source}", file.display())]
    Point {
        /// The sweep file.
        file: PathBuf,
        /// The point's axis values, `key=value, key=value` (`(base)` without axes).
        point: String,
        /// The scene's error.
        source: SceneError,
    },
}

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad scene file or command-line override (exit code 2).
    #[error(transparent)]
    Scene(#[from] SceneError),

    /// Bad sweep file, or a point of a sweep whose scene does not validate (exit code 2).
    #[error(transparent)]
    Sweep(#[from] SweepError),

    /// Bad usage or unusable input that is not a scene key (exit code 2): a missing file, a
    /// run directory of another schema, an HDF5 file that is not ours.
    #[error("{0}")]
    Input(String),

    /// The physical model is not well posed (exit code 2): no support, a particle without
    /// neighbours. Carries the scene key it concerns (`boundary`, `particles.groups[1]`) and
    /// what is wrong; the driver prefixes the scene file.
    #[error("{key}: {message}")]
    Model { key: String, message: String },

    /// A linear solve failed or its residual is too large (exit code 1).
    #[error("{stage}: linear solver ({method}) failed: {message}")]
    Solver { stage: &'static str, method: String, message: String },

    /// The numerics broke down during a march (exit code 1): NaN/Inf, a collapsing step.
    #[error("{stage}: {message} (at t = {time_h} h, step {step})")]
    Numerics { stage: &'static str, message: String, time_h: f64, step: u64 },

    /// The run was interrupted by a signal before it could checkpoint (exit code 130).
    #[error("interrupted: {0}")]
    Interrupted(String),

    /// A checkpoint or result file could not be read or written (exit code 1).
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
}

impl Error {
    /// Exit code of the command line: 2 for bad input or usage, 1 for a failed run.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Scene(_) | Error::Sweep(_) | Error::Input(_) | Error::Model { .. } => 2,
            Error::Solver { .. } | Error::Numerics { .. } | Error::Io { .. } => 1,
            Error::Interrupted(_) => 130,
        }
    }

    /// A model error at a scene key.
    pub fn model(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Model { key: key.into(), message: message.into() }
    }

    /// Names the scene file in a model error (turning it into a scene error at its key).
    pub fn in_scene(self, file: &std::path::Path) -> Self {
        match self {
            Error::Model { key, message } => Error::Scene(SceneError { file: file.to_path_buf(), key, message }),
            e => e,
        }
    }

    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::Io { path: path.into(), message: message.to_string() }
    }
}

impl From<mpscreep_core::Error> for Error {
    fn from(e: mpscreep_core::Error) -> Self {
        use mpscreep_core::Error as C;
        match e {
            C::Input(m) => Error::Input(m),
            C::Model { key, message } => Error::Model { key, message },
            C::Solver { stage, method, message } => Error::Solver { stage, method, message },
            C::Numerics { stage, message, time_h, step } => Error::Numerics { stage, message, time_h, step },
            C::Interrupted(m) => Error::Interrupted(m),
        }
    }
}

impl From<mpscreep_io::Error> for Error {
    fn from(e: mpscreep_io::Error) -> Self {
        match e {
            mpscreep_io::Error::Input(m) => Error::Input(m),
            mpscreep_io::Error::Io { path, message } => Error::Io { path, message },
        }
    }
}

/// Result type of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;
