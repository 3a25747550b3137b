//! Error against spacing (and wall time) of every scheme on the two elastic verification
//! problems (validation.md E2, E3):
//!
//! - tension patch (uniaxial stress σ = 100 MPa, width n·l0, height 2n·l0) in both support
//!   layouts (`symmetry`: the quarter model of `configs/tension.yaml`; `ghost`: the
//!   prototypes' ghost layers below the body carrying the exact linear field), square and hex
//!   lattices, plane stress; error = max |U − U_exact| / max |U_exact| over the body;
//! - cantilever L/D = 8 against Timoshenko & Goodier, n particles across the depth, with the
//!   exact field on the clamp ghosts (as the prototypes) and with U = 0 on them (as
//!   `configs/cantilever.yaml`); tip ratio = mean u_y of the end column / exact, and the
//!   relative L2 error of U over the body.
//!
//! Run: `cargo bench --bench convergence` (a plain `harness = false` binary; prints Markdown
//! tables). `CONVERGENCE_MAX_N=40` stops the refinement at n = 40 (default 80).
//! Wall time = generate + neighbours + assembly + factorisation + solve, one thread.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use common::{cantilever_yaml, model, tension_yaml, timoshenko_goodier, uniaxial, TensionLayout};
use mpscreep::config::PlaneMode;

const SCHEMES: [&str; 3] = ["paper", "consistent", "variational"];

fn main() {
    let max_n: usize = std::env::var("CONVERGENCE_MAX_N").ok().and_then(|v| v.parse().ok()).unwrap_or(80);
    let ns: Vec<usize> = [10usize, 20, 40, 80].into_iter().filter(|&n| n <= max_n).collect();
    println!("# Elastic convergence (r_e = 2.1 l0, E = 200 GPa, nu = 0.3)\n");
    println!("mpscreep {} ({})\n", env!("CARGO_PKG_VERSION"), option_env!("MPSCREEP_GIT_COMMIT").unwrap_or(""));

    println!("## Tension patch: max |U - U_exact| / max |U_exact| (plane stress)\n");
    println!(
        "| layout | lattice | scheme | {} | order (last pair) | wall s (largest) |",
        ns.iter().map(|n| format!("n = {n}")).collect::<Vec<_>>().join(" | ")
    );
    println!("|---|---|---|{}---|---|", "---|".repeat(ns.len()));
    for layout in [TensionLayout::Symmetry, TensionLayout::Ghost] {
        for lattice in ["square", "hex"] {
            for scheme in SCHEMES {
                let mut errs = Vec::new();
                let mut cells = Vec::new();
                let mut wall = 0.0;
                for &n in &ns {
                    let t = Instant::now();
                    match tension(layout, scheme, lattice, n) {
                        Ok(e) => {
                            errs.push(e);
                            cells.push(format!("{e:.2e}"));
                        }
                        Err(e) => cells.push(format!("error: {e}")),
                    }
                    wall = t.elapsed().as_secs_f64();
                }
                println!(
                    "| {} | {lattice} | {scheme} | {} | {} | {wall:.2} |",
                    if layout == TensionLayout::Symmetry { "symmetry" } else { "ghost" },
                    cells.join(" | "),
                    if errs.len() == ns.len() { order(&errs) } else { "-".into() }
                );
            }
        }
    }

    println!("\n## Cantilever L/D = 8 (Timoshenko & Goodier), square lattice, plane stress\n");
    println!("tip ratio = mean u_y of the end column / exact; L2 = ||U - U_exact|| / ||U_exact|| over the body\n");
    println!("| clamp | scheme | n across depth | particles | tip ratio | L2 error | wall s |");
    println!("|---|---|---|---|---|---|---|");
    for exact_ghosts in [true, false] {
        for scheme in SCHEMES {
            for &n in &ns {
                let t = Instant::now();
                let (ratio, l2, np) = cantilever(scheme, n, exact_ghosts);
                let wall = t.elapsed().as_secs_f64();
                println!(
                    "| {} | {scheme} | {n} | {np} | {ratio:.5} | {l2:.2e} | {wall:.2} |",
                    if exact_ghosts { "exact field on ghosts" } else { "U = 0 on ghosts" }
                );
            }
        }
    }
}

/// Observed order log2(e(n/2)/e(n)) of the last pair, or "-" at round-off.
fn order(errs: &[f64]) -> String {
    match errs {
        [.., a, b] if *b > 1e-9 => format!("{:.2}", (a / b).log2()),
        _ => "-".into(),
    }
}

/// The tension patch error, or the library's error (printed in the table).
fn tension(layout: TensionLayout, scheme: &str, lattice: &str, n: usize) -> mpscreep::Result<f64> {
    let sigma = 100.0;
    let m = model(&tension_yaml(layout, scheme, lattice, "stress", n, sigma));
    let exact = |x: [f64; 2]| uniaxial(PlaneMode::Stress, 200000.0, 0.3, sigma, x);
    let s = m.try_system(Some(&exact))?;
    let sol = s.sys.solve(1.0, None)?;
    Ok(m.max_rel_error(&sol.u, exact))
}

fn cantilever(scheme: &str, nh: usize, exact_ghosts: bool) -> (f64, f64, usize) {
    let load = 0.1;
    let m = model(&cantilever_yaml(scheme, nh, load));
    let exact = |x: [f64; 2]| timoshenko_goodier(x, -load, 0.8, 0.1, 200000.0, 0.3).0;
    let s = if exact_ghosts { m.system(Some(&exact)) } else { m.system(None) };
    let sol = s.solve();
    let (mut num, mut den) = (0.0, 0.0);
    for p in m.body() {
        let e = exact(m.particles.position[p]);
        num += (sol.u[p][0] - e[0]).powi(2) + (sol.u[p][1] - e[1]).powi(2);
        den += e[0] * e[0] + e[1] * e[1];
    }
    (m.tip_ratio(&sol.u, exact), (num / den).sqrt(), m.particles.len())
}
