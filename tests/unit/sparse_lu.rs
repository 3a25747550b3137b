//! The sparse LU of the non-symmetric systems (`Factorization::lu`: UMFPACK with the default
//! feature `suitesparse`, faer's LU without; issue 13, item 3): agreement with faer's LU,
//! typed errors on singular and malformed matrices, and bits independent of the BLAS threads.

use crate::common;

use common::{block_yaml, model};
use mpscreep_core::solve::{relative_residual, Csr, Factorization};

fn rel_diff(x: &[f64], y: &[f64]) -> f64 {
    let d: f64 = x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    let n: f64 = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    d / n
}

/// The reduced lsmps matrix and load of a clamped `nx` × `ny` block with a hole and a traction
/// on the right edge (hole radius ny/4 spacings): a non-symmetric matrix of the kind the
/// direct LU is for.
fn lsmps_block(nx: usize, ny: usize) -> (Csr, Vec<f64>) {
    let yaml =
        block_yaml("lsmps", "square", nx, ny, ny as f64 / 4.0, 0.0, 1, 2.1) + "  - {name: pull, edge: right, traction: [20.0, 5.0]}\n";
    let m = model(&yaml);
    let s = m.system(None);
    (s.sys.k.clone(), s.sys.load.clone())
}

/// `Factorization::lu` (the default backend) agrees with faer's LU to rounding and solves to
/// a small residual; the backend is the one the feature selects.
#[test]
fn lu_agrees_with_faer_lu_on_an_lsmps_matrix() {
    let (k, load) = lsmps_block(40, 24);
    assert!(k.asymmetry() > 1e-6, "the lsmps matrix is not symmetric");
    let lu = Factorization::lu(&k, faer::Par::Seq).expect("LU");
    assert_eq!(lu.method(), "lu");
    assert_eq!(lu.backend(), Factorization::LU_BACKEND);
    assert_eq!(Factorization::LU_BACKEND, if cfg!(feature = "suitesparse") { "umfpack" } else { "faer" });
    let mut x = load.clone();
    lu.try_solve_in_place(&mut x).expect("solve");
    let faer_lu = Factorization::lu_faer(&k, faer::Par::Seq).expect("faer LU");
    assert_eq!(faer_lu.backend(), "faer");
    let mut y = load.clone();
    faer_lu.try_solve_in_place(&mut y).expect("faer solve");
    let (rx, ry) = (relative_residual(&k, &x, &load), relative_residual(&k, &y, &load));
    let d = rel_diff(&x, &y);
    eprintln!("{} residual {rx:.2e}, faer residual {ry:.2e}, difference {d:.2e} ({} unknowns)", lu.backend(), k.n);
    assert!(rx < 1e-12 && ry < 1e-12, "residuals {rx:e} / {ry:e}");
    assert!(d < 1e-9, "{} and faer differ by {d:e}", lu.backend());
    // A wrong right-hand side length is an error, not a panic.
    assert!(lu.try_solve_in_place(&mut [1.0]).is_err());
}

fn csr(n: usize, entries: &[(usize, usize, f64)]) -> Csr {
    let mut rows = vec![Vec::new(); n];
    for &(i, j, v) in entries {
        rows[i].push((j as u32, v));
    }
    let mut a = Csr { n, row_ptr: vec![0], ..Csr::default() };
    for mut r in rows {
        r.sort_by_key(|e| e.0);
        for (j, v) in r {
            a.col.push(j);
            a.val.push(v);
        }
        a.row_ptr.push(a.col.len());
    }
    a
}

/// Singular matrices (a zero row and column; two equal rows) and a matrix with a NaN are
/// typed errors of `Factorization::lu`, never a panic, with a message that says so.
#[test]
fn singular_or_non_finite_matrices_are_errors() {
    // 3 × 3 with an empty row and column 1: structurally singular.
    let zero_row = csr(3, &[(0, 0, 2.0), (0, 2, 1.0), (2, 0, 1.0), (2, 2, 3.0)]);
    // rows 0 and 1 equal: numerically singular.
    let equal_rows = csr(3, &[(0, 0, 1.0), (0, 1, 2.0), (1, 0, 1.0), (1, 1, 2.0), (2, 2, 1.0), (2, 0, 0.5)]);
    let e = Factorization::lu(&zero_row, faer::Par::Seq).expect_err("zero row");
    eprintln!("zero row: {}", e.0);
    assert!(e.0.contains("singular"), "zero row: {}", e.0);
    match Factorization::lu(&equal_rows, faer::Par::Seq) {
        Err(e) => {
            eprintln!("equal rows: {}", e.0);
            assert!(e.0.contains("singular"), "equal rows: {}", e.0);
        }
        // faer's LU (the build without `suitesparse`) does not detect a numerically singular
        // matrix: its solve is then not a solution, which the residual check of
        // ElasticSystem::solve_rhs reports as a typed error.
        Ok(f) => {
            if cfg!(feature = "suitesparse") {
                panic!("UMFPACK accepted a singular matrix");
            }
            let b = vec![1.0, 2.0, 3.0];
            let mut x = b.clone();
            f.solve_in_place(&mut x);
            let r = relative_residual(&equal_rows, &x, &b);
            eprintln!("equal rows (faer): accepted, relative residual of a solve {r:e}");
            assert!(r.is_nan() || r > 1e-8, "a singular matrix solved to residual {r:e}");
        }
    }
    let nan = csr(2, &[(0, 0, 1.0), (1, 1, f64::NAN), (0, 1, 0.5)]);
    let r = Factorization::lu(&nan, faer::Par::Seq);
    // faer's LU has no check of its own for a NaN; UMFPACK's binding refuses it up front.
    if cfg!(feature = "suitesparse") {
        let e = r.expect_err("NaN entry");
        assert!(e.0.contains("non-finite"), "{}", e.0);
    }
    let empty = Csr { n: 0, row_ptr: vec![0], ..Csr::default() };
    if cfg!(feature = "suitesparse") {
        assert!(Factorization::lu(&empty, faer::Par::Seq).is_err());
    }
    // A malformed matrix (a column index out of range) is refused by both backends.
    let bad = Csr { n: 2, row_ptr: vec![0, 1, 2], col: vec![0, 5], val: vec![1.0, 1.0] };
    assert!(Factorization::lu(&bad, faer::Par::Seq).is_err());
    assert!(Factorization::lu_faer(&bad, faer::Par::Seq).is_err());
}

/// KLU (bound for the benchmark) agrees with UMFPACK and refuses a singular matrix.
#[cfg(feature = "suitesparse")]
#[test]
fn klu_agrees_and_refuses_singular_matrices() {
    use mpscreep_core::solve::suitesparse::{Klu, KluOrdering};
    let (k, load) = lsmps_block(30, 18);
    let lu = Factorization::lu(&k, faer::Par::Seq).expect("LU");
    let mut x = load.clone();
    lu.try_solve_in_place(&mut x).expect("solve");
    for o in [KluOrdering::Amd, KluOrdering::Colamd] {
        let mut klu = Klu::new(&k, o).expect("KLU");
        let mut y = load.clone();
        klu.solve_in_place(&mut y).expect("KLU solve");
        let d = rel_diff(&y, &x);
        assert!(d < 1e-9, "KLU ({o:?}) and UMFPACK differ by {d:e}");
    }
    let singular = csr(3, &[(0, 0, 1.0), (0, 1, 2.0), (1, 0, 1.0), (1, 1, 2.0), (2, 2, 1.0)]);
    let e = Klu::new(&singular, KluOrdering::Amd).err().expect("singular");
    assert!(e.0.contains("singular"), "{}", e.0);
}

/// UMFPACK's only parallelism is the BLAS it calls (OpenBLAS on Debian), whose thread count
/// changes the bits (measured: docs/benchmarks.md, "Sparse LU"); the binding sets the BLAS to
/// one thread, so the solution must have the same bits whatever `OPENBLAS_NUM_THREADS` says.
/// OpenBLAS reads that variable once, when it is loaded, so the test runs itself twice as a
/// child process, with 1 and 2, on a matrix whose fronts are large enough for OpenBLAS to use
/// its threads.
#[cfg(feature = "suitesparse")]
#[test]
fn umfpack_bits_do_not_depend_on_the_blas_threads() {
    const CHILD: &str = "MPSCREEP_TEST_LU_CHILD";
    let name = "sparse_lu::umfpack_bits_do_not_depend_on_the_blas_threads";
    if std::env::var_os(CHILD).is_some() {
        let (k, load) = lsmps_block(160, 80);
        let lu = Factorization::lu(&k, faer::Par::Seq).expect("LU");
        let mut x = load.clone();
        lu.try_solve_in_place(&mut x).expect("solve");
        let mut h: u64 = 0xcbf29ce484222325;
        for v in &x {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x100000001b3);
            }
        }
        println!("LU-HASH {h:016x} {}", k.n);
        return;
    }
    let exe = std::env::current_exe().expect("test binary");
    let run = |threads: &str| {
        let out = std::process::Command::new(&exe)
            .args(["--exact", name, "--nocapture", "--test-threads", "1"])
            .env(CHILD, "1")
            .env("OPENBLAS_NUM_THREADS", threads)
            .env("OMP_NUM_THREADS", threads)
            .output()
            .expect("run the test binary");
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(out.status.success(), "child with {threads} BLAS thread(s) failed: {stdout}{}", String::from_utf8_lossy(&out.stderr));
        stdout.lines().find_map(|l| l.split("LU-HASH ").nth(1).map(str::to_string)).unwrap_or_else(|| panic!("no hash in: {stdout}"))
    };
    let (one, two) = (run("1"), run("2"));
    eprintln!("1 BLAS thread: {one}; 2 BLAS threads: {two}");
    assert_eq!(one, two, "UMFPACK's solution depends on the number of BLAS threads");
}

/// `solver.lu` (issue 13, item 3): faer is the default (its back-substitution is the faster
/// one for a creep march), and both libraries give the same preload to round-off.
#[test]
fn solver_lu_default_is_faer_and_both_agree() {
    use mpscreep_core::solve::LuLibrary;
    let base = crate::common::block_yaml("lsmps", "square", 12, 10, 2.5, 0.0, 5, 3.1) + "  - {name: t, edge: right, traction: [50, 10]}\n";
    let m = crate::common::model(&base);
    assert_eq!(m.scene.solver.lu, LuLibrary::Faer);
    assert!(!m.scene.to_yaml().contains("lu:"), "the default is left out of the resolved scene (input hashes unchanged)");
    if !cfg!(feature = "suitesparse") {
        return;
    }
    let faer = m.system(None).solve().u;
    let um = crate::common::model(&(base.clone() + "solver: {lu: umfpack}\n"));
    assert_eq!(um.scene.solver.lu, LuLibrary::Umfpack);
    assert!(um.scene.to_yaml().contains("lu: umfpack"));
    let umf = um.system(None).solve().u;
    let scale = faer.iter().map(|u| u[0].abs().max(u[1].abs())).fold(0.0f64, f64::max);
    let diff = faer.iter().zip(&umf).map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs())).fold(0.0f64, f64::max);
    assert!(scale > 0.0 && diff <= 1e-9 * scale, "faer and UMFPACK differ by {diff:e} of {scale:e}");
}
