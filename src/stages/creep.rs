//! Stage 4, `creep`: the creep march of the scene ([`mpscreep_core::march`]); the pipeline
//! runs it with its observer ([`crate::pipeline`]).

use mpscreep_core::march::{March, MarchSpec};
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::particles::ParticleSet;
use mpscreep_core::system::Factored;

use crate::config::Scene;
use crate::error::{Error, Result};

/// What the march reads of a scene besides its problem.
pub fn march_spec(scene: &Scene) -> Result<MarchSpec<'_>> {
    let time = scene.time.as_ref().ok_or_else(|| Error::Input("the scene has no time section".into()))?;
    Ok(MarchSpec {
        time,
        loading: &scene.loading,
        output_times: &scene.output.times,
        history: &scene.output.history,
        checkpoint_every: scene.output.checkpoint_every,
    })
}

/// Builds the creep march of a scene: the creep law, the factored system (taken from `reuse`,
/// the preload's of the same run, when it is this system's) and the expanded schedule.
pub fn march<'a>(
    scene: &Scene,
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    par: faer::Par,
    reuse: Option<Factored>,
) -> Result<March<'a>> {
    Ok(March::with_factor(&scene.problem(), march_spec(scene)?, particles, table, par, reuse)?)
}
