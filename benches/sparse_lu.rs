//! The sparse LU benchmark of docs/benchmarks.md ("Sparse LU"): factorises the real preload
//! matrix of a scene with one direct solver and prints one CSV line (factor and solve time,
//! factor size, the process's peak RSS, a hash of the solution's bits). One solver per process,
//! so that `/usr/bin/time -v` (scripts/bench_lu.sh) sees the peak memory of that solver alone.
//!
//! ```text
//! cargo bench --bench sparse_lu -- SOLVER PARTICLES [THREADS] [SCENE] [SCHEME]
//! ```
//!
//! (a plain binary, `harness = false`; without arguments it prints its usage and exits 0, so
//! that `cargo bench` as a whole stays quick).
//!
//! - SOLVER: `faer` (faer's LU, COLAMD, sequential as the library runs it), `faer-par` (faer's
//!   LU with THREADS threads), `umfpack` (UMFPACK's default strategy: AMD on A + Aᵀ here),
//!   `umfpack-colamd` (UMFPACK's unsymmetric strategy: COLAMD, as faer), `klu` (KLU, AMD),
//!   `klu-colamd`, `none` (assembly only: the memory baseline);
//! - PARTICLES: the target number of body particles (the spacing is set from the scene's area);
//! - THREADS: rayon's threads for the assembly and `faer-par` (default 1); the BLAS threads of
//!   UMFPACK are set by the caller (`OPENBLAS_NUM_THREADS`);
//! - SCENE: `hole` (configs/plate_hole_creep_650C.yaml, quarter plate with a hole, one
//!   conforming layer; default) or `plate` (configs/creep_plate_650C.yaml, the paper's plate),
//!   made elastic (creep law, schedule and time section removed): the preload's matrix;
//! - SCHEME: the kernel scheme, default `lsmps`.
//!
//! Output (stdout): `solver,scene,scheme,particles,dofs,nnz,threads,assemble_s,factor_s,solve_s,
//! residual,lu_nnz,rss_before_factor_mib,peak_rss_mib,x_hash,factor_cpu_s`; the solve time is the median of 5
//! back-substitutions of b = K·1.

use std::path::Path;
use std::time::Instant;

use faer::Par;
use mpscreep::config::load_scene;
use mpscreep::stages::{generate, neighbors};
use mpscreep_core::boundary::prescribed_displacements;
use mpscreep_core::schemes::{self, SchemeInput};
use mpscreep_core::solve::{relative_residual, Factorization};
use mpscreep_core::system::{assemble, DofMap};

/// VmHWM (peak resident set) of this process, MiB.
fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map(|kib| kib / 1024.0)
        .unwrap_or(f64::NAN)
}

/// CPU time (user + system) of this process so far, s (/proc/self/stat, clock ticks of 10 ms):
/// the wall times of a machine shared with other builds are inflated, the CPU times less so.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = after.split_whitespace().filter_map(|v| v.parse().ok()).collect();
    // fields after the command: state(skipped, not a number) ppid ... utime is field 14 overall
    if f.len() > 12 {
        (f[10] + f[11]) / 100.0
    } else {
        f64::NAN
    }
}

/// FNV-1a of the bits of x: equal hashes mean bit-identical solutions.
fn hash_bits(x: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for v in x {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

enum Solver {
    Faer(Factorization),
    #[cfg(feature = "suitesparse")]
    Umfpack(mpscreep_core::solve::suitesparse::Umfpack),
    #[cfg(feature = "suitesparse")]
    Klu(mpscreep_core::solve::suitesparse::Klu),
}

fn main() {
    // cargo bench appends `--bench`; options are not ours.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    if args.len() < 2 {
        eprintln!("usage: sparse_lu SOLVER PARTICLES [THREADS] [hole|plate] [SCHEME] (scripts/bench_lu.sh runs it)");
        return;
    }
    let solver = args[0].as_str();
    let target: f64 = args[1].parse().expect("PARTICLES: a number");
    let threads: usize = args.get(2).map(|s| s.parse().expect("THREADS: a number")).unwrap_or(1);
    let scene_name = args.get(3).map(String::as_str).unwrap_or("hole");
    let scheme_name = args.get(4).map(String::as_str).unwrap_or("lsmps");
    rayon::ThreadPoolBuilder::new().num_threads(threads).build_global().expect("rayon pool");

    let (file, area) = match scene_name {
        "hole" => ("configs/plate_hole_creep_650C.yaml", 0.04 * 0.04 - std::f64::consts::PI * 0.01 * 0.01 / 4.0),
        "plate" => ("configs/creep_plate_650C.yaml", 0.05 * 0.10),
        other => panic!("unknown scene {other}: hole or plate"),
    };
    let spacing = (area / target).sqrt();
    // The preload alone: an elastic scene (lsmps refuses a creep march at a hole).
    let mut overrides = vec![format!("particles.spacing={spacing:.6e}"), format!("kernel.scheme={scheme_name}")];
    for key in ["material.creep", "material.temperature", "loading", "time", "output.times", "output.history"] {
        overrides.push(format!("{key}=null"));
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let scene = load_scene(&path, &overrides).unwrap_or_else(|e| panic!("scene: {e}"));
    let t0 = Instant::now();
    let particles = generate::generate(&scene).expect("generate");
    let table = neighbors::build(&particles, &scene.kernel).expect("neighbors");
    let input = SchemeInput::new(&scene.problem(), &particles, &table);
    let scheme = schemes::build(scene.kernel.scheme, input).expect("scheme");
    let prescribed = prescribed_displacements(&scene.boundary, &particles);
    let dofs = DofMap::new(&particles, &prescribed, scheme.reduction());
    let (k, _) = assemble(scheme.as_ref(), &dofs);
    let assemble_s = t0.elapsed().as_secs_f64();
    let ones = vec![1.0; k.n];
    let mut b = vec![0.0; k.n];
    k.mul(&ones, &mut b);
    let rss_before = peak_rss_mib();
    eprintln!(
        "{scene_name}/{scheme_name}: {} particles, {} DOFs, {} non-zeros, asymmetry {:.2e}; assembled in {assemble_s:.2} s",
        particles.len(),
        k.n,
        k.nnz(),
        k.asymmetry()
    );

    let (t1, c1) = (Instant::now(), cpu_seconds());
    let f = match solver {
        "none" => None,
        "faer" => Some(Solver::Faer(Factorization::lu_faer(&k, Par::Seq).expect("faer LU"))),
        "faer-par" => Some(Solver::Faer(Factorization::lu_faer(&k, Par::rayon(threads)).expect("faer LU"))),
        #[cfg(feature = "suitesparse")]
        "umfpack" | "umfpack-colamd" => {
            use mpscreep_core::solve::suitesparse::{Umfpack, UmfpackStrategy};
            let s = if solver == "umfpack" { UmfpackStrategy::Auto } else { UmfpackStrategy::Unsymmetric };
            Some(Solver::Umfpack(Umfpack::new(&k, s).expect("UMFPACK")))
        }
        #[cfg(feature = "suitesparse")]
        "klu" | "klu-colamd" => {
            use mpscreep_core::solve::suitesparse::{Klu, KluOrdering};
            let o = if solver == "klu" { KluOrdering::Amd } else { KluOrdering::Colamd };
            Some(Solver::Klu(Klu::new(&k, o).expect("KLU")))
        }
        other => panic!("unknown solver {other}"),
    };
    let factor_s = t1.elapsed().as_secs_f64();
    let factor_cpu_s = cpu_seconds() - c1;

    let (mut solve_s, mut residual, mut lu_nnz, mut xh) = (f64::NAN, f64::NAN, f64::NAN, 0u64);
    if let Some(mut f) = f {
        let mut times = Vec::new();
        let mut x = b.clone();
        for _ in 0..5 {
            let t = Instant::now();
            x = match &mut f {
                Solver::Faer(f) => {
                    let mut x = b.clone();
                    f.try_solve_in_place(&mut x).expect("solve");
                    x
                }
                #[cfg(feature = "suitesparse")]
                Solver::Umfpack(f) => {
                    let mut x = vec![0.0; b.len()];
                    f.solve(&b, &mut x).expect("solve");
                    x
                }
                #[cfg(feature = "suitesparse")]
                Solver::Klu(f) => {
                    let mut x = b.clone();
                    f.solve_in_place(&mut x).expect("solve");
                    x
                }
            };
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        solve_s = times[2];
        residual = relative_residual(&k, &x, &b);
        xh = hash_bits(&x);
        lu_nnz = match &f {
            Solver::Faer(_) => f64::NAN,
            #[cfg(feature = "suitesparse")]
            Solver::Umfpack(f) => f.stats.lu_nnz,
            #[cfg(feature = "suitesparse")]
            Solver::Klu(f) => f.stats.lu_nnz,
        };
    }
    println!(
        "{solver},{scene_name},{scheme_name},{},{},{},{threads},{assemble_s:.3},{factor_s:.3},{solve_s:.4},{residual:.2e},{lu_nnz:.0},{rss_before:.0},{:.0},{xh:016x},{factor_cpu_s:.2}",
        particles.len(),
        k.n,
        k.nnz(),
        peak_rss_mib()
    );
}
