//! Typed errors of the numerical core (thiserror). Each carries what a user needs to act: the
//! scene key a model error concerns, the stage and iteration of a numerical failure. The
//! application maps them to exit codes (`mpscreep::Error::exit_code`).

/// Every error the core returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Unusable input that is not a scene key (exit code 2): a march without a creep law or
    /// time section.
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

    /// The march was interrupted before it could checkpoint (exit code 130).
    #[error("interrupted: {0}")]
    Interrupted(String),
}

impl Error {
    /// A model error at a scene key.
    pub fn model(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Model { key: key.into(), message: message.into() }
    }
}

/// Result type of the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;
