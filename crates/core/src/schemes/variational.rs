//! The `variational` scheme: an energy (Hamiltonian-MPS type) discretisation, after the
//! public MphElastic formulation reduced to small strain (physics.md §3,
//! `prototypes/energy_scheme.py`).
//!
//! With the corrected gradient of weight $\omega = w$,
//! $\mathbf{b}_{ek} = w_{ek} A_e \mathbf{r}_{ek}$, $A_e = (\sum_k w_{ek}\mathbf{r}_{ek}\mathbf{r}_{ek}^\top)^{-1}$,
//! $H_e = \sum_k (\mathbf{U}_k - \mathbf{U}_e)\otimes\mathbf{b}_{ek}$, the energy is
//! $$ \Pi = \sum_{e} V_e\,\tfrac12(\varepsilon_e - \varepsilon_{c,e}) : C : (\varepsilon_e - \varepsilon_{c,e}) +
//!   \sum_e \sum_{j} \frac{\alpha E d\, V_e}{S_e} w_{ej}\,\tfrac12 \lvert \mathbf{U}_j - \mathbf{U}_e - H_e \mathbf{r}_{ej}\rvert^2, $$
//! $\varepsilon_e = \mathrm{sym} H_e$, $S_e = \sum_j w_{ej} r_{ej}^2$, summed over the body and
//! ghost particles (mirror particles are images: their energy is their partner's).
//! $K = \partial^2\Pi/\partial\mathbf{U}^2$ is symmetric positive definite once rigid modes
//! are fixed (sparse Cholesky); the creep pseudo-force is $-\partial\Pi/\partial\mathbf{U}$ at
//! zero displacement: $\mathbf{g}_p = \sum_e V_e B_{ep}^\top \sigma_{c,e}$. The stabilisation
//! vanishes for linear fields, so the tension patch and C3 hold; it removes the
//! zero-energy modes of the corrected gradient.

use super::{Reduction, RowAccumulator, Scheme, SchemeInfo, SchemeInput};
use crate::boundary::TractionRule;
use crate::kernel::weight;
use crate::kernel::SchemeKind;
use crate::material::elastic::Elastic;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::{GradientWeight, NeighborTable};
use crate::particles::{Kind, ParticleSet};

/// `variational`: the energy (Galerkin) form, robust on irregular particles; its rows couple
/// neighbours of neighbours.
pub const INFO: SchemeInfo = SchemeInfo {
    kind: SchemeKind::Variational,
    default_radius: 2.1,
    reduction: Reduction::Galerkin,
    gradient_weight: GradientWeight::W,
    traction_rows: false,
    lattice_only: false,
    one_ring: false,
    build: |input| Ok(Box::new(Variational::new(input))),
};

pub struct Variational<'a> {
    particles: &'a ParticleSet,
    table: &'a NeighborTable,
    elastic: Elastic,
    /// b_ek aligned with the neighbour table.
    b: Vec<Vec2>,
    bsum: Vec<Vec2>,
    /// Stabilisation constant α E d V_e / S_e per particle.
    stab: Vec<f64>,
}

impl<'a> Variational<'a> {
    pub fn new(input: SchemeInput<'a>) -> Self {
        let SchemeInput { particles, table, elastic, stabilization, .. } = input;
        let x = &particles.position;
        let mut b = Vec::with_capacity(table.nnz());
        let mut bsum = Vec::with_capacity(x.len());
        let mut stab = Vec::with_capacity(x.len());
        for i in 0..x.len() {
            let mut s = [0.0; 2];
            let mut sw = 0.0;
            for &j in table.of(i) {
                let r = math::sub(x[j as usize], x[i]);
                let d = math::norm(r);
                let w = weight(d, table.re);
                let v = math::scale(math::mat_vec(&table.minv[i], r), w);
                s = math::add(s, v);
                sw += w * d * d;
                b.push(v);
            }
            bsum.push(s);
            stab.push(if sw > 0.0 { stabilization * elastic.e * 2.0 * particles.volume[i] / sw } else { 0.0 });
        }
        Variational { particles, table, elastic, b, bsum, stab }
    }

    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.table.offsets[i] as usize..self.table.offsets[i + 1] as usize
    }

    /// Whether particle e carries energy.
    #[inline]
    fn has_energy(&self, e: usize) -> bool {
        self.particles.kind[e] != Kind::Mirror
    }

    /// The gradient coefficient of U_l in H_e (0 if l is not in e's stencil).
    #[inline]
    fn coef(&self, e: usize, l: usize) -> Option<Vec2> {
        if l == e {
            let s = self.bsum[e];
            return Some([-s[0], -s[1]]);
        }
        let r = self.range(e);
        self.table.index[r.clone()].binary_search(&(l as u32)).ok().map(|k| self.b[r.start + k])
    }
}

/// Bᵀ C B for gradient coefficients p (of the row) and l (of the column); Voigt engineering strain.
#[inline]
fn btcb(el: &Elastic, bp: Vec2, bl: Vec2) -> Mat2 {
    let (lam, mu) = (el.lambda, el.mu);
    let l2m = lam + 2.0 * mu;
    // B(b) = [[bx, 0], [0, by], [by, bx]];  C = [[l2m, lam, 0], [lam, l2m, 0], [0, 0, mu]].
    let cb = |b: Vec2| [[l2m * b[0], lam * b[1]], [lam * b[0], l2m * b[1]], [mu * b[1], mu * b[0]]];
    let c = cb(bl);
    let bt = [[bp[0], 0.0, bp[1]], [0.0, bp[1], bp[0]]];
    let mut m = [[0.0; 2]; 2];
    for r in 0..2 {
        for s in 0..2 {
            m[r][s] = bt[r][0] * c[0][s] + bt[r][1] * c[1][s] + bt[r][2] * c[2][s];
        }
    }
    m
}

impl Scheme for Variational<'_> {
    fn kind(&self) -> SchemeKind {
        SchemeKind::Variational
    }
    fn traction_rule(&self) -> TractionRule {
        TractionRule::OuterRow
    }

    fn row(&self, p: usize, acc: &mut RowAccumulator, out: &mut Vec<(u32, Mat2)>) {
        let x = &self.particles.position;
        let elems = std::iter::once(p as u32).chain(self.table.of(p).iter().copied());
        let mut zeta = Vec::new();
        for e in elems {
            let e = e as usize;
            if !self.has_energy(e) {
                continue;
            }
            let Some(bp) = self.coef(e, p) else { continue };
            let ve = self.particles.volume[e];
            let r = self.range(e);
            let nb = &self.table.index[r.clone()];
            // Elastic energy: V_e B_ep^T C B_el over the stencil {e} ∪ N(e).
            acc.add(e as u32, &math::mat_scale(&btcb(&self.elastic, bp, [-self.bsum[e][0], -self.bsum[e][1]]), ve));
            for (k, &l) in nb.iter().enumerate() {
                acc.add(l, &math::mat_scale(&btcb(&self.elastic, bp, self.b[r.start + k]), ve));
            }
            // Stabilisation: Σ_j c_ej ζ_ej,p ζ_ej,l, ζ over the stencil (entry 0 is e itself).
            let ce = self.stab[e];
            if ce == 0.0 {
                continue;
            }
            let p_slot = if p == e { Some(0) } else { nb.binary_search(&(p as u32)).ok().map(|k| k + 1) };
            let Some(p_slot) = p_slot else { continue };
            for (jk, &j) in nb.iter().enumerate() {
                let rej = math::sub(x[j as usize], x[e]);
                let w = weight(math::norm(rej), self.table.re);
                zeta.clear();
                let mut sum = 0.0;
                zeta.push(0.0);
                for k in 0..nb.len() {
                    let beta = math::dot(self.b[r.start + k], rej);
                    sum += beta;
                    zeta.push(-beta + if k == jk { 1.0 } else { 0.0 });
                }
                zeta[0] = -1.0 + sum;
                let zp = zeta[p_slot];
                if zp == 0.0 {
                    continue;
                }
                let f = ce * w * zp;
                acc.add(e as u32, &math::mat_scale(&math::IDENTITY, f * zeta[0]));
                for (k, &l) in nb.iter().enumerate() {
                    acc.add(l, &math::mat_scale(&math::IDENTITY, f * zeta[k + 1]));
                }
            }
        }
        acc.drain_into(out);
    }

    fn creep_force(&self, p: usize, sigma_c: &[Sym2]) -> Vec2 {
        let mut f = [0.0; 2];
        let elems = std::iter::once(p as u32).chain(self.table.of(p).iter().copied());
        for e in elems {
            let e = e as usize;
            if !self.has_energy(e) {
                continue;
            }
            let Some(b) = self.coef(e, p) else { continue };
            let s = sigma_c[e];
            let v = self.particles.volume[e];
            // B(b)^T σ = [bx σxx + by σxy, by σyy + bx σxy]
            f[0] += v * (b[0] * s[0] + b[1] * s[2]);
            f[1] += v * (b[1] * s[1] + b[0] * s[2]);
        }
        f
    }
}
