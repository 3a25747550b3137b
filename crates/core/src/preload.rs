//! Stage 3, `preload`: the elastic solution at the first load of the schedule (load factor 1
//! for a scene without a schedule), with R, D, strain, stress and von Mises at every particle,
//! and the stress recovered on the free and loaded boundary itself.

use crate::boundary::{
    edge_forces, loaded_edges_with, nominal_resultant, prescribed_displacements, surface_feet, traction_forces, LoadedEdge,
};
use crate::error::Result;
use crate::fields::{Fields, SolverStats};
use crate::math::{self, Vec2};
use crate::neighbors::NeighborTable;
use crate::particles::ParticleSet;
use crate::problem::Problem;
use crate::recovery::{SurfaceRecovery, SurfaceStress};
use crate::schedule::Segment;
use crate::schemes::{self, SchemeInput};
use crate::system::{ElasticSystem, Factored};

/// The result of the preload stage.
#[derive(Debug, Clone)]
pub struct PreloadOutput {
    pub fields: Fields,
    pub stats: SolverStats,
    /// The load factor of the solution.
    pub load_factor: f64,
    /// Resultant force of every traction condition at that load factor (MN).
    pub resultants: Vec<(String, Vec2)>,
    /// The stress on the free and loaded boundary itself ([`crate::recovery`]).
    pub surface: SurfaceStress,
}

/// The load factor of the preload: the first segment's, or 1.
pub fn preload_factor(loading: &[Segment]) -> f64 {
    match loading.first() {
        Some(Segment::Load { factor, .. }) => *factor,
        _ => 1.0,
    }
}

/// Builds the elastic system of a problem (assembly and factorisation), with its loaded edges.
pub fn system<'a>(
    problem: &Problem,
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    par: faer::Par,
) -> Result<(ElasticSystem<'a>, Vec<LoadedEdge>, Vec<Vec<Vec2>>)> {
    system_with(problem, particles, table, par, None)
}

/// [`system`], taking the factorisation from `reuse` when it is this system's
/// ([`ElasticSystem::with_factor`]).
pub fn system_with<'a>(
    problem: &Problem,
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    par: faer::Par,
    reuse: Option<Factored>,
) -> Result<(ElasticSystem<'a>, Vec<LoadedEdge>, Vec<Vec<Vec2>>)> {
    // The surface feet, found once: the lsmps traction rows, the collocated loads and the
    // boundary stress recovery all read them.
    let body = problem.body();
    let feet = surface_feet(body.shape, body.conditions, particles, table);
    let surface = SurfaceRecovery::with_feet(particles, table, &feet);
    let input = SchemeInput::with_surface(problem, particles, table, feet.clone());
    let elastic = input.elastic;
    let scheme = schemes::build(problem.kernel.scheme, input)?;
    let edges = loaded_edges_with(body, particles, table, scheme.traction_rule(), &feet)?;
    let per_edge = edge_forces(body, &edges);
    let traction = particle_loads(scheme.as_ref(), particles, &edges, &per_edge);
    let prescribed = prescribed_displacements(body.conditions, particles);
    let mut sys = ElasticSystem::with_factor(particles, table, scheme, elastic, &prescribed, traction, problem.solver, par, reuse)?;
    sys.surface = surface;
    Ok((sys, edges, per_edge))
}

/// The traction force on every particle at load factor 1 (MN): the scheme's own consistent
/// loads ([`crate::schemes::Scheme::traction_forces`]) or the nodal loads of the loaded edges.
pub fn particle_loads(
    scheme: &dyn crate::schemes::Scheme,
    particles: &ParticleSet,
    edges: &[LoadedEdge],
    per_edge: &[Vec<Vec2>],
) -> Vec<Vec2> {
    match scheme.traction_forces() {
        Some(t) => t.to_vec(),
        None => traction_forces(particles, edges, per_edge),
    }
}

/// Solves the elastic preload at load factor `lambda` ([`preload_factor`] of the schedule).
pub fn preload(problem: &Problem, lambda: f64, particles: &ParticleSet, table: &NeighborTable, par: faer::Par) -> Result<PreloadOutput> {
    preload_keeping(problem, lambda, particles, table, par).map(|(out, _)| out)
}

/// [`preload`], also returning the factorisation, for a creep march of the same run
/// ([`crate::march::March::with_factor`]).
pub fn preload_keeping(
    problem: &Problem,
    lambda: f64,
    particles: &ParticleSet,
    table: &NeighborTable,
    par: faer::Par,
) -> Result<(PreloadOutput, Factored)> {
    let (sys, edges, _) = system(problem, particles, table, par)?;
    let t = std::time::Instant::now();
    let sol = sys.solve(lambda, None)?;
    let mut stats = sys.stats.clone();
    stats.solve_seconds = t.elapsed().as_secs_f64();
    stats.residual = sol.residual;
    stats.iterations = sol.iterations;
    let resultants = edges.iter().map(|e| (e.name.clone(), math::scale(nominal_resultant(problem.body(), e), lambda))).collect();
    let surface = sys.surface.elastic_stress(&sys.elastic, &sol.u);
    let fields = sys.fields(sol.u, None);
    Ok((PreloadOutput { fields, stats, load_factor: lambda, resultants, surface }, sys.into_factored()))
}
