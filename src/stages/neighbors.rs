//! Stage 2, `neighbors`: the neighbour table of the scene's scheme ([`mpscreep_core::neighbors`]).

use mpscreep_core::kernel::KernelSpec;
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::particles::ParticleSet;

use crate::error::Result;

/// Builds the neighbour table for the scheme of `kernel`.
pub fn build(particles: &ParticleSet, kernel: &KernelSpec) -> Result<NeighborTable> {
    Ok(mpscreep_core::neighbors::build(particles, kernel, mpscreep_core::schemes::info(kernel.scheme).gradient_weight)?)
}
