//! `mpscreep check`'s size estimate (issue 6: the memory model follows the solver).

use std::path::Path;

use mpscreep::config::Scene;
use mpscreep::report::{estimate, memory_model};

fn plate(extra: &str) -> Scene {
    let yaml = format!(
        "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [0.05, 0.1]}}}}\nparticles: {{spacing: 0.001}}\n{extra}\
         material: {{plane: stress, E: 200000, nu: 0.3}}\nboundary:\n  - {{name: clamp, edge: top, clamp: true}}\n  - {{name: load, edge: bottom, traction: [0, -50]}}\n"
    );
    Scene::from_yaml(&yaml, Path::new("test.yaml"), &[]).expect("scene")
}

/// Issue 6: the estimate names the solver the preload will use (LU for the collocation
/// schemes, Cholesky for `variational`, CG or BiCGSTAB with AMG or ILU(0) when asked), and orders their peak
/// memory as measured (LU > Cholesky > iterative at the same size), each growing with the
/// unknowns.
#[test]
fn issue6_check_memory_estimate_follows_the_solver() {
    let lu = estimate(&plate("kernel: {scheme: consistent}\n")).expect("estimate");
    let chol = estimate(&plate("kernel: {scheme: variational}\n")).expect("estimate");
    let it = estimate(&plate("kernel: {scheme: consistent}\nsolver: {linear: iterative, preconditioner: ilu0}\n")).expect("estimate");
    assert_eq!((lu.solver, chol.solver, it.solver), ("lu", "cholesky", "bicgstab+ilu0"));
    // the default preconditioner is AMG: CG for the symmetric matrix, BiCGSTAB for the others
    let amg = estimate(&plate("kernel: {scheme: consistent}\nsolver: {linear: iterative}\n")).expect("estimate");
    let amg_cg = estimate(&plate("kernel: {scheme: variational}\nsolver: {linear: iterative}\n")).expect("estimate");
    assert_eq!((amg.solver, amg_cg.solver), ("bicgstab+amg", "cg+amg"));
    // the AMG hierarchy needs far less than the direct factors, and is linear in the size
    assert!(
        lu.memory_mib > amg.memory_mib && chol.memory_mib > amg_cg.memory_mib,
        "{} {} {} {}",
        lu.memory_mib,
        amg.memory_mib,
        chol.memory_mib,
        amg_cg.memory_mib
    );
    let ratio = memory_model("cg+amg", 1_000_000, 1e9, 500_000) / memory_model("cg+amg", 100_000, 1e8, 50_000);
    assert!(ratio > 9.0 && ratio < 10.5, "{ratio}");
    assert_eq!(lu.dofs, chol.dofs);
    assert!(lu.memory_mib > chol.memory_mib && chol.memory_mib > it.memory_mib, "{} {} {}", lu.memory_mib, chol.memory_mib, it.memory_mib);
    for solver in ["lu", "cholesky", "bicgstab+ilu0", "cg+amg", "bicgstab+amg"] {
        let small = memory_model(solver, 10_000, 1e7, 5_000);
        let large = memory_model(solver, 100_000, 1e8, 50_000);
        assert!(large > 5.0 * small, "{solver}: {small} -> {large}");
    }
    // A direct factor fills faster than the matrix: more than linear in the unknowns.
    let ratio = memory_model("lu", 1_000_000, 0.0, 0) / memory_model("lu", 100_000, 0.0, 0);
    assert!(ratio > 10.0, "{ratio}");
}

/// Issue 6: for a direct solver `check` also prints what `solver.linear: iterative` (AMG)
/// would need, the estimate of that solver itself; an iterative scene prints no alternative.
#[test]
fn issue6_check_names_the_iterative_alternative() {
    let text = mpscreep::report::check(&plate("kernel: {scheme: consistent}\n")).expect("check");
    let amg = estimate(&plate("kernel: {scheme: consistent}\nsolver: {linear: iterative}\n")).expect("estimate");
    let want = format!("memory with solver.linear: iterative: about {:.0} MiB (bicgstab+amg)", amg.memory_mib);
    assert!(text.contains(&want), "{text}");
    let text = mpscreep::report::check(&plate("kernel: {scheme: variational}\nsolver: {linear: iterative}\n")).expect("check");
    assert!(!text.contains("memory with solver.linear"), "{text}");
}
