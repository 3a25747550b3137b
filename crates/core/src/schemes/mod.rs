//! Discretisations of the static Navier equation (physics.md §3), one file per scheme behind
//! one trait.
//!
//! Every scheme gives, for a row particle $p$, the 2×2 blocks $K_{pl}$ of the stiffness
//! $K = -\partial \mathbf{f}^{int}/\partial \mathbf{U}$ (MN/m, rows are forces on particles),
//! and the creep pseudo-force $\mathbf{g}_p(\sigma_c)$ (MN) of the initial-strain method, so
//! that equilibrium with a creep stress $\sigma_c = C:\varepsilon_c$ reads
//! $$ K \mathbf{U} = \mathbf{f}^{ext} + \mathbf{g}(\sigma_c). $$
//! Each scheme's $\mathbf{g}$ is consistent with its $K$: a compatible creep strain
//! $\varepsilon_c = \mathrm{sym}\,\nabla \mathbf{U}^*$ of a linear $\mathbf{U}^*$ gives
//! $K\mathbf{U}^* = \mathbf{g}$ (no stress), validation C3.
//!
//! | scheme | file | reduction | traction |
//! |---|---|---|---|
//! | `paper` | [`paper`] | collocation | outer row |
//! | `consistent` | [`consistent`] | collocation | deficit |
//! | `variational` | [`variational`] | Galerkin (energy) | outer row |
//! | `lsmps` | [`lsmps`] | collocation | traction rows |
//! | `lifted` | [`lifted`] | Galerkin (sub-cell) | consistent loads |

pub mod collocation;
pub mod consistent;
pub mod lifted;
pub mod lsmps;
pub mod paper;
pub mod variational;

use crate::boundary::{surface_feet, Foot, TractionRule};
use crate::error::Result;
use crate::kernel::SchemeKind;
use crate::material::elastic::Elastic;
use crate::math::{Mat2, Sym2, Vec2};
use crate::neighbors::{GradientWeight, NeighborTable};
use crate::particles::ParticleSet;
use crate::problem::Problem;
use rayon::prelude::*;

/// How the rows of a scheme are reduced to the unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduction {
    /// Strong form: only the body particles' equations count (mirror and ghost rows dropped).
    Collocation,
    /// Energy form: mirror rows are derivatives of the energy and fold into their partners.
    Galerkin,
}

/// Everything scheme-specific that is known before the scheme is built, declared by each
/// scheme's file (`INFO`) and read by the neighbour table (the gradient weight), the assembly
/// (the reduction), the scheme's input (whether it reads the surface feet), config (the
/// default radius) and `check` (the stencil, the accuracy limits it warns about).
#[derive(Debug, Clone, Copy)]
pub struct SchemeInfo {
    pub kind: SchemeKind,
    /// Default $r_e / l_0$.
    pub default_radius: f64,
    pub reduction: Reduction,
    /// The pair weight of the corrected gradient (moment matrices, stress recovery).
    pub gradient_weight: GradientWeight,
    /// Whether its rows on the free and loaded surface are traction rows at foot points
    /// ([`surface_feet`]).
    pub traction_rows: bool,
    /// Whether it is consistent on lattices only: on jittered or boundary-conforming
    /// particles its interior rows leave a residual (`check` warns).
    pub lattice_only: bool,
    /// Whether its rows couple only the particles within $r_e$ (else within $2 r_e$: the
    /// matrix of `check`'s size estimate).
    pub one_ring: bool,
    /// Builds the scheme on its input.
    pub build: for<'a> fn(SchemeInput<'a>) -> Result<Box<dyn Scheme + 'a>>,
}

/// Every scheme, in the order of [`SchemeKind::ALL`]: the one place a new scheme is
/// registered.
pub const SCHEMES: [&SchemeInfo; 5] = [&paper::INFO, &consistent::INFO, &variational::INFO, &lsmps::INFO, &lifted::INFO];

/// The static description of a scheme.
pub fn info(kind: SchemeKind) -> &'static SchemeInfo {
    SCHEMES.iter().find(|s| s.kind == kind).expect("every SchemeKind is registered in SCHEMES")
}

/// What every scheme is built from.
#[derive(Debug, Clone)]
pub struct SchemeInput<'a> {
    pub particles: &'a ParticleSet,
    pub table: &'a NeighborTable,
    pub elastic: Elastic,
    /// Stabilisation factor α of the `variational` scheme.
    pub stabilization: f64,
    /// The foot points of every particle's traction row ([`surface_feet`]; read by `lsmps`).
    pub surface: Vec<Vec<Foot>>,
    /// The body's shape, conditions and thickness (read by `lifted`, which builds its cells
    /// and loads from them; `None` for the others).
    pub body: Option<OwnedBody>,
}

/// A copy of the body ([`crate::boundary::Body`]) for the schemes that keep none of it.
#[derive(Debug, Clone)]
pub struct OwnedBody {
    pub shape: crate::geometry::Shape,
    pub conditions: Vec<crate::boundary::BoundaryCondition>,
    pub thickness: f64,
}

impl<'a> SchemeInput<'a> {
    /// The input of a scene's scheme (the surface feet only where the scheme reads them).
    pub fn new(problem: &Problem, particles: &'a ParticleSet, table: &'a NeighborTable) -> Self {
        let surface = if info(problem.kernel.scheme).traction_rows {
            surface_feet(problem.geometry, problem.boundary, particles, table)
        } else {
            Vec::new()
        };
        Self::with_surface(problem, particles, table, surface)
    }

    /// [`SchemeInput::new`] with the surface feet already found (kept only for `lsmps`).
    pub fn with_surface(problem: &Problem, particles: &'a ParticleSet, table: &'a NeighborTable, surface: Vec<Vec<Foot>>) -> Self {
        let surface = if info(problem.kernel.scheme).traction_rows { surface } else { Vec::new() };
        SchemeInput {
            particles,
            table,
            elastic: Elastic::from_material(problem.material),
            stabilization: problem.kernel.stabilization,
            surface,
            body: (problem.kernel.scheme == SchemeKind::Lifted).then(|| {
                let b = problem.body();
                OwnedBody { shape: b.shape.clone(), conditions: b.conditions.to_vec(), thickness: b.thickness }
            }),
        }
    }
}

/// The points that carry the creep state of a scheme whose strain varies inside a particle's
/// cell ([`lifted`]): point q belongs to particle `owner[q]` and stands for the volume
/// `weight[q]` (m³) of its cell. The other schemes carry it at the particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StrainPoints {
    pub owner: Vec<u32>,
    pub position: Vec<Vec2>,
    pub weight: Vec<f64>,
}

impl StrainPoints {
    pub fn len(&self) -> usize {
        self.owner.len()
    }
    pub fn is_empty(&self) -> bool {
        self.owner.is_empty()
    }
}

/// Accumulates 2×2 blocks by column particle for one row (a marker array, reused).
#[derive(Debug, Default)]
pub struct RowAccumulator {
    slot: Vec<u32>,
    cols: Vec<u32>,
    blocks: Vec<Mat2>,
}

impl RowAccumulator {
    pub fn new(n: usize) -> Self {
        RowAccumulator { slot: vec![u32::MAX; n], cols: Vec::new(), blocks: Vec::new() }
    }
    #[inline]
    pub fn add(&mut self, col: u32, b: &Mat2) {
        let s = self.slot[col as usize];
        if s == u32::MAX {
            self.slot[col as usize] = self.cols.len() as u32;
            self.cols.push(col);
            self.blocks.push(*b);
        } else {
            let m = &mut self.blocks[s as usize];
            for r in 0..2 {
                for c in 0..2 {
                    m[r][c] += b[r][c];
                }
            }
        }
    }
    /// Moves the row into `out` (in the order columns were first touched) and resets.
    pub fn drain_into(&mut self, out: &mut Vec<(u32, Mat2)>) {
        out.clear();
        for (k, &c) in self.cols.iter().enumerate() {
            out.push((c, self.blocks[k]));
            self.slot[c as usize] = u32::MAX;
        }
        self.cols.clear();
        self.blocks.clear();
    }
}

/// A discretisation of the Navier operator.
pub trait Scheme: Send + Sync {
    fn kind(&self) -> SchemeKind;
    fn reduction(&self) -> Reduction {
        info(self.kind()).reduction
    }
    fn traction_rule(&self) -> TractionRule;
    /// The blocks $K_{pl}$ of row particle `p` into `out` (any column order, no duplicates).
    fn row(&self, p: usize, acc: &mut RowAccumulator, out: &mut Vec<(u32, Mat2)>);
    /// The creep pseudo-force on particle `p` (MN) for creep stresses `sigma_c` of every
    /// particle (mirror particles carrying the mirrored tensor), or of every strain point
    /// when the scheme has them ([`Scheme::strain_points`]).
    fn creep_force(&self, p: usize, sigma_c: &[Sym2]) -> Vec2;
    /// The creep pseudo-forces of particles `0..n` at once ([`Scheme::creep_force`] of each);
    /// a scheme overrides it when a shared contraction makes the batch cheaper.
    fn creep_forces(&self, n: usize, sigma_c: &[Sym2]) -> Vec<Vec2> {
        (0..n).into_par_iter().with_min_len(1024).map(|p| self.creep_force(p, sigma_c)).collect()
    }
    /// The points that carry the creep state, when they are not the particles.
    fn strain_points(&self) -> Option<&StrainPoints> {
        None
    }
    /// The total strain at every strain point for particle displacements `u` (schemes with
    /// strain points only).
    fn point_strains(&self, _u: &[Vec2]) -> Vec<Sym2> {
        Vec::new()
    }
    /// Values at the strain points carried to their particles (zero at the others; schemes
    /// with strain points only).
    fn to_particles(&self, _v: &[Sym2]) -> Vec<Sym2> {
        Vec::new()
    }
    /// ∇U of every particle by the scheme's own gradient, when it has one (`None`: the
    /// corrected gradient of [`crate::operators`]); mirror particles are filled in by the caller.
    fn gradients(&self, _u: &[Vec2]) -> Option<Vec<Mat2>> {
        None
    }
    /// The traction forces at load factor 1 (MN) by particle, when the scheme integrates its
    /// own (consistent) loads; `None`: the nodal loads of [`crate::boundary::edge_forces`].
    fn traction_forces(&self) -> Option<&[Vec2]> {
        None
    }
}

/// Builds a scheme; `lsmps` refuses particles whose quadratic fit is degenerate.
pub fn build(kind: SchemeKind, input: SchemeInput<'_>) -> Result<Box<dyn Scheme + '_>> {
    (info(kind).build)(input)
}
