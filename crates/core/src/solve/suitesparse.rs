//! A thin binding to SuiteSparse's sparse LU factorisations, UMFPACK and KLU (the system
//! library, Debian `libsuitesparse-dev`), behind the cargo feature `suitesparse` (on by
//! default). This is the only module that declares foreign functions.
//!
//! Why: the non-symmetric systems of the collocation schemes (`lsmps`, `consistent`, `paper`)
//! factor 10–15× slower with faer's sparse LU than the symmetric ones with its Cholesky;
//! UMFPACK (multifrontal, BLAS-3 on its frontal matrices, AMD on A + Aᵀ for a matrix whose
//! pattern is symmetric, as these are) needed 1.1–1.9× less CPU time and 1.5–2.3× less peak
//! memory than faer's LU on the lsmps matrices of 10⁴ and 10⁵ particles (docs/benchmarks.md,
//! "Sparse LU"): better, not the order of magnitude hoped for. KLU is bound too, for the
//! comparison only (4–6× slower than UMFPACK there).
//!
//! The 64-bit-index versions (`umfpack_dl_*`, `klu_l_*`) are used, so that neither the
//! matrix nor the factors overflow a 32-bit index.
//!
//! Determinism: UMFPACK is sequential itself; its only parallelism is in the BLAS it calls
//! (OpenBLAS on Debian), and that changes the bits: the lsmps preload of 20 016 unknowns gave
//! different solutions with `OPENBLAS_NUM_THREADS=1` and `2` (docs/benchmarks.md, "Sparse
//! LU"). So before each factorisation the BLAS is set to one thread ([`blas_single_thread`]),
//! and `tests/unit/sparse_lu.rs` checks that the solution is bit-identical whatever
//! `OPENBLAS_NUM_THREADS` says. KLU calls no BLAS.
//!
//! Thread safety: an [`Umfpack`] holds plain vectors (the factors copied out of UMFPACK) and
//! is shared between threads like any value. KLU's solve writes into a workspace of its
//! numeric object, so [`Klu`] is `Send` but not `Sync` and its solve takes `&mut self`.

use std::ffi::c_void;
use std::os::raw::c_double;

use super::{Csr, SolveFailure};

type Long = i64; // SuiteSparse_long on 64-bit Linux

const UMFPACK_CONTROL: usize = 20;
const UMFPACK_INFO: usize = 90;
const UMFPACK_STRATEGY: usize = 5;
const UMFPACK_STRATEGY_UNSYMMETRIC: f64 = 1.0;
const UMFPACK_IRSTEP: usize = 7;
const UMFPACK_OK: Long = 0;
const UMFPACK_WARNING_SINGULAR_MATRIX: Long = 1;
const UMFPACK_PEAK_MEMORY: usize = 41;
const UMFPACK_LNZ: usize = 43;
const UMFPACK_UNZ: usize = 44;
const UMFPACK_STRATEGY_USED: usize = 18;
const UMFPACK_RCOND: usize = 67;

#[link(name = "umfpack")]
extern "C" {
    fn umfpack_dl_defaults(control: *mut c_double);
    fn umfpack_dl_symbolic(
        n_row: Long,
        n_col: Long,
        ap: *const Long,
        ai: *const Long,
        ax: *const c_double,
        symbolic: *mut *mut c_void,
        control: *const c_double,
        info: *mut c_double,
    ) -> Long;
    fn umfpack_dl_numeric(
        ap: *const Long,
        ai: *const Long,
        ax: *const c_double,
        symbolic: *mut c_void,
        numeric: *mut *mut c_void,
        control: *const c_double,
        info: *mut c_double,
    ) -> Long;
    fn umfpack_dl_get_lunz(
        lnz: *mut Long,
        unz: *mut Long,
        n_row: *mut Long,
        n_col: *mut Long,
        nz_udiag: *mut Long,
        numeric: *mut c_void,
    ) -> Long;
    fn umfpack_dl_get_numeric(
        lp: *mut Long,
        lj: *mut Long,
        lx: *mut c_double,
        up: *mut Long,
        ui: *mut Long,
        ux: *mut c_double,
        p: *mut Long,
        q: *mut Long,
        dx: *mut c_double,
        do_recip: *mut Long,
        rs: *mut c_double,
        numeric: *mut c_void,
    ) -> Long;
    fn umfpack_dl_free_symbolic(symbolic: *mut *mut c_void);
    fn umfpack_dl_free_numeric(numeric: *mut *mut c_void);
}

extern "C" {
    /// glibc's dlsym (in libc itself since glibc 2.34).
    fn dlsym(handle: *mut c_void, symbol: *const std::os::raw::c_char) -> *mut c_void;
}

/// Sets the BLAS that UMFPACK calls to one thread, for results that do not depend on the
/// thread count (`--threads` and the assembly's rayon pool are unaffected). A BLAS's thread
/// count is the one setting of its library for the whole process, so this is a process-wide
/// side effect, but nothing else in mpscreep calls the system BLAS (faer has its own kernels).
/// The setter is looked up at run time (OpenBLAS, BLIS, MKL), so that any BLAS the system's
/// `libblas.so.3` points to links; a BLAS without one (the reference BLAS) is sequential.
pub fn blas_single_thread() {
    const SETTERS: [&[u8]; 4] =
        [b"openblas_set_num_threads\0", b"goto_set_num_threads\0", b"bli_thread_set_num_threads\0", b"MKL_Set_Num_Threads\0"];
    for name in SETTERS {
        // SAFETY: RTLD_DEFAULT (a null handle on glibc) searches the loaded objects; the name is
        // NUL-terminated. Each of these setters has the C signature void f(int) (BLIS: a
        // dim_t = int64 argument, for which passing 1 in the first integer register is the same
        // on x86-64 and aarch64).
        unsafe {
            let f = dlsym(std::ptr::null_mut(), name.as_ptr().cast());
            if !f.is_null() {
                if name.starts_with(b"bli_") {
                    let set = std::mem::transmute::<*mut c_void, extern "C" fn(i64)>(f);
                    set(1);
                } else {
                    let set = std::mem::transmute::<*mut c_void, extern "C" fn(std::os::raw::c_int)>(f);
                    set(1);
                }
            }
        }
    }
}

/// `klu_l_common` of SuiteSparse 5 (klu.h), field for field.
#[repr(C)]
struct KluCommon {
    tol: c_double,
    memgrow: c_double,
    initmem_amd: c_double,
    initmem: c_double,
    maxwork: c_double,
    btf: Long,
    ordering: Long,
    scale: Long,
    user_order: *mut c_void,
    user_data: *mut c_void,
    halt_if_singular: Long,
    status: Long,
    nrealloc: Long,
    structural_rank: Long,
    numerical_rank: Long,
    singular_col: Long,
    noffdiag: Long,
    flops: c_double,
    rcond: c_double,
    condest: c_double,
    rgrowth: c_double,
    work: c_double,
    memusage: usize,
    mempeak: usize,
}

#[link(name = "klu")]
extern "C" {
    fn klu_l_defaults(common: *mut KluCommon) -> Long;
    fn klu_l_analyze(n: Long, ap: *mut Long, ai: *mut Long, common: *mut KluCommon) -> *mut c_void;
    fn klu_l_factor(ap: *mut Long, ai: *mut Long, ax: *mut c_double, symbolic: *mut c_void, common: *mut KluCommon) -> *mut c_void;
    fn klu_l_solve(symbolic: *mut c_void, numeric: *mut c_void, ldim: Long, nrhs: Long, b: *mut c_double, common: *mut KluCommon) -> Long;
    fn klu_l_free_symbolic(symbolic: *mut *mut c_void, common: *mut KluCommon) -> Long;
    fn klu_l_free_numeric(numeric: *mut *mut c_void, common: *mut KluCommon) -> Long;
}

/// A CSR matrix as the compressed sparse columns (64-bit indices) SuiteSparse reads.
struct Csc {
    n: usize,
    ptr: Vec<Long>,
    idx: Vec<Long>,
    val: Vec<f64>,
}

impl Csc {
    fn of(a: &Csr) -> Result<Self, SolveFailure> {
        if a.n == 0 {
            return Err(SolveFailure("the matrix has no unknowns".into()));
        }
        if a.row_ptr.len() != a.n + 1 || a.row_ptr[a.n] != a.nnz() || a.col.len() != a.nnz() || a.col.iter().any(|&c| c as usize >= a.n) {
            return Err(SolveFailure("malformed CSR matrix".into()));
        }
        if let Some(i) = a.val.iter().position(|v| !v.is_finite()) {
            return Err(SolveFailure(format!("the matrix has a non-finite entry (non-zero {i})")));
        }
        let t = a.transpose(); // CSR of Aᵀ = CSC of A
        Ok(Csc { n: a.n, ptr: t.row_ptr.iter().map(|&p| p as Long).collect(), idx: t.col.iter().map(|&c| c as Long).collect(), val: t.val })
    }
}

/// Statistics of a factorisation, for the benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorStats {
    /// Non-zeros of L + U (UMFPACK: both diagonals counted, as it reports them).
    pub lu_nnz: f64,
    /// Peak memory of the factorisation as the library counts it (bytes).
    pub peak_bytes: f64,
    /// Reciprocal condition estimate (UMFPACK: min |U_kk| / max |U_kk|).
    pub rcond: f64,
    /// UMFPACK's strategy used: 1 unsymmetric (COLAMD), 3 symmetric (AMD on A + Aᵀ).
    pub strategy: f64,
}

/// An UMFPACK LU factorisation P R A Q = L U (R a row scaling, P and Q permutations), with
/// the factors copied out of UMFPACK's numeric object into plain compressed rows (L) and
/// columns (U), and UMFPACK's objects freed.
///
/// Why copied: umfpack_dl_solve walks the factors in UMFPACK's element storage; on the lsmps
/// matrix of 6 092 unknowns it took 23 ms with its default iterative refinement and 10 ms
/// without, against 2.8 ms for faer's back-substitution, and 4.8–8.6 ms for the two plain
/// sweeps here (one loaded machine, docs/benchmarks.md, "Sparse LU"). The creep march does
/// one back-substitution per step. The sweeps over L by rows and U by columns are sequential
/// and need no workspace but one vector, so the solve is deterministic and the value can be
/// shared between threads.
pub struct Umfpack {
    n: usize,
    /// L (unit lower triangular) by rows, the unit diagonal left out.
    l_ptr: Vec<usize>,
    l_col: Vec<u32>,
    l_val: Vec<f64>,
    /// U (upper triangular) by columns, the diagonal left out (in `u_diag`).
    u_ptr: Vec<usize>,
    u_row: Vec<u32>,
    u_val: Vec<f64>,
    u_diag: Vec<f64>,
    /// Row k of P R A is row p[k] of A; column k of A Q is column q[k] of A.
    p: Vec<u32>,
    q: Vec<u32>,
    /// Row scaling: row i of R A is row i of A times `scale[i]`.
    scale: Vec<f64>,
    pub stats: FactorStats,
}

/// UMFPACK's fill-reducing ordering strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UmfpackStrategy {
    /// UMFPACK's default: it chooses (AMD on A + Aᵀ for a nearly symmetric pattern).
    Auto,
    /// COLAMD on A with column-tree post-ordering, as faer's LU orders.
    Unsymmetric,
}

/// The symbolic and numeric objects of one factorisation, freed when dropped.
struct UmfpackObjects {
    symbolic: *mut c_void,
    numeric: *mut c_void,
}

impl Drop for UmfpackObjects {
    fn drop(&mut self) {
        // SAFETY: each pointer is null or was made by UMFPACK and is freed once (the free
        // functions set it to null).
        unsafe {
            if !self.numeric.is_null() {
                umfpack_dl_free_numeric(&mut self.numeric);
            }
            if !self.symbolic.is_null() {
                umfpack_dl_free_symbolic(&mut self.symbolic);
            }
        }
    }
}

fn to_u32(v: Vec<Long>) -> Vec<u32> {
    v.into_iter().map(|i| i as u32).collect()
}

impl Umfpack {
    /// Factorises A (symbolic analysis, then numeric factorisation) and copies the factors
    /// out. A singular matrix (a zero pivot) is an error.
    pub fn new(a: &Csr, strategy: UmfpackStrategy) -> Result<Self, SolveFailure> {
        if a.n > u32::MAX as usize {
            return Err(SolveFailure("more than 4e9 unknowns".into()));
        }
        let csc = Csc::of(a)?;
        let n = csc.n as Long;
        let mut control = [0.0; UMFPACK_CONTROL];
        let mut info = [0.0; UMFPACK_INFO];
        // SAFETY: control has UMFPACK_CONTROL entries.
        unsafe { umfpack_dl_defaults(control.as_mut_ptr()) };
        if strategy == UmfpackStrategy::Unsymmetric {
            control[UMFPACK_STRATEGY] = UMFPACK_STRATEGY_UNSYMMETRIC;
        }
        // No iterative refinement (the solve is ours, and callers check the true residual).
        control[UMFPACK_IRSTEP] = 0.0;
        let mut obj = UmfpackObjects { symbolic: std::ptr::null_mut(), numeric: std::ptr::null_mut() };
        // SAFETY: the CSC arrays are valid (checked in Csc::of: n + 1 pointers, indices < n)
        // and outlive the call; the out-pointer is owned by `obj`, freed by its Drop.
        let status = unsafe {
            umfpack_dl_symbolic(
                n,
                n,
                csc.ptr.as_ptr(),
                csc.idx.as_ptr(),
                csc.val.as_ptr(),
                &mut obj.symbolic,
                control.as_ptr(),
                info.as_mut_ptr(),
            )
        };
        if status != UMFPACK_OK {
            return Err(SolveFailure(format!("UMFPACK symbolic analysis failed: {}", umfpack_status(status))));
        }
        // The numeric factorisation is where UMFPACK calls the BLAS.
        blas_single_thread();
        // SAFETY: as above; the symbolic object was made by umfpack_dl_symbolic of this pattern.
        let status = unsafe {
            umfpack_dl_numeric(
                csc.ptr.as_ptr(),
                csc.idx.as_ptr(),
                csc.val.as_ptr(),
                obj.symbolic,
                &mut obj.numeric,
                control.as_ptr(),
                info.as_mut_ptr(),
            )
        };
        let stats = FactorStats {
            lu_nnz: info[UMFPACK_LNZ] + info[UMFPACK_UNZ],
            peak_bytes: info[UMFPACK_PEAK_MEMORY] * 8.0, // in Units of 8 bytes
            rcond: info[UMFPACK_RCOND],
            strategy: info[UMFPACK_STRATEGY_USED],
        };
        if status == UMFPACK_WARNING_SINGULAR_MATRIX {
            return Err(SolveFailure("numeric LU (UMFPACK): the matrix is singular (a zero pivot): is the body supported?".into()));
        }
        if status != UMFPACK_OK {
            return Err(SolveFailure(format!("numeric LU (UMFPACK) failed: {}", umfpack_status(status))));
        }
        if !(stats.rcond > 0.0) {
            return Err(SolveFailure(format!(
                "numeric LU (UMFPACK): the matrix is singular (reciprocal condition estimate {:e}): is the body supported?",
                stats.rcond
            )));
        }
        drop(csc);
        // The factors' sizes, then L and U one after the other (UMFPACK's indices are 64-bit;
        // ours 32-bit, converted per factor to keep the peak low).
        let (mut lnz, mut unz, mut nr, mut nc, mut nzud) = (0, 0, 0, 0, 0);
        // SAFETY: a valid numeric object; the outputs are plain integers.
        let status = unsafe { umfpack_dl_get_lunz(&mut lnz, &mut unz, &mut nr, &mut nc, &mut nzud, obj.numeric) };
        if status != UMFPACK_OK || nr != n || nc != n || nzud != n {
            return Err(SolveFailure(format!("UMFPACK: could not read the factors' sizes: {}", umfpack_status(status))));
        }
        let null_i = std::ptr::null_mut::<Long>();
        let null_d = std::ptr::null_mut::<f64>();
        let (mut lp, mut lj, mut lx) = (vec![0 as Long; a.n + 1], vec![0 as Long; lnz as usize], vec![0.0; lnz as usize]);
        let (mut p, mut q, mut rs) = (vec![0 as Long; a.n], vec![0 as Long; a.n], vec![0.0; a.n]);
        let mut do_recip: Long = 0;
        // SAFETY: each array has the size umfpack_dl_get_lunz gave; absent parts are null.
        let status = unsafe {
            umfpack_dl_get_numeric(
                lp.as_mut_ptr(),
                lj.as_mut_ptr(),
                lx.as_mut_ptr(),
                null_i,
                null_i,
                null_d,
                p.as_mut_ptr(),
                q.as_mut_ptr(),
                null_d,
                &mut do_recip,
                rs.as_mut_ptr(),
                obj.numeric,
            )
        };
        if status != UMFPACK_OK {
            return Err(SolveFailure(format!("UMFPACK: could not copy L: {}", umfpack_status(status))));
        }
        // L by rows without its unit diagonal (the last entry of each row).
        let (l_ptr, l_col, l_val) = without_diagonal(a.n, &lp, &lj, &lx);
        drop((lp, lj, lx));
        let (mut up, mut ui, mut ux, mut dx) =
            (vec![0 as Long; a.n + 1], vec![0 as Long; unz as usize], vec![0.0; unz as usize], vec![0.0; a.n]);
        // SAFETY: as above.
        let status = unsafe {
            umfpack_dl_get_numeric(
                null_i,
                null_i,
                null_d,
                up.as_mut_ptr(),
                ui.as_mut_ptr(),
                ux.as_mut_ptr(),
                null_i,
                null_i,
                dx.as_mut_ptr(),
                null_i,
                null_d,
                obj.numeric,
            )
        };
        if status != UMFPACK_OK {
            return Err(SolveFailure(format!("UMFPACK: could not copy U: {}", umfpack_status(status))));
        }
        drop(obj);
        // U by columns without its diagonal (kept apart in `dx`).
        let (u_ptr, u_row, u_val) = without_diagonal(a.n, &up, &ui, &ux);
        drop((up, ui, ux));
        if let Some(k) = dx.iter().position(|d| *d == 0.0 || !d.is_finite()) {
            return Err(SolveFailure(format!("numeric LU (UMFPACK): the matrix is singular (pivot {k} is {})", dx[k])));
        }
        let scale = if do_recip != 0 { rs } else { rs.into_iter().map(|r| 1.0 / r).collect() };
        Ok(Umfpack { n: a.n, l_ptr, l_col, l_val, u_ptr, u_row, u_val, u_diag: dx, p: to_u32(p), q: to_u32(q), scale, stats })
    }

    /// Solves A x = b: c = P R b, L y = c (by rows), U z = y (by columns), x = Q z. Sequential,
    /// so the bits do not depend on any thread count.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) -> Result<(), SolveFailure> {
        let n = self.n;
        if b.len() != n || x.len() != n {
            return Err(SolveFailure(format!("right-hand side of length {} for {n} unknowns", b.len())));
        }
        let mut y: Vec<f64> = self.p.iter().map(|&i| b[i as usize] * self.scale[i as usize]).collect();
        for i in 0..n {
            let mut s = y[i];
            for k in self.l_ptr[i]..self.l_ptr[i + 1] {
                s -= self.l_val[k] * y[self.l_col[k] as usize];
            }
            y[i] = s;
        }
        for j in (0..n).rev() {
            let zj = y[j] / self.u_diag[j];
            y[j] = zj;
            for k in self.u_ptr[j]..self.u_ptr[j + 1] {
                y[self.u_row[k] as usize] -= self.u_val[k] * zj;
            }
        }
        for (k, &j) in self.q.iter().enumerate() {
            x[j as usize] = y[k];
        }
        Ok(())
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Bytes held by the copied factors.
    pub fn bytes(&self) -> usize {
        (self.l_val.len() + self.u_val.len()) * 12 + self.n * (8 * 4 + 16)
    }
}

fn umfpack_status(status: Long) -> String {
    let what = match status {
        -1 => "out of memory",
        -3 => "invalid numeric object",
        -4 => "invalid symbolic object",
        -5 => "argument missing",
        -6 => "n is not positive",
        -8 => "invalid matrix",
        -11 => "different pattern",
        -13 => "invalid system",
        -15 => "invalid permutation",
        -18 => "ordering failed",
        -911 => "internal error",
        _ => "unknown status",
    };
    format!("{what} (status {status})")
}

/// KLU's fill-reducing ordering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KluOrdering {
    /// AMD on A + Aᵀ (KLU's default).
    Amd,
    /// COLAMD on A.
    Colamd,
}

/// A KLU LU factorisation (BTF, then a left-looking LU of each block).
pub struct Klu {
    csc: Csc,
    common: KluCommon,
    symbolic: *mut c_void,
    numeric: *mut c_void,
    pub stats: FactorStats,
}

// SAFETY: the objects are owned by this value and freed once in Drop; a solve takes `&mut
// self` (KLU writes into the numeric object's workspace), so the value is not Sync.
unsafe impl Send for Klu {}

impl Klu {
    /// Factorises A; a singular matrix is an error.
    pub fn new(a: &Csr, ordering: KluOrdering) -> Result<Self, SolveFailure> {
        let mut csc = Csc::of(a)?;
        // SAFETY: an all-zero KluCommon (null function and data pointers) is a valid value for
        // klu_l_defaults to fill.
        let mut common: KluCommon = unsafe { std::mem::zeroed() };
        // SAFETY: common is a klu_l_common.
        unsafe { klu_l_defaults(&mut common) };
        common.ordering = match ordering {
            KluOrdering::Amd => 0,
            KluOrdering::Colamd => 1,
        };
        let n = csc.n as Long;
        // SAFETY: valid CSC arrays (Csc::of); KLU only reads them.
        let symbolic = unsafe { klu_l_analyze(n, csc.ptr.as_mut_ptr(), csc.idx.as_mut_ptr(), &mut common) };
        let mut f = Klu {
            csc,
            common,
            symbolic,
            numeric: std::ptr::null_mut(),
            stats: FactorStats { lu_nnz: 0.0, peak_bytes: 0.0, rcond: 0.0, strategy: 0.0 },
        };
        if f.symbolic.is_null() {
            return Err(SolveFailure(format!("KLU analysis failed (status {})", f.common.status)));
        }
        // SAFETY: as above, with the symbolic object of this pattern.
        f.numeric =
            unsafe { klu_l_factor(f.csc.ptr.as_mut_ptr(), f.csc.idx.as_mut_ptr(), f.csc.val.as_mut_ptr(), f.symbolic, &mut f.common) };
        f.stats.peak_bytes = f.common.mempeak as f64;
        if !f.numeric.is_null() {
            // SAFETY: klu_l_numeric begins with the Longs n, nblocks, lnz, unz (klu.h).
            let head = unsafe { std::slice::from_raw_parts(f.numeric as *const Long, 4) };
            f.stats.lu_nnz = (head[2] + head[3]) as f64;
        }
        if f.numeric.is_null() || f.common.status != 0 {
            return Err(SolveFailure(if f.common.status == 1 {
                "numeric LU (KLU): the matrix is singular (a zero pivot): is the body supported?".into()
            } else {
                format!("numeric LU (KLU) failed (status {})", f.common.status)
            }));
        }
        Ok(f)
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&mut self, b: &mut [f64]) -> Result<(), SolveFailure> {
        let n = self.csc.n;
        if b.len() != n {
            return Err(SolveFailure(format!("right-hand side of length {} for {n} unknowns", b.len())));
        }
        // SAFETY: b has n entries, the objects belong to this matrix.
        let ok = unsafe { klu_l_solve(self.symbolic, self.numeric, n as Long, 1, b.as_mut_ptr(), &mut self.common) };
        if ok != 1 {
            return Err(SolveFailure(format!("KLU solve failed (status {})", self.common.status)));
        }
        Ok(())
    }
}

impl Drop for Klu {
    fn drop(&mut self) {
        // SAFETY: each pointer is null or made by KLU, freed once.
        unsafe {
            if !self.numeric.is_null() {
                klu_l_free_numeric(&mut self.numeric, &mut self.common);
            }
            if !self.symbolic.is_null() {
                klu_l_free_symbolic(&mut self.symbolic, &mut self.common);
            }
        }
    }
}

/// A compressed factor of UMFPACK (rows of L or columns of U: `ptr` [n + 1], 64-bit `idx`,
/// `val`) without its diagonal entries, with 32-bit indices.
fn without_diagonal(n: usize, ptr: &[Long], idx: &[Long], val: &[f64]) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
    let off = idx.len().saturating_sub(n);
    let (mut p, mut ix, mut v) = (Vec::with_capacity(n + 1), Vec::with_capacity(off), Vec::with_capacity(off));
    p.push(0);
    for i in 0..n {
        for k in ptr[i] as usize..ptr[i + 1] as usize {
            if idx[k] as usize != i {
                ix.push(idx[k] as u32);
                v.push(val[k]);
            }
        }
        p.push(ix.len());
    }
    (p, ix, v)
}
