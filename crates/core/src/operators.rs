//! Particle operators built on the neighbour table.
//!
//! **Corrected gradient.** With a pair weight $\omega_{ij}$,
//! $$ M_i = \sum_j \omega_{ij}\, \mathbf{r}_{ij} \mathbf{r}_{ij}^\top, \qquad
//!    \mathbf{a}_{ij} = \omega_{ij} M_i^{-1} \mathbf{r}_{ij}, \qquad
//!    \nabla \mathbf{U}_i = \sum_j (\mathbf{U}_j - \mathbf{U}_i) \otimes \mathbf{a}_{ij}, $$
//! exact for every linear field at every particle with a non-degenerate neighbourhood.
//! The `consistent` scheme uses $\omega = w/r^2$ (so $M_i = \sum_j w_{ij} \mathbf{t}_{ij}\mathbf{t}_{ij}^\top$,
//! physics.md §3), the `variational` scheme $\omega = w$.
//!
//! **Deficit vector.** $\mathbf{m}_i = \sum_j (w_{ij}/r_{ij})\, \mathbf{t}_{ij}$ vanishes in the
//! lattice interior and measures the missing neighbours near a surface.

use rayon::prelude::*;

use crate::kernel::weight;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::{GradientWeight, NeighborTable};

/// The gradient weights $\mathbf{a}_{ij}$ of particle i, in neighbour order.
#[inline]
pub fn gradient_weights(x: &[Vec2], table: &NeighborTable, minv: &[Mat2], gw: GradientWeight, i: usize, out: &mut Vec<Vec2>) {
    out.clear();
    for &j in table.of(i) {
        let r = math::sub(x[j as usize], x[i]);
        let om = gw.omega(math::norm(r), table.re);
        out.push(math::scale(math::mat_vec(&minv[i], r), om));
    }
}

/// ∇U of every particle (row a, column c = ∂U_a/∂x_c).
pub fn displacement_gradients(x: &[Vec2], table: &NeighborTable, minv: &[Mat2], gw: GradientWeight, u: &[Vec2]) -> Vec<Mat2> {
    (0..x.len())
        .into_par_iter()
        .with_min_len(1024)
        .map_init(Vec::new, |a, i| {
            gradient_weights(x, table, minv, gw, i, a);
            let mut g = math::ZERO;
            for (k, &j) in table.of(i).iter().enumerate() {
                let du = math::sub(u[j as usize], u[i]);
                g = math::mat_add(&g, &math::outer(du, a[k]));
            }
            g
        })
        .collect()
}

/// D = tr ∇U and R = ∂v/∂x − ∂u/∂y from a gradient.
#[inline]
pub fn div_rot(g: &Mat2) -> (f64, f64) {
    (g[0][0] + g[1][1], g[1][0] - g[0][1])
}

/// Strain sym ∇U.
#[inline]
pub fn strain(g: &Mat2) -> Sym2 {
    math::sym(g)
}

/// The deficit vector $\mathbf{m}_i = \sum_j (w_{ij}/r_{ij})\,\mathbf{t}_{ij}$ of particle i.
pub fn deficit(x: &[Vec2], table: &NeighborTable, i: usize) -> Vec2 {
    let mut m = [0.0; 2];
    for &j in table.of(i) {
        let r = math::sub(x[j as usize], x[i]);
        let d = math::norm(r);
        m = math::add(m, math::scale(r, weight(d, table.re) / (d * d)));
    }
    m
}

/// Quadratic least-squares derivatives (LSMPS, Tamai & Koshizuka, Comp. Part. Mech. 1:277,
/// 2014, type A). With the scaled Taylor basis
/// $\mathbf{p}(\mathbf{r}) = (X, Y, X^2, XY, Y^2)$, $(X, Y) = \mathbf{r}/r_e$, the moment matrix
/// $$ M_i = \sum_j w_{ij}\, \mathbf{p}(\mathbf{r}_{ij})\, \mathbf{p}(\mathbf{r}_{ij})^\top $$
/// and $H = \mathrm{diag}(1/r_e, 1/r_e, 2/r_e^2, 1/r_e^2, 2/r_e^2)$, the derivatives
/// $\partial\phi_i = (\partial_x, \partial_y, \partial_{xx}, \partial_{xy}, \partial_{yy})\phi_i$ are
/// $$ \partial\phi_i = \sum_j \mathbf{q}_{ij}\,(\phi_j - \phi_i), \qquad \mathbf{q}_{ij} = w_{ij}\, H M_i^{-1} \mathbf{p}(\mathbf{r}_{ij}), $$
/// exact for every quadratic field wherever $M_i$ is regular (five neighbours not on one conic
/// through $\mathbf{x}_i$).
pub mod quadratic {
    use nalgebra::{SMatrix, SVector};

    use crate::kernel::weight;
    use crate::math::{self, Vec2};
    use crate::neighbors::NeighborTable;

    /// Indices of the five derivatives in a weight vector.
    pub const DX: usize = 0;
    pub const DY: usize = 1;
    pub const DXX: usize = 2;
    pub const DXY: usize = 3;
    pub const DYY: usize = 4;

    /// The smallest reciprocal condition number $\lambda_{\min}/\lambda_{\max}$ of $M_i$ accepted:
    /// below it the fit amplifies round-off by more than about 1e8.
    pub const MIN_RCOND: f64 = 1e-8;

    /// Derivative weights $\mathbf{q}_{ij}$ of one particle.
    pub type Weights = [f64; 5];

    /// The weights $\mathbf{q}_{ij}$ of particle i into `out` (neighbour order) and the
    /// reciprocal condition number of $M_i$; `out` is left empty when that is below
    /// [`MIN_RCOND`] (or the matrix is singular).
    pub fn weights(x: &[Vec2], table: &NeighborTable, i: usize, out: &mut Vec<Weights>) -> f64 {
        out.clear();
        let re = table.re;
        let basis = |r: Vec2| {
            let (a, b) = (r[0] / re, r[1] / re);
            SVector::<f64, 5>::from([a, b, a * a, a * b, b * b])
        };
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        for &j in table.of(i) {
            let r = math::sub(x[j as usize], x[i]);
            let p = basis(r);
            m += p * p.transpose() * weight(math::norm(r), re);
        }
        let eig = m.symmetric_eigen();
        let (lo, hi) = eig.eigenvalues.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l.abs())));
        let rcond = if hi > 0.0 { (lo / hi).max(0.0) } else { 0.0 };
        if !(rcond >= MIN_RCOND) {
            return rcond;
        }
        let Some(chol) = m.cholesky() else { return 0.0 };
        let h = [1.0 / re, 1.0 / re, 2.0 / (re * re), 1.0 / (re * re), 2.0 / (re * re)];
        for &j in table.of(i) {
            let r = math::sub(x[j as usize], x[i]);
            let q = chol.solve(&(basis(r) * weight(math::norm(r), re)));
            out.push(std::array::from_fn(|k| h[k] * q[k]));
        }
        rcond
    }

    /// The gradient weight (∂x, ∂y) at the point $\mathbf{x}_i + \boldsymbol\delta$ of the fit's
    /// Taylor polynomial: $\mathbf{b} = (q_x + q_{xx}\delta_x + q_{xy}\delta_y,\ q_y + q_{xy}\delta_x + q_{yy}\delta_y)$,
    /// exact for quadratic fields.
    #[inline]
    pub fn gradient_at(q: &Weights, delta: Vec2) -> Vec2 {
        [q[DX] + q[DXX] * delta[0] + q[DXY] * delta[1], q[DY] + q[DXY] * delta[0] + q[DYY] * delta[1]]
    }
}
