//! The smoothed-aggregation AMG preconditioner (`src/amg.rs`) and its Krylov methods (issue 6:
//! the iterative solver at 10⁵ and 10⁶ particles). References are the direct solvers' solutions
//! of the same matrices, computed here.

use crate::common;

use common::{block_yaml, model};
use mpscreep_core::amg::{Amg, AmgParams, AmgPreconditioner};
use mpscreep_core::solve::cg;
use mpscreep_core::solve::{bicgstab, relative_residual, Csr, Factorization};
use mpscreep_core::system::near_null_space;

/// A clamped block of `nx` × `ny` particles with a traction on the right edge, its reduced
/// matrix and load, and the AMG input (nodes and rigid-body modes).
struct Problem {
    k: Csr,
    load: Vec<f64>,
    node_ptr: Vec<usize>,
    b: Vec<f64>,
}

fn problem(scheme: &str, nx: usize, ny: usize) -> Problem {
    let yaml = block_yaml(scheme, "square", nx, ny, 0.0, 0.0, 1, 2.1)
        + "  - {name: pull, edge: right, traction: [20.0, 5.0]}\nsolver: {linear: iterative, preconditioner: ilu0}\n";
    let m = model(&yaml);
    let s = m.system(None);
    let (node_ptr, b) = near_null_space(&m.particles, &s.sys.dofs);
    Problem { k: s.sys.k.clone(), load: s.sys.load.clone(), node_ptr, b }
}

/// Small coarse levels, so that the test systems (a few thousand unknowns) get 3–4 levels.
fn params() -> AmgParams {
    AmgParams { max_coarse: 60, ..AmgParams::default() }
}

fn rel_diff(x: &[f64], y: &[f64]) -> f64 {
    let d: f64 = x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    let n: f64 = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    d / n
}

fn solve_cg(p: &Problem, tol: f64) -> (Vec<f64>, u64, usize) {
    let amg = Amg::new(&p.k, p.node_ptr.clone(), p.b.clone(), 3, &params()).expect("AMG setup");
    let mut x = vec![0.0; p.k.n];
    let r = cg(&p.k, &AmgPreconditioner { amg: &amg, a: &p.k }, &p.load, &mut x, tol, 500).expect("CG converges");
    (x, r.iterations, amg.levels())
}

/// The rigid-body modes are a near-null space of the variational matrix: K b vanishes on the
/// rows of the particles that do not reach the clamp (most of the rows of a block clamped on
/// one short side), for each mode.
#[test]
fn rigid_modes_are_a_near_null_space() {
    let p = problem("variational", 20, 10);
    let n = p.k.n;
    for m in 0..3 {
        let v: Vec<f64> = (0..n).map(|d| p.b[3 * d + m]).collect();
        let mut kv = vec![0.0; n];
        p.k.mul(&v, &mut kv);
        let amax = p.k.val.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let vmax = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        // the whole vector: most rows vanish, so the norm is much smaller than |K| |b| √n
        let total: f64 = kv.iter().map(|x| x * x).sum::<f64>().sqrt();
        let bound = amax * vmax * (n as f64).sqrt();
        assert!(total < 0.3 * bound, "mode {m}: |K b| = {total:e}, |K| |b| sqrt(n) = {bound:e}");
        // interior rows: count those below 1e-8 of the scale
        let small = kv.iter().filter(|x| x.abs() < 1e-8 * amax * vmax).count();
        assert!(small > n / 2, "mode {m}: only {small} of {n} rows annihilate the mode");
    }
}

/// AMG-preconditioned CG on the variational (symmetric) block: converges to the tolerance,
/// agrees with the sparse Cholesky solution to 1e-8, and its iteration count hardly grows when
/// the spacing is halved (multigrid, unlike ILU(0), is nearly mesh-independent).
#[test]
fn cg_amg_variational_agrees_with_cholesky_and_scales() {
    let coarse = problem("variational", 24, 12);
    let fine = problem("variational", 48, 24);
    let (x1, it1, lv1) = solve_cg(&coarse, 1e-12);
    let (x2, it2, lv2) = solve_cg(&fine, 1e-12);
    assert!(lv1 >= 3 && lv2 >= lv1, "levels {lv1} {lv2}");
    eprintln!("CG+AMG iterations: {it1} ({} unknowns, {lv1} levels), {it2} ({} unknowns, {lv2} levels)", coarse.k.n, fine.k.n);
    assert!(relative_residual(&fine.k, &x2, &fine.load) < 1e-11);
    let chol = Factorization::cholesky(&fine.k, faer::Par::Seq).expect("Cholesky");
    let mut xd = fine.load.clone();
    chol.solve_in_place(&mut xd);
    let d = rel_diff(&x2, &xd);
    assert!(d < 1e-8, "AMG-CG vs Cholesky: {d:e}");
    assert!(relative_residual(&coarse.k, &x1, &coarse.load) < 1e-11);
    // bounded and nearly independent of the spacing
    assert!(it1 <= 40 && it2 <= 40, "iterations {it1} {it2}");
    assert!((it2 as f64) <= 1.5 * it1 as f64 + 1.0, "iterations grow with refinement: {it1} -> {it2}");
    // ILU(0)-BiCGSTAB needs more iterations on the fine block (and two products per iteration)
    let ilu = mpscreep_core::solve::Ilu0::new(&fine.k).expect("ILU(0)");
    let mut x = vec![0.0; fine.k.n];
    let r = bicgstab(&fine.k, &ilu, &fine.load, &mut x, 1e-12, 5000).expect("ILU(0)-BiCGSTAB");
    eprintln!("ILU(0)-BiCGSTAB iterations: {}", r.iterations);
    assert!(r.iterations > it2, "ILU(0): {} BiCGSTAB iterations, AMG: {it2} CG iterations", r.iterations);
}

/// The non-symmetric `consistent` matrix with AMG-preconditioned BiCGSTAB (P from A, R = Pᵀ):
/// converges and agrees with the sparse LU solution to 1e-8.
#[test]
fn bicgstab_amg_consistent_agrees_with_lu() {
    let p = problem("consistent", 48, 24);
    assert!(p.k.asymmetry() > 1e-6, "the consistent matrix is not symmetric");
    let amg = Amg::new(&p.k, p.node_ptr.clone(), p.b.clone(), 3, &params()).expect("AMG setup");
    let mut x = vec![0.0; p.k.n];
    let r = bicgstab(&p.k, &AmgPreconditioner { amg: &amg, a: &p.k }, &p.load, &mut x, 1e-12, 500).expect("BiCGSTAB converges");
    eprintln!("BiCGSTAB+AMG iterations on the consistent block: {}", r.iterations);
    assert!(r.iterations <= 40, "{} iterations", r.iterations);
    let lu = Factorization::lu(&p.k, faer::Par::Seq).expect("LU");
    let mut xd = p.load.clone();
    lu.solve_in_place(&mut xd);
    let d = rel_diff(&x, &xd);
    assert!(d < 1e-8, "AMG-BiCGSTAB vs LU: {d:e}");
}

/// The whole iterative solve through `ElasticSystem` (default AMG parameters, `cg+amg` and
/// `bicgstab+amg`) gives bit-identical unknowns with 1 and 2 rayon threads.
#[test]
fn amg_solve_is_bit_identical_with_1_and_2_threads() {
    for scheme in ["variational", "consistent"] {
        let yaml = block_yaml(scheme, "square", 64, 40, 0.0, 0.0, 1, 2.1)
            + "  - {name: pull, edge: right, traction: [20.0, 5.0]}\nsolver: {linear: iterative}\n";
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| {
                let m = model(&yaml);
                let s = m.system(None);
                let want = if scheme == "variational" { "cg+amg" } else { "bicgstab+amg" };
                assert_eq!(s.sys.stats.method, want);
                let sol = s.solve();
                assert!(sol.iterations > 1, "{scheme}: {} iterations", sol.iterations);
                eprintln!("{scheme}, {threads} thread(s): {} unknowns, {} iterations", sol.x.len(), sol.iterations);
                sol.x
            })
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.len(), b.len());
        let same = a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(same, "{scheme}: the solution depends on the thread count (max diff {:e})", rel_diff(&a, &b));
    }
}

/// Failures are typed errors with the iteration count and the residual, never panics: the
/// iteration limit, and CG on a negative definite matrix (a breakdown).
#[test]
fn amg_krylov_failures_are_errors() {
    let p = problem("variational", 24, 12);
    let amg = Amg::new(&p.k, p.node_ptr.clone(), p.b.clone(), 3, &params()).expect("AMG setup");
    let mut x = vec![0.0; p.k.n];
    let e = cg(&p.k, &AmgPreconditioner { amg: &amg, a: &p.k }, &p.load, &mut x, 1e-12, 2).expect_err("2 iterations are too few");
    assert!(e.0.contains("did not converge in 2 iterations") && e.0.contains("relative residual"), "{}", e.0);
    let mut neg = p.k.clone();
    neg.val.iter_mut().for_each(|v| *v = -*v);
    let mut x = vec![0.0; p.k.n];
    let e = cg(&neg, &AmgPreconditioner { amg: &amg, a: &p.k }, &p.load, &mut x, 1e-12, 50).expect_err("not positive definite");
    assert!(e.0.contains("broke down at iteration 1"), "{}", e.0);
    // a near-null space of the wrong length
    let e = Amg::new(&p.k, p.node_ptr.clone(), vec![0.0; 5], 3, &params()).expect_err("bad input");
    assert!(e.0.contains("near-null"), "{}", e.0);
}
