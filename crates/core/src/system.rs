//! The discrete elastic system: unknowns, assembly of a scheme's rows into the reduced
//! matrix, the load vectors, the factorisation, and the recovery of U, R, D, strain and
//! stress at every particle.
//!
//! **Unknowns.** Every particle's displacement is an affine function of the unknowns x:
//! $\mathbf{U}_p = T_p\, \mathbf{x}_{[p]} + \lambda\, \mathbf{b}_p$, with λ the load factor.
//! A body particle has two unknowns ($T_p = I$), or one on a symmetry plane
//! ($T_p = $ the plane's tangent); a ghost has none ($\mathbf{b}_p$ its prescribed
//! displacement); a mirror particle with reflection $S_p$ of partner q has
//! $T_p = S_p T_q$, $\mathbf{b}_p = S_p \mathbf{b}_q$.
//!
//! **Reduction.** For collocation schemes the reduced equations are $T_i^\top$ times the
//! equations of the body particles i; for the energy scheme the rows of mirror particles
//! fold into their partners ($T^\top K T$, which keeps the matrix symmetric).

use rayon::prelude::*;

use crate::amg::{Amg, AmgParams, AmgPreconditioner};

use crate::error::{Error, Result};
use crate::fields::{CreepStrains, Fields, SolverStats};
use crate::material::elastic::{von_mises, Elastic};
use crate::math::{self, Mat2, Sym2, Vec2};
use crate::neighbors::GradientWeight;
use crate::neighbors::NeighborTable;
use crate::operators::{displacement_gradients, div_rot, strain};
use crate::particles::{Kind, ParticleSet};
use crate::schemes::{Reduction, RowAccumulator, Scheme};
use crate::solve::{bicgstab, cg, relative_residual, Csr, Factorization, Ilu0, LinearMethod, PreconditionerKind, SolverSpec};

/// How every particle's displacement depends on the unknowns.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    pub ndof: usize,
    /// First unknown of particle p (meaningful when `count[p] > 0`).
    pub first: Vec<u32>,
    /// Number of unknowns of particle p: 0, 1 or 2.
    pub count: Vec<u8>,
    /// The columns of T_p (the first `count[p]` are used).
    pub basis: Vec<Mat2>,
    /// b_p at load factor 1 (m).
    pub offset: Vec<Vec2>,
    /// For every particle that owns unknowns: the particles whose rows fold into them (itself
    /// first, then its mirrors in index order; mirrors only for the Galerkin reduction).
    pub sources: Vec<Vec<u32>>,
}

impl DofMap {
    /// Builds the map from the particle kinds, rollers and mirrors; `prescribed[p]` is the
    /// displacement of fixed particle p at load factor 1.
    pub fn new(particles: &ParticleSet, prescribed: &[Vec2], reduction: Reduction) -> DofMap {
        let n = particles.len();
        let mut first = vec![0u32; n];
        let mut count = vec![0u8; n];
        let mut basis = vec![math::ZERO; n];
        let mut offset = vec![[0.0; 2]; n];
        let mut ndof = 0u32;
        for p in 0..n {
            match particles.kind[p] {
                Kind::Free => {
                    first[p] = ndof;
                    let nr = particles.roller[p];
                    if nr != [0.0, 0.0] {
                        count[p] = 1;
                        basis[p] = [[-nr[1], 0.0], [nr[0], 0.0]];
                        ndof += 1;
                    } else {
                        count[p] = 2;
                        basis[p] = math::IDENTITY;
                        ndof += 2;
                    }
                }
                Kind::Fixed => offset[p] = prescribed[p],
                Kind::Mirror => {}
            }
        }
        let mut sources: Vec<Vec<u32>> = (0..n).map(|p| if count[p] > 0 { vec![p as u32] } else { Vec::new() }).collect();
        for p in 0..n {
            if particles.kind[p] != Kind::Mirror {
                continue;
            }
            let q = particles.partner[p] as usize;
            let s = &particles.reflection[p];
            first[p] = first[q];
            count[p] = count[q];
            basis[p] = math::mat_mul(s, &basis[q]);
            offset[p] = math::mat_vec(s, offset[q]);
            if reduction == Reduction::Galerkin && count[q] > 0 {
                sources[q].push(p as u32);
            }
        }
        DofMap { ndof: ndof as usize, first, count, basis, offset, sources }
    }

    /// U of every particle for unknowns x and load factor λ.
    pub fn expand(&self, x: &[f64], lambda: f64) -> Vec<Vec2> {
        (0..self.first.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|p| {
                let t = &self.basis[p];
                let f = self.first[p] as usize;
                let mut u = math::scale(self.offset[p], lambda);
                for c in 0..self.count[p] as usize {
                    u[0] += t[0][c] * x[f + c];
                    u[1] += t[1][c] * x[f + c];
                }
                u
            })
            .collect()
    }

    /// Reduces per-particle forces (of the row particles) to the unknowns: Σ T_rᵀ f_r.
    pub fn reduce(&self, f: impl Fn(usize) -> Vec2 + Sync) -> Vec<f64> {
        let mut out = vec![0.0; self.ndof];
        let parts: Vec<(usize, [f64; 2], u8)> = (0..self.first.len())
            .into_par_iter()
            .with_min_len(1024)
            .filter(|&q| self.count[q] > 0 && self.sources[q].first() == Some(&(q as u32)))
            .map(|q| {
                let mut acc = [0.0; 2];
                for &r in &self.sources[q] {
                    let v = f(r as usize);
                    let t = &self.basis[r as usize];
                    for c in 0..self.count[q] as usize {
                        acc[c] += t[0][c] * v[0] + t[1][c] * v[1];
                    }
                }
                (self.first[q] as usize, acc, self.count[q])
            })
            .collect();
        for (f0, acc, c) in parts {
            out[f0..f0 + c as usize].copy_from_slice(&acc[..c as usize]);
        }
        out
    }

    /// Checks that the constraints remove every rigid motion; the error says which motion
    /// is free.
    pub fn check_support(particles: &ParticleSet) -> Result<()> {
        // Rigid motions u = (a − ω y, b + ω x) in coordinates centred and scaled on the body.
        let body: Vec<&Vec2> = (0..particles.len()).filter(|&p| particles.kind[p] == Kind::Free).map(|p| &particles.position[p]).collect();
        let nb = body.len().max(1) as f64;
        let c = body.iter().fold([0.0; 2], |s, p| math::add(s, **p));
        let c = math::scale(c, 1.0 / nb);
        let size = body.iter().map(|p| math::norm(math::sub(**p, c))).fold(0.0, f64::max).max(1e-300);
        let mut g = nalgebra::Matrix3::<f64>::zeros();
        let mut add_row = |r: nalgebra::Vector3<f64>| g += r * r.transpose();
        let mut fixed = 0usize;
        let mut normals: Vec<Vec2> = Vec::new();
        for p in 0..particles.len() {
            match particles.kind[p] {
                Kind::Fixed => {
                    let q = math::scale(math::sub(particles.position[p], c), 1.0 / size);
                    add_row(nalgebra::Vector3::new(1.0, 0.0, -q[1]));
                    add_row(nalgebra::Vector3::new(0.0, 1.0, q[0]));
                    fixed += 1;
                }
                Kind::Mirror => {
                    // S = I − 2 n nᵀ for a single reflection.
                    let s = particles.reflection[p];
                    if math::det(&s) < 0.0 {
                        let nn = [(1.0 - s[0][0]) / 2.0, (1.0 - s[1][1]) / 2.0];
                        let n = [nn[0].max(0.0).sqrt(), nn[1].max(0.0).sqrt() * if s[0][1] > 0.0 { -1.0 } else { 1.0 }];
                        if !normals.iter().any(|m| (math::dot(*m, n)).abs() > 1.0 - 1e-9) {
                            normals.push(n);
                        }
                    }
                }
                Kind::Free => {
                    let n = particles.roller[p];
                    if n != [0.0, 0.0] && !normals.iter().any(|m| (math::dot(*m, n)).abs() > 1.0 - 1e-9) {
                        normals.push(n);
                    }
                }
            }
        }
        let scale_fixed = if fixed > 0 { 1.0 / fixed as f64 } else { 0.0 };
        g *= scale_fixed;
        for n in &normals {
            g += nalgebra::Vector3::new(n[0], n[1], 0.0) * nalgebra::Vector3::new(n[0], n[1], 0.0).transpose();
            g += nalgebra::Vector3::new(0.0, 0.0, 1.0) * nalgebra::Vector3::new(0.0, 0.0, 1.0).transpose();
        }
        let eig = g.symmetric_eigen();
        let (kmin, lmin) = eig.eigenvalues.iter().enumerate().fold((0, f64::INFINITY), |b, (k, &l)| if l < b.1 { (k, l) } else { b });
        let tr = g.trace().max(1e-300);
        if lmin <= 1e-10 * tr {
            let v = eig.eigenvectors.column(kmin);
            let what = if v[2].abs() > 0.9 {
                "a rigid rotation".to_string()
            } else {
                format!("a rigid translation along ({:.3}, {:.3})", v[0], v[1])
            };
            return Err(Error::model(
                "boundary",
                format!(
                    "the body has no support against {what}: add a clamp or displacement condition, or \
                     symmetry conditions on two non-parallel edges"
                ),
            ));
        }
        Ok(())
    }
}

/// Accumulates one or two reduced rows over unknown columns (a marker array, reused).
struct DofAccumulator {
    slot: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<[f64; 2]>,
}

impl DofAccumulator {
    fn new(n: usize) -> Self {
        DofAccumulator { slot: vec![u32::MAX; n], cols: Vec::new(), vals: Vec::new() }
    }
    #[inline]
    fn add(&mut self, col: u32, v: [f64; 2]) {
        let s = self.slot[col as usize];
        if s == u32::MAX {
            self.slot[col as usize] = self.cols.len() as u32;
            self.cols.push(col);
            self.vals.push(v);
        } else {
            let e = &mut self.vals[s as usize];
            e[0] += v[0];
            e[1] += v[1];
        }
    }
}

/// The reduced rows of one particle: sorted columns and one or two value rows.
struct ReducedRows {
    cols: Vec<u32>,
    vals: Vec<[f64; 2]>,
    rhs: [f64; 2],
}

/// Assembles the reduced matrix K and the Dirichlet right-hand side (at load factor 1).
pub fn assemble(scheme: &dyn Scheme, dofs: &DofMap) -> (Csr, Vec<f64>) {
    let n = dofs.first.len();
    let owners: Vec<usize> = (0..n).filter(|&q| dofs.count[q] > 0 && dofs.sources[q].first() == Some(&(q as u32))).collect();
    let rows: Vec<ReducedRows> = owners
        .par_iter()
        .with_min_len(256)
        .map_init(
            || (RowAccumulator::new(n), DofAccumulator::new(dofs.ndof), Vec::new()),
            |(acc, dacc, blocks), &q| {
                let nq = dofs.count[q] as usize;
                let mut rhs = [0.0; 2];
                for &r in &dofs.sources[q] {
                    let r = r as usize;
                    scheme.row(r, acc, blocks);
                    let tr = &dofs.basis[r];
                    for (l, b) in blocks.iter() {
                        let l = *l as usize;
                        // M = T_rᵀ B (nq × 2)
                        let mut m = [[0.0; 2]; 2];
                        for a in 0..nq {
                            for c in 0..2 {
                                m[a][c] = tr[0][a] * b[0][c] + tr[1][a] * b[1][c];
                            }
                        }
                        let off = dofs.offset[l];
                        for a in 0..nq {
                            rhs[a] -= m[a][0] * off[0] + m[a][1] * off[1];
                        }
                        let nl = dofs.count[l] as usize;
                        let tl = &dofs.basis[l];
                        for c in 0..nl {
                            let mut v = [0.0; 2];
                            for a in 0..nq {
                                v[a] = m[a][0] * tl[0][c] + m[a][1] * tl[1][c];
                            }
                            dacc.add(dofs.first[l] + c as u32, v);
                        }
                    }
                }
                let mut order: Vec<usize> = (0..dacc.cols.len()).collect();
                order.sort_unstable_by_key(|&k| dacc.cols[k]);
                let cols: Vec<u32> = order.iter().map(|&k| dacc.cols[k]).collect();
                let vals: Vec<[f64; 2]> = order.iter().map(|&k| dacc.vals[k]).collect();
                for &c in &dacc.cols {
                    dacc.slot[c as usize] = u32::MAX;
                }
                dacc.cols.clear();
                dacc.vals.clear();
                ReducedRows { cols, vals, rhs }
            },
        )
        .collect();
    let nnz: usize = owners.iter().zip(&rows).map(|(&q, r)| r.cols.len() * dofs.count[q] as usize).sum();
    let mut k =
        Csr { n: dofs.ndof, row_ptr: Vec::with_capacity(dofs.ndof + 1), col: Vec::with_capacity(nnz), val: Vec::with_capacity(nnz) };
    let mut rhs = Vec::with_capacity(dofs.ndof);
    k.row_ptr.push(0);
    for (&q, r) in owners.iter().zip(&rows) {
        for a in 0..dofs.count[q] as usize {
            for (c, v) in r.cols.iter().zip(&r.vals) {
                if v[a] != 0.0 {
                    k.col.push(*c);
                    k.val.push(v[a]);
                }
            }
            k.row_ptr.push(k.col.len());
            rhs.push(r.rhs[a]);
        }
    }
    (k, rhs)
}

/// The preconditioner of the iterative solver.
#[allow(clippy::large_enum_variant)] // one per system: boxing the hierarchy buys nothing
pub enum Precond {
    Ilu0(Ilu0),
    Amg(Amg),
}

/// The Krylov method of the iterative solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Krylov {
    Cg,
    Bicgstab,
}

/// The linear solver of a system.
pub enum Solver {
    Direct(Factorization),
    Iterative { pre: Precond, krylov: Krylov, tol: f64, max_iter: u64 },
}

/// The AMG input of a reduced system: the unknowns grouped by particle (`node_ptr`: particle
/// k of the owners owns unknowns `node_ptr[k]..node_ptr[k + 1]`) and the three rigid-body
/// modes (translations along x and y, rotation about the body's centroid in coordinates scaled
/// by the body's size) at every unknown, interleaved (`b[3 d + m]`): the displacement
/// T_p x of particle p is projected on its basis columns.
pub fn near_null_space(particles: &ParticleSet, dofs: &DofMap) -> (Vec<usize>, Vec<f64>) {
    let n = dofs.first.len();
    let owners: Vec<usize> = (0..n).filter(|&q| dofs.count[q] > 0 && dofs.sources[q].first() == Some(&(q as u32))).collect();
    let nb = owners.len().max(1) as f64;
    let c = owners.iter().fold([0.0; 2], |s, &p| math::add(s, particles.position[p]));
    let c = math::scale(c, 1.0 / nb);
    let size = owners.iter().map(|&p| math::norm(math::sub(particles.position[p], c))).fold(0.0, f64::max).max(1e-300);
    let mut ptr = Vec::with_capacity(owners.len() + 1);
    ptr.push(0usize);
    let mut b = vec![0.0; 3 * dofs.ndof];
    for &p in &owners {
        let f = dofs.first[p] as usize;
        debug_assert_eq!(f, *ptr.last().unwrap());
        let x = math::scale(math::sub(particles.position[p], c), 1.0 / size);
        let modes: [Vec2; 3] = [[1.0, 0.0], [0.0, 1.0], [-x[1], x[0]]];
        let t = &dofs.basis[p];
        for col in 0..dofs.count[p] as usize {
            for (m, u) in modes.iter().enumerate() {
                b[3 * (f + col) + m] = t[0][col] * u[0] + t[1][col] * u[1];
            }
        }
        ptr.push(f + dofs.count[p] as usize);
    }
    (ptr, b)
}

/// An assembled and factorised elastic system, ready for any number of solves.
pub struct ElasticSystem<'a> {
    pub particles: &'a ParticleSet,
    pub table: &'a NeighborTable,
    pub scheme: Box<dyn Scheme + 'a>,
    pub elastic: Elastic,
    pub dofs: DofMap,
    pub k: Csr,
    /// Reduced external load at factor 1: tractions plus the prescribed displacements' terms.
    pub load: Vec<f64>,
    /// Per-particle traction forces at factor 1 (MN).
    pub traction: Vec<Vec2>,
    pub solver: Solver,
    pub stats: SolverStats,
    /// The stress recovery on the free and loaded boundary (empty unless the builder sets it:
    /// [`crate::stages::preload::system`] does).
    pub surface: crate::recovery::SurfaceRecovery,
    pub residual_tolerance: f64,
    gradient: GradientWeight,
    /// Number of solves (back-substitutions or iterative solves) so far.
    solves: std::sync::atomic::AtomicU64,
}

/// The result of one solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Unknowns.
    pub x: Vec<f64>,
    /// Displacement of every particle.
    pub u: Vec<Vec2>,
    /// Relative residual of the reduced system.
    pub residual: f64,
    pub iterations: u64,
}

/// The solver a system uses: `cholesky` for a symmetric (Galerkin) matrix and `lu` for the
/// others when direct; when iterative, `cg+amg` (symmetric) or `bicgstab+amg` with the AMG
/// preconditioner, `bicgstab+ilu0` with ILU(0).
pub fn solver_method(linear: LinearMethod, preconditioner: PreconditionerKind, symmetric: bool) -> &'static str {
    match (linear, preconditioner) {
        (LinearMethod::Direct, _) if symmetric => "cholesky",
        (LinearMethod::Direct, _) => "lu",
        (LinearMethod::Iterative, PreconditionerKind::Amg) if symmetric => "cg+amg",
        (LinearMethod::Iterative, PreconditionerKind::Amg) => "bicgstab+amg",
        (LinearMethod::Iterative, PreconditionerKind::Ilu0) => "bicgstab+ilu0",
    }
}

/// The factorisation of an elastic system with its statistics, kept to serve a later stage of
/// the same run (the creep march after the preload) without factorising the same matrix again.
pub struct Factored {
    solver: Solver,
    stats: SolverStats,
}

impl<'a> ElasticSystem<'a> {
    /// Assembles and factorises. `prescribed` holds the displacement of every fixed particle
    /// at load factor 1, `traction` the force on every particle at load factor 1.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        particles: &'a ParticleSet,
        table: &'a NeighborTable,
        scheme: Box<dyn Scheme + 'a>,
        elastic: Elastic,
        prescribed: &[Vec2],
        traction: Vec<Vec2>,
        solver: &SolverSpec,
        par: faer::Par,
    ) -> Result<Self> {
        Self::with_factor(particles, table, scheme, elastic, prescribed, traction, solver, par, None)
    }

    /// Gives up the system for its factorisation (see [`Factored`]).
    pub fn into_factored(self) -> Factored {
        Factored { solver: self.solver, stats: self.stats }
    }

    /// [`ElasticSystem::new`], taking the factorisation from `reuse` when it is one of this
    /// system's matrix (built from the same particles, table and scene by the caller; checked
    /// here by the method, the number of unknowns and of non-zeros), else factorising. A reused
    /// factorisation reports `factor_seconds` 0.
    #[allow(clippy::too_many_arguments)]
    pub fn with_factor(
        particles: &'a ParticleSet,
        table: &'a NeighborTable,
        scheme: Box<dyn Scheme + 'a>,
        elastic: Elastic,
        prescribed: &[Vec2],
        traction: Vec<Vec2>,
        solver: &SolverSpec,
        par: faer::Par,
        reuse: Option<Factored>,
    ) -> Result<Self> {
        DofMap::check_support(particles)?;
        let t0 = std::time::Instant::now();
        let dofs = DofMap::new(particles, prescribed, scheme.reduction());
        if dofs.ndof == 0 {
            return Err(Error::model("boundary", "the body has no free particle: every particle is fixed"));
        }
        let (k, dir) = assemble(scheme.as_ref(), &dofs);
        let mut load = dofs.reduce(|p| traction[p]);
        for (l, d) in load.iter_mut().zip(&dir) {
            *l += d;
        }
        let assemble_seconds = t0.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        let symmetric = scheme.reduction() == Reduction::Galerkin;
        let method_err = |m: &str, e: crate::solve::SolveFailure| Error::Solver { stage: "factorisation", method: m.into(), message: e.0 };
        let wanted = solver_method(solver.linear, solver.preconditioner, symmetric);
        let reuse = reuse.filter(|f| f.stats.method == wanted && f.stats.dofs == dofs.ndof && f.stats.nnz == k.nnz());
        let (solver_impl, method) = match reuse {
            Some(f) => (f.solver, wanted),
            None => match solver.linear {
                LinearMethod::Direct if symmetric => {
                    (Solver::Direct(Factorization::cholesky(&k, par).map_err(|e| method_err("cholesky", e))?), "cholesky")
                }
                LinearMethod::Direct => {
                    (Solver::Direct(Factorization::lu_with(&k, par, solver.lu).map_err(|e| method_err("lu", e))?), "lu")
                }
                LinearMethod::Iterative => {
                    let pre = match solver.preconditioner {
                        PreconditionerKind::Ilu0 => Precond::Ilu0(Ilu0::new(&k).map_err(|e| method_err(wanted, e))?),
                        PreconditionerKind::Amg => {
                            let (ptr, b) = near_null_space(particles, &dofs);
                            Precond::Amg(Amg::new(&k, ptr, b, 3, &AmgParams::default()).map_err(|e| method_err(wanted, e))?)
                        }
                    };
                    let krylov = if wanted.starts_with("cg") { Krylov::Cg } else { Krylov::Bicgstab };
                    (Solver::Iterative { pre, krylov, tol: solver.iterative_tolerance, max_iter: solver.max_iterations }, wanted)
                }
            },
        };
        let factor_seconds = t1.elapsed().as_secs_f64();
        let stats = SolverStats {
            method: method.into(),
            dofs: dofs.ndof,
            nnz: k.nnz(),
            assemble_seconds,
            factor_seconds,
            solve_seconds: 0.0,
            iterations: 0,
            residual: 0.0,
        };
        let gradient = crate::schemes::info(scheme.kind()).gradient_weight;
        Ok(ElasticSystem {
            particles,
            table,
            scheme,
            elastic,
            dofs,
            k,
            load,
            traction,
            solver: solver_impl,
            stats,
            residual_tolerance: solver.residual_tolerance,
            gradient,
            solves: std::sync::atomic::AtomicU64::new(0),
            surface: Default::default(),
        })
    }

    /// The reduced creep pseudo-force for creep stresses of every particle.
    pub fn creep_rhs(&self, sigma_c: &[Sym2]) -> Vec<f64> {
        let f = self.scheme.creep_forces(self.dofs.first.len(), sigma_c);
        self.dofs.reduce(|p| f[p])
    }

    /// The number of solves so far.
    pub fn solve_count(&self) -> u64 {
        self.solves.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Solves K x = rhs, checks the residual, and expands U at load factor `lambda`. The
    /// residual is the true one, ‖K x − rhs‖ / ‖rhs‖: computed here after a back-substitution,
    /// and the Krylov methods' own last one (they end on the true residual) after an
    /// iterative solve.
    pub fn solve_rhs(&self, rhs: &[f64], lambda: f64, guess: Option<&[f64]>) -> Result<Solution> {
        self.solves.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let (x, iterations, residual) = match &self.solver {
            Solver::Direct(f) => {
                let mut x = rhs.to_vec();
                f.try_solve_in_place(&mut x).map_err(|e| Error::Solver {
                    stage: "linear solve",
                    method: self.stats.method.clone(),
                    message: e.0,
                })?;
                let residual = relative_residual(&self.k, &x, rhs);
                (x, 0, residual)
            }
            Solver::Iterative { pre, krylov, tol, max_iter } => {
                let mut x = guess.map(|g| g.to_vec()).unwrap_or_else(|| vec![0.0; rhs.len()]);
                let r = match (pre, krylov) {
                    (Precond::Ilu0(m), _) => bicgstab(&self.k, m, rhs, &mut x, *tol, *max_iter),
                    (Precond::Amg(amg), Krylov::Cg) => cg(&self.k, &AmgPreconditioner { amg, a: &self.k }, rhs, &mut x, *tol, *max_iter),
                    (Precond::Amg(amg), Krylov::Bicgstab) => {
                        bicgstab(&self.k, &AmgPreconditioner { amg, a: &self.k }, rhs, &mut x, *tol, *max_iter)
                    }
                };
                let r = r.map_err(|e| Error::Solver { stage: "linear solve", method: self.stats.method.clone(), message: e.0 })?;
                (x, r.iterations, r.residual)
            }
        };
        if !(residual <= self.residual_tolerance) {
            return Err(Error::Solver {
                stage: "linear solve",
                method: self.stats.method.clone(),
                message: format!("relative residual {residual:.3e} exceeds solver.residual_tolerance {:.1e}", self.residual_tolerance),
            });
        }
        let u = self.dofs.expand(&x, lambda);
        Ok(Solution { x, u, residual, iterations })
    }

    /// Solves at load factor `lambda` with creep stresses `sigma_c` (None: no creep).
    pub fn solve(&self, lambda: f64, sigma_c: Option<&[Sym2]>) -> Result<Solution> {
        let mut rhs: Vec<f64> = self.load.iter().map(|v| v * lambda).collect();
        if let Some(sc) = sigma_c {
            for (r, g) in rhs.iter_mut().zip(self.creep_rhs(sc)) {
                *r += g;
            }
        }
        self.solve_rhs(&rhs, lambda, None)
    }

    /// ∇U of every particle (mirror particles from their partners: S ∇U_q Sᵀ).
    pub fn gradients(&self, u: &[Vec2]) -> Vec<Mat2> {
        let p = self.particles;
        let mut g =
            self.scheme.gradients(u).unwrap_or_else(|| displacement_gradients(&p.position, self.table, &self.table.minv, self.gradient, u));
        for i in 0..p.len() {
            if p.kind[i] == Kind::Mirror {
                let s = &p.reflection[i];
                let q = p.partner[i] as usize;
                g[i] = math::mat_mul(&math::mat_mul(s, &g[q]), &math::transpose(s));
            }
        }
        g
    }

    /// The number of points that carry the creep state: the scheme's strain points
    /// ([`Scheme::strain_points`]), or the particles.
    pub fn point_count(&self) -> usize {
        self.scheme.strain_points().map_or(self.particles.len(), |p| p.len())
    }

    /// The particle a creep-state point belongs to, and the volume it stands for (m³).
    pub fn point_owner(&self, q: usize) -> (usize, f64) {
        match self.scheme.strain_points() {
            None => (q, self.particles.volume[q]),
            Some(p) => (p.owner[q] as usize, p.weight[q]),
        }
    }

    /// Whether creep-state point q integrates creep: a body particle's point (mirrors carry
    /// their partner's state, fixed particles none that matters).
    pub fn point_is_body(&self, q: usize) -> bool {
        match self.scheme.strain_points() {
            None => self.particles.kind[q] == Kind::Free,
            Some(_) => true,
        }
    }

    /// The total strain at every creep-state point for displacements `u`.
    pub fn point_strains(&self, u: &[Vec2]) -> Vec<Sym2> {
        match self.scheme.strain_points() {
            None => self.gradients(u).iter().map(math::sym).collect(),
            Some(_) => self.scheme.point_strains(u),
        }
    }

    /// The fields at the creep-state points (the particles' [`ElasticSystem::fields`] when the
    /// state lives there): the strain, stress, σ_zz and von Mises stress from which the creep
    /// rates are computed; `u` stays the particles' and R is zero at strain points.
    pub fn point_fields(&self, u: Vec<Vec2>, creep: Option<&CreepStrains>) -> Fields {
        if self.scheme.strain_points().is_none() {
            return self.fields(u, creep);
        }
        let eps = self.scheme.point_strains(&u);
        let n = eps.len();
        let mut f = Fields {
            u,
            r: vec![0.0; n],
            d: Vec::with_capacity(n),
            strain: Vec::with_capacity(n),
            stress: Vec::with_capacity(n),
            stress_zz: Vec::with_capacity(n),
            von_mises: Vec::with_capacity(n),
        };
        for (q, e) in eps.into_iter().enumerate() {
            let ec = creep.map(|c| c.total(q)).unwrap_or([0.0; 3]);
            let (s, szz) = self.elastic.stress(e, ec);
            f.d.push(e[0] + e[1]);
            f.strain.push(e);
            f.stress.push(s);
            f.stress_zz.push(szz);
            f.von_mises.push(von_mises(s, szz));
        }
        f
    }

    /// Creep strains of the creep-state points carried to the particles (the same strains
    /// when the state lives there): each cell's linear interpolation of its points' values at
    /// the particle, mirrors from their partners.
    pub fn particle_creep(&self, c: &CreepStrains) -> CreepStrains {
        if self.scheme.strain_points().is_none() {
            return c.clone();
        }
        let p = self.particles;
        let carry = |v: &[Sym2]| {
            let mut out = self.scheme.to_particles(v);
            for i in 0..p.len() {
                if p.kind[i] == Kind::Mirror {
                    out[i] = math::sym_transform(&p.reflection[i], out[p.partner[i] as usize]);
                }
            }
            out
        };
        CreepStrains { eps_c1: carry(&c.eps_c1), eps_c2: carry(&c.eps_c2), eps_c3: carry(&c.eps_c3) }
    }

    /// All output fields for displacements `u` and creep strains `creep` (None: elastic).
    pub fn fields(&self, u: Vec<Vec2>, creep: Option<&CreepStrains>) -> Fields {
        let g = self.gradients(&u);
        let n = u.len();
        let mut f = Fields {
            u,
            r: Vec::with_capacity(n),
            d: Vec::with_capacity(n),
            strain: Vec::with_capacity(n),
            stress: Vec::with_capacity(n),
            stress_zz: Vec::with_capacity(n),
            von_mises: Vec::with_capacity(n),
        };
        for (i, gi) in g.iter().enumerate() {
            let (d, r) = div_rot(gi);
            let eps = strain(gi);
            let ec = creep.map(|c| c.total(i)).unwrap_or([0.0; 3]);
            let (s, szz) = self.elastic.stress(eps, ec);
            f.d.push(d);
            f.r.push(r);
            f.strain.push(eps);
            f.stress.push(s);
            f.stress_zz.push(szz);
            f.von_mises.push(von_mises(s, szz));
        }
        f
    }
}
