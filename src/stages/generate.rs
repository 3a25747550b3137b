//! Stage 1, `generate`: the particle set of the scene ([`mpscreep_core::generate`]).

use mpscreep_core::particles::ParticleSet;

use crate::config::Scene;
use crate::error::Result;

/// Generates the particle set of a scene.
pub fn generate(scene: &Scene) -> Result<ParticleSet> {
    Ok(mpscreep_core::generate::generate(&scene.problem())?)
}
