//! Verification of the `lsmps` scheme (issue 7; docs/verification.md, "LSMPS"). References are
//! closed forms: the Navier operator and the tractions of a quadratic field, rigid motions,
//! the uniaxial-stress solution, Timoshenko & Goodier's cantilever, Kirsch's plate.

use crate::common::{
    cantilever_yaml, fast_solver, model, norm, tension_patch_errors, tension_yaml, timoshenko_goodier, uniaxial, Model, TensionLayout,
};
use mpscreep::config::PlaneMode;
use mpscreep_core::boundary::surface_feet;
use mpscreep_core::math::Vec2;

const E: f64 = 200000.0;
const NU: f64 = 0.3;
const LATTICES: [&str; 2] = ["square", "hex"];

/// A block `nx` × `ny` l0 clamped on the left (ghost layers), free elsewhere, with an optional
/// centred hole of radius `hole` l0 and jittered interior particles.
fn block_yaml(lattice: &str, nx: usize, ny: usize, hole: f64, jitter: f64, radius: f64) -> String {
    crate::common::block_yaml("lsmps", lattice, nx, ny, hole, jitter, 11, radius)
}

/// Lamé constants of plane stress, computed here.
fn lame() -> (f64, f64) {
    (E * NU / (1.0 - NU * NU), E / (2.0 * (1.0 + NU)))
}

/// A quadratic field u = a1 x² + a2 xy + a3 y² + a4 x + a5 y, v likewise (x from `c`), with its
/// gradient and its Navier operator μ∇²U + (λ+μ)∇D (constant), all from the coefficients.
struct Quadratic {
    a: [f64; 5],
    b: [f64; 5],
    c: Vec2,
}

impl Quadratic {
    fn u(&self, x: Vec2) -> Vec2 {
        let (x, y) = (x[0] - self.c[0], x[1] - self.c[1]);
        let f = |k: &[f64; 5]| k[0] * x * x + k[1] * x * y + k[2] * y * y + k[3] * x + k[4] * y;
        [f(&self.a), f(&self.b)]
    }
    fn grad(&self, x: Vec2) -> [[f64; 2]; 2] {
        let (x, y) = (x[0] - self.c[0], x[1] - self.c[1]);
        let g = |k: &[f64; 5]| [2.0 * k[0] * x + k[1] * y + k[3], k[1] * x + 2.0 * k[2] * y + k[4]];
        [g(&self.a), g(&self.b)]
    }
    fn stress(&self, x: Vec2) -> [[f64; 2]; 2] {
        let (lam, mu) = lame();
        let g = self.grad(x);
        let d = g[0][0] + g[1][1];
        let s = |a: usize, b: usize| lam * d * if a == b { 1.0 } else { 0.0 } + mu * (g[a][b] + g[b][a]);
        [[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]]
    }
    fn navier(&self) -> Vec2 {
        let (lam, mu) = lame();
        let (a, b) = (&self.a, &self.b);
        [
            mu * (2.0 * a[0] + 2.0 * a[2]) + (lam + mu) * (2.0 * a[0] + b[1]),
            mu * (2.0 * b[0] + 2.0 * b[2]) + (lam + mu) * (a[1] + 2.0 * b[2]),
        ]
    }
}

fn field() -> Quadratic {
    Quadratic { a: [0.3, -0.7, 0.5, 1e-3, -4e-4], b: [0.2, 0.9, -0.4, 9e-4, -6e-4], c: [0.008, 0.006] }
}

/// The row forces the exact quadratic field must produce: −V_p N on body rows and
/// (V_p/l0) Σ_f σ(x_f) n_f on traction rows (closed-form stress at the foot points).
fn quadratic_row_forces(m: &Model, q: &Quadratic) -> Vec<Vec2> {
    let feet = surface_feet(&m.scene.geometry, &m.scene.boundary, &m.particles, &m.table);
    let n = q.navier();
    (0..m.particles.len())
        .map(|p| {
            let v = m.particles.volume[p];
            if feet[p].is_empty() {
                return [-v * n[0], -v * n[1]];
            }
            let c = v / m.particles.spacing;
            feet[p].iter().fold([0.0; 2], |acc, f| {
                let s = q.stress(f.point);
                [acc[0] + c * (s[0][0] * f.normal[0] + s[0][1] * f.normal[1]), acc[1] + c * (s[1][0] * f.normal[0] + s[1][1] * f.normal[1])]
            })
        })
        .collect()
}

fn max_norm(f: &[Vec2], set: &[usize]) -> f64 {
    set.iter().map(|&p| norm(f[p])).fold(0.0, f64::max)
}

/// Issue 7: every row of `lsmps` is exact for a quadratic field on jittered particles (0.2
/// spacing), with a hole and on both lattices: body rows give −V N, traction rows the
/// traction at their foot points.
#[test]
fn issue7_lsmps_rows_are_exact_for_quadratic_fields_on_jittered_particles() {
    let q = field();
    for lattice in LATTICES {
        for (hole, jitter, radius) in [(0.0, 0.0, 2.1), (0.0, 0.2, 2.1), (3.0, 0.2, 2.1), (3.0, 0.2, 3.1)] {
            let m = model(&block_yaml(lattice, 16, 12, hole, jitter, radius));
            let s = m.scheme();
            let f = m.apply(s.as_ref(), &m.field(|x| q.u(x)));
            let want = quadratic_row_forces(&m, &q);
            let body = m.body();
            let scale = max_norm(&want, &body);
            let worst = body.iter().map(|&p| norm([f[p][0] - want[p][0], f[p][1] - want[p][1]])).fold(0.0, f64::max) / scale;
            println!("lsmps quadratic rows {lattice} hole {hole} jitter {jitter} radius {radius}: {worst:.1e}");
            assert!(worst <= 1e-9, "{lattice} hole {hole} jitter {jitter} radius {radius}: {worst:.2e}");
        }
    }
}

/// Issue 7: the quadratic patch test solved: with the closed-form row forces as the load and
/// the field on the ghosts, the solution is the quadratic field to round-off (jitter 0.2).
#[test]
fn issue7_lsmps_quadratic_patch_test_on_jittered_particles() {
    let q = field();
    for lattice in LATTICES {
        for hole in [0.0, 3.0] {
            let m = model(&fast_solver(block_yaml(lattice, 16, 12, hole, 0.2, 2.1)));
            let exact = |x: Vec2| q.u(x);
            let s = m.system(Some(&exact));
            let f = quadratic_row_forces(&m, &q);
            let mut rhs = s.sys.dofs.reduce(|p| f[p]);
            // The prescribed ghosts' terms (the traction part of `load` is zero: no traction edge).
            for (r, l) in rhs.iter_mut().zip(&s.sys.load) {
                *r += l;
            }
            let sol = s.sys.solve_rhs(&rhs, 1.0, None).expect("solve");
            let err = m.max_rel_error(&sol.u, exact);
            println!("lsmps quadratic patch {lattice} hole {hole} jitter 0.2: {err:.1e}");
            assert!(err <= 1e-9, "{lattice} hole {hole}: {err:.2e}");
        }
    }
}

/// Issue 7: on boundary-conforming particles (a hole of radius 3 l0, one and two layers,
/// both lattices, interior jitter 0.2) every `lsmps` row is exact for a quadratic field, the
/// quadratic patch test is solved to round-off, and rigid motions cost no force.
#[test]
fn issue7_lsmps_is_exact_for_quadratic_fields_on_conforming_particles() {
    let q = field();
    for lattice in LATTICES {
        for layers in [1, 2] {
            for jitter in [0.0, 0.2] {
                let yaml =
                    block_yaml(lattice, 16, 12, 3.0, jitter, 3.1).replace("boundary_layers: 0}", &format!("boundary_layers: {layers}}}"));
                assert!(yaml.contains("boundary_layers"));
                let m = model(&fast_solver(yaml));
                let on_boundary = m.particles.normal.iter().filter(|n| norm(**n) > 0.0).count();
                assert!(on_boundary > 0);
                let s = m.scheme();
                let f = m.apply(s.as_ref(), &m.field(|x| q.u(x)));
                let want = quadratic_row_forces(&m, &q);
                let body = m.body();
                let scale = max_norm(&want, &body);
                let rows = body.iter().map(|&p| norm([f[p][0] - want[p][0], f[p][1] - want[p][1]])).fold(0.0, f64::max) / scale;
                let exact = |x: Vec2| q.u(x);
                let sys = m.system(Some(&exact));
                let mut rhs = sys.sys.dofs.reduce(|p| want[p]);
                for (r, l) in rhs.iter_mut().zip(&sys.sys.load) {
                    *r += l;
                }
                let sol = sys.sys.solve_rhs(&rhs, 1.0, None).expect("solve");
                let patch = m.max_rel_error(&sol.u, exact);
                let c = [0.008, 0.006];
                let reference = max_norm(&m.apply(s.as_ref(), &m.field(|x| [x[0] - c[0], 0.0])), &body);
                let rigid = max_norm(&m.apply(s.as_ref(), &m.field(|x| [-(x[1] - c[1]) + 1e-2, x[0] - c[0]])), &body) / reference;
                println!(
                    "lsmps conforming {lattice} layers {layers} jitter {jitter}: {on_boundary} boundary particles, rows {rows:.1e}, patch {patch:.1e}, rigid {rigid:.1e}"
                );
                assert!(rows <= 1e-9 && patch <= 1e-9 && rigid <= 5e-11, "{lattice} {layers} {jitter}: {rows:.2e} {patch:.2e} {rigid:.2e}");
            }
        }
    }
}

/// Issue 7, item 3: the stress recovered on the boundary itself is exact for a quadratic
/// displacement field for every scheme's particle set and kernel radius, on the clipped
/// lattice and on conforming particles; with a linear creep strain too, from `lsmps`'s
/// particle stresses: at every foot point it is the closed-form σ = C:(ε − ε_c) there.
#[test]
fn issue7_surface_stress_is_exact_for_quadratic_fields_every_scheme() {
    use mpscreep_core::fields::CreepStrains;
    use mpscreep_core::recovery::SurfaceRecovery;
    let q = field();
    let ec = |x: Vec2| [1e-3 * x[0] - 4e-4 * x[1] + 2e-5, -7e-4 * x[0] + 3e-4 * x[1], 5e-4 * x[1] - 1e-5];
    for scheme in ["paper", "consistent", "variational", "lsmps"] {
        // The collocation schemes on conforming layers are refused by the scene (issue 13).
        let layer_counts: &[usize] = if matches!(scheme, "paper" | "consistent") { &[0] } else { &[0, 2] };
        for &layers in layer_counts {
            let radius = if scheme == "lsmps" { 3.1 } else { 2.1 };
            let yaml = crate::common::block_yaml(scheme, "square", 16, 12, 3.0, 0.0, 11, radius)
                .replace("boundary_layers: 0}", &format!("boundary_layers: {layers}}}"));
            let m = model(&yaml);
            let rec = SurfaceRecovery::new(&m.scene.geometry, &m.scene.boundary, &m.particles, &m.table);
            let x = &m.particles.position;
            let u = m.field(|p| q.u(p));
            let creep = CreepStrains {
                eps_c1: x.iter().map(|p| ec(*p)).collect(),
                eps_c2: vec![[0.0; 3]; x.len()],
                eps_c3: vec![[0.0; 3]; x.len()],
            };
            // Elastic: from the fit alone (no creep strain).
            let got = rec.elastic_stress(&m.elastic(), &u);
            let (lam, mu) = lame();
            let mut worst = 0.0f64;
            for k in (0..got.len()).filter(|&k| !got.linear[k]) {
                let s = q.stress(got.point[k]);
                let want = [s[0][0], s[1][1], s[0][1]];
                worst =
                    worst.max((0..3).map(|c| (got.stress[k][c] - want[c]).abs()).fold(0.0, f64::max) / norm([s[0][0], s[1][1]]).max(1.0));
            }
            println!("surface stress {scheme} layers {layers} elastic: {} points, worst {worst:.1e}", got.len());
            assert!(worst <= 1e-9, "{scheme} layers {layers} elastic: {worst:.2e}");
            if scheme != "lsmps" {
                continue;
            }
            // Creep: the particle stresses of `lsmps` (exact here) carried to the feet.
            let sys = m.system(None);
            let fields = sys.sys.fields(u.clone(), Some(&creep));
            let got = rec.creep_stress(&m.elastic(), &u, |i| creep.total(i), &fields.stress, &fields.stress_zz);
            assert!(!got.is_empty());
            let (mut worst, mut linear) = (0.0f64, 0);
            for k in 0..got.len() {
                if got.linear[k] {
                    linear += 1;
                    continue;
                }
                let p = got.point[k];
                let s = q.stress(p);
                let e = ec(p);
                // σ_c = C:ε_c in plane stress.
                let tr = e[0] + e[1];
                let want = [s[0][0] - (lam * tr + 2.0 * mu * e[0]), s[1][1] - (lam * tr + 2.0 * mu * e[1]), s[0][1] - 2.0 * mu * e[2]];
                let scale = norm([s[0][0], s[1][1]]).max(1.0);
                worst = worst.max((0..3).map(|c| (got.stress[k][c] - want[c]).abs()).fold(0.0, f64::max) / scale);
            }
            println!("surface stress {scheme} layers {layers}: {} points ({linear} linear), worst {worst:.1e}", got.len());
            assert!(worst <= 1e-9, "{scheme} layers {layers}: {worst:.2e}");
            assert!(linear * 10 <= got.len(), "{scheme} layers {layers}: {linear} of {} points fell back to linear", got.len());
        }
    }
}

/// Issue 7: rigid translations and rotations cost no force at any particle.
#[test]
fn issue7_lsmps_rigid_motions_cost_no_force() {
    for lattice in LATTICES {
        for (hole, jitter, radius) in [(0.0, 0.0, 2.1), (3.0, 0.0, 2.1), (3.0, 0.1, 2.1), (3.0, 0.2, 2.1), (3.0, 0.2, 3.1)] {
            let m = model(&block_yaml(lattice, 16, 12, hole, jitter, radius));
            let s = m.scheme();
            let body = m.body();
            let c = [0.008, 0.006];
            let reference = max_norm(&m.apply(s.as_ref(), &m.field(|x| [x[0] - c[0], 0.0])), &body);
            let t = max_norm(&m.apply(s.as_ref(), &m.field(|_| [0.8e-2, -0.6e-2])), &body) / reference;
            let r = max_norm(&m.apply(s.as_ref(), &m.field(|x| [-(x[1] - c[1]), x[0] - c[0]])), &body) / reference;
            println!("lsmps rigid {lattice} hole {hole} jitter {jitter} radius {radius}: translation {t:.1e}, rotation {r:.1e}");
            // Round-off of the fits: 1e-12 (validation E1) on lattices; jittered particles at
            // r_e = 2.1 give fits of poorer condition (measured up to 1.1e-11, docs/verification.md).
            let bound = if jitter > 0.0 { 5e-11 } else { 1e-12 };
            assert!(t <= bound && r <= bound, "{lattice} hole {hole} jitter {jitter} radius {radius}: {t:.2e}, {r:.2e}");
        }
    }
}

/// Issue 7: the tension patch is exact (symmetry planes or ghosts, both lattices, plane
/// stress and strain).
#[test]
fn issue7_lsmps_tension_patch_is_exact() {
    for (case, err, serr) in tension_patch_errors("lsmps") {
        assert!(err <= 1e-10 && serr <= 1e-9, "{case}: {err:.2e}, {serr:.2e}");
    }
}

/// Issue 7 (found by the accuracy-vs-time study): the tension patch stays exact on
/// boundary-conforming particles (layers on the loaded top edge and the free right edge).
#[test]
fn issue7_lsmps_tension_patch_is_exact_on_conforming_particles() {
    let sigma = 100.0;
    for layout in [TensionLayout::Symmetry, TensionLayout::Ghost] {
        for lattice in LATTICES {
            for layers in [1, 2] {
                let yaml = tension_yaml(layout, "lsmps", lattice, "stress", 10, sigma)
                    .replace("radius: 2.1, ", "")
                    .replace(&format!("lattice: {lattice}}}"), &format!("lattice: {lattice}, boundary_layers: {layers}}}"));
                assert!(yaml.contains("boundary_layers"));
                let m = model(&fast_solver(yaml));
                let exact = |x: Vec2| uniaxial(PlaneMode::Stress, E, NU, sigma, x);
                let s = m.system(Some(&exact));
                // Residual of the exact field, row by row.
                let sch = m.scheme();
                let f = m.apply(sch.as_ref(), &m.field(exact));
                let load = &s.sys.traction;
                let mut worst = (0.0, 0usize);
                for p in m.body() {
                    let r = norm([f[p][0] - load[p][0], f[p][1] - load[p][1]]);
                    if r > worst.0 {
                        worst = (r, p);
                    }
                }
                let sol = s.solve();
                let err = m.max_rel_error(&sol.u, exact);
                let x = m.particles.position[worst.1];
                println!(
                    "lsmps tension {layout:?} {lattice} layers {layers}: U {err:.1e}; largest row residual {:.2e} at particle {} ({:.4}, {:.4}) (load there [{:.3e}, {:.3e}])",
                    worst.0, worst.1, x[0], x[1], load[worst.1][0], load[worst.1][1]
                );
                assert!(err <= 1e-9, "{layout:?} {lattice} layers {layers}: {err:.2e}");
            }
        }
    }
}

const LOAD: f64 = 0.1;

fn tg(x: Vec2) -> Vec2 {
    timoshenko_goodier(x, -LOAD, 0.8, 0.1, E, NU).0
}

/// L2 error ‖U − U_exact‖ / ‖U_exact‖ over the body particles, and the tip ratio, of the
/// cantilever with `nh` particles across the depth (exact field on the clamp ghosts).
fn cantilever(nh: usize, jitter: f64, radius: f64) -> (f64, f64) {
    let yaml = cantilever_yaml("lsmps", nh, LOAD)
        .replace("lattice: square}", &format!("lattice: square, jitter: {jitter}, seed: 5}}"))
        .replace("radius: 2.1", &format!("radius: {radius}"));
    let m = model(&fast_solver(yaml));
    let s = m.system(Some(&tg));
    let sol = s.solve();
    let (mut e2, mut u2) = (0.0, 0.0);
    for p in m.body() {
        let e = tg(m.particles.position[p]);
        e2 += (sol.u[p][0] - e[0]).powi(2) + (sol.u[p][1] - e[1]).powi(2);
        u2 += e[0] * e[0] + e[1] * e[1];
    }
    ((e2 / u2).sqrt(), m.tip_ratio(&sol.u, tg))
}

/// Issue 7: the cantilever converges at second order in displacement with the default
/// r_e = 3.1 l0, on the lattice and on particles jittered by 0.2 spacing (at r_e = 2.1 the
/// jittered set is erratic: printed, not asserted).
#[test]
fn issue7_lsmps_cantilever_converges_at_second_order() {
    for (jitter, radius) in [(0.0, 3.1), (0.2, 3.1), (0.0, 2.1), (0.2, 2.1)] {
        let runs: Vec<(f64, f64)> = [10, 20, 40].iter().map(|&n| cantilever(n, jitter, radius)).collect();
        let orders: Vec<f64> = runs.windows(2).map(|w| (w[0].0 / w[1].0).log2()).collect();
        println!(
            "lsmps cantilever jitter {jitter} radius {radius}: L2 {:.3e} {:.3e} {:.3e}, tip ratios {:.4} {:.4} {:.4}, orders {orders:.2?}",
            runs[0].0, runs[1].0, runs[2].0, runs[0].1, runs[1].1, runs[2].1
        );
        if radius == 3.1 {
            for q in &orders {
                assert!((1.7..2.4).contains(q), "jitter {jitter}: observed order {q:.2}");
            }
            assert!((runs[2].1 - 1.0).abs() < 0.01, "jitter {jitter}: tip ratio at 40: {:.4}", runs[2].1);
        }
    }
}

/// Issue 7, validation C3 for `lsmps`: a compatible (uniform) creep strain in a free body
/// (symmetry planes) gives no stress to round-off. Also measured: the linear
/// ε_c = sym ∇U* of a quadratic U* in a block whose clamp ghosts carry U* (jittered particles,
/// a hole), which the traction rows do not reproduce (see the bound below).
#[test]
fn issue7_lsmps_compatible_creep_strain_gives_no_stress() {
    use mpscreep_core::fields::CreepStrains;
    let strains = |ec: Vec<[f64; 3]>| {
        let n = ec.len();
        CreepStrains { eps_c1: ec, eps_c2: vec![[0.0; 3]; n], eps_c3: vec![[0.0; 3]; n] }
    };
    let worst_stress = |m: &Model, f: &mpscreep_core::fields::Fields| {
        m.body().iter().map(|&p| f.stress[p].iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max)
    };
    // Uniform, free body.
    let yaml = "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.02, 0.04]}}\nparticles: {spacing: 0.002}\n\
                kernel: {scheme: lsmps}\nmaterial: {E: 150000, nu: 0.3}\nboundary:\n\
                \x20 - {name: left, edge: left, symmetry: true}\n  - {name: bottom, edge: bottom, symmetry: true}\n";
    let m = model(yaml);
    let s = m.system(None);
    let ec = [1.0e-3, -4.0e-4, 0.0];
    let sc = vec![s.sys.elastic.creep_stress(ec); m.particles.len()];
    let sol = s.sys.solve_rhs(&s.sys.creep_rhs(&sc), 1.0, None).expect("solve");
    let f = s.sys.fields(sol.u, Some(&strains(vec![ec; m.particles.len()])));
    let scale = s.sys.elastic.c_eps(ec).iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let uniform = worst_stress(&m, &f) / scale;
    println!("C3 lsmps uniform: max |stress| / |C:eps_c| = {uniform:.1e}");
    assert!(uniform <= 1e-10, "uniform: {uniform:.2e}");
    // Linear, compatible with the quadratic field U*.
    let q = Quadratic { a: [0.05, -0.02, 0.03, 1e-3, 0.0], b: [0.01, 0.04, -0.02, 0.0, -4e-4], c: [0.008, 0.006] };
    for (lattice, layers) in [("square", 0), ("hex", 0), ("square", 1), ("hex", 1), ("square", 2)] {
        let yaml = block_yaml(lattice, 16, 12, 3.0, 0.2, 3.1).replace("boundary_layers: 0}", &format!("boundary_layers: {layers}}}"));
        let m = model(&fast_solver(yaml));
        let exact = |x: Vec2| q.u(x);
        let s = m.system(Some(&exact));
        let ec: Vec<[f64; 3]> = m
            .field(|_| [0.0; 2])
            .iter()
            .enumerate()
            .map(|(p, _)| {
                let g = q.grad(m.particles.position[p]);
                [g[0][0], g[1][1], 0.5 * (g[0][1] + g[1][0])]
            })
            .collect();
        let sc: Vec<[f64; 3]> = ec.iter().map(|e| s.sys.elastic.creep_stress(*e)).collect();
        let mut rhs = s.sys.creep_rhs(&sc);
        for (r, l) in rhs.iter_mut().zip(&s.sys.load) {
            *r += l;
        }
        let sol = s.sys.solve_rhs(&rhs, 1.0, None).expect("solve");
        let scale = sc.iter().flat_map(|v| v.iter()).fold(0.0f64, |a, v| a.max(v.abs()));
        let f = s.sys.fields(sol.u, Some(&strains(ec)));
        let linear = worst_stress(&m, &f) / scale;
        println!("C3 lsmps linear compatible creep strain, {lattice}, layers {layers}, jitter 0.2, hole: max |stress| / max |sigma_c| = {linear:.2e}");
        // On the clipped lattice not exact, and not asserted: traction rows take σ_c at the
        // particle, not at its foot point. The extrapolated σ_c(x_f) makes this case exact (4e-14
        // square, 6e-13 hex) but made the march of C1 diverge from round-off after 900 h
        // (docs/verification.md, "LSMPS"). On boundary-conforming particles the surface
        // particles are their own feet, so the case is exact.
        assert!(linear.is_finite());
        if layers > 0 {
            assert!(linear <= 1e-9, "{lattice} layers {layers}: {linear:.2e}");
        }
    }
}

/// Issue 7: the paper's two creep cases (validation C1 and C2) with `lsmps` stay within
/// their 0.5 % tolerance of the closed form and of the ODE reference.
#[test]
fn issue7_lsmps_paper_creep_cases() {
    use crate::creep::{law, plate, relaxation_reference, run, CREEP, RELAX};
    use mpscreep_core::material::creep::Hardening;
    let lsmps = |yaml: String| yaml.replace("material:\n", "kernel: {scheme: lsmps}\nmaterial:\n");
    let times = [1.0, 10.0, 100.0, 1000.0];
    let s = 88.263;
    let (obs, _) = run(&lsmps(plate(0.005, "symmetric", 650.0, 144199.0, s, CREEP, "{}", "units"))).expect("march");
    let (obs_c, _) = run(&plate(0.005, "symmetric", 650.0, 144199.0, s, CREEP, "{}", "units")).expect("march");
    let creep = law(650.0, Hardening::Units);
    for t in times {
        let got = obs.at("strain_creep_axial_mean", t).expect("output");
        let consistent = obs_c.at("strain_creep_axial_mean", t).expect("output");
        let want = creep.strain(s, t);
        println!(
            "C1 lsmps t = {t:6} h: {got:.6e}, closed form {want:.6e} ({:+.3} %), consistent {consistent:.6e}",
            100.0 * (got / want - 1.0)
        );
        assert!((got / want - 1.0).abs() < 5e-3, "C1 t = {t}: {got} vs {want}");
    }
    let (e, s0) = (148919.0, 104.0);
    let (obs, _) = run(&lsmps(plate(0.005, "symmetric", 600.0, e, s0, RELAX, "{}", "units"))).expect("march");
    let (obs_c, _) = run(&plate(0.005, "symmetric", 600.0, e, s0, RELAX, "{}", "units")).expect("march");
    let reference = relaxation_reference(law(600.0, Hardening::Units).as_ref(), Hardening::Units, e, s0, &times);
    for (t, want) in times.iter().zip(&reference) {
        let got = obs.at("stress_axial_mean", *t).expect("output");
        let consistent = obs_c.at("stress_axial_mean", *t).expect("output");
        println!(
            "C2 lsmps t = {t:6} h: {got:.4} MPa, ODE {want:.4} MPa ({:+.3} %), consistent {consistent:.4}",
            100.0 * (got / want - 1.0)
        );
        assert!((got / want - 1.0).abs() < 5e-3, "C2 t = {t}: {got} vs {want}");
    }
}

/// Kirsch's displacement field of a hole of radius `a` in an infinite plate under remote
/// tension `s0` along x (plane stress, κ = (3 − ν)/(1 + ν)), and its σ_xx.
fn kirsch(x: Vec2, a: f64, s0: f64) -> (Vec2, f64) {
    let (_, mu) = lame();
    let kappa = (3.0 - NU) / (1.0 + NU);
    let (r, th) = ((x[0] * x[0] + x[1] * x[1]).sqrt(), x[1].atan2(x[0]));
    let (c2, s2) = ((2.0 * th).cos(), (2.0 * th).sin());
    let ur = s0 / (4.0 * mu) * (r * ((kappa - 1.0) / 2.0 + c2) + a * a / r * (1.0 + (1.0 + kappa) * c2) - a.powi(4) / r.powi(3) * c2);
    let ut = s0 / (4.0 * mu) * ((1.0 - kappa) * a * a / r - r - a.powi(4) / r.powi(3)) * s2;
    let u = [ur * th.cos() - ut * th.sin(), ur * th.sin() + ut * th.cos()];
    let (c4, q2, q4) = ((4.0 * th).cos(), a * a / (r * r), a.powi(4) / r.powi(4));
    let sxx = s0 * (1.0 - q2 * (1.5 * c2 + c4) + 1.5 * q4 * c4);
    (u, sxx)
}

/// Issue 7, item 3: the Kirsch plate (quarter model, symmetry planes, exact displacement on
/// the ghosts of the outer edges x = 4a and y = 4a): σ_xx at the hole edge θ = 90°, exact
/// 3 σ0, for every scheme at a/l0 = 10, 20, 40: the particle nearest to (0, a), and the
/// stress at its foot point on the hole from a quadratic fit of the scheme's displacements.
#[test]
#[ignore = "release: long verification run"]
fn issue7_kirsch_stress_concentration_every_scheme() {
    use mpscreep_core::operators::quadratic;
    let (a, s0) = (0.01, 100.0);
    let mut errors = Vec::new();
    for (scheme, layers) in
        [("paper", 0), ("consistent", 0), ("variational", 0), ("lsmps", 0), ("variational", 2), ("lsmps", 1), ("lsmps", 2)]
    {
        for n in [10, 20, 40] {
            let l0 = a / n as f64;
            let yaml = format!(
                "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [{w}, {w}]}}, holes: [{{circle: {{center: [0, 0], radius: {a}}}}}]}}\n\
                 particles: {{spacing: {l0}, boundary_layers: {layers}}}\nkernel: {{scheme: {scheme}}}\nmaterial: {{plane: stress, E: {E}, nu: {NU}}}\nboundary:\n\
                 \x20 - {{name: left, edge: {{segment: [[0, {a}], [0, {w}]]}}, symmetry: true}}\n\
                 \x20 - {{name: bottom, edge: {{segment: [[{a}, 0], [{w}, 0]]}}, symmetry: true}}\n\
                 \x20 - {{name: right, edge: right, clamp: true}}\n  - {{name: top, edge: top, clamp: true}}\n",
                w = 4.0 * a
            );
            let m = model(&yaml);
            let exact = |x: Vec2| kirsch(x, a, s0).0;
            let s = m.system(Some(&exact));
            let sol = s.solve();
            let fields = s.sys.fields(sol.u.clone(), None);
            let err = m.max_rel_error(&sol.u, exact);
            let x = &m.particles.position;
            let p = m.body().into_iter().min_by(|&i, &j| norm([x[i][0], x[i][1] - a]).total_cmp(&norm([x[j][0], x[j][1] - a]))).unwrap();
            let particle = fields.stress[p][0] / s0;
            let at_particle = kirsch(x[p], a, s0).1 / s0;
            // The foot on the hole and the gradient of the quadratic fit there.
            let r = norm(x[p]);
            let foot = [x[p][0] * a / r, x[p][1] * a / r];
            let mut w = Vec::new();
            quadratic::weights(x, &m.table, p, &mut w);
            assert!(!w.is_empty());
            let delta = [foot[0] - x[p][0], foot[1] - x[p][1]];
            let mut g = [[0.0; 2]; 2];
            for (k, &j) in m.table.of(p).iter().enumerate() {
                let b = quadratic::gradient_at(&w[k], delta);
                let du = [sol.u[j as usize][0] - sol.u[p][0], sol.u[j as usize][1] - sol.u[p][1]];
                for c in 0..2 {
                    for d in 0..2 {
                        g[c][d] += du[c] * b[d];
                    }
                }
            }
            let (lam, mu) = lame();
            let edge = ((lam + 2.0 * mu) * g[0][0] + lam * g[1][1]) / s0;
            let at_foot = kirsch(foot, a, s0).1 / s0;
            println!(
                "Kirsch {scheme} layers {layers} a/l0 = {n}: max U error {err:.2e}; particle at ({:.3}a, {:.3}a): σxx/σ0 = {particle:.4} (exact there {at_particle:.4}); \
                 at its foot on the hole: {edge:.4} (exact {at_foot:.4}, 3 at θ = 90°)",
                x[p][0] / a, x[p][1] / a
            );
            // Issue 7's acceptance: within 1 % of 3 at a/l0 = 20 with `lsmps` on
            // boundary-conforming particles (measured 3.006 with one layer, 2.979 with two).
            // On the clipped lattice a regression bound around the measured 2.953 (20), 2.988 (40).
            if scheme == "lsmps" && n >= 20 {
                let bound = match (layers, n) {
                    (0, 20) => 0.06,
                    (0, _) => 0.02,
                    (_, 20) => 0.03,
                    _ => 0.01,
                };
                assert!((edge - 3.0).abs() < bound, "lsmps layers {layers} a/l0 = {n}: edge {edge:.4}");
            }
            if scheme == "lsmps" && layers > 0 {
                errors.push(err);
            }
        }
    }
    // Displacement convergence of `lsmps` on conforming particles, a/l0 = 10, 20, 40 per layer count.
    for (layers, e) in [1, 2].iter().zip(errors.chunks(3)) {
        let (p1, p2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
        println!("Kirsch lsmps layers {layers}: max U error orders {p1:.2}, {p2:.2}");
        assert!(p2 > 1.5, "layers {layers}: order {p2:.2}");
    }
}
