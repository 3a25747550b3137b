//! The `lifted` scheme: a symmetric Galerkin form on the clipped Voronoi cells of the body
//! particles, with the quadratic least-squares fit of each particle as the displacement of its
//! cell and a lifted reconstruction gradient (issue 13; research in
//! `scripts/research/issue13/subcell/REPORT2.md` § 4).
//!
//! **Cell polynomial.** With the LSMPS weights $\mathbf q_{ij}$ of [`crate::operators::quadratic`]
//! and $\mathbf b(\boldsymbol\delta) = (\delta_x, \delta_y, \delta_x^2/2, \delta_x\delta_y, \delta_y^2/2)$,
//! the displacement in the cell $\Omega_i$ is
//! $$ \mathbf u^i(\mathbf x_i + \boldsymbol\delta) = \mathbf U_i + \sum_j \mathbf b(\boldsymbol\delta)\cdot\mathbf q_{ij}\,(\mathbf U_j - \mathbf U_i), $$
//! exact for quadratic fields. Across a cell edge $\mathbf u^i$ and $\mathbf u^j$ differ.
//!
//! **Lifted gradient.** With $\mathbf p(\mathbf x) = (1, \delta_x/l_0, \delta_y/l_0)$ and the cell's
//! moment matrix $M_i = \int_{\Omega_i} \mathbf p\,\mathbf p^\top dA$,
//! $$ \tilde\nabla_c u_a(\mathbf x) = \partial_c u^i_a(\mathbf x) + \mathbf p(\mathbf x)^\top M_i^{-1}
//!    \oint_{\partial\Omega_i} \mathbf p\, n_c\, (\hat u_a - u^i_a)\, ds, $$
//! with the edge value $\hat{\mathbf u} = \tfrac12(\mathbf u^i + \mathbf u^j)$ on an edge shared with
//! cell $j$, $\hat{\mathbf u} = \mathbf u^i$ on a free or loaded edge, $\hat{\mathbf u} = \mathbf u^i - (\mathbf m\cdot\mathbf u^i)\,\mathbf m$ on a
//! symmetry plane of normal $\mathbf m$, and $\hat{\mathbf u} = \bar{\mathbf u}$ on a clamped or displaced
//! edge. The lifted gradient is exact for quadratic fields (every jump vanishes) and, summed
//! over the cells, satisfies the discrete divergence theorem (the edge terms telescope), so the
//! symmetric Galerkin form below passes the quadratic patch test. In each cell it is linear:
//! $\tilde\varepsilon(\mathbf x) = \sum_k p_k(\mathbf x)\, E_k \mathbf U$.
//!
//! **Mean dilatation (plane strain).** Incompressible creep would lock a form with several
//! strain points per particle, so in plane strain the in-plane trace is replaced by its cell
//! mean: $\bar\varepsilon = \tilde\varepsilon + \tfrac12(\bar\theta_i - \theta)(1, 1, 0)$,
//! $\theta = \tilde\varepsilon_{xx} + \tilde\varepsilon_{yy}$ (B-bar). Plane stress keeps $\tilde\varepsilon$.
//!
//! **Stiffness and loads.** With $b$ the thickness and $C$ in Voigt form,
//! $$ K = \sum_i b \int_{\Omega_i} B^\top C\, B\, dA = \sum_i \sum_{k,l} b\,(M_i)_{kl}\, E_k^\top C E_l, \qquad
//!    \mathbf f_I = b \int_{\Gamma_t} \Psi_I\, \bar{\mathbf t}\, ds, $$
//! exact because the strain is linear in each cell: only the cells' moments up to degree 2 and
//! the edge points of [`crate::cells`] enter. $K$ is symmetric positive definite (Cholesky).
//!
//! **Creep at strain points.** The creep state (creep strain, hardening variables) lives at
//! three strain points per cell, $\mathbf x_q = \mathbf x_i + l_0(\boldsymbol\mu + \sqrt2\,L\,\mathbf e_q)$ with
//! the cell's centroid $\boldsymbol\mu$ and covariance $L L^\top$ (in units of $l_0$), $\mathbf e_q$ three unit
//! vectors 120° apart and weights $w_q = b|\Omega_i|/3$: a rule exact for the cell's moments up
//! to degree 2, so $\sum_q w_q B(\mathbf x_q)^\top C B(\mathbf x_q) = K$ exactly. The creep pseudo-force
//! $\mathbf g = \sum_q w_q B(\mathbf x_q)^\top \sigma_{c,q}$ is then consistent with $K$ (C3), and a
//! creep strain that is linear in a cell is followed exactly. A state per particle is not
//! enough: it cannot follow the strain's variation inside a cell, and the march drifts
//! (REPORT2 § 6: +474 % with a constant, −282 % with a linear creep strain per particle, tube
//! 10 across, n = 1, 200 τ).
//!
//! **Particle values.** The strain, creep strain and so the stress of a particle (its output,
//! and the stress on the boundary when the particle lies on it) are recovered from the strain
//! points of its patch (the cells of the particles within 3.7 l0) by a least-squares
//! quadratic evaluated at $\mathbf x_i$ (superconvergent patch recovery), each point weighted by
//! its volume and a Gaussian of its distance (width 2.25 l0; [`recovery_weights`]). The cell's own linear
//! field evaluated at a boundary particle is an extrapolation: at a bore 20 spacings across it
//! is 1.5 % off Lamé's hoop stress, the recovery 0.39 % (docs/verification.md, "The lifted
//! scheme"). The march itself uses only the points' values.

use super::{Reduction, RowAccumulator, Scheme, SchemeInfo, SchemeInput, StrainPoints};
use crate::boundary::{BoundaryKind, Selection, Traction, TractionRule};
use crate::cells::{self, Across, Cells};
use crate::error::{Error, Result};
use crate::kernel::SchemeKind;
use crate::material::elastic::Elastic;
use crate::material::PlaneMode;
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::{GradientWeight, NeighborTable};
use crate::operators::quadratic::{self, Weights, DX, DXX, DXY, DY, DYY};
use crate::particles::{Kind, ParticleSet};
use rayon::prelude::*;

/// `lifted`: symmetric sub-cell Galerkin with the lifted gradient of the quadratic fit.
pub const INFO: SchemeInfo = SchemeInfo {
    kind: SchemeKind::Lifted,
    default_radius: 3.1,
    reduction: Reduction::Galerkin,
    gradient_weight: GradientWeight::W,
    traction_rows: false,
    lattice_only: false,
    one_ring: false,
    build: |input| Ok(Box::new(Lifted::new(input)?)),
};

/// The largest chord (in spacings) of the polylines that stand for curved boundary pieces.
const CHORD: f64 = 0.25;

/// What a boundary piece is for the lifting and the loads.
#[derive(Debug, Clone, Copy)]
enum Side<'c> {
    Free,
    Loaded(&'c Traction, &'c crate::geometry::Curve),
    Symmetry,
    Prescribed,
}

/// The strain operator of one cell: $\tilde\varepsilon(\mathbf x) = \sum_k p_k(\mathbf x) E_k U$
/// (engineering shear), on the cell's local columns.
#[derive(Debug, Clone, Default)]
struct CellOp {
    /// Local columns (particles), sorted.
    cols: Vec<u32>,
    /// $\hat B_r = \sum_k L_{kr} E_k$ with $b M = L L^\top$, then $C \hat B_r$: [r][s][2m].
    bhat: Vec<f64>,
    cbhat: Vec<f64>,
    /// $E_k$: [k][s][2m]; and the rotation rows $\omega_k$ of $\omega = \partial_y u_x - \partial_x u_y$: [k][2m].
    emat: Vec<f64>,
    wrot: Vec<f64>,
    /// The cell's three strain points: $\mathbf p$ there, and the weights $\alpha_q$ of the
    /// linear interpolation of point values to the particle.
    pts: [[f64; 3]; 3],
    alpha: [f64; 3],
}

impl CellOp {
    #[inline]
    fn m(&self) -> usize {
        self.cols.len()
    }
}

/// A point of the free or loaded boundary, with the shape row of its cell's fit there.
#[derive(Debug, Clone)]
struct SurfacePoint {
    x: Vec2,
    n: Vec2,
    /// Length weight times thickness (m²).
    w: f64,
    /// The range of its shape row in `Lifted::psi`.
    psi: std::ops::Range<usize>,
}

pub struct Lifted {
    cells: Vec<CellOp>,
    /// The strain points: three per body particle's cell (`first_point[i]..first_point[i+1]`).
    points: StrainPoints,
    first_point: Vec<u32>,
    /// The edge points of the free and loaded boundary, and their shape rows.
    surface: Vec<SurfacePoint>,
    psi: Vec<(u32, f64)>,
    /// For every particle: the (cell, local column) pairs it appears in.
    touching: Vec<Vec<(u32, u32)>>,
    /// Consistent traction forces at load factor 1 (MN).
    traction: Vec<Vec2>,
    /// For every particle: the patch-recovery weights (strain point, β) of its values
    /// (module docs, "Particle values").
    recovery: Vec<Vec<(u32, f64)>>,
}

/// The radius of the recovery patch (units of l0): the body particles within it lend their
/// strain points to the fit. With the Gaussian [`WIDTH`] and volume weights of
/// [`recovery_weights`] (docs/verification.md, "The lifted scheme", variant table): 3.7 l0
/// and 2.25 l0 bring the largest single bore particle of the Norton n = 5 tube (20 across) from
/// 1.52 % to 0.78 % off Bailey's stress, where wider patches (4.2–4.7 l0, widths 2–2.5 l0)
/// smooth the bore further but blur Kirsch's steep hole stress (0.0126–0.025 σ0 against 0.0132
/// at a/l0 = 20).
const PATCH: f64 = 3.7;

/// The width (units of l0) of the Gaussian weight of a strain point's distance in the
/// recovery fit.
const WIDTH: f64 = 2.25;

/// Voigt stiffness [[λ+2μ, λ, 0], [λ, λ+2μ, 0], [0, 0, μ]].
fn voigt(el: &Elastic) -> [[f64; 3]; 3] {
    let l2m = el.lambda + 2.0 * el.mu;
    [[l2m, el.lambda, 0.0], [el.lambda, l2m, 0.0], [0.0, 0.0, el.mu]]
}

/// A scalar row over a cell's local columns.
struct Local<'c> {
    cols: &'c [u32],
}

impl Local<'_> {
    #[inline]
    fn at(&self, p: u32) -> usize {
        self.cols.binary_search(&p).expect("every particle a cell's rows touch is one of its columns")
    }
}

impl Lifted {
    pub fn new(input: SchemeInput<'_>) -> Result<Self> {
        let SchemeInput { particles, table, elastic, body, .. } = input;
        let body = body.ok_or_else(|| Error::model("kernel.scheme", "lifted needs the body's shape and boundary conditions"))?;
        let body = crate::boundary::Body { shape: &body.shape, conditions: &body.conditions, thickness: body.thickness };
        let x = &particles.position;
        let n = particles.len();
        let l0 = particles.spacing;
        if body.conditions.iter().any(|c| matches!(c.on, Selection::Region(_))) {
            return Err(Error::model(
                "kernel.scheme",
                "lifted does not support region conditions (clamp or displacement on a region): use an edge condition or another scheme",
            ));
        }
        // The quadratic fit of every body particle.
        let fits: Vec<Vec<Weights>> = (0..n)
            .into_par_iter()
            .with_min_len(256)
            .map_init(Vec::new, |w, i| {
                if particles.kind[i] != Kind::Free {
                    return Ok(Vec::new());
                }
                let rc = quadratic::weights(x, table, i, w);
                if w.is_empty() {
                    return Err(Error::model(
                        "particles",
                        format!(
                            "lifted: the quadratic fit of particle {i} at ({:.6}, {:.6}) is degenerate (reciprocal condition {rc:.2e}): \
                             use a larger kernel.radius or another scheme",
                            x[i][0], x[i][1]
                        ),
                    ));
                }
                Ok(w.clone())
            })
            .collect::<Result<_>>()?;
        let cells = cells::build(particles, body.shape, CHORD * l0).map_err(|g| {
            Error::model(
                "particles",
                format!("lifted: no particle's cell reaches ({:.6}, {:.6}) (a gap in the particle set)", g.point[0], g.point[1]),
            )
        })?;
        let pieces = body.shape.boundary_pieces();
        let size = body.shape.bbox().size();
        let tol = 1e-9 * size[0].max(size[1]);
        let sides: Vec<Side> = pieces
            .iter()
            .map(|p| {
                let mid = p.point_at(0.5 * p.length());
                let cond = body.conditions.iter().find(|c| c.curve().is_some_and(|cv| cv.distance(mid) <= tol && cv.covers(mid, tol)));
                match cond.map(|c| (&c.kind, c.curve())) {
                    None => Side::Free,
                    Some((BoundaryKind::Traction(t), Some(cv))) => Side::Loaded(t, cv),
                    Some((BoundaryKind::Symmetry, _)) => Side::Symmetry,
                    Some((BoundaryKind::Clamp | BoundaryKind::Displacement(_), _)) => Side::Prescribed,
                    Some(_) => Side::Free,
                }
            })
            .collect();
        let ctx = Ctx { particles, table, fits: &fits, cells: &cells, sides: &sides, elastic, thickness: body.thickness };
        let built: Vec<Built> = (0..n)
            .into_par_iter()
            .with_min_len(64)
            .map(|i| if particles.kind[i] == Kind::Free { ctx.cell(i).and_then(|c| ctx.finish(i, c)) } else { Ok(Built::default()) })
            .collect::<Result<_>>()?;
        let mut traction = vec![[0.0; 2]; n];
        let mut touching: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        let mut ops = Vec::with_capacity(n);
        let (mut surface, mut psi) = (Vec::new(), Vec::new());
        let nq: usize = built.iter().map(|b| b.points.len()).sum();
        let mut points = StrainPoints { owner: Vec::with_capacity(nq), position: Vec::with_capacity(nq), weight: Vec::with_capacity(nq) };
        let mut first_point = Vec::with_capacity(n + 1);
        for (i, Built { op, loads, surface: pts, points: qs }) in built.into_iter().enumerate() {
            first_point.push(points.owner.len() as u32);
            for (xq, wq) in qs {
                points.owner.push(i as u32);
                points.position.push(xq);
                points.weight.push(wq);
            }
            for (p, f) in loads {
                traction[p as usize] = math::add(traction[p as usize], f);
            }
            for (mut sp, rows) in pts {
                let start = psi.len();
                psi.extend(rows);
                sp.psi = start..psi.len();
                surface.push(sp);
            }
            for (k, &c) in op.cols.iter().enumerate() {
                touching[c as usize].push((i as u32, k as u32));
            }
            ops.push(op);
        }
        first_point.push(points.owner.len() as u32);
        for t in &mut touching {
            t.shrink_to_fit();
        }
        let recovery = (0..n)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                if particles.kind[i] == Kind::Free {
                    recovery_weights(particles, table, &points, &first_point, &ops[i], i)
                } else {
                    Vec::new()
                }
            })
            .collect();
        Ok(Lifted { cells: ops, points, first_point, surface, psi, touching, traction, recovery })
    }
}

/// One built cell: its operator, its consistent traction forces, its surface points.
#[derive(Default)]
struct Built {
    op: CellOp,
    loads: Vec<(u32, Vec2)>,
    surface: Vec<(SurfacePoint, Vec<(u32, f64)>)>,
    /// The strain points (position, weight m³).
    points: Vec<(Vec2, f64)>,
}

/// A cell before its factors: its columns, strain rows $E_k$ [k][s][2m], rotation rows
/// $\omega_k$ [k][2m], its moments, loads and surface points.
struct Stage1 {
    cols: Vec<u32>,
    emat: Vec<f64>,
    wrot: Vec<f64>,
    mm: nalgebra::Matrix3<f64>,
    loads: Vec<(u32, Vec2)>,
    surface: Vec<(SurfacePoint, Vec<(u32, f64)>)>,
}

/// What building one cell reads.
struct Ctx<'c> {
    particles: &'c ParticleSet,
    table: &'c NeighborTable,
    fits: &'c [Vec<Weights>],
    cells: &'c Cells,
    sides: &'c [Side<'c>],
    elastic: Elastic,
    thickness: f64,
}

impl Ctx<'_> {
    /// The fit polynomial's shape row of cell k at `y`: (particle, value).
    fn psi(&self, k: usize, y: Vec2, out: &mut Vec<(u32, f64)>) {
        out.clear();
        let d = math::sub(y, self.particles.position[k]);
        let b = [d[0], d[1], 0.5 * d[0] * d[0], d[0] * d[1], 0.5 * d[1] * d[1]];
        let mut own = 1.0;
        for (q, &j) in self.fits[k].iter().zip(self.table.of(k)) {
            let c: f64 = (0..5).map(|m| b[m] * q[m]).sum();
            own -= c;
            out.push((j, c));
        }
        out.push((k as u32, own));
    }

    /// The traction of a loaded piece at `y` with outward normal `nrm` (MPa, at factor 1).
    fn traction(&self, t: &Traction, curve: &crate::geometry::Curve, y: Vec2, nrm: Vec2) -> Vec2 {
        match t {
            Traction::Uniform(v) => *v,
            Traction::Normal(p) => math::scale(nrm, *p),
            Traction::Parabolic { resultant } => {
                let l = curve.length();
                let s = curve.project(y).s.clamp(0.0, l);
                math::scale(*resultant, 6.0 * s * (l - s) / (l * l * l * self.thickness))
            }
        }
    }

    /// The prescribed displacement at the point `y` of a clamped or displaced edge, as weights
    /// over the ghost particles near it: their least-squares quadratic fit (weight
    /// $w = r_e/r - 1$), exact for every quadratic ghost field (a uniform one in a scene; a
    /// manufactured one in a test); a linear fit where the quadratic one is degenerate.
    fn ghost_fit(&self, i: usize, y: Vec2) -> Result<Vec<(u32, f64)>> {
        let p = self.particles;
        let re = self.table.re;
        let ghosts: Vec<u32> = self.table.of(i).iter().copied().filter(|&j| p.kind[j as usize] == Kind::Fixed).collect();
        let basis = |j: u32| {
            let d = math::sub(p.position[j as usize], y);
            let (a, b) = (d[0] / re, d[1] / re);
            [1.0, a, b, a * a, a * b, b * b]
        };
        let wt = |j: u32| {
            let r = math::norm(math::sub(p.position[j as usize], y));
            (re / r.max(1e-12 * re) - 1.0).max(0.0)
        };
        for size in [6usize, 3] {
            let mut m = nalgebra::DMatrix::<f64>::zeros(size, size);
            for &j in &ghosts {
                let b = basis(j);
                let w = wt(j);
                for r in 0..size {
                    for c in 0..size {
                        m[(r, c)] += w * b[r] * b[c];
                    }
                }
            }
            let eig = m.clone().symmetric_eigen();
            let (lo, hi) = eig.eigenvalues.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l.abs())));
            if !(hi > 0.0 && lo / hi >= quadratic::MIN_RCOND) {
                continue;
            }
            let Some(chol) = m.cholesky() else { continue };
            let e0 = chol.solve(&nalgebra::DVector::from_fn(size, |r, _| if r == 0 { 1.0 } else { 0.0 }));
            return Ok(ghosts
                .iter()
                .map(|&j| {
                    let b = basis(j);
                    (j, wt(j) * (0..size).map(|r| e0[r] * b[r]).sum::<f64>())
                })
                .filter(|c| c.1 != 0.0)
                .collect());
        }
        Err(Error::model(
            "boundary",
            format!("lifted: too few ghost particles near the prescribed edge at ({:.6}, {:.6}) (particle {i})", y[0], y[1]),
        ))
    }

    /// The strain operator of cell i and its consistent traction forces.
    fn cell(&self, i: usize) -> Result<Stage1> {
        let p = self.particles;
        let x = &p.position;
        let h = p.spacing;
        let xi = x[i];
        let edges = &self.cells.edges[self.cells.edge_points(i)];
        // Local columns: the own stencil, the stencils across every shared edge, and the
        // prescribed particles that carry the value of a clamped or displaced edge.
        let mut cols: Vec<u32> = std::iter::once(i as u32).chain(self.table.of(i).iter().copied()).collect();
        let mut ghost_of: Vec<Vec<(u32, f64)>> = vec![Vec::new(); edges.len()];
        for (g, e) in edges.iter().enumerate() {
            match e.across {
                Across::Cell(j) => {
                    cols.push(j);
                    cols.extend_from_slice(self.table.of(j as usize));
                }
                Across::Boundary(k) => {
                    if let Side::Prescribed = self.sides[k as usize] {
                        let w = self.ghost_fit(i, e.x)?;
                        cols.extend(w.iter().map(|c| c.0));
                        ghost_of[g] = w;
                    }
                }
            }
        }
        cols.sort_unstable();
        cols.dedup();
        // The list grew with a stencil per edge point (8 pushes of a stencil in an interior
        // square cell): keep its length only, as the cell keeps it (the memory model of
        // `check` counts 4 m bytes).
        cols.shrink_to_fit();
        let m = cols.len();
        let nd = 2 * m;
        let loc = Local { cols: &cols };
        // Moments of the cell in p = (1, δx/h, δy/h) (area, m²).
        let mut mm = nalgebra::Matrix3::<f64>::zeros();
        for q in self.cells.volume_points(i) {
            let d = math::sub(self.cells.qx[q], xi);
            let pv = nalgebra::Vector3::new(1.0, d[0] / h, d[1] / h);
            mm += pv * pv.transpose() * self.cells.qw[q];
        }
        let minv = mm.try_inverse().ok_or_else(|| {
            Error::model("particles", format!("lifted: the cell of particle {i} at ({:.6}, {:.6}) is degenerate", xi[0], xi[1]))
        })?;
        // D[a][c][k]: rows over 2m of ∂_c u_a, coefficient k of p.
        let mut dmat = vec![0.0; 2 * 2 * 3 * nd];
        let at = |a: usize, c: usize, k: usize| ((a * 2 + c) * 3 + k) * nd;
        // The gradient of u^i: ∂x Ψ = q_x + δx q_xx + δy q_xy, ∂y Ψ = q_y + δx q_xy + δy q_yy.
        let li = loc.at(i as u32);
        for (q, &j) in self.fits[i].iter().zip(self.table.of(i)) {
            let lj = loc.at(j);
            let gx = [q[DX], h * q[DXX], h * q[DXY]];
            let gy = [q[DY], h * q[DXY], h * q[DYY]];
            for a in 0..2 {
                for k in 0..3 {
                    dmat[at(a, 0, k) + 2 * lj + a] += gx[k];
                    dmat[at(a, 0, k) + 2 * li + a] -= gx[k];
                    dmat[at(a, 1, k) + 2 * lj + a] += gy[k];
                    dmat[at(a, 1, k) + 2 * li + a] -= gy[k];
                }
            }
        }
        // The lifting of the jumps and the consistent loads.
        let mut loads: Vec<(u32, Vec2)> = Vec::new();
        let mut surface = Vec::new();
        let (mut pi, mut pj) = (Vec::new(), Vec::new());
        for (g, e) in edges.iter().enumerate() {
            let d = math::sub(e.x, xi);
            let pg = minv * nalgebra::Vector3::new(1.0, d[0] / h, d[1] / h);
            // jump[a] as rows over 2m.
            let mut add_jump = |a: usize, col: usize, v: f64| {
                for c in 0..2 {
                    let f = e.w * e.n[c] * v;
                    for k in 0..3 {
                        dmat[at(a, c, k) + col] += f * pg[k];
                    }
                }
            };
            match e.across {
                Across::Cell(j) => {
                    self.psi(i, e.x, &mut pi);
                    self.psi(j as usize, e.x, &mut pj);
                    for a in 0..2 {
                        for &(l, v) in &pj {
                            add_jump(a, 2 * loc.at(l) + a, 0.5 * v);
                        }
                        for &(l, v) in &pi {
                            add_jump(a, 2 * loc.at(l) + a, -0.5 * v);
                        }
                    }
                }
                Across::Boundary(k) => match self.sides[k as usize] {
                    Side::Free => {
                        self.psi(i, e.x, &mut pi);
                        surface.push((SurfacePoint { x: e.x, n: e.n, w: self.thickness * e.w, psi: 0..0 }, pi.clone()));
                    }
                    Side::Loaded(t, curve) => {
                        let tv = self.traction(t, curve, e.x, e.n);
                        self.psi(i, e.x, &mut pi);
                        for &(l, v) in &pi {
                            loads.push((l, math::scale(tv, self.thickness * e.w * v)));
                        }
                        surface.push((SurfacePoint { x: e.x, n: e.n, w: self.thickness * e.w, psi: 0..0 }, pi.clone()));
                    }
                    Side::Symmetry => {
                        // û − u^i = −(m·u^i) m.
                        self.psi(i, e.x, &mut pi);
                        let mn = e.n;
                        for a in 0..2 {
                            for &(l, v) in &pi {
                                for b in 0..2 {
                                    add_jump(a, 2 * loc.at(l) + b, -mn[a] * mn[b] * v);
                                }
                            }
                        }
                    }
                    Side::Prescribed => {
                        self.psi(i, e.x, &mut pi);
                        for a in 0..2 {
                            for &(gp, v) in &ghost_of[g] {
                                add_jump(a, 2 * loc.at(gp) + a, v);
                            }
                            for &(l, v) in &pi {
                                add_jump(a, 2 * loc.at(l) + a, -v);
                            }
                        }
                    }
                },
            }
        }
        // Engineering strain rows E[k][s] (s: xx, yy, γxy).
        let mut emat = vec![0.0; 3 * 3 * nd];
        let ei = |k: usize, s: usize| (k * 3 + s) * nd;
        for k in 0..3 {
            for col in 0..nd {
                emat[ei(k, 0) + col] = dmat[at(0, 0, k) + col];
                emat[ei(k, 1) + col] = dmat[at(1, 1, k) + col];
                emat[ei(k, 2) + col] = dmat[at(0, 1, k) + col] + dmat[at(1, 0, k) + col];
            }
        }
        let mut wrot = vec![0.0; 3 * nd];
        for k in 0..3 {
            for col in 0..nd {
                wrot[k * nd + col] = dmat[at(0, 1, k) + col] - dmat[at(1, 0, k) + col];
            }
        }
        Ok(Stage1 { cols, emat, wrot, mm, loads, surface })
    }

    /// Completes cell i: in plane strain the B-bar dilatation (module docs), then the factors
    /// of the stiffness and the strain points.
    fn finish(&self, i: usize, c: Stage1) -> Result<Built> {
        let p = self.particles;
        let h = p.spacing;
        let xi = p.position[i];
        let Stage1 { cols, mut emat, wrot, mm, loads, surface } = c;
        let nd = 2 * cols.len();
        let ei = |k: usize, s: usize| (k * 3 + s) * nd;
        if self.elastic.plane == PlaneMode::Strain {
            // B-bar: the in-plane trace replaced by its cell mean.
            let area = mm[(0, 0)];
            let pbar = [1.0, mm[(0, 1)] / area, mm[(0, 2)] / area];
            for col in 0..nd {
                let th: [f64; 3] = std::array::from_fn(|k| emat[ei(k, 0) + col] + emat[ei(k, 1) + col]);
                let mean = pbar[0] * th[0] + pbar[1] * th[1] + pbar[2] * th[2];
                for s in 0..2 {
                    emat[ei(0, s) + col] += 0.5 * (mean - th[0]);
                    emat[ei(1, s) + col] -= 0.5 * th[1];
                    emat[ei(2, s) + col] -= 0.5 * th[2];
                }
            }
        }
        let b = self.thickness;
        let chol = (mm * b).cholesky().ok_or_else(|| {
            Error::model("particles", format!("lifted: the cell of particle {i} at ({:.6}, {:.6}) is degenerate", xi[0], xi[1]))
        })?;
        let l = chol.l();
        let cv = voigt(&self.elastic);
        let mut bhat = vec![0.0; 9 * nd];
        let mut cbhat = vec![0.0; 9 * nd];
        for r in 0..3 {
            for s in 0..3 {
                let row = &mut bhat[(r * 3 + s) * nd..(r * 3 + s + 1) * nd];
                for k in r..3 {
                    let f = l[(k, r)];
                    if f != 0.0 {
                        for (o, v) in row.iter_mut().zip(&emat[ei(k, s)..ei(k, s) + nd]) {
                            *o += f * v;
                        }
                    }
                }
            }
            for s in 0..3 {
                for t in 0..3 {
                    let c = cv[s][t];
                    if c != 0.0 {
                        for col in 0..nd {
                            cbhat[(r * 3 + s) * nd + col] += c * bhat[(r * 3 + t) * nd + col];
                        }
                    }
                }
            }
        }
        // Three strain points exact for the cell's moments up to degree 2: with the mean μ
        // and covariance Σ = L Lᵀ of the cell (in p coordinates), z_q = μ + √2 L e_q, e_q three
        // unit vectors 120° apart, weights b|Ω_i|/3 (Σ_q e_q = 0, Σ_q e_q e_qᵀ = 3/2 I).
        let area = mm[(0, 0)];
        let mu = [mm[(0, 1)] / area, mm[(0, 2)] / area];
        let cov = nalgebra::Matrix2::new(
            mm[(1, 1)] / area - mu[0] * mu[0],
            mm[(1, 2)] / area - mu[0] * mu[1],
            mm[(1, 2)] / area - mu[0] * mu[1],
            mm[(2, 2)] / area - mu[1] * mu[1],
        );
        let lc = cov.cholesky().ok_or_else(|| {
            Error::model("particles", format!("lifted: the cell of particle {i} at ({:.6}, {:.6}) is degenerate", xi[0], xi[1]))
        })?;
        let lc = lc.l();
        let mut pts = [[0.0; 3]; 3];
        let mut points = Vec::with_capacity(3);
        for (q, pt) in pts.iter_mut().enumerate() {
            let ang = std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * q as f64 / 3.0;
            let e = [std::f64::consts::SQRT_2 * ang.cos(), std::f64::consts::SQRT_2 * ang.sin()];
            let z = [mu[0] + lc[(0, 0)] * e[0], mu[1] + lc[(1, 0)] * e[0] + lc[(1, 1)] * e[1]];
            *pt = [1.0, z[0], z[1]];
            points.push(([xi[0] + h * z[0], xi[1] + h * z[1]], b * area / 3.0));
        }
        let pmat = nalgebra::Matrix3::from_fn(|r, c| pts[r][c]);
        let pinv = pmat.try_inverse().ok_or_else(|| {
            Error::model("particles", format!("lifted: the cell of particle {i} at ({:.6}, {:.6}) is degenerate", xi[0], xi[1]))
        })?;
        // f(x_i) = c_0 with P c = f: α_q = (P⁻¹)_{0q}.
        let alpha = [pinv[(0, 0)], pinv[(0, 1)], pinv[(0, 2)]];
        Ok(Built { op: CellOp { cols, bhat, cbhat, emat, wrot, pts, alpha }, loads, surface, points })
    }
}

impl Lifted {
    /// The consistent load $b\int_{\Gamma} \Psi_I\,\bar{\mathbf t}\,ds$ (MN) of a traction field
    /// `t(x, n)` (MPa) on the free and loaded boundary, by particle (`n` particles): what a
    /// manufactured solution's tractions load the body with.
    pub fn load_of(&self, n: usize, t: impl Fn(Vec2, Vec2) -> Vec2) -> Vec<Vec2> {
        let mut f = vec![[0.0; 2]; n];
        for sp in &self.surface {
            let tv = t(sp.x, sp.n);
            for &(l, v) in &self.psi[sp.psi.clone()] {
                f[l as usize] = math::add(f[l as usize], math::scale(tv, sp.w * v));
            }
        }
        f
    }

    /// (ε_xx, ε_yy, γ_xy, ω) at every strain point for displacements `u` (ω, the rotation
    /// ∂y u_x − ∂x u_y, only with `rotation`, else 0).
    fn at_points(&self, u: &[Vec2], rotation: bool) -> Vec<[f64; 4]> {
        let per: Vec<[[f64; 4]; 3]> = self
            .cells
            .par_iter()
            .with_min_len(256)
            .filter(|op| !op.cols.is_empty())
            .map(|op| {
                let nd = 2 * op.m();
                let ul: Vec<f64> = op.cols.iter().flat_map(|&c| u[c as usize]).collect();
                let dot = |row: &[f64]| -> f64 { row.iter().zip(&ul).map(|(a, b)| a * b).sum() };
                // E_k u (engineering shear) and ω_k u for k = 0, 1, 2.
                let eu: [[f64; 4]; 3] = std::array::from_fn(|k| {
                    let e = |s: usize| dot(&op.emat[(k * 3 + s) * nd..(k * 3 + s + 1) * nd]);
                    [e(0), e(1), e(2), if rotation { dot(&op.wrot[k * nd..(k + 1) * nd]) } else { 0.0 }]
                });
                std::array::from_fn(|q| {
                    let p = op.pts[q];
                    std::array::from_fn(|s| p[0] * eu[0][s] + p[1] * eu[1][s] + p[2] * eu[2][s])
                })
            })
            .collect();
        per.into_iter().flatten().collect()
    }

    /// Values at the strain points carried to every particle by its recovery weights (zero
    /// at particles that are not in the body).
    fn recover<T: Copy + Send + Sync>(&self, v: &[T], zero: T, add: impl Fn(T, f64, &T) -> T + Sync) -> Vec<T> {
        self.recovery.par_iter().with_min_len(256).map(|w| w.iter().fold(zero, |acc, &(q, b)| add(acc, b, &v[q as usize]))).collect()
    }
}

/// The patch-recovery weights of body particle i: the weighted least-squares quadratic
/// $\hat v(\mathbf x) = \sum_{|\alpha| \le 2} c_\alpha\,((\mathbf x - \mathbf x_i)/l_0)^\alpha$ through the values
/// $v_q$ at the strain points of the cells of the body particles within [`PATCH`] l0 of
/// $\mathbf x_i$ (i's own among them), evaluated at $\mathbf x_i$:
/// $$ \min_c \sum_q \omega_q \big(\hat v(\mathbf x_q) - v_q\big)^2, \qquad
///    \omega_q = w_q\, e^{-(d_q / \rho)^2}, \qquad d_q = |\mathbf x_q - \mathbf x_i| / l_0, $$
/// with $w_q$ the point's volume and $\rho$ = [`WIDTH`], so that
/// $\hat v(\mathbf x_i) = c_0 = \sum_q \beta_q v_q$, $\beta_q = \omega_q\, e_0^\top (A^\top \Omega A)^{-1} \mathbf a_q$
/// ($\mathbf a_q$ the monomials at $\mathbf x_q$). It is exact for quadratic fields whatever the
/// weights (superconvergent patch recovery, Zienkiewicz & Zhu 1992). The weights are what
/// makes the value at a boundary particle, an extrapolation from a one-sided patch, smooth
/// along the boundary: the strain points of the clipped boundary cells scatter by ±2–3 %
/// about the exact stress (their cells' linear fields have wrong slopes where the lattice
/// meets an arc), and the volume weight keeps the many small boundary cells from dominating
/// the fit while the Gaussian lets a wider patch average them without the bias of its far
/// points. Where the patch cannot carry a quadratic (fewer than 12 points, or a reciprocal
/// condition of $A^\top \Omega A$ below 1e-10) the cell's own linear interpolation is used.
fn recovery_weights(
    particles: &ParticleSet,
    table: &NeighborTable,
    points: &StrainPoints,
    first: &[u32],
    op: &CellOp,
    i: usize,
) -> Vec<(u32, f64)> {
    let x = &particles.position;
    let h = particles.spacing;
    let own = first[i]..first[i + 1];
    let linear = || own.clone().zip(op.alpha).collect::<Vec<_>>();
    // The body particles within PATCH l0 of i, reached through the neighbour table (the patch
    // is wider than the kernel), in ascending order.
    let within = |j: usize| particles.kind[j] == Kind::Free && math::norm(math::sub(x[j], x[i])) <= PATCH * h;
    let mut seen = std::collections::BTreeSet::from([i as u32]);
    let mut frontier = vec![i as u32];
    while let Some(k) = frontier.pop() {
        for &j in table.of(k as usize) {
            if within(j as usize) && seen.insert(j) {
                frontier.push(j);
            }
        }
    }
    let mut patch: Vec<u32> = own.clone().collect();
    for &j in &seen {
        if j as usize != i {
            patch.extend(first[j as usize]..first[j as usize + 1]);
        }
    }
    if patch.len() < 12 {
        return linear();
    }
    let basis = |q: u32| {
        let d = math::sub(points.position[q as usize], x[i]);
        let (a, b) = (d[0] / h, d[1] / h);
        nalgebra::Vector6::new(1.0, a, b, a * a, a * b, b * b)
    };
    // ω_q, the volumes relative to those of i's own points (the fit does not depend on their scale).
    let scale = 1.0 / (points.weight[own.start as usize].max(f64::MIN_POSITIVE));
    let weight = |q: u32| {
        let d = math::norm(math::sub(points.position[q as usize], x[i])) / (WIDTH * h);
        points.weight[q as usize] * scale * (-d * d).exp()
    };
    let mut ata = nalgebra::Matrix6::<f64>::zeros();
    for &q in &patch {
        let r = basis(q);
        ata += r * r.transpose() * weight(q);
    }
    let Some(inv) = ata.try_inverse() else { return linear() };
    let rcond = 1.0 / (ata.norm() * inv.norm());
    if !(rcond > 1e-10) {
        return linear();
    }
    let e0 = inv.row(0).transpose();
    patch.into_iter().map(|q| (q, e0.dot(&basis(q)) * weight(q))).collect()
}

impl Scheme for Lifted {
    fn kind(&self) -> SchemeKind {
        SchemeKind::Lifted
    }
    fn traction_rule(&self) -> TractionRule {
        TractionRule::OuterRow
    }

    fn row(&self, p: usize, acc: &mut RowAccumulator, out: &mut Vec<(u32, Mat2)>) {
        for &(c, k) in &self.touching[p] {
            let op = &self.cells[c as usize];
            let nd = 2 * op.m();
            let k = k as usize;
            for (l, &col) in op.cols.iter().enumerate() {
                let mut blk = [[0.0; 2]; 2];
                for r in 0..3 {
                    for s in 0..3 {
                        let bt = &op.bhat[(r * 3 + s) * nd..];
                        let cb = &op.cbhat[(r * 3 + s) * nd..];
                        for a in 0..2 {
                            let bv = bt[2 * k + a];
                            if bv != 0.0 {
                                blk[a][0] += bv * cb[2 * l];
                                blk[a][1] += bv * cb[2 * l + 1];
                            }
                        }
                    }
                }
                acc.add(col, &blk);
            }
        }
        acc.drain_into(out);
    }

    /// $\mathbf g_p = \sum_q w_q B(\mathbf x_q)_p^\top \sigma_{c,q}$ over the strain points of the cells
    /// that touch p (`sigma_c` by strain point).
    fn creep_force(&self, p: usize, sigma_c: &[Sym2]) -> Vec2 {
        let mut f = [0.0; 2];
        for &(c, k) in &self.touching[p] {
            let op = &self.cells[c as usize];
            let nd = 2 * op.m();
            let q0 = self.first_point[c as usize] as usize;
            for (q, pq) in op.pts.iter().enumerate() {
                let s = sigma_c[q0 + q];
                let w = self.points.weight[q0 + q];
                for a in 0..2 {
                    let col = 2 * k as usize + a;
                    for (kk, &pk) in pq.iter().enumerate() {
                        let e = &op.emat[kk * 3 * nd..];
                        f[a] += w * pk * (e[col] * s[0] + e[nd + col] * s[1] + e[2 * nd + col] * s[2]);
                    }
                }
            }
        }
        f
    }

    /// The same sums as [`Lifted::creep_force`], contracted once per cell first:
    /// $v_k = \sum_q w_q\,p_k(\mathbf x_q)\,\boldsymbol\sigma_{c,q}$, then
    /// $f_{p} \mathrel{+}= \sum_k E_k^\top v_k$ over the cells that touch p (a third of the
    /// products, and the stresses read once).
    fn creep_forces(&self, n: usize, sigma_c: &[Sym2]) -> Vec<Vec2> {
        // Per cell: v_k, then its local force vector Σ_k E_kᵀ v_k over the cell's columns
        // (the rows of E_k read in order), gathered by particle in a fixed order.
        let local: Vec<Vec<f64>> = (0..self.cells.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|c| {
                let op = &self.cells[c];
                if op.cols.is_empty() {
                    return Vec::new();
                }
                let nd = 2 * op.m();
                let q0 = self.first_point[c] as usize;
                let mut v = [[0.0; 3]; 3];
                for (q, pq) in op.pts.iter().enumerate() {
                    let (s, w) = (sigma_c[q0 + q], self.points.weight[q0 + q]);
                    for (vk, &pk) in v.iter_mut().zip(pq) {
                        for (a, &sa) in vk.iter_mut().zip(&s) {
                            *a += w * pk * sa;
                        }
                    }
                }
                let mut out = vec![0.0; nd];
                for (kk, vk) in v.iter().enumerate() {
                    for (s, &vs) in vk.iter().enumerate() {
                        let row = &op.emat[(kk * 3 + s) * nd..(kk * 3 + s + 1) * nd];
                        for (o, &e) in out.iter_mut().zip(row) {
                            *o += e * vs;
                        }
                    }
                }
                out
            })
            .collect();
        (0..n)
            .into_par_iter()
            .with_min_len(256)
            .map(|p| {
                let mut f = [0.0; 2];
                for &(c, k) in self.touching.get(p).map(Vec::as_slice).unwrap_or(&[]) {
                    let l = &local[c as usize];
                    f[0] += l[2 * k as usize];
                    f[1] += l[2 * k as usize + 1];
                }
                f
            })
            .collect()
    }

    fn strain_points(&self) -> Option<&StrainPoints> {
        Some(&self.points)
    }

    fn point_strains(&self, u: &[Vec2]) -> Vec<Sym2> {
        self.at_points(u, false).into_iter().map(|v| [v[0], v[1], 0.5 * v[2]]).collect()
    }

    fn to_particles(&self, v: &[Sym2]) -> Vec<Sym2> {
        self.recover(v, [0.0; 3], |acc, w, x| std::array::from_fn(|s| acc[s] + w * x[s]))
    }

    /// ∇U at every body particle: the patch recovery of the gradients at the strain points
    /// (the B-bar strain and the rotation of each cell's fit there), so that the particle's
    /// stress is the recovery of the points' stresses.
    fn gradients(&self, u: &[Vec2]) -> Option<Vec<Mat2>> {
        // ε_xy = γ/2, ω = ∂y u_x − ∂x u_y.
        let at_points: Vec<Mat2> =
            self.at_points(u, true).into_iter().map(|v| [[v[0], 0.5 * (v[2] + v[3])], [0.5 * (v[2] - v[3]), v[1]]]).collect();
        Some(self.recover(&at_points, math::ZERO, |acc, w, g| math::mat_add(&acc, &math::mat_scale(g, w))))
    }

    fn traction_forces(&self) -> Option<&[Vec2]> {
        Some(&self.traction)
    }
}

#[cfg(test)]
mod tests {}
