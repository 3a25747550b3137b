//! The `paper` scheme: the operators of Chikazawa et al. (SMiRT18, 2005, eqs. 2-8 to 2-17) as
//! reconstructed in physics.md §3, kept to reproduce the paper, not as a default.
//!
//! - Laplacian (λ0 form): $\langle\nabla^2\phi\rangle_i = \frac{2d}{\lambda^0 n^0}\sum_j (\phi_j-\phi_i)\, w_{ij}$;
//! - divergence and rotation normalised by $n^0$: $D_i = \frac{d}{n^0}\sum_j \frac{w_{ij}}{r_{ij}}\mathbf{t}_{ij}\cdot(\mathbf{U}_j-\mathbf{U}_i)$,
//!   $R_i = \frac{d}{n^0}\sum_j \frac{w_{ij}}{r_{ij}}\mathbf{s}_{ij}\cdot(\mathbf{U}_j-\mathbf{U}_i)$;
//! - sum-form gradient and curl, $\frac{d}{n^0}\sum_j(\phi_i+\phi_j)\frac{w_{ij}}{r_{ij}}\mathbf{t}_{ij}$;
//! - the traction $\bar{\mathbf t}/l_0$ on the outer row.
//!
//! Measured shortcomings (validation E1–E3): a rigid rotation of the surface rows costs energy,
//! so the cantilever is far too stiff; the tension patch is first-order accurate.

use super::collocation::{Collocation, LaplacianForm, RotDivForm};
use super::{Reduction, SchemeInfo, SchemeInput};
use crate::boundary::TractionRule;
use crate::kernel::SchemeKind;
use crate::neighbors::GradientWeight;

/// The paper's scheme: consistent on lattices only, a stencil of two rings.
pub const INFO: SchemeInfo = SchemeInfo {
    kind: SchemeKind::Paper,
    default_radius: 2.1,
    reduction: Reduction::Collocation,
    gradient_weight: GradientWeight::WOverR2,
    traction_rows: false,
    lattice_only: true,
    one_ring: false,
    build: |input| Ok(Box::new(new(input))),
};

pub fn new(input: SchemeInput<'_>) -> Collocation<'_> {
    Collocation::new(input, SchemeKind::Paper, LaplacianForm::Lambda0, RotDivForm::N0, TractionRule::OuterRowDensity)
}
