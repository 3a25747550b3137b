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

use crate::error::Error;
use crate::kernel::weight;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::NeighborTable;

/// Pair weight of a corrected gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradientWeight {
    /// ω = w / r² (the `consistent` and `paper` schemes' stress recovery).
    WOverR2,
    /// ω = w (the `variational` scheme).
    W,
}

impl GradientWeight {
    #[inline]
    pub fn omega(self, r: f64, re: f64) -> f64 {
        let w = weight(r, re);
        match self {
            GradientWeight::WOverR2 => w / (r * r),
            GradientWeight::W => w,
        }
    }
}

/// Inverse moment matrices $M_i^{-1}$ of every particle; `None` where the neighbourhood does
/// not span the plane.
pub fn moment_inverses(x: &[Vec2], table: &NeighborTable, gw: GradientWeight) -> Vec<Option<Mat2>> {
    let re = table.re;
    (0..x.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            let mut m = math::ZERO;
            for &j in table.of(i) {
                let r = math::sub(x[j as usize], x[i]);
                let d = math::norm(r);
                m = math::mat_add(&m, &math::mat_scale(&math::outer(r, r), gw.omega(d, re)));
            }
            math::inverse(&m)
        })
        .collect()
}

/// The error for a particle whose gradient is undefined.
pub fn degenerate_particle(x: &[Vec2], table: &NeighborTable, i: usize) -> Error {
    Error::model(
        "kernel.radius",
        format!(
            "particle {i} at ({:.6}, {:.6}) has {} neighbours that do not span the plane: \
             its gradient is undefined (increase kernel.radius or check the geometry for slivers)",
            x[i][0],
            x[i][1],
            table.of(i).len()
        ),
    )
}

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
