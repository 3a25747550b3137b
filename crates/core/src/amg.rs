//! Smoothed-aggregation algebraic multigrid (SA-AMG) for the reduced elastic systems: the
//! preconditioner of the Krylov methods in [`crate::solve`] (CG for the symmetric
//! `variational` matrix, BiCGSTAB for the collocation schemes).
//!
//! **Setup** (Vaněk, Mandel & Brezina 1996), on every level:
//! 1. *strength of connection* between nodes (a node is the one to three unknowns of a particle
//!    on the finest level, of an aggregate on the coarser ones): nodes i ≠ j are strongly
//!    connected when ‖A_ij‖_F ≥ θ √(‖A_ii‖_F ‖A_jj‖_F) in either direction (the graph is
//!    symmetrised, so a non-symmetric A works too);
//! 2. *greedy aggregation* in three passes (root nodes whose strong neighbourhood is free, then
//!    the left-over nodes join a neighbouring aggregate, then the rest aggregate among
//!    themselves), in node order;
//! 3. the *tentative prolongator* T: on every aggregate a QR factorisation of the near-null
//!    space (the rigid-body modes on the finest level: two translations and the rotation) gives
//!    T's columns (Q) and the next level's near-null space (R); dependent modes (an aggregate
//!    of one particle cannot rotate) are dropped, so coarse nodes have 1–3 unknowns;
//! 4. one damped-Jacobi smoothing P = (I − ω D⁻¹A) T, ω = (4/3) / ρ(D⁻¹A), ρ from a power
//!    iteration with a fixed start vector;
//! 5. the Galerkin coarse operator A_c = Pᵀ A P (R = Pᵀ also for a non-symmetric A);
//!
//! until a level has at most `max_coarse` unknowns, which is factorised (faer's sparse LU).
//! **Cycle:** a V-cycle with one symmetric Gauss–Seidel sweep (forward then backward) before
//! and after the coarse correction: a symmetric positive definite preconditioner for a
//! symmetric positive definite A, usable in CG.
//!
//! **Determinism.** Nothing depends on the number of threads: matrix products and mat-vecs are
//! parallel by rows (each row summed in a fixed order), dot products are summed in fixed-size
//! chunks combined in a fixed order, aggregation and Gauss–Seidel are serial, the coarse
//! factorisation is sequential.

use rayon::prelude::*;

use crate::solve::{norm, Csr, Factorization, Preconditioner, SolveFailure};

/// Parameters of the AMG hierarchy (passed in, never global).
#[derive(Debug, Clone, PartialEq)]
pub struct AmgParams {
    /// Strength-of-connection threshold θ.
    pub strength: f64,
    /// A level with at most this many unknowns is solved directly.
    pub max_coarse: usize,
    /// At most this many levels (the last one solved directly).
    pub max_levels: usize,
    /// At least this many levels when the finest one can be coarsened (2: the preconditioner
    /// is never just the direct solve of the whole system).
    pub min_levels: usize,
    /// Power iterations for ρ(D⁻¹A).
    pub power_iterations: usize,
    /// Gauss–Seidel sweeps before and after the coarse correction.
    pub sweeps: usize,
    /// Smooth the prolongator with the filtered matrix (the weak connections dropped and
    /// added to the diagonal): sparser prolongators and coarse operators.
    pub filter: bool,
}

impl Default for AmgParams {
    fn default() -> Self {
        AmgParams { strength: 0.04, max_coarse: 2000, max_levels: 12, min_levels: 2, power_iterations: 15, sweeps: 1, filter: true }
    }
}

// ---------------------------------------------------------------------------------------------
// Rectangular sparse matrices.

/// A rectangular sparse matrix in compressed sparse row form.
#[derive(Debug, Clone, Default)]
struct Rect {
    nrows: usize,
    ncols: usize,
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
}

/// A borrowed CSR view (a [`Csr`] or a [`Rect`]).
#[derive(Clone, Copy)]
struct View<'a> {
    nrows: usize,
    ncols: usize,
    row_ptr: &'a [usize],
    col: &'a [u32],
    val: &'a [f64],
}

impl<'a> View<'a> {
    fn of_csr(a: &'a Csr) -> Self {
        View { nrows: a.n, ncols: a.n, row_ptr: &a.row_ptr, col: &a.col, val: &a.val }
    }
    fn of(a: &'a Rect) -> Self {
        View { nrows: a.nrows, ncols: a.ncols, row_ptr: &a.row_ptr, col: &a.col, val: &a.val }
    }
    /// y = A x (parallel by rows).
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().with_min_len(2048).enumerate().for_each(|(i, yi)| {
            let mut s = 0.0;
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *yi = s;
        });
    }
    /// y += A x.
    fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().with_min_len(2048).enumerate().for_each(|(i, yi)| {
            let mut s = 0.0;
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *yi += s;
        });
    }
}

impl Rect {
    fn nnz(&self) -> usize {
        self.val.len()
    }
    fn into_csr(self) -> Csr {
        debug_assert_eq!(self.nrows, self.ncols);
        Csr { n: self.nrows, row_ptr: self.row_ptr, col: self.col, val: self.val }
    }
}

/// The transpose (serial counting sort: deterministic, rows sorted).
fn transpose(a: View) -> Rect {
    let (row_ptr, col, val) = crate::solve::transpose_parts(a.nrows, a.ncols, a.row_ptr, a.col, a.val);
    Rect { nrows: a.ncols, ncols: a.nrows, row_ptr, col, val }
}

/// Rows of a matrix built in parallel in fixed chunks of rows: `row(i, cols, vals, scratch)`
/// appends row i (sorted columns) to the chunk's buffers.
fn build_rows<S: Send, F>(nrows: usize, ncols: usize, init: impl Fn() -> S + Sync + Send, row: F) -> Rect
where
    F: Fn(usize, &mut Vec<u32>, &mut Vec<f64>, &mut S) + Sync + Send,
{
    const ROWS: usize = 1024;
    let chunks: Vec<(Vec<usize>, Vec<u32>, Vec<f64>)> = (0..nrows.div_ceil(ROWS))
        .into_par_iter()
        .map_init(&init, |s, c| {
            let (r0, r1) = (c * ROWS, ((c + 1) * ROWS).min(nrows));
            let mut len = Vec::with_capacity(r1 - r0);
            let (mut cols, mut vals) = (Vec::new(), Vec::new());
            for i in r0..r1 {
                let before = cols.len();
                row(i, &mut cols, &mut vals, s);
                len.push(cols.len() - before);
            }
            cols.shrink_to_fit();
            vals.shrink_to_fit();
            (len, cols, vals)
        })
        .collect();
    let nnz: usize = chunks.iter().map(|c| c.1.len()).sum();
    let mut out = Rect { nrows, ncols, row_ptr: Vec::with_capacity(nrows + 1), col: Vec::with_capacity(nnz), val: Vec::with_capacity(nnz) };
    out.row_ptr.push(0);
    for (len, cols, vals) in chunks {
        let mut p = out.col.len();
        for l in len {
            p += l;
            out.row_ptr.push(p);
        }
        out.col.extend_from_slice(&cols);
        out.val.extend_from_slice(&vals);
    }
    out
}

/// A dense accumulator of one sparse row (a marker array over the columns).
struct RowAcc {
    slot: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl RowAcc {
    fn new(n: usize) -> Self {
        RowAcc { slot: vec![u32::MAX; n], cols: Vec::new(), vals: Vec::new() }
    }
    #[inline]
    fn add(&mut self, c: u32, v: f64) {
        let s = self.slot[c as usize];
        if s == u32::MAX {
            self.slot[c as usize] = self.cols.len() as u32;
            self.cols.push(c);
            self.vals.push(v);
        } else {
            self.vals[s as usize] += v;
        }
    }
    /// Appends the row, sorted by column, and clears the accumulator.
    fn flush(&mut self, cols: &mut Vec<u32>, vals: &mut Vec<f64>) {
        let mut order: Vec<u32> = (0..self.cols.len() as u32).collect();
        order.sort_unstable_by_key(|&k| self.cols[k as usize]);
        for &k in &order {
            cols.push(self.cols[k as usize]);
            vals.push(self.vals[k as usize]);
        }
        for &c in &self.cols {
            self.slot[c as usize] = u32::MAX;
        }
        self.cols.clear();
        self.vals.clear();
    }
}

/// C = A B (rows of C in parallel, each summed in a fixed order).
fn spgemm(a: View, b: View) -> Rect {
    assert_eq!(a.ncols, b.nrows);
    build_rows(
        a.nrows,
        b.ncols,
        || RowAcc::new(b.ncols),
        |i, cols, vals, acc| {
            for k in a.row_ptr[i]..a.row_ptr[i + 1] {
                let (j, v) = (a.col[k] as usize, a.val[k]);
                for kk in b.row_ptr[j]..b.row_ptr[j + 1] {
                    acc.add(b.col[kk], v * b.val[kk]);
                }
            }
            acc.flush(cols, vals);
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Setup.

/// Unknowns grouped in nodes: node k owns unknowns `ptr[k]..ptr[k + 1]`.
#[derive(Debug, Clone)]
struct Nodes {
    ptr: Vec<usize>,
    of_dof: Vec<u32>,
}

impl Nodes {
    fn new(ptr: Vec<usize>) -> Self {
        let n = *ptr.last().unwrap_or(&0);
        let mut of_dof = vec![0u32; n];
        for k in 0..ptr.len() - 1 {
            for d in ptr[k]..ptr[k + 1] {
                of_dof[d] = k as u32;
            }
        }
        Nodes { ptr, of_dof }
    }
    fn len(&self) -> usize {
        self.ptr.len() - 1
    }
}

/// The symmetrised strong-connection graph of the nodes (CSR, without the diagonal).
fn strength(a: &Csr, nodes: &Nodes, theta: f64) -> (Vec<usize>, Vec<u32>) {
    let nn = nodes.len();
    // ‖A_ii‖_F² per node.
    let diag: Vec<f64> = (0..nn)
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            let mut s = 0.0;
            for d in nodes.ptr[i]..nodes.ptr[i + 1] {
                for k in a.row_ptr[d]..a.row_ptr[d + 1] {
                    if nodes.of_dof[a.col[k] as usize] as usize == i {
                        s += a.val[k] * a.val[k];
                    }
                }
            }
            s.sqrt()
        })
        .collect();
    let t2 = theta * theta;
    let g = build_rows(
        nn,
        nn,
        || RowAcc::new(nn),
        |i, cols, vals, acc| {
            for d in nodes.ptr[i]..nodes.ptr[i + 1] {
                for k in a.row_ptr[d]..a.row_ptr[d + 1] {
                    let j = nodes.of_dof[a.col[k] as usize];
                    if j as usize != i {
                        acc.add(j, a.val[k] * a.val[k]);
                    }
                }
            }
            // keep the strong ones
            let (mut c2, mut v2) = (Vec::new(), Vec::new());
            acc.flush(&mut c2, &mut v2);
            for (c, v) in c2.into_iter().zip(v2) {
                if v >= t2 * diag[i] * diag[c as usize] && v > 0.0 {
                    cols.push(c);
                    vals.push(1.0);
                }
            }
        },
    );
    // symmetrise: the union of G and Gᵀ
    let gt = transpose(View::of(&g));
    let s = build_rows(
        nn,
        nn,
        || (),
        |i, cols, vals, _| {
            let (a0, a1) = (g.row_ptr[i], g.row_ptr[i + 1]);
            let (b0, b1) = (gt.row_ptr[i], gt.row_ptr[i + 1]);
            let (mut p, mut q) = (a0, b0);
            while p < a1 || q < b1 {
                let cp = if p < a1 { g.col[p] } else { u32::MAX };
                let cq = if q < b1 { gt.col[q] } else { u32::MAX };
                let c = cp.min(cq);
                if cp == c {
                    p += 1;
                }
                if cq == c {
                    q += 1;
                }
                cols.push(c);
                vals.push(1.0);
            }
        },
    );
    (s.row_ptr, s.col)
}

/// Greedy aggregation of the nodes on the strength graph; returns the aggregate of every node
/// and the number of aggregates.
fn aggregate(ptr: &[usize], adj: &[u32]) -> (Vec<u32>, usize) {
    let n = ptr.len() - 1;
    const NONE: u32 = u32::MAX;
    let mut agg = vec![NONE; n];
    let mut count = 0u32;
    // pass 1: roots whose whole strong neighbourhood is free
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let nb = &adj[ptr[i]..ptr[i + 1]];
        if nb.iter().all(|&j| agg[j as usize] == NONE) {
            agg[i] = count;
            for &j in nb {
                agg[j as usize] = count;
            }
            count += 1;
        }
    }
    // pass 2: left-over nodes join the aggregate of a neighbour from pass 1 (the neighbour
    // with the most strong links into that aggregate would be better; the first one is used)
    let pass1 = agg.clone();
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        if let Some(&j) = adj[ptr[i]..ptr[i + 1]].iter().find(|&&j| pass1[j as usize] != NONE) {
            agg[i] = pass1[j as usize];
        }
    }
    // pass 3: the rest aggregate with their free neighbours
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        agg[i] = count;
        for &j in &adj[ptr[i]..ptr[i + 1]] {
            if agg[j as usize] == NONE {
                agg[j as usize] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// The tentative prolongator of an aggregation (QR of the near-null space on every aggregate)
/// with the coarse nodes and the coarse near-null space.
fn tentative(nodes: &Nodes, agg: &[u32], naggs: usize, b: &[f64], nb: usize) -> (Rect, Nodes, Vec<f64>) {
    let ndof = nodes.of_dof.len();
    // the dofs of every aggregate, in increasing order
    let mut start = vec![0usize; naggs + 1];
    for i in 0..nodes.len() {
        start[agg[i] as usize + 1] += nodes.ptr[i + 1] - nodes.ptr[i];
    }
    for a in 0..naggs {
        start[a + 1] += start[a];
    }
    let mut next = start.clone();
    let mut dofs = vec![0u32; ndof];
    for i in 0..nodes.len() {
        for d in nodes.ptr[i]..nodes.ptr[i + 1] {
            let a = agg[i] as usize;
            dofs[next[a]] = d as u32;
            next[a] += 1;
        }
    }
    // QR per aggregate (modified Gram–Schmidt, twice, dropping dependent modes)
    struct Local {
        q: Vec<f64>, // m × rank, column-major
        r: Vec<f64>, // rank × nb, row-major
        rank: usize,
    }
    let locals: Vec<Local> = (0..naggs)
        .into_par_iter()
        .with_min_len(256)
        .map(|a| {
            let ds = &dofs[start[a]..start[a + 1]];
            let m = ds.len();
            let mut q: Vec<f64> = Vec::with_capacity(m * nb);
            let mut r: Vec<f64> = Vec::with_capacity(nb * nb);
            let mut rank = 0;
            for k in 0..nb {
                let mut v: Vec<f64> = ds.iter().map(|&d| b[d as usize * nb + k]).collect();
                let n0 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                let mut rk = vec![0.0; nb];
                for _ in 0..2 {
                    for j in 0..rank {
                        let qj = &q[j * m..(j + 1) * m];
                        let c: f64 = qj.iter().zip(&v).map(|(x, y)| x * y).sum();
                        rk[j] += c;
                        for (vi, qi) in v.iter_mut().zip(qj) {
                            *vi -= c * qi;
                        }
                    }
                }
                let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if nv > 1e-10 * n0 && nv > 0.0 && rank < m {
                    for x in v.iter_mut() {
                        *x /= nv;
                    }
                    q.extend_from_slice(&v);
                    rk[rank] = nv;
                    rank += 1;
                }
                // column k of R (rows 0..rank)
                r.extend_from_slice(&rk);
            }
            // r holds nb columns of length nb (column-major); transpose to rank × nb row-major
            let mut rr = vec![0.0; rank * nb];
            for k in 0..nb {
                for j in 0..rank {
                    rr[j * nb + k] = r[k * nb + j];
                }
            }
            Local { q, r: rr, rank }
        })
        .collect();
    let mut cptr = vec![0usize; naggs + 1];
    for a in 0..naggs {
        cptr[a + 1] = cptr[a] + locals[a].rank;
    }
    let nc = cptr[naggs];
    let mut bc = vec![0.0; nc * nb];
    for a in 0..naggs {
        bc[cptr[a] * nb..cptr[a + 1] * nb].copy_from_slice(&locals[a].r);
    }
    // T row by row: the dof's position in its aggregate
    let mut pos = vec![0u32; ndof];
    for a in 0..naggs {
        for (l, &d) in dofs[start[a]..start[a + 1]].iter().enumerate() {
            pos[d as usize] = l as u32;
        }
    }
    let mut t = Rect { nrows: ndof, ncols: nc, row_ptr: Vec::with_capacity(ndof + 1), col: Vec::new(), val: Vec::new() };
    t.row_ptr.push(0);
    for d in 0..ndof {
        let a = agg[nodes.of_dof[d] as usize] as usize;
        let m = start[a + 1] - start[a];
        let l = pos[d] as usize;
        for j in 0..locals[a].rank {
            t.col.push((cptr[a] + j) as u32);
            t.val.push(locals[a].q[j * m + l]);
        }
        t.row_ptr.push(t.col.len());
    }
    (t, Nodes::new(cptr), bc)
}

/// The filtered matrix: the entries between strongly connected nodes (and within a node);
/// every dropped entry is added to its row's diagonal, which keeps the row sums.
fn filtered(a: &Csr, nodes: &Nodes, gp: &[usize], gadj: &[u32]) -> Csr {
    let nn = nodes.len();
    build_rows(
        a.n,
        a.n,
        || vec![u32::MAX; nn],
        |d, cols, vals, stamp| {
            let i = nodes.of_dof[d] as usize;
            stamp[i] = d as u32;
            for &j in &gadj[gp[i]..gp[i + 1]] {
                stamp[j as usize] = d as u32;
            }
            let mut dropped = 0.0;
            let mut diag_at = usize::MAX;
            for k in a.row_ptr[d]..a.row_ptr[d + 1] {
                let c = a.col[k] as usize;
                if c == d {
                    diag_at = cols.len();
                }
                if stamp[nodes.of_dof[c] as usize] == d as u32 {
                    cols.push(c as u32);
                    vals.push(a.val[k]);
                } else {
                    dropped += a.val[k];
                }
            }
            if diag_at != usize::MAX {
                vals[diag_at] += dropped;
            }
        },
    )
    .into_csr()
}

/// ρ(D⁻¹A) by power iteration from a fixed start vector.
fn spectral_radius(a: &Csr, dinv: &[f64], iterations: usize) -> f64 {
    let n = a.n;
    let mut x: Vec<f64> = (0..n).map(|i| 1.0 + ((i * 7919) % 101) as f64 / 101.0).collect();
    let mut y = vec![0.0; n];
    let mut rho = 0.0;
    let nx = norm(&x);
    x.iter_mut().for_each(|v| *v /= nx);
    for _ in 0..iterations.max(1) {
        View::of_csr(a).mul(&x, &mut y);
        y.par_iter_mut().zip(dinv.par_iter()).for_each(|(v, d)| *v *= d);
        let ny = norm(&y);
        if !(ny > 0.0) || !ny.is_finite() {
            break;
        }
        rho = ny;
        y.par_iter_mut().for_each(|v| *v /= ny);
        std::mem::swap(&mut x, &mut y);
    }
    rho
}

fn diagonal_inverse(a: &Csr) -> Result<Vec<f64>, SolveFailure> {
    let d = a.diagonal();
    d.iter()
        .enumerate()
        .map(|(i, &v)| {
            if v != 0.0 && v.is_finite() {
                Ok(1.0 / v)
            } else {
                Err(SolveFailure(format!("AMG: zero or non-finite diagonal at unknown {i}")))
            }
        })
        .collect()
}

/// The smoothed prolongator P = (I − ω D⁻¹A) T.
fn smooth_prolongator(a: &Csr, dinv: &[f64], t: &Rect, omega: f64) -> Rect {
    let mut p = spgemm(View::of_csr(a), View::of(t));
    for i in 0..t.nrows {
        let (s, e) = (p.row_ptr[i], p.row_ptr[i + 1]);
        let f = -omega * dinv[i];
        for k in s..e {
            p.val[k] *= f;
        }
        // add T's entries (T's pattern is contained in A T's: A has its diagonal)
        for kt in t.row_ptr[i]..t.row_ptr[i + 1] {
            let c = t.col[kt];
            if let Ok(off) = p.col[s..e].binary_search(&c) {
                p.val[s + off] += t.val[kt];
            }
        }
    }
    p
}

struct Level {
    /// The operator of this level (None on the finest level: the caller's matrix).
    a: Option<Csr>,
    dinv: Vec<f64>,
    p: Rect,
    r: Rect,
}

/// A smoothed-aggregation AMG hierarchy.
pub struct Amg {
    levels: Vec<Level>,
    coarse: Factorization,
    sweeps: usize,
    n: usize,
    /// Unknowns per level (finest first, the coarsest last).
    pub sizes: Vec<usize>,
    /// Non-zeros of the operator per level.
    pub nnzs: Vec<usize>,
    /// Non-zeros of all prolongators and restrictions.
    pub transfer_nnz: usize,
}

impl std::fmt::Debug for Amg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Amg(sizes {:?}, nnz {:?})", self.sizes, self.nnzs)
    }
}

impl Amg {
    /// Builds the hierarchy for `a`. `node_ptr` groups the unknowns in nodes (node k owns
    /// `node_ptr[k]..node_ptr[k + 1]`, ending at `a.n`), `b` is the near-null space, `nb`
    /// vectors interleaved by unknown (`b[d * nb + k]`).
    pub fn new(a: &Csr, node_ptr: Vec<usize>, b: Vec<f64>, nb: usize, params: &AmgParams) -> Result<Amg, SolveFailure> {
        if node_ptr.last().copied() != Some(a.n) || b.len() != a.n * nb {
            return Err(SolveFailure(format!(
                "AMG: {} nodes ending at {:?} and {} near-null values for {} unknowns",
                node_ptr.len().saturating_sub(1),
                node_ptr.last(),
                b.len(),
                a.n
            )));
        }
        let mut levels: Vec<Level> = Vec::new();
        let mut nodes = Nodes::new(node_ptr);
        let mut b = b;
        let mut sizes = vec![a.n];
        let mut nnzs = vec![a.nnz()];
        let mut transfer_nnz = 0;
        let mut current: Option<Csr> = None; // None: the finest
        loop {
            let op = current.as_ref().unwrap_or(a);
            let nlev = levels.len() + 1;
            let must = nlev < params.min_levels;
            if (!must && op.n <= params.max_coarse) || nlev >= params.max_levels {
                break;
            }
            let dinv = diagonal_inverse(op)?;
            let (gp, gadj) = strength(op, &nodes, params.strength);
            let (agg, naggs) = aggregate(&gp, &gadj);
            if naggs == 0 || naggs >= nodes.len() {
                break; // no coarsening
            }
            let (t, cnodes, bc) = tentative(&nodes, &agg, naggs, &b, nb);
            if t.ncols as f64 > 0.9 * op.n as f64 && !must {
                break;
            }
            let filt = if params.filter { Some(filtered(op, &nodes, &gp, &gadj)) } else { None };
            drop(gadj);
            let (sm, sm_dinv) = match &filt {
                Some(f) => (f, diagonal_inverse(f)?),
                None => (op, dinv.clone()),
            };
            let rho = spectral_radius(sm, &sm_dinv, params.power_iterations);
            if !(rho > 0.0) {
                return Err(SolveFailure("AMG: the spectral radius estimate of D⁻¹A is not positive".into()));
            }
            let p = smooth_prolongator(sm, &sm_dinv, &t, 4.0 / 3.0 / rho);
            drop(filt);
            drop(t);
            let r = transpose(View::of(&p));
            let ap = spgemm(View::of_csr(op), View::of(&p));
            let ac = spgemm(View::of(&r), View::of(&ap)).into_csr();
            drop(ap);
            transfer_nnz += p.nnz() + r.nnz();
            sizes.push(ac.n);
            nnzs.push(ac.nnz());
            let this = current.take();
            levels.push(Level { a: this, dinv, p, r });
            current = Some(ac);
            nodes = cnodes;
            b = bc;
        }
        let coarse_a = current.as_ref().unwrap_or(a);
        let coarse = Factorization::lu_faer(coarse_a, faer::Par::Seq)
            .map_err(|e| SolveFailure(format!("AMG coarsest level ({} unknowns): {}", coarse_a.n, e.0)))?;
        Ok(Amg { levels, coarse, sweeps: params.sweeps.max(1), n: a.n, sizes, nnzs, transfer_nnz })
    }

    /// Bytes held by the hierarchy (operators of the coarse levels, transfers, diagonals).
    pub fn bytes(&self) -> usize {
        let ops: usize = self.nnzs[1..].iter().sum::<usize>() * 12;
        ops + self.transfer_nnz * 12 + self.sizes.iter().sum::<usize>() * 8
    }

    /// The number of levels (with the coarsest).
    pub fn levels(&self) -> usize {
        self.levels.len() + 1
    }

    /// One V-cycle for A z = r from z = 0 (`a` is the finest operator the hierarchy was built
    /// for).
    pub fn vcycle(&self, a: &Csr, r: &[f64], z: &mut [f64]) {
        assert_eq!(a.n, self.n);
        self.cycle(0, a, r, z);
    }

    fn cycle(&self, l: usize, a0: &Csr, b: &[f64], x: &mut [f64]) {
        if l == self.levels.len() {
            x.copy_from_slice(b);
            self.coarse.solve_in_place(x);
            return;
        }
        let lev = &self.levels[l];
        let a = lev.a.as_ref().unwrap_or(a0);
        // pre-smoothing: forward Gauss–Seidel from zero, which leaves the residual
        // r = b − A x = −U x (U the strictly upper part); further sweeps are symmetric
        let mut res = vec![0.0; a.n];
        forward_gs_from_zero(a, &lev.dinv, b, x, &mut res);
        for _ in 1..self.sweeps {
            backward_gs(a, &lev.dinv, b, x);
            forward_gs(a, &lev.dinv, b, x);
        }
        if self.sweeps > 1 {
            View::of_csr(a).mul(x, &mut res);
            res.par_iter_mut().zip(b.par_iter()).for_each(|(r, bi)| *r = bi - *r);
        }
        let nc = lev.p.ncols;
        let mut bc = vec![0.0; nc];
        View::of(&lev.r).mul(&res, &mut bc);
        drop(res);
        let mut xc = vec![0.0; nc];
        self.cycle(l + 1, a0, &bc, &mut xc);
        View::of(&lev.p).mul_add(&xc, x);
        // post-smoothing: the adjoint of the pre-smoothing (backward first), so that the
        // V-cycle is symmetric for a symmetric A
        for _ in 1..self.sweeps {
            backward_gs(a, &lev.dinv, b, x);
            forward_gs(a, &lev.dinv, b, x);
        }
        backward_gs(a, &lev.dinv, b, x);
    }
}

/// Forward Gauss–Seidel from x = 0 (the rows' columns are sorted, so only the strictly lower
/// part is read), and the residual b − A x = −U x it leaves.
fn forward_gs_from_zero(a: &Csr, dinv: &[f64], b: &[f64], x: &mut [f64], res: &mut [f64]) {
    let n = a.n;
    for i in 0..n {
        let mut s = b[i];
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k] as usize;
            if j >= i {
                break;
            }
            s -= a.val[k] * x[j];
        }
        x[i] = s * dinv[i];
    }
    let xs: &[f64] = x;
    res.par_iter_mut().with_min_len(2048).enumerate().for_each(|(i, r)| {
        let mut s = 0.0;
        for k in (a.row_ptr[i]..a.row_ptr[i + 1]).rev() {
            let j = a.col[k] as usize;
            if j <= i {
                break;
            }
            s -= a.val[k] * xs[j];
        }
        *r = s;
    });
}

/// One Gauss–Seidel sweep over the rows in the order `rows` (forward or backward).
fn gs_sweep(a: &Csr, dinv: &[f64], b: &[f64], x: &mut [f64], rows: impl Iterator<Item = usize>) {
    for i in rows {
        let mut s = b[i];
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k] as usize;
            if j != i {
                s -= a.val[k] * x[j];
            }
        }
        x[i] = s * dinv[i];
    }
}

/// One forward Gauss–Seidel sweep.
fn forward_gs(a: &Csr, dinv: &[f64], b: &[f64], x: &mut [f64]) {
    gs_sweep(a, dinv, b, x, 0..a.n);
}

/// One backward Gauss–Seidel sweep.
fn backward_gs(a: &Csr, dinv: &[f64], b: &[f64], x: &mut [f64]) {
    gs_sweep(a, dinv, b, x, (0..a.n).rev());
}

/// The AMG V-cycle as a preconditioner of its finest matrix.
pub struct AmgPreconditioner<'a> {
    pub amg: &'a Amg,
    pub a: &'a Csr,
}

impl Preconditioner for AmgPreconditioner<'_> {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.amg.vcycle(self.a, r, z);
    }
}
