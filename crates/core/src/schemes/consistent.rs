//! The `consistent` scheme (the default): the paper's split
//! $2\mu\nabla^2\mathbf{U} + \mu\nabla\times R + \lambda\nabla D$ with operators chosen so that
//! the discrete operator is exact for every linear field at every particle (physics.md §3):
//!
//! - Laplacian (r² form): $\langle\nabla^2\phi\rangle_i = \frac{2d}{n^0}\sum_j (\phi_j-\phi_i)\, w_{ij}/r_{ij}^2$,
//!   twice the sum-form gradient's pair weight (rule 3 of physics.md);
//! - corrected divergence and rotation: $\mathbf{a}_{ij} = (w_{ij}/r_{ij}) M_i^{-1}\mathbf{t}_{ij}$,
//!   $M_i = \sum_j w_{ij}\mathbf{t}_{ij}\mathbf{t}_{ij}^\top$;
//! - sum-form gradient and curl normalised by $n^0$ (free surfaces need no boundary row);
//! - traction $F_i = (2d/n^0)\,\lvert\mathbf{m}_i\cdot\mathbf{n}\rvert\,\bar{\mathbf t}$ on every particle
//!   within $r_e$ of the loaded edge.
//!
//! The tension patch is exact to round-off; K is slightly non-symmetric (sparse LU).

use super::collocation::{Collocation, LaplacianForm, RotDivForm};
use super::{Reduction, SchemeInfo, SchemeInput};
use crate::boundary::TractionRule;
use crate::kernel::SchemeKind;
use crate::neighbors::GradientWeight;

/// `consistent`: consistent on lattices only, a stencil of two rings.
pub const INFO: SchemeInfo = SchemeInfo {
    kind: SchemeKind::Consistent,
    default_radius: 2.1,
    reduction: Reduction::Collocation,
    gradient_weight: GradientWeight::WOverR2,
    traction_rows: false,
    lattice_only: true,
    one_ring: false,
    build: |input| Ok(Box::new(new(input))),
};

pub fn new(input: SchemeInput<'_>) -> Collocation<'_> {
    Collocation::new(input, SchemeKind::Consistent, LaplacianForm::R2, RotDivForm::Corrected, TractionRule::Deficit)
}
