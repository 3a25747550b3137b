//! Derived numbers of a scene for `mpscreep check`: particles, kernel constants, unknowns and
//! an estimate of the memory a run needs.

use std::fmt::Write;

use crate::config::{Scene, SchemeKind};
use crate::error::Result;
use crate::stages::{generate, neighbors};
use mpscreep_core::particles::Kind;

/// The text `mpscreep check` prints. Generates the particles and the neighbour table in
/// memory (both are fast) and estimates the rest.
pub fn check(scene: &Scene) -> Result<String> {
    let mut s = check_inner(scene).map_err(|e| e.in_scene(&scene.source))?;
    for w in warnings(scene) {
        s.push_str(&format!("warning: {w}\n"));
    }
    Ok(s)
}

/// Known accuracy limits a scene runs into (printed by `check` and `run`; the run goes on).
pub fn warnings(scene: &Scene) -> Vec<String> {
    let mut w = Vec::new();
    let j = scene.particles.jitter;
    let info = mpscreep_core::schemes::info(scene.kernel.scheme);
    if j > 0.0 && info.lattice_only {
        w.push(format!(
            "particles.jitter = {j} with kernel.scheme `{}`: the collocation schemes are consistent on lattices only; on irregular \
             particles their interior rows leave a residual proportional to the neighbour deficit, and the tension patch is off \
             by 11 % at jitter 0.05 (docs/benchmarks.md); use `lsmps` or `variational` on irregular particles",
            scene.kernel.scheme.name()
        ));
    }
    if j > 0.0
        && scene.kernel.scheme == SchemeKind::Lsmps
        && scene.solver.linear == crate::config::LinearMethod::Iterative
        && scene.solver.preconditioner == crate::config::PreconditionerKind::Amg
    {
        w.push(format!(
            "particles.jitter = {j} with kernel.scheme `lsmps` and solver.preconditioner `amg`: AMG-BiCGSTAB did not converge \
             on the lsmps matrix of jittered particles (a jitter-0.2 cantilever); use solver.preconditioner `ilu0` or solver.linear `direct`"
        ));
    }
    w
}

/// The sizes `mpscreep check` derives from a scene (also the resources of a sweep's jobs).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// All particles (body, fixed ghosts and mirrors).
    pub particles: usize,
    /// Body particles.
    pub free: usize,
    /// Fixed ghost particles.
    pub fixed: usize,
    /// Mirror particles.
    pub mirror: usize,
    /// Body particles on a symmetry plane (one DOF each instead of two).
    pub rollers: usize,
    /// Unknowns of the elastic system.
    pub dofs: usize,
    /// Estimated non-zeros of the matrix.
    pub nnz: usize,
    /// Estimated bytes of the matrix.
    pub matrix_bytes: f64,
    /// The linear solver the scene will use: `lu`, `cholesky`, `cg+amg`, `bicgstab+amg` or
    /// `bicgstab+ilu0`.
    pub solver: &'static str,
    /// Estimated peak memory of the preload (MiB), by [`memory_model`].
    pub memory_mib: f64,
}

/// Peak memory of a preload (MiB) for `dofs` unknowns, a matrix of `matrix_bytes` and
/// `particles` particles (`solver` a method name of [`Estimate::solver`], or `lu-umfpack` for
/// the LU of `solver.lu: umfpack`). Sparse direct factors of these 2-D stencils fill faster than the
/// matrix: the model is a power law in the unknowns fitted to peak-RSS measurements of the
/// creep plate on the square lattice (docs/benchmarks/2026-12-15/targets.txt: 19 800 and
/// 198 000 unknowns), $M = M_0\,(n/19\,800)^{b}$ with $M_0 = 630$ MiB, $b = 1.34$ for the LU
/// (`paper`, `consistent`, `lsmps`; an over-estimate for the one-ring `lsmps` stencil) and
/// $M_0 = 145$ MiB, $b = 1.14$ for the Cholesky (`variational`); $M_0 = 312$ MiB, $b = 1.19$
/// for UMFPACK's LU (through its peaks of 315 MiB and 4.89 GiB on the lsmps matrices of
/// 20 016 and 200 374 unknowns, docs/benchmarks.md, "Sparse LU"); the iterative solver holds the
/// matrix, its ILU(0) of the same pattern and a few vectors (626 MB measured at 198 000).
/// With the AMG preconditioner (`cg+amg`, `bicgstab+amg`) the peak is the matrix, the
/// assembly's row buffers or the hierarchy's setup (the filtered matrix, A P, the coarse
/// operators), linear in the size: 1.95 × the estimated matrix bytes, fitted to the peak RSS of
/// the plate's preload (docs/benchmarks/2026-12-16/amg: 569 / 618 MiB measured at 200 256
/// unknowns for `variational` / `consistent`, 5491 MiB at 1 999 396 unknowns, `variational`).
/// 20 MiB and 600 bytes per particle are added for the process and the particle data.
pub fn memory_model(solver: &str, dofs: usize, matrix_bytes: f64, particles: usize) -> f64 {
    let n = dofs as f64 / 19800.0;
    let vectors = dofs as f64 * 8.0 * 10.0 / 1048576.0;
    let solve = match solver {
        "lu" => 630.0 * n.powf(1.34),
        "lu-umfpack" => 312.0 * n.powf(1.19),
        "cholesky" => 145.0 * n.powf(1.14),
        "cg+amg" | "bicgstab+amg" => 1.95 * matrix_bytes / 1048576.0 + vectors,
        _ => 2.0 * matrix_bytes / 1048576.0 + vectors,
    };
    20.0 + solve + particles as f64 * 600.0 / 1048576.0
}

/// Generates the particles and the neighbour table in memory and estimates the size of a
/// run; also returns them for the report.
fn estimate_with(scene: &Scene) -> Result<(Estimate, mpscreep_core::particles::ParticleSet, mpscreep_core::neighbors::NeighborTable)> {
    let p = generate::generate(scene)?;
    mpscreep_core::system::DofMap::check_support(&p)?;
    let t = neighbors::build(&p, &scene.kernel)?;
    Ok((estimate_of(scene, &p), p, t))
}

/// The size estimate of a scene's run from its particles.
pub fn estimate_of(scene: &Scene, p: &mpscreep_core::particles::ParticleSet) -> Estimate {
    let (free, fixed, mirror) = p.counts();
    let rollers = (0..p.len()).filter(|&i| p.kind[i] == Kind::Free && p.roller[i] != [0.0, 0.0]).count();
    let dofs = 2 * free - rollers;
    // Two-ring stencil of an interior particle.
    let ring2 = {
        let r2 = 2.0 * scene.kernel.radius;
        (std::f64::consts::PI
            * r2
            * r2
            * match p.lattice {
                crate::config::Lattice::Square => 1.0,
                crate::config::Lattice::Hex => 2.0 / 3f64.sqrt(),
            }) as usize
    };
    // One-ring stencil (`lsmps`): the particles within r_e.
    let ring1 = (ring2 as f64 / 4.0) as usize;
    let stencil = if mpscreep_core::schemes::info(scene.kernel.scheme).one_ring { ring1 } else { ring2 };
    let nnz = dofs * 2 * stencil;
    let matrix_bytes = nnz as f64 * 12.0;
    let solver = mpscreep_core::system::solver_method(
        scene.solver.linear,
        scene.solver.preconditioner,
        mpscreep_core::schemes::info(scene.kernel.scheme).reduction == mpscreep_core::schemes::Reduction::Galerkin,
    );
    let model = if solver == "lu" && scene.solver.lu == mpscreep_core::solve::LuLibrary::Umfpack { "lu-umfpack" } else { solver };
    let memory_mib = memory_model(model, dofs, matrix_bytes, p.len());
    Estimate { particles: p.len(), free, fixed, mirror, rollers, dofs, nnz, matrix_bytes, solver, memory_mib }
}

/// The memory this machine has available (MiB): `MemAvailable` + `SwapFree` of
/// /proc/meminfo, or `None` where that cannot be read.
pub fn available_memory_mib() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib = |key: &str| -> Option<f64> {
        text.lines().find_map(|l| l.strip_prefix(key)).and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
    };
    Some((kib("MemAvailable:")? + kib("SwapFree:").unwrap_or(0.0)) / 1024.0)
}

/// The size estimate of a scene (the numbers of `mpscreep check`), with model errors named
/// in the scene file.
pub fn estimate(scene: &Scene) -> Result<Estimate> {
    estimate_with(scene).map(|(e, _, _)| e).map_err(|e| e.in_scene(&scene.source))
}

fn check_inner(scene: &Scene) -> Result<String> {
    let (e, p, t) = estimate_with(scene)?;
    let Estimate { free, fixed, mirror, rollers, dofs, nnz, matrix_bytes: k_bytes, memory_mib, .. } = e.clone();
    let median = {
        let mut c: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Free).map(|i| t.of(i).len()).collect();
        c.sort_unstable();
        c.get(c.len() / 2).copied().unwrap_or(0)
    };
    let mut s = String::new();
    let _ = writeln!(s, "scene: {} (valid)", scene.source.display());
    let _ = writeln!(s, "particles: {} ({free} body, {fixed} fixed, {mirror} mirror, {rollers} on symmetry planes)", p.len());
    let _ = writeln!(s, "lattice: {:?}, spacing {} m", p.lattice, p.spacing);
    let layers = scene.particles.boundary_layers;
    if layers > 0 {
        let on = (0..p.len()).filter(|&i| p.kind[i] == Kind::Free && p.normal[i] != [0.0, 0.0]).count();
        let body_area: f64 = (0..p.len())
            .filter(|&i| p.kind[i] != Kind::Mirror && scene.geometry.contains_eps(p.position[i], 1e-9 * p.spacing))
            .map(|i| p.volume[i])
            .sum::<f64>()
            / scene.material.thickness;
        let _ = writeln!(
            s,
            "boundary-conforming: {layers} layer(s), {on} particles on the free and loaded boundary; volumes sum to {:.12e} m^2 (geometry {:.12e} m^2)",
            body_area,
            scene.geometry.area()
        );
    }
    let _ = writeln!(
        s,
        "kernel: r_e = {} l0 = {:.6e} m, n0 = {:.6}, lambda0 = {:.6e} m^2, {} neighbours (median)",
        scene.kernel.radius, t.re, t.n0, t.lambda0, median
    );
    let _ = writeln!(s, "scheme: {}", scene.kernel.scheme.name());
    let _ = writeln!(s, "unknowns: {dofs}");
    let _ = writeln!(s, "matrix: about {nnz} non-zeros ({:.1} MiB)", k_bytes / 1048576.0);
    let _ = writeln!(
        s,
        "memory: about {memory_mib:.0} MiB at the peak of the preload ({}{}; a model fitted to measurements, docs/benchmarks.md)",
        e.solver,
        if e.solver == "lu" && scene.solver.lu == mpscreep_core::solve::LuLibrary::Umfpack { ", umfpack" } else { "" }
    );
    if scene.solver.linear == crate::config::LinearMethod::Direct {
        // The alternative for a model whose factor is large: AMG (its preload is also far
        // faster at 10⁵ particles; a creep step costs an iterative solve instead of a
        // back-substitution).
        let galerkin = mpscreep_core::schemes::info(scene.kernel.scheme).reduction == mpscreep_core::schemes::Reduction::Galerkin;
        let alt =
            mpscreep_core::system::solver_method(crate::config::LinearMethod::Iterative, crate::config::PreconditionerKind::Amg, galerkin);
        let alt_mib = memory_model(alt, dofs, k_bytes, p.len());
        let _ = writeln!(s, "memory with solver.linear: iterative: about {alt_mib:.0} MiB ({alt})");
    }
    if let Some(c) = &scene.material.creep {
        let hardening = crate::config::to_yaml_text(&c.hardening);
        let _ = writeln!(s, "creep: law {}, alpha {}, hardening {}", c.law_name(), c.alpha, hardening.trim());
        let phases = mpscreep_core::schedule::expand(&scene.loading);
        let end = phases.last().map(|p| p.end).unwrap_or(0.0);
        let _ =
            writeln!(s, "schedule: {} h in {} phases ({} segments)", crate::config::show_number(end), phases.len(), scene.loading.len());
    }
    let _ = writeln!(s, "output: {}", scene.output.dir.display());
    Ok(s)
}
