//! The pipeline's four stages, each one function from the validated scene and the upstream
//! stage's output to a typed output. They take the scene apart into the core's typed values
//! ([`crate::config::Scene::problem`]) and call the core; only [`crate::pipeline`] reads and
//! writes their checkpoints.

pub mod creep;
pub mod generate;
pub mod neighbors;
pub mod preload;
