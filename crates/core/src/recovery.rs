//! Stress recovery on the boundary itself (issue 7, item 3), for every scheme.
//!
//! A particle of the free or loaded surface ([`crate::boundary::surface_feet`]) has foot points
//! $\mathbf{x}_f = \mathbf{x}_i + \boldsymbol\delta_f$ on the boundary. The displacement gradient
//! there is the gradient of the quadratic least-squares fit of the solved displacements
//! ([`crate::operators::quadratic`]) evaluated at the foot,
//! $$ \nabla\mathbf{U}(\mathbf{x}_f) = \sum_j (\mathbf{U}_j - \mathbf{U}_i)\otimes\mathbf{b}_{ij}(\boldsymbol\delta_f), $$
//! exact for quadratic displacement fields whatever scheme computed them, and the creep strain
//! there is the fit's linear extrapolation
//! $\varepsilon_c(\mathbf{x}_f) = \varepsilon_{c,i} + \sum_j (\varepsilon_{c,j} - \varepsilon_{c,i})\,(\mathbf{q}^{x,y}_{ij}\cdot\boldsymbol\delta_f)$;
//! then $\sigma(\mathbf{x}_f) = C : (\varepsilon(\mathbf{x}_f) - \varepsilon_c(\mathbf{x}_f))$. So the
//! peak stress at a hole edge is reported at the edge, not half a spacing inside. A particle on
//! the boundary (boundary-conforming layers) is its own foot. Where a surface particle's
//! quadratic fit is degenerate (too few neighbours, as at some corners with a small kernel
//! radius) its corrected linear gradient at the particle is used instead ([`SurfaceStress::linear`]).

use rayon::prelude::*;

use crate::boundary::{surface_feet, BoundaryCondition, Foot};
use crate::geometry::Shape;
use crate::material::elastic::von_mises;
use crate::material::elastic::Elastic;
use crate::math::{self, Sym2, Vec2};
use crate::neighbors::GradientWeight;
use crate::neighbors::NeighborTable;
use crate::operators::quadratic::{self, gradient_at, DX, DY};
use crate::operators::{gradient_weights, strain};
use crate::particles::ParticleSet;

/// One recovery point: its particle and foot, and the weights of its neighbours.
#[derive(Debug, Clone)]
struct Point {
    particle: u32,
    foot: Foot,
    /// (j, b_ij(δ), q_ij·δ) for every neighbour j.
    weights: Vec<(u32, Vec2, f64)>,
    /// b_ij(0): the fit's gradient weights at the particle, in neighbour order.
    b0: Vec<Vec2>,
    linear: bool,
}

/// The recovery operator of a particle set: built once, applied at every output.
#[derive(Debug, Clone, Default)]
pub struct SurfaceRecovery {
    points: Vec<Point>,
}

/// Stresses at the boundary's foot points.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SurfaceStress {
    /// The surface particle of each point.
    pub particle: Vec<u32>,
    /// The foot point on the boundary (m).
    pub point: Vec<Vec2>,
    /// The outward unit normal there.
    pub normal: Vec<Vec2>,
    /// σ at the foot, `[xx, yy, xy]` (MPa).
    pub stress: Vec<Sym2>,
    /// σ_zz (MPa; zero in plane stress).
    pub stress_zz: Vec<f64>,
    /// Von Mises stress (MPa).
    pub von_mises: Vec<f64>,
    /// Whether the point fell back to the particle's linear gradient (degenerate fit).
    pub linear: Vec<bool>,
}

impl SurfaceStress {
    pub fn len(&self) -> usize {
        self.point.len()
    }
    pub fn is_empty(&self) -> bool {
        self.point.is_empty()
    }
    /// The point of the largest von Mises stress.
    pub fn peak(&self) -> Option<usize> {
        (0..self.len()).max_by(|&a, &b| self.von_mises[a].total_cmp(&self.von_mises[b]))
    }
    /// The largest von Mises stress (MPa), 0 without surface points.
    pub fn peak_von_mises(&self) -> f64 {
        self.peak().map(|k| self.von_mises[k]).unwrap_or(0.0)
    }
}

impl SurfaceRecovery {
    /// The recovery points of every free and loaded surface of a body.
    pub fn new(shape: &Shape, conditions: &[BoundaryCondition], particles: &ParticleSet, table: &NeighborTable) -> Self {
        let feet = surface_feet(shape, conditions, particles, table);
        Self::with_feet(particles, table, &feet)
    }

    /// The recovery points of given foot points (`feet[i]` of particle i).
    pub fn with_feet(particles: &ParticleSet, table: &NeighborTable, feet: &[Vec<Foot>]) -> Self {
        let x = &particles.position;
        let points = (0..particles.len())
            .into_par_iter()
            .with_min_len(1024)
            .flat_map_iter(|i| {
                let mut out = Vec::new();
                if feet[i].is_empty() {
                    return out;
                }
                let mut q = Vec::new();
                quadratic::weights(x, table, i, &mut q);
                let mut lin = Vec::new();
                if q.is_empty() {
                    gradient_weights(x, table, &table.minv, GradientWeight::WOverR2, i, &mut lin);
                }
                for foot in &feet[i] {
                    let delta = math::sub(foot.point, x[i]);
                    let weights = table
                        .of(i)
                        .iter()
                        .enumerate()
                        .map(|(k, &j)| {
                            if q.is_empty() {
                                (j, lin[k], 0.0)
                            } else {
                                (j, gradient_at(&q[k], delta), q[k][DX] * delta[0] + q[k][DY] * delta[1])
                            }
                        })
                        .collect();
                    let b0 = if q.is_empty() { lin.clone() } else { q.iter().map(|w| [w[DX], w[DY]]).collect() };
                    out.push(Point { particle: i as u32, foot: *foot, weights, b0, linear: q.is_empty() });
                }
                out
            })
            .collect();
        SurfaceRecovery { points }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The stresses at every point for displacements `u` (every particle, mirrors and ghosts
    /// included) of an elastic state: $\sigma(\mathbf{x}_f) = C:\varepsilon(\mathbf{x}_f)$ from the
    /// fit alone, exact for quadratic displacement fields whatever scheme computed them.
    pub fn elastic_stress(&self, elastic: &Elastic, u: &[Vec2]) -> SurfaceStress {
        self.collect(|pt| {
            let i = pt.particle as usize;
            let mut g = math::ZERO;
            for &(j, b, _) in &pt.weights {
                g = math::mat_add(&g, &math::outer(math::sub(u[j as usize], u[i]), b));
            }
            elastic.stress(strain(&g), [0.0; 3])
        })
    }

    /// The stresses at every point of a creep state (`eps_c(i)`: the total creep strain of
    /// particle i): the particle's own stress (the scheme's,
    /// `stress`, `stress_zz`, from which its creep strain grew) carried to the foot by the fit,
    /// $\sigma(\mathbf{x}_f) = \sigma_i + C:\big(\varepsilon(\mathbf{x}_f) - \varepsilon(\mathbf{x}_i)\big) - C:\big(\varepsilon_c(\mathbf{x}_f) - \varepsilon_{c,i}\big)$,
    /// both differences from the fit ($\varepsilon(\mathbf{x}_i)$ its gradient at the particle).
    /// Creep strains grow far beyond the elastic ones, so the stress must come from the same
    /// gradient as the creep strain: recomputing it from the fit alone would turn the small
    /// difference between two gradient operators into a large stress error. Exact for quadratic
    /// displacements and linear creep strains when the particle stresses are (`lsmps`); at a
    /// boundary-conforming particle (its own foot) it is the particle's stress.
    pub fn creep_stress(
        &self,
        elastic: &Elastic,
        u: &[Vec2],
        eps_c: impl Fn(usize) -> Sym2 + Sync + Send,
        stress: &[Sym2],
        stress_zz: &[f64],
    ) -> SurfaceStress {
        self.collect(|pt| {
            let i = pt.particle as usize;
            let (mut dg, mut dec) = (math::ZERO, [0.0; 3]);
            let eci = eps_c(i);
            for (&(j, b, l), &b0) in pt.weights.iter().zip(&pt.b0) {
                let j = j as usize;
                let du = math::sub(u[j], u[i]);
                // b(δ) − b(0): the fit's gradient change from the particle to the foot.
                dg = math::mat_add(&dg, &math::outer(du, math::sub(b, b0)));
                let d = math::sub3(eps_c(j), eci);
                for k in 0..3 {
                    dec[k] += l * d[k];
                }
            }
            let (ds, dzz) = elastic.stress(strain(&dg), dec);
            ([stress[i][0] + ds[0], stress[i][1] + ds[1], stress[i][2] + ds[2]], stress_zz[i] + dzz)
        })
    }

    fn collect(&self, at: impl Fn(&Point) -> (Sym2, f64) + Sync + Send) -> SurfaceStress {
        let per: Vec<(Sym2, f64)> = self.points.par_iter().with_min_len(256).map(at).collect();
        let mut out = SurfaceStress::default();
        for (pt, (s, szz)) in self.points.iter().zip(per) {
            out.particle.push(pt.particle);
            out.point.push(pt.foot.point);
            out.normal.push(pt.foot.normal);
            out.stress.push(s);
            out.stress_zz.push(szz);
            out.von_mises.push(von_mises(s, szz));
            out.linear.push(pt.linear);
        }
        out
    }
}
