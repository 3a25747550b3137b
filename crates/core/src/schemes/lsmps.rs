//! The `lsmps` scheme: strong-form collocation of the Navier equation with derivatives from a
//! weighted least-squares fit on a quadratic Taylor basis (LSMPS type A, Tamai & Koshizuka,
//! "Least squares moving particle semi-implicit method", Comp. Part. Mech. 1:277–305, 2014),
//! [`crate::operators::quadratic`]: $\partial\phi_i = \sum_j \mathbf{q}_{ij}(\phi_j - \phi_i)$,
//! exact for quadratic fields on any arrangement with a regular moment matrix.
//!
//! **Body rows** (the particle's force, $K = -V_i\,\partial\mathbf{L}_i/\partial\mathbf{U}$):
//! $$ \mathbf{L}_i = \begin{pmatrix} (\lambda+2\mu)\,\partial_{xx}u + \mu\,\partial_{yy}u + (\lambda+\mu)\,\partial_{xy}v \\
//!    (\lambda+\mu)\,\partial_{xy}u + \mu\,\partial_{xx}v + (\lambda+2\mu)\,\partial_{yy}v \end{pmatrix}_i . $$
//!
//! **Traction rows.** A particle on a free or loaded surface
//! ([`crate::boundary::surface_feet`]) has, instead, the traction at its foot points
//! $\mathbf{x}_f = \mathbf{x}_i + \boldsymbol\delta_f$ on the boundary, with the gradient of the
//! fit's Taylor polynomial there, $\nabla\mathbf{U}(\mathbf{x}_f) = \sum_j (\mathbf{U}_j - \mathbf{U}_i)\otimes\mathbf{b}_{ij}(\boldsymbol\delta_f)$
//! ([`crate::operators::quadratic::gradient_at`]):
//! $$ c_i \sum_f \sigma\big(\nabla\mathbf{U}(\mathbf{x}_f)\big)\,\mathbf{n}_f = c_i \sum_f \bar{\mathbf t}(\mathbf{x}_f), \qquad c_i = V_i / l_0 , $$
//! so the boundary condition holds on the boundary itself (second order), not half a spacing
//! inside; a corner particle sums the conditions of its two edges. Clamped and displaced
//! edges (ghosts) and symmetry planes (mirrors, through [`crate::system::DofMap`]) keep body
//! rows. Stencils are one ring; K is non-symmetric (sparse LU).
//!
//! **Creep** (initial strain, $\sigma = C:(\varepsilon - \varepsilon_c)$, $\sigma_c = C:\varepsilon_c$):
//! $\mathbf{g}_i = -V_i\,(\nabla\cdot\sigma_c)_i$ on body rows with the same fit,
//! $(\nabla\cdot\sigma_c)_{i,a} = \sum_j \sum_c q^{c}_{ij}\,(\sigma_{c,j} - \sigma_{c,i})_{ac}$, and
//! $\mathbf{g}_i = c_i\sum_f \sigma_c(\mathbf{x}_f)\,\mathbf{n}_f$ on traction rows with
//! $\sigma_c(\mathbf{x}_f) = \sigma_{c,i} + \sum_j (\sigma_{c,j}-\sigma_{c,i})\,(\mathbf{q}^{x,y}_{ij}\cdot\boldsymbol\delta_f)$.
//! Both are exact for linear $\sigma_c$, so a compatible creep strain of a quadratic
//! displacement gives no stress (validation C3).
//!
//! **Stress recovery**: $\nabla\mathbf{U}_i$ from the fit (second order); a ghost whose fit is
//! degenerate (the outer corner of a ghost layer) falls back to the corrected gradient.

use rayon::prelude::*;

use super::{Reduction, RowAccumulator, Scheme, SchemeInfo, SchemeInput};
use crate::boundary::TractionRule;
use crate::boundary::{traction_row_scale, Foot};
use crate::error::{Error, Result};
use crate::kernel::SchemeKind;
use crate::material::elastic::Elastic;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::GradientWeight;
use crate::neighbors::NeighborTable;
use crate::operators::gradient_weights;
use crate::operators::quadratic::{self, gradient_at, Weights, DX, DXX, DXY, DY, DYY};
use crate::particles::{Kind, ParticleSet};

/// The traction $\sigma(\nabla\mathbf{U})\,\mathbf{n}$ per unit $\mathbf{U}_j$ for a gradient
/// weight $\mathbf{b}$ ($\nabla\mathbf{U} = \mathbf{U}_j\otimes\mathbf{b}$):
/// $B_{ad} = \lambda n_a b_d + \mu(\delta_{ad}\,\mathbf{b}\cdot\mathbf{n} + b_a n_d)$.
#[inline]
fn traction_block(el: &Elastic, b: Vec2, n: Vec2) -> Mat2 {
    let bn = math::dot(b, n);
    let mut m = [[0.0; 2]; 2];
    for a in 0..2 {
        for d in 0..2 {
            m[a][d] = el.lambda * n[a] * b[d] + el.mu * (if a == d { bn } else { 0.0 } + b[a] * n[d]);
        }
    }
    m
}

/// The Navier operator per unit $\mathbf{U}_j$ for second-derivative weights $\mathbf{q}$.
#[inline]
fn navier_block(el: &Elastic, q: &Weights) -> Mat2 {
    let (l2m, lpm, mu) = (el.lambda + 2.0 * el.mu, el.lambda + el.mu, el.mu);
    [[l2m * q[DXX] + mu * q[DYY], lpm * q[DXY]], [lpm * q[DXY], mu * q[DXX] + l2m * q[DYY]]]
}

/// `lsmps`: strong-form collocation of quadratic least-squares derivatives with traction rows
/// at the foot points of the free and loaded surface; its quadratic fits need more
/// neighbours than the five they fit (radius 3.1: at 2.1 a jittered set gives erratic
/// errors, docs/verification.md, "LSMPS"). It recovers stress with its own fit; the corrected
/// gradient ($w/r^2$) serves ghosts whose fit is degenerate.
pub const INFO: SchemeInfo = SchemeInfo {
    kind: SchemeKind::Lsmps,
    default_radius: 3.1,
    reduction: Reduction::Collocation,
    gradient_weight: GradientWeight::WOverR2,
    traction_rows: true,
    lattice_only: false,
    one_ring: true,
    build: |input| Ok(Box::new(Lsmps::new(input)?)),
};

pub struct Lsmps<'a> {
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    elastic: Elastic,
    /// q_ij aligned with the neighbour table (zeros for particles without a fit).
    q: Vec<Weights>,
    /// −Σ_j q_ij: the weight of φ_i itself.
    qself: Vec<Weights>,
    /// Whether the particle has a fit (mirrors never: they take their partner's gradient).
    fitted: Vec<bool>,
    /// The traction rows' foot points.
    feet: Vec<Vec<Foot>>,
}

impl<'a> Lsmps<'a> {
    /// Fits every particle; a body particle with a singular or badly conditioned moment
    /// matrix is an error that names it.
    pub fn new(input: SchemeInput<'a>) -> Result<Self> {
        let SchemeInput { particles, table, elastic, surface, .. } = input;
        let x = &particles.position;
        let n = x.len();
        let fits: Vec<(Vec<Weights>, f64)> = (0..n)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                let mut w = Vec::new();
                if particles.kind[i] == Kind::Mirror {
                    return (w, f64::NAN);
                }
                let rcond = quadratic::weights(x, table, i, &mut w);
                (w, rcond)
            })
            .collect();
        let mut q = Vec::with_capacity(table.nnz());
        let mut qself = Vec::with_capacity(n);
        let mut fitted = Vec::with_capacity(n);
        for (i, (w, rcond)) in fits.into_iter().enumerate() {
            let ok = !w.is_empty();
            if !ok && particles.kind[i] == Kind::Free {
                return Err(degenerate_fit(x, table, i, rcond));
            }
            fitted.push(ok);
            let mut sum = [0.0; 5];
            if ok {
                for v in &w {
                    for k in 0..5 {
                        sum[k] -= v[k];
                    }
                }
                q.extend(w);
            } else {
                q.extend(std::iter::repeat_n([0.0; 5], table.of(i).len()));
            }
            qself.push(sum);
        }
        let feet = if surface.is_empty() { vec![Vec::new(); n] } else { surface };
        Ok(Lsmps { particles, table, elastic, q, qself, fitted, feet })
    }

    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.table.offsets[i] as usize..self.table.offsets[i + 1] as usize
    }

    /// The traction rows' foot points of every particle.
    pub fn feet(&self) -> &[Vec<Foot>] {
        &self.feet
    }
}

/// The error for a particle whose quadratic fit is degenerate.
fn degenerate_fit(x: &[Vec2], table: &NeighborTable, i: usize, rcond: f64) -> Error {
    Error::model(
        "kernel.radius",
        format!(
            "particle {i} at ({:.6}, {:.6}) has {} neighbours whose quadratic moment matrix is {} \
             (reciprocal condition {rcond:.1e}, at least {:.0e} needed): the `lsmps` fit needs at least five \
             neighbours that do not lie on one conic through the particle (two rows, or a line, do): \
             increase kernel.radius (the default 3.1 suits both lattices), refine particles.spacing so \
             that every part of the body is at least three particles thick, or remove slivers from the geometry",
            x[i][0],
            x[i][1],
            table.of(i).len(),
            if rcond > 0.0 { "badly conditioned" } else { "singular" },
            quadratic::MIN_RCOND,
        ),
    )
}

impl Scheme for Lsmps<'_> {
    fn kind(&self) -> SchemeKind {
        SchemeKind::Lsmps
    }
    fn traction_rule(&self) -> TractionRule {
        TractionRule::Collocated
    }

    fn row(&self, p: usize, acc: &mut RowAccumulator, out: &mut Vec<(u32, Mat2)>) {
        let r = self.range(p);
        let nb = &self.table.index[r.clone()];
        let el = &self.elastic;
        if self.feet[p].is_empty() {
            let f = -self.particles.volume[p];
            for (k, &j) in nb.iter().enumerate() {
                acc.add(j, &math::mat_scale(&navier_block(el, &self.q[r.start + k]), f));
            }
            acc.add(p as u32, &math::mat_scale(&navier_block(el, &self.qself[p]), f));
        } else {
            let c = traction_row_scale(self.particles.volume[p], self.particles.spacing);
            for foot in &self.feet[p] {
                let delta = math::sub(foot.point, self.particles.position[p]);
                for (k, &j) in nb.iter().enumerate() {
                    let b = gradient_at(&self.q[r.start + k], delta);
                    acc.add(j, &math::mat_scale(&traction_block(el, b, foot.normal), c));
                }
                let b = gradient_at(&self.qself[p], delta);
                acc.add(p as u32, &math::mat_scale(&traction_block(el, b, foot.normal), c));
            }
        }
        acc.drain_into(out);
    }

    fn creep_force(&self, p: usize, sigma_c: &[Sym2]) -> Vec2 {
        let r = self.range(p);
        let sp = sigma_c[p];
        let nb = &self.table.index[r.clone()];
        if self.feet[p].is_empty() {
            // −V_p ∇·σ_c
            let mut d = [0.0; 2];
            for (k, &j) in nb.iter().enumerate() {
                let q = &self.q[r.start + k];
                let ds = math::sub3(sigma_c[j as usize], sp);
                d[0] += q[DX] * ds[0] + q[DY] * ds[2];
                d[1] += q[DX] * ds[2] + q[DY] * ds[1];
            }
            return math::scale(d, -self.particles.volume[p]);
        }
        let c = traction_row_scale(self.particles.volume[p], self.particles.spacing);
        let mut f = [0.0; 2];
        for foot in &self.feet[p] {
            f = math::add(f, math::scale(math::mat_vec(&math::sym_to_mat(sp), foot.normal), c));
        }
        f
    }

    fn gradients(&self, u: &[Vec2]) -> Option<Vec<Mat2>> {
        let x = &self.particles.position;
        Some(
            (0..x.len())
                .into_par_iter()
                .with_min_len(1024)
                .map_init(Vec::new, |a, i| {
                    let r = self.range(i);
                    let nb = &self.table.index[r.clone()];
                    let mut g = math::ZERO;
                    if self.fitted[i] {
                        for (k, &j) in nb.iter().enumerate() {
                            let q = &self.q[r.start + k];
                            g = math::mat_add(&g, &math::outer(math::sub(u[j as usize], u[i]), [q[DX], q[DY]]));
                        }
                    } else if self.particles.kind[i] != Kind::Mirror {
                        gradient_weights(x, self.table, &self.table.minv, GradientWeight::WOverR2, i, a);
                        for (k, &j) in nb.iter().enumerate() {
                            g = math::mat_add(&g, &math::outer(math::sub(u[j as usize], u[i]), a[k]));
                        }
                    }
                    g
                })
                .collect(),
        )
    }
}
