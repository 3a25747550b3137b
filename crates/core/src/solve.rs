//! Sparse linear algebra: a CSR matrix, sparse LU (UMFPACK from SuiteSparse with the default
//! feature `suitesparse`, faer's otherwise) and faer's sparse Cholesky (symbolic analysis and
//! numeric factorisation once, then back-substitutions), and preconditioned Krylov solvers for
//! very large systems. Parallelism is passed in ([`faer::Par`]), never global.

use serde::Serialize;

#[cfg(feature = "suitesparse")]
pub mod suitesparse;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{self, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::linalg::lu::{self, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// A square sparse matrix in compressed sparse row form (u32 column indices).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Csr {
    pub n: usize,
    pub row_ptr: Vec<usize>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl Csr {
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        use rayon::prelude::*;
        y.par_iter_mut().with_min_len(4096).enumerate().for_each(|(i, yi)| {
            let mut s = 0.0;
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *yi = s;
        });
    }

    /// The transpose, which is this matrix in compressed sparse column form.
    pub fn transpose(&self) -> Csr {
        let (row_ptr, col, val) = transpose_parts(self.n, self.n, &self.row_ptr, &self.col, &self.val);
        Csr { n: self.n, row_ptr, col, val }
    }

    /// max |A − Aᵀ| / max |A|: zero for a symmetric matrix.
    pub fn asymmetry(&self) -> f64 {
        let t = self.transpose();
        let mut amax: f64 = 0.0;
        let mut dmax: f64 = 0.0;
        for i in 0..self.n {
            let (a, b) = (self.row_ptr[i]..self.row_ptr[i + 1], t.row_ptr[i]..t.row_ptr[i + 1]);
            // both rows are sorted by column
            let (mut p, mut q) = (a.start, b.start);
            while p < a.end || q < b.end {
                let cp = if p < a.end { self.col[p] } else { u32::MAX };
                let cq = if q < b.end { t.col[q] } else { u32::MAX };
                let (vp, vq) = if cp == cq {
                    let r = (self.val[p], t.val[q]);
                    p += 1;
                    q += 1;
                    r
                } else if cp < cq {
                    p += 1;
                    (self.val[p - 1], 0.0)
                } else {
                    q += 1;
                    (0.0, t.val[q - 1])
                };
                amax = amax.max(vp.abs());
                dmax = dmax.max((vp - vq).abs());
            }
        }
        if amax > 0.0 {
            dmax / amax
        } else {
            0.0
        }
    }

    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| (self.row_ptr[i]..self.row_ptr[i + 1]).find(|&k| self.col[k] as usize == i).map(|k| self.val[k]).unwrap_or(0.0))
            .collect()
    }
}

/// The transpose of an `nrows × ncols` CSR matrix given by its parts: the CSR parts
/// (`row_ptr`, `col`, `val`) of the `ncols × nrows` transpose, each row in increasing column
/// order.
pub(crate) fn transpose_parts(nrows: usize, ncols: usize, row_ptr: &[usize], col: &[u32], val: &[f64]) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
    let mut count = vec![0usize; ncols + 1];
    for &c in col {
        count[c as usize + 1] += 1;
    }
    for i in 0..ncols {
        count[i + 1] += count[i];
    }
    let mut next = count.clone();
    let mut t_col = vec![0u32; val.len()];
    let mut t_val = vec![0.0; val.len()];
    for i in 0..nrows {
        for k in row_ptr[i]..row_ptr[i + 1] {
            let c = col[k] as usize;
            let d = next[c];
            t_col[d] = i as u32;
            t_val[d] = val[k];
            next[c] += 1;
        }
    }
    (count, t_col, t_val)
}

/// Why a factorisation or solve failed.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveFailure(pub String);

enum Factor {
    Lu {
        symbolic: SymbolicLu<u32>,
        numeric: NumericLu<u32, f64>,
    },
    #[cfg(feature = "suitesparse")]
    Umfpack(suitesparse::Umfpack),
    Llt {
        symbolic: SymbolicCholesky<u32>,
        values: Vec<f64>,
    },
}

/// A factorised matrix: every [`Factorization::solve`] is one back-substitution.
pub struct Factorization {
    factor: Factor,
    n: usize,
    par: Par,
}

impl std::fmt::Debug for Factorization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Factorization({}, n = {})", self.method(), self.n)
    }
}

impl Factorization {
    /// Sparse LU of a general matrix, the direct solver of the non-symmetric systems.
    ///
    /// With the feature `suitesparse` (default): UMFPACK with its default strategy (for these
    /// matrices, whose pattern is symmetric: AMD on A + Aᵀ, threshold partial pivoting,
    /// factors copied out for a sequential solve), on the `lsmps` systems 1.1–1.9× less
    /// factorisation CPU time and 1.5–2.2× less peak memory than faer's LU at 10⁴–10⁵
    /// particles (docs/benchmarks.md, "Sparse LU"; the back-substitution is not faster). The
    /// BLAS is set to one thread, so it runs sequentially and `par` is unused. Without the
    /// feature: [`Factorization::lu_faer`].
    #[cfg(feature = "suitesparse")]
    pub fn lu(a: &Csr, _par: Par) -> Result<Self, SolveFailure> {
        let f = suitesparse::Umfpack::new(a, suitesparse::UmfpackStrategy::Auto)?;
        Ok(Factorization { factor: Factor::Umfpack(f), n: a.n, par: Par::Seq })
    }

    /// Sparse LU of a general matrix, the direct solver of the non-symmetric systems: faer's
    /// LU ([`Factorization::lu_faer`]), the pure-Rust build (feature `suitesparse` off).
    #[cfg(not(feature = "suitesparse"))]
    pub fn lu(a: &Csr, par: Par) -> Result<Self, SolveFailure> {
        Self::lu_faer(a, par)
    }

    /// Sparse LU with the library `solver.lu` names: faer's ([`Factorization::lu_faer`]) or
    /// UMFPACK ([`Factorization::lu`] with the feature `suitesparse`; an error without it).
    pub fn lu_with(a: &Csr, par: Par, library: LuLibrary) -> Result<Self, SolveFailure> {
        match library {
            LuLibrary::Faer => Self::lu_faer(a, par),
            LuLibrary::Umfpack if cfg!(feature = "suitesparse") => Self::lu(a, par),
            LuLibrary::Umfpack => Err(SolveFailure("this build has no UMFPACK (cargo feature `suitesparse` off)".into())),
        }
    }

    /// Which library factorises in [`Factorization::lu`]: `"umfpack"` or `"faer"`.
    pub const LU_BACKEND: &'static str = if cfg!(feature = "suitesparse") { "umfpack" } else { "faer" };

    /// faer's sparse LU of a general matrix (COLAMD ordering, partial pivoting): the pure-Rust
    /// LU, used by [`Factorization::lu`] without the feature `suitesparse` and by the AMG's
    /// coarsest level (a small matrix, where it is fast enough).
    pub fn lu_faer(a: &Csr, par: Par) -> Result<Self, SolveFailure> {
        if a.row_ptr.len() != a.n + 1 || a.row_ptr[a.n] != a.nnz() || a.col.iter().any(|&c| c as usize >= a.n) {
            return Err(SolveFailure("malformed CSR matrix".into()));
        }
        let csc = a.transpose(); // CSR of Aᵀ = CSC of A
        let col_ptr: Vec<u32> = csc.row_ptr.iter().map(|&v| v as u32).collect();
        if csc.nnz() > u32::MAX as usize {
            return Err(SolveFailure("more than 4e9 non-zeros".into()));
        }
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &col_ptr, None, &csc.col);
        let mat = SparseColMatRef::new(sym, &csc.val);
        let symbolic = lu::factorize_symbolic_lu(sym, Default::default()).map_err(|e| SolveFailure(format!("symbolic LU: {e:?}")))?;
        let mut numeric = NumericLu::new();
        let mut buf = MemBuffer::try_new(symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default()))
            .map_err(|_| SolveFailure("out of memory for the LU workspace".into()))?;
        symbolic
            .factorize_numeric_lu(&mut numeric, mat, par, MemStack::new(&mut buf), Default::default())
            .map_err(|e| SolveFailure(format!("numeric LU: {e:?} (the matrix is singular: is the body supported?)")))?;
        Ok(Factorization { factor: Factor::Lu { symbolic, numeric }, n: a.n, par })
    }

    /// Sparse Cholesky of a symmetric positive definite matrix (AMD ordering); reads the lower
    /// triangle.
    pub fn cholesky(a: &Csr, par: Par) -> Result<Self, SolveFailure> {
        // CSC lower triangle = CSR upper triangle of the symmetric matrix.
        let mut col_ptr = Vec::with_capacity(a.n + 1);
        let mut rows = Vec::new();
        let mut vals = Vec::new();
        col_ptr.push(0u32);
        for i in 0..a.n {
            for k in a.row_ptr[i]..a.row_ptr[i + 1] {
                if a.col[k] as usize >= i {
                    rows.push(a.col[k]);
                    vals.push(a.val[k]);
                }
            }
            col_ptr.push(rows.len() as u32);
        }
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &col_ptr, None, &rows);
        let mat = SparseColMatRef::new(sym, &vals);
        let symbolic = cholesky::factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
            .map_err(|e| SolveFailure(format!("symbolic Cholesky: {e:?}")))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let mut buf = MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
            .map_err(|_| SolveFailure("out of memory for the Cholesky workspace".into()))?;
        symbolic
            .factorize_numeric_llt(&mut values, mat, Side::Lower, Default::default(), par, MemStack::new(&mut buf), Default::default())
            .map_err(|e| SolveFailure(format!("numeric Cholesky: {e:?} (the matrix is not positive definite: is the body supported?)")))?;
        Ok(Factorization { factor: Factor::Llt { symbolic, values }, n: a.n, par })
    }

    /// `"lu"` or `"cholesky"` (whichever library factorised: see [`Factorization::backend`]).
    pub fn method(&self) -> &'static str {
        match self.factor {
            Factor::Lu { .. } => "lu",
            #[cfg(feature = "suitesparse")]
            Factor::Umfpack(_) => "lu",
            Factor::Llt { .. } => "cholesky",
        }
    }

    /// The library that factorised: `"faer"` or `"umfpack"`.
    pub fn backend(&self) -> &'static str {
        match self.factor {
            Factor::Lu { .. } | Factor::Llt { .. } => "faer",
            #[cfg(feature = "suitesparse")]
            Factor::Umfpack(_) => "umfpack",
        }
    }

    /// Solves A x = b in place (b becomes x). Should the back-substitution fail (it cannot
    /// with a factorisation made here, but UMFPACK reports errors such as running out of
    /// memory), b is filled with NaN, which every residual check refuses; use
    /// [`Factorization::try_solve_in_place`] for the error itself.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        if self.try_solve_in_place(b).is_err() {
            b.iter_mut().for_each(|v| *v = f64::NAN);
        }
    }

    /// Solves A x = b in place (b becomes x); an error when b has the wrong length or the
    /// library reports a failure.
    pub fn try_solve_in_place(&self, b: &mut [f64]) -> Result<(), SolveFailure> {
        let n = self.n;
        if b.len() != n {
            return Err(SolveFailure(format!("right-hand side of length {} for {n} unknowns", b.len())));
        }
        match &self.factor {
            Factor::Lu { symbolic, numeric } => {
                let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
                let mut buf = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, self.par));
                lu::LuRef::new_unchecked(symbolic, numeric).solve_in_place_with_conj(Conj::No, rhs, self.par, MemStack::new(&mut buf));
            }
            Factor::Llt { symbolic, values } => {
                let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
                let mut buf = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, self.par));
                cholesky::LltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, rhs, self.par, MemStack::new(&mut buf));
            }
            #[cfg(feature = "suitesparse")]
            Factor::Umfpack(f) => {
                let rhs = b.to_vec();
                f.solve(&rhs, b)?;
            }
        }
        Ok(())
    }
}

/// Relative residual ‖A x − b‖ / ‖b‖ (‖A x‖ when b = 0).
pub fn relative_residual(a: &Csr, x: &[f64], b: &[f64]) -> f64 {
    let mut ax = vec![0.0; a.n];
    a.mul(x, &mut ax);
    let num: f64 = ax.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    if den > 0.0 {
        num / den
    } else {
        num
    }
}

/// Incomplete LU with zero fill, ILU(0), on the pattern of A.
pub struct Ilu0 {
    a: Csr,
    diag: Vec<usize>,
}

impl Ilu0 {
    pub fn new(a: &Csr) -> Result<Self, SolveFailure> {
        let mut m = a.clone();
        let n = m.n;
        let mut diag = vec![usize::MAX; n];
        for i in 0..n {
            for k in m.row_ptr[i]..m.row_ptr[i + 1] {
                if m.col[k] as usize == i {
                    diag[i] = k;
                }
            }
            if diag[i] == usize::MAX {
                return Err(SolveFailure(format!("ILU(0): row {i} has no diagonal entry")));
            }
        }
        let mut pos = vec![usize::MAX; n];
        for i in 0..n {
            let (s, e) = (m.row_ptr[i], m.row_ptr[i + 1]);
            for k in s..e {
                pos[m.col[k] as usize] = k;
            }
            for k in s..e {
                let j = m.col[k] as usize;
                if j >= i {
                    break;
                }
                let piv = m.val[diag[j]];
                if piv == 0.0 {
                    return Err(SolveFailure(format!("ILU(0): zero pivot at row {j}")));
                }
                let l = m.val[k] / piv;
                m.val[k] = l;
                for kk in diag[j] + 1..m.row_ptr[j + 1] {
                    let c = m.col[kk] as usize;
                    let p = pos[c];
                    if p != usize::MAX {
                        m.val[p] -= l * m.val[kk];
                    }
                }
            }
            for k in s..e {
                pos[m.col[k] as usize] = usize::MAX;
            }
            if m.val[diag[i]] == 0.0 || !m.val[diag[i]].is_finite() {
                return Err(SolveFailure(format!("ILU(0): zero or non-finite pivot at row {i}")));
            }
        }
        Ok(Ilu0 { a: m, diag })
    }

    /// z = (LU)⁻¹ r.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let m = &self.a;
        for i in 0..m.n {
            let mut s = r[i];
            for k in m.row_ptr[i]..self.diag[i] {
                s -= m.val[k] * z[m.col[k] as usize];
            }
            z[i] = s;
        }
        for i in (0..m.n).rev() {
            let mut s = z[i];
            for k in self.diag[i] + 1..m.row_ptr[i + 1] {
                s -= m.val[k] * z[m.col[k] as usize];
            }
            z[i] = s / m.val[self.diag[i]];
        }
    }
}

/// Outcome of an iterative solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterativeResult {
    pub iterations: u64,
    pub residual: f64,
}

use rayon::prelude::*;

/// A preconditioner: z = M⁻¹ r.
pub trait Preconditioner: Sync {
    fn apply(&self, r: &[f64], z: &mut [f64]);
}

impl Preconditioner for Ilu0 {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        Ilu0::apply(self, r, z)
    }
}

// ---------------------------------------------------------------------------------------------
// Deterministic vector kernels.

/// Chunk length of the deterministic reductions (independent of the thread count).
const CHUNK: usize = 8192;

/// Σ a_i b_i, summed in fixed chunks combined in order.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> =
        a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)).map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>()).collect();
    parts.iter().sum()
}

pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Right-preconditioned BiCGSTAB (with ILU(0) or the AMG V-cycle): solves A x = b from the
/// initial guess in `x`.
pub fn bicgstab<M: Preconditioner + ?Sized>(
    a: &Csr,
    m: &M,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: u64,
) -> Result<IterativeResult, SolveFailure> {
    let n = a.n;
    let bnorm = dot(b, b).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(IterativeResult { iterations: 0, residual: 0.0 });
    }
    // The recursive residual drifts from the true one b − A x, and BiCGSTAB can stagnate
    // (ρ = 0): both restart from the true residual of the current x, at most RESTARTS times.
    const RESTARTS: u32 = 5;
    let true_residual = |x: &[f64], r: &mut [f64]| {
        a.mul(x, r);
        r.par_iter_mut().zip(b.par_iter()).for_each(|(ri, bi)| *ri = bi - *ri);
        dot(r, r).sqrt() / bnorm
    };
    let mut r = vec![0.0; n];
    let mut v = vec![0.0; n];
    let mut p = vec![0.0; n];
    let mut phat = vec![0.0; n];
    let mut s = vec![0.0; n];
    let mut shat = vec![0.0; n];
    let mut t = vec![0.0; n];
    let mut it = 0u64;
    let mut restarts = 0u32;
    loop {
        let rn = true_residual(x, &mut r);
        if rn < tol {
            return Ok(IterativeResult { iterations: it, residual: rn });
        }
        if restarts > RESTARTS {
            // converged by the recursive residual every time: the caller checks the true one
            return Ok(IterativeResult { iterations: it, residual: rn });
        }
        restarts += 1;
        let r0 = r.clone();
        let (mut rho, mut alpha, mut omega) = (1.0, 1.0, 1.0);
        v.iter_mut().for_each(|e| *e = 0.0);
        p.iter_mut().for_each(|e| *e = 0.0);
        loop {
            it += 1;
            if it > max_iter {
                let res = true_residual(x, &mut r);
                return Err(SolveFailure(format!("BiCGSTAB did not converge in {max_iter} iterations (relative residual {res:.3e})")));
            }
            let rho_new = dot(&r0, &r);
            if !rho_new.is_finite() {
                return Err(SolveFailure(format!("BiCGSTAB broke down at iteration {it} (rho = {rho_new:e})")));
            }
            if rho_new == 0.0 {
                if restarts > RESTARTS {
                    let res = true_residual(x, &mut r);
                    return Err(SolveFailure(format!(
                        "BiCGSTAB broke down at iteration {it} (rho = 0 after {RESTARTS} restarts; relative residual {res:.3e})"
                    )));
                }
                break; // restart
            }
            let beta = (rho_new / rho) * (alpha / omega);
            rho = rho_new;
            p.par_iter_mut().zip(r.par_iter().zip(v.par_iter())).for_each(|(pi, (ri, vi))| *pi = ri + beta * (*pi - omega * vi));
            m.apply(&p, &mut phat);
            a.mul(&phat, &mut v);
            alpha = rho / dot(&r0, &v);
            s.par_iter_mut().zip(r.par_iter().zip(v.par_iter())).for_each(|(si, (ri, vi))| *si = ri - alpha * vi);
            let snorm = dot(&s, &s).sqrt();
            if snorm / bnorm < tol {
                x.par_iter_mut().zip(phat.par_iter()).for_each(|(xi, pi)| *xi += alpha * pi);
                break; // check the true residual
            }
            m.apply(&s, &mut shat);
            a.mul(&shat, &mut t);
            omega = dot(&t, &s) / dot(&t, &t);
            x.par_iter_mut().zip(phat.par_iter().zip(shat.par_iter())).for_each(|(xi, (pi, si))| *xi += alpha * pi + omega * si);
            r.par_iter_mut().zip(s.par_iter().zip(t.par_iter())).for_each(|(ri, (si, ti))| *ri = si - omega * ti);
            let rn = dot(&r, &r).sqrt() / bnorm;
            if !rn.is_finite() {
                return Err(SolveFailure(format!("BiCGSTAB broke down at iteration {it} (residual {rn:e})")));
            }
            if rn < tol || omega == 0.0 {
                break; // check the true residual, or restart
            }
        }
    }
}

/// Preconditioned conjugate gradients for a symmetric positive definite A (and a symmetric
/// positive definite preconditioner): solves A x = b from the initial guess in `x`, until the
/// relative residual ‖r‖/‖b‖ is below `tol`.
pub fn cg<M: Preconditioner + ?Sized>(
    a: &Csr,
    m: &M,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: u64,
) -> Result<IterativeResult, SolveFailure> {
    let n = a.n;
    let bnorm = norm(b);
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(IterativeResult { iterations: 0, residual: 0.0 });
    }
    let mut r = vec![0.0; n];
    a.mul(x, &mut r);
    r.par_iter_mut().zip(b.par_iter()).for_each(|(ri, bi)| *ri = bi - *ri);
    let mut rn = norm(&r) / bnorm;
    if rn < tol {
        return Ok(IterativeResult { iterations: 0, residual: rn });
    }
    let mut z = vec![0.0; n];
    m.apply(&r, &mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut q = vec![0.0; n];
    let mut restarts = 0u32;
    for it in 1..=max_iter {
        a.mul(&p, &mut q);
        let pq = dot(&p, &q);
        if !(pq > 0.0) || !pq.is_finite() || !(rz > 0.0) {
            return Err(SolveFailure(format!(
                "CG broke down at iteration {it} (pᵀAp = {pq:e}, rᵀz = {rz:e}; relative residual {rn:.3e}): the matrix or the preconditioner is not positive definite"
            )));
        }
        let alpha = rz / pq;
        x.par_iter_mut().zip(p.par_iter()).for_each(|(xi, pi)| *xi += alpha * pi);
        r.par_iter_mut().zip(q.par_iter()).for_each(|(ri, qi)| *ri -= alpha * qi);
        rn = norm(&r) / bnorm;
        if !rn.is_finite() {
            return Err(SolveFailure(format!("CG broke down at iteration {it} (residual {rn:e})")));
        }
        if rn < tol {
            // the recursive residual drifts from the true one: check it, and restart from it
            // (at most 5 times; then the caller checks the true residual)
            a.mul(x, &mut r);
            r.par_iter_mut().zip(b.par_iter()).for_each(|(ri, bi)| *ri = bi - *ri);
            rn = norm(&r) / bnorm;
            if rn < tol || restarts >= 5 {
                return Ok(IterativeResult { iterations: it, residual: rn });
            }
            restarts += 1;
            m.apply(&r, &mut z);
            rz = dot(&r, &z);
            p.copy_from_slice(&z);
            continue;
        }
        m.apply(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut().zip(z.par_iter()).for_each(|(pi, zi)| *pi = zi + beta * *pi);
    }
    Err(SolveFailure(format!("CG did not converge in {max_iter} iterations (relative residual {rn:.3e})")))
}

/// Linear solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum LinearMethod {
    /// Sparse LU (`paper`, `consistent`, `lsmps`: UMFPACK with the feature `suitesparse`, else
    /// faer) or sparse Cholesky (`variational`, faer).
    Direct,
    /// Preconditioned Krylov iteration: CG (`variational`, symmetric) or BiCGSTAB (the
    /// collocation schemes), preconditioned by [`PreconditionerKind`].
    Iterative,
}

/// Preconditioner of the iterative solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum PreconditionerKind {
    /// Smoothed-aggregation algebraic multigrid (one V-cycle), [`crate::amg`]: CG for the
    /// symmetric `variational` matrix, BiCGSTAB for the others.
    Amg,
    /// Incomplete LU with zero fill, with BiCGSTAB for every scheme.
    Ilu0,
}

/// The library of the sparse LU of the non-symmetric systems (`solver.lu`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash, Default)]
#[serde(rename_all = "lowercase")]
pub enum LuLibrary {
    /// faer's LU (the default): its back-substitution is the faster one, and a creep march is
    /// mostly back-substitutions (the paper's plate: 13.2 s against 16.2 s with UMFPACK).
    #[default]
    Faer,
    /// UMFPACK (SuiteSparse, feature `suitesparse`): 1.1–1.9× less factorisation CPU time and
    /// 1.5–2.3× less peak memory (docs/benchmarks.md, "Sparse LU"), for large preloads.
    Umfpack,
}

impl LuLibrary {
    pub fn is_default(&self) -> bool {
        *self == LuLibrary::default()
    }
}

/// Validated `solver` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverSpec {
    pub linear: LinearMethod,
    /// The library of the direct LU; default `faer`. Left out of the resolved scene at its
    /// default, so that the stage input hashes of existing scenes do not change.
    #[serde(skip_serializing_if = "LuLibrary::is_default")]
    pub lu: LuLibrary,
    /// Preconditioner of `iterative`; default `amg`.
    pub preconditioner: PreconditionerKind,
    /// Largest accepted relative residual ‖K U − f‖ / ‖f‖ of a solve, in (0, 1e-2]; default 1e-8.
    pub residual_tolerance: f64,
    /// Stopping tolerance of the iterative solver (relative residual), in (0, 1e-2]; default 1e-10.
    pub iterative_tolerance: f64,
    /// Iteration limit of the iterative solver, ≥ 1; default 20000.
    pub max_iterations: u64,
}
