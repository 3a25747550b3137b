//! Stage 3, `preload`: the elastic solution at the first load of the schedule
//! ([`mpscreep_core::preload`]).

use mpscreep_core::boundary::LoadedEdge;
use mpscreep_core::math::Vec2;
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::particles::ParticleSet;
use mpscreep_core::preload::{self as core, PreloadOutput};
use mpscreep_core::system::{ElasticSystem, Factored};

use crate::config::Scene;
use crate::error::Result;

/// The load factor of the preload: the first segment's, or 1.
pub fn preload_factor(scene: &Scene) -> f64 {
    core::preload_factor(&scene.loading)
}

/// Builds the elastic system of a scene (assembly and factorisation), with its loaded edges.
pub fn system<'a>(
    scene: &Scene,
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    par: faer::Par,
) -> Result<(ElasticSystem<'a>, Vec<LoadedEdge>, Vec<Vec<Vec2>>)> {
    Ok(core::system(&scene.problem(), particles, table, par)?)
}

/// Solves the elastic preload.
pub fn preload(scene: &Scene, particles: &ParticleSet, table: &NeighborTable, par: faer::Par) -> Result<PreloadOutput> {
    Ok(core::preload(&scene.problem(), preload_factor(scene), particles, table, par)?)
}

/// [`preload`], also returning the factorisation, for the creep march of the same run.
pub fn preload_keeping(scene: &Scene, particles: &ParticleSet, table: &NeighborTable, par: faer::Par) -> Result<(PreloadOutput, Factored)> {
    Ok(core::preload_keeping(&scene.problem(), preload_factor(scene), particles, table, par)?)
}
