//! Strong-form (collocation) MPS discretisation of
//! $$ 2\mu\nabla^2\mathbf{U} + \mu\nabla\times R + \lambda\nabla D + \mathbf{F} = 0, $$
//! shared by the `paper` and `consistent` schemes, which differ only in the Laplacian's pair
//! weight and in the normalisation of the divergence and rotation.
//!
//! Force density at particle i (the row, multiplied by $V_i$ to make it a force):
//! $$ \mathbf{L}_i = 2\mu\sum_j c_{ij}(\mathbf{U}_j-\mathbf{U}_i) +
//!    \mu\sum_j (R_i+R_j)\,\mathbf{h}_{ij} + \lambda\sum_j (D_i+D_j)\,\mathbf{g}_{ij}, $$
//! $\mathbf{g}_{ij} = \frac{d}{n^0}\frac{w_{ij}}{r_{ij}}\mathbf{t}_{ij}$ (sum-form gradient),
//! $\mathbf{h}_{ij} = (g_{ij,y}, -g_{ij,x})$ (sum-form curl), and
//! $D_j = \sum_k \mathbf{a}_{jk}\cdot(\mathbf{U}_k-\mathbf{U}_j)$,
//! $R_j = \sum_k (J\mathbf{a}_{jk})\cdot(\mathbf{U}_k-\mathbf{U}_j)$, $J\mathbf{a} = (-a_y, a_x)$.
//! A mirror particle takes $D$ and $\det(S)\,R$ of its partner (S its reflection), so that
//! the stencil never reaches past the mirror layer.
//!
//! Creep pseudo-force (physics.md §6): $\mathbf{g}_i = -V_i \sum_j (\sigma_{c,i}+\sigma_{c,j})\cdot\mathbf{g}_{ij}$.

use rayon::prelude::*;

use super::{RowAccumulator, Scheme, SchemeInput};
use crate::boundary::TractionRule;
use crate::kernel::weight;
use crate::kernel::SchemeKind;
use crate::material::elastic::Elastic;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::NeighborTable;
use crate::particles::{Kind, ParticleSet};

/// The Laplacian's pair weight $c_{ij}$.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaplacianForm {
    /// $c_{ij} = \frac{2d}{\lambda^0 n^0} w_{ij}$ (MPS, the paper).
    Lambda0,
    /// $c_{ij} = \frac{2d}{n^0} w_{ij}/r_{ij}^2$.
    R2,
}

/// The divergence and rotation pair vector $\mathbf{a}_{ij}$.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotDivForm {
    /// $\mathbf{a}_{ij} = \frac{d}{n^0}\frac{w_{ij}}{r_{ij}}\mathbf{t}_{ij}$ (the paper).
    N0,
    /// $\mathbf{a}_{ij} = \frac{w_{ij}}{r_{ij}} M_i^{-1}\mathbf{t}_{ij}$ (exact for linear fields).
    Corrected,
}

/// The collocation scheme with its precomputed pair data (aligned with the neighbour table).
pub struct Collocation<'a> {
    kind: SchemeKind,
    rule: TractionRule,
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    elastic: Elastic,
    /// Laplacian pair weight c_ij.
    c: Vec<f64>,
    /// Sum-form gradient pair vector g_ij.
    g: Vec<Vec2>,
    /// Divergence/rotation pair vector a_ij.
    a: Vec<Vec2>,
    /// Σ_j g_ij and Σ_j a_ij per particle.
    gsum: Vec<Vec2>,
    asum: Vec<Vec2>,
}

#[inline]
fn curl(g: Vec2) -> Vec2 {
    [g[1], -g[0]]
}

impl<'a> Collocation<'a> {
    pub fn new(input: SchemeInput<'a>, kind: SchemeKind, lap: LaplacianForm, rd: RotDivForm, rule: TractionRule) -> Self {
        let SchemeInput { particles, table, elastic, .. } = input;
        let x = &particles.position;
        let d = 2.0;
        let (n0, lambda0, re) = (table.n0, table.lambda0, table.re);
        let per_particle: Vec<(Vec<f64>, Vec<Vec2>, Vec<Vec2>)> = (0..x.len())
            .into_par_iter()
            .with_min_len(512)
            .map(|i| {
                let nb = table.of(i);
                let (mut c, mut g, mut a) = (Vec::with_capacity(nb.len()), Vec::with_capacity(nb.len()), Vec::with_capacity(nb.len()));
                for &j in nb {
                    let r = math::sub(x[j as usize], x[i]);
                    let dist = math::norm(r);
                    let w = weight(dist, re);
                    let t = math::scale(r, 1.0 / dist);
                    c.push(match lap {
                        LaplacianForm::Lambda0 => 2.0 * d / (lambda0 * n0) * w,
                        LaplacianForm::R2 => 2.0 * d / n0 * w / (dist * dist),
                    });
                    g.push(math::scale(t, d / n0 * w / dist));
                    a.push(match rd {
                        RotDivForm::N0 => math::scale(t, d / n0 * w / dist),
                        RotDivForm::Corrected => math::scale(math::mat_vec(&table.minv[i], t), w / dist),
                    });
                }
                (c, g, a)
            })
            .collect();
        let nnz = table.nnz();
        let (mut c, mut g, mut a) = (Vec::with_capacity(nnz), Vec::with_capacity(nnz), Vec::with_capacity(nnz));
        let mut gsum = Vec::with_capacity(x.len());
        let mut asum = Vec::with_capacity(x.len());
        for (ci, gi, ai) in per_particle {
            gsum.push(gi.iter().fold([0.0; 2], |s, v| math::add(s, *v)));
            asum.push(ai.iter().fold([0.0; 2], |s, v| math::add(s, *v)));
            c.extend(ci);
            g.extend(gi);
            a.extend(ai);
        }
        Collocation { kind, rule, particles, table, elastic, c, g, a, gsum, asum }
    }

    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.table.offsets[i] as usize..self.table.offsets[i + 1] as usize
    }

    /// Adds `scale · vec ⊗ (row of D_q)` (or of R_q) to the accumulator.
    #[inline]
    fn add_dr_row(&self, acc: &mut RowAccumulator, q: usize, vec: Vec2, scale: f64, rotation: bool) {
        let (src, sign) = match self.particles.kind[q] {
            Kind::Mirror => {
                let s = &self.particles.reflection[q];
                (self.particles.partner[q] as usize, if rotation { math::det(s).signum() } else { 1.0 })
            }
            _ => (q, 1.0),
        };
        let f = scale * sign;
        let map = |a: Vec2| if rotation { math::perp(a) } else { a };
        let r = self.range(src);
        for (k, &j) in self.table.index[r.clone()].iter().enumerate() {
            let av = map(self.a[r.start + k]);
            acc.add(j, &math::mat_scale(&math::outer(vec, av), f));
        }
        let s = map(self.asum[src]);
        acc.add(src as u32, &math::mat_scale(&math::outer(vec, s), -f));
    }
}

impl Scheme for Collocation<'_> {
    fn kind(&self) -> SchemeKind {
        self.kind
    }
    fn traction_rule(&self) -> TractionRule {
        self.rule
    }

    fn row(&self, p: usize, acc: &mut RowAccumulator, out: &mut Vec<(u32, Mat2)>) {
        let (lambda, mu) = (self.elastic.lambda, self.elastic.mu);
        // K = −V_p ∂L_p/∂U: every term below carries the factor −V_p.
        let f = -self.particles.volume[p];
        let r = self.range(p);
        let mut diag = 0.0;
        for (k, &j) in self.table.index[r.clone()].iter().enumerate() {
            let c = 2.0 * mu * self.c[r.start + k];
            diag -= c;
            acc.add(j, &math::mat_scale(&math::IDENTITY, f * c));
        }
        acc.add(p as u32, &math::mat_scale(&math::IDENTITY, f * diag));
        // λ Σ_j (D_p + D_j) g_pj and μ Σ_j (R_p + R_j) h_pj.
        self.add_dr_row(acc, p, self.gsum[p], f * lambda, false);
        self.add_dr_row(acc, p, curl(self.gsum[p]), f * mu, true);
        for (k, &j) in self.table.index[r.clone()].iter().enumerate() {
            let g = self.g[r.start + k];
            self.add_dr_row(acc, j as usize, g, f * lambda, false);
            self.add_dr_row(acc, j as usize, curl(g), f * mu, true);
        }
        acc.drain_into(out);
    }

    fn creep_force(&self, p: usize, sigma_c: &[Sym2]) -> Vec2 {
        let r = self.range(p);
        let sp = sigma_c[p];
        let mut f = [0.0; 2];
        for (k, &j) in self.table.index[r.clone()].iter().enumerate() {
            let sj = sigma_c[j as usize];
            let s = [sp[0] + sj[0], sp[1] + sj[1], sp[2] + sj[2]];
            let g = self.g[r.start + k];
            f[0] += s[0] * g[0] + s[2] * g[1];
            f[1] += s[2] * g[0] + s[1] * g[1];
        }
        math::scale(f, -self.particles.volume[p])
    }
}
