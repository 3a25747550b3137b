//! The discrete problem apart from its particles: the typed parts of a validated scene that
//! generation, assembly and the creep march read. The application builds it from its scene
//! (`mpscreep::config::Scene::problem`); nothing in the core sees the scene itself.

use crate::boundary::{Body, BoundaryCondition};
use crate::geometry::Shape;
use crate::kernel::KernelSpec;
use crate::material::Material;
use crate::particles::ParticleSpec;
use crate::solve::SolverSpec;

/// The body, its particles' specification, the discretisation, the material, the boundary
/// conditions and the linear solver.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    pub geometry: &'a Shape,
    pub particles: &'a ParticleSpec,
    pub kernel: &'a KernelSpec,
    pub material: &'a Material,
    /// Boundary conditions; condition k is bit k of every particle's group mask.
    pub boundary: &'a [BoundaryCondition],
    pub solver: &'a SolverSpec,
}

impl<'a> Problem<'a> {
    /// The body as the boundary rules see it.
    pub fn body(&self) -> Body<'a> {
        Body { shape: self.geometry, conditions: self.boundary, thickness: self.material.thickness }
    }

    /// Group names in bit order: one per boundary condition, then the named particle groups.
    pub fn group_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.boundary.iter().map(|b| b.name.clone()).collect();
        names.extend(self.particles.groups.iter().map(|g| g.name.clone()));
        names
    }
}
