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

/// Every error the application returns: bad scene and sweep files, bad usage, and the
/// errors of the numerical core and of the file layer as they are.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad scene file or command-line override (exit code 2).
    #[error(transparent)]
    Scene(#[from] SceneError),

    /// Bad sweep file, or a point of a sweep whose scene does not validate (exit code 2).
    #[error(transparent)]
    Sweep(#[from] SweepError),

    /// Bad usage or unusable input that is not a scene key (exit code 2): a missing file, a
    /// run directory of another schema.
    #[error("{0}")]
    Input(String),

    /// An error of the numerical core: a model that is not well posed (exit code 2; the
    /// driver names the scene file, [`Error::in_scene`]), a failed solve or march (1), an
    /// interruption (130).
    #[error(transparent)]
    Core(#[from] mpscreep_core::Error),

    /// An error of the file layer: a file that is not ours (exit code 2), or one that could
    /// not be read or written (1).
    #[error(transparent)]
    File(#[from] mpscreep_io::Error),
}

impl Error {
    /// Exit code of the command line: 2 for bad input or usage, 1 for a failed run, 130 for
    /// an interruption.
    pub fn exit_code(&self) -> i32 {
        use mpscreep_core::Error as C;
        match self {
            Error::Scene(_) | Error::Sweep(_) | Error::Input(_) => 2,
            Error::Core(C::Input(_) | C::Model { .. }) => 2,
            Error::Core(C::Solver { .. } | C::Numerics { .. }) => 1,
            Error::Core(C::Interrupted(_)) => 130,
            Error::File(mpscreep_io::Error::Input(_)) => 2,
            Error::File(mpscreep_io::Error::Io { .. } | mpscreep_io::Error::Untrusted { .. }) => 1,
        }
    }

    /// Names the scene file in a model error (turning it into a scene error at its key).
    pub fn in_scene(self, file: &std::path::Path) -> Self {
        match self {
            Error::Core(mpscreep_core::Error::Model { key, message }) => {
                Error::Scene(SceneError { file: file.to_path_buf(), key, message })
            }
            e => e,
        }
    }

    /// Shorthand for an I/O error on a path.
    pub fn io(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::File(mpscreep_io::Error::io(path, message))
    }

    /// The run was stopped (a signal, `--stop-at`) before it could checkpoint.
    pub fn interrupted(message: impl Into<String>) -> Self {
        Error::Core(mpscreep_core::Error::Interrupted(message.into()))
    }
}

/// Result type of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;
