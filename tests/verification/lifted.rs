//! Verification of the `lifted` scheme (issue 13; docs/verification.md, "The lifted scheme").
//! References are closed forms: a quadratic displacement field in equilibrium (patch test),
//! the uniaxial-stress solution, Lamé's thick tube and Kirsch's plate with a hole (their
//! tractions applied exactly through the scheme's consistent loads).

use crate::common::{fast_solver, model, norm, tension_patch_errors, Model};
use mpscreep::config::PlaneMode;
use mpscreep_core::math::Vec2;
use mpscreep_core::schemes::lifted::Lifted;
use mpscreep_core::schemes::{Scheme, SchemeInput};

const E: f64 = 200000.0;
const NU: f64 = 0.3;

/// The scene's `lifted` scheme, for its consistent loads of a traction field.
fn lifted(m: &Model) -> Lifted {
    Lifted::new(SchemeInput::new(&m.scene.problem(), &m.particles, &m.table)).unwrap_or_else(|e| panic!("lifted: {e}"))
}

/// Lamé constants (λ of the in-plane law: plane stress or strain).
fn lame(plane: PlaneMode) -> (f64, f64) {
    let mu = E / (2.0 * (1.0 + NU));
    let lam = match plane {
        PlaneMode::Stress => E * NU / (1.0 - NU * NU),
        PlaneMode::Strain => E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU)),
    };
    (lam, mu)
}

/// A quadratic field u = a0 x² + a1 xy + a2 y² + a3 x + a4 y (v with b) about `c`, in
/// equilibrium without body force: a1 and b1 are chosen so that μ∇²U + (λ+μ)∇D = 0.
struct Quadratic {
    a: [f64; 5],
    b: [f64; 5],
    c: Vec2,
    lam: f64,
    mu: f64,
}

impl Quadratic {
    fn new(plane: PlaneMode) -> Self {
        let (lam, mu) = lame(plane);
        let (mut a, mut b) = ([0.3, 0.0, 0.5, 1e-3, -4e-4], [0.2, 0.0, -0.4, 9e-4, -6e-4]);
        b[1] = -mu * (2.0 * a[0] + 2.0 * a[2]) / (lam + mu) - 2.0 * a[0];
        a[1] = -mu * (2.0 * b[0] + 2.0 * b[2]) / (lam + mu) - 2.0 * b[2];
        Quadratic { a, b, c: [0.008, 0.006], lam, mu }
    }
    fn u(&self, x: Vec2) -> Vec2 {
        let (x, y) = (x[0] - self.c[0], x[1] - self.c[1]);
        let f = |k: &[f64; 5]| k[0] * x * x + k[1] * x * y + k[2] * y * y + k[3] * x + k[4] * y;
        [f(&self.a), f(&self.b)]
    }
    fn stress(&self, x: Vec2) -> [[f64; 2]; 2] {
        let (x, y) = (x[0] - self.c[0], x[1] - self.c[1]);
        let g = |k: &[f64; 5]| [2.0 * k[0] * x + k[1] * y + k[3], k[1] * x + 2.0 * k[2] * y + k[4]];
        let g = [g(&self.a), g(&self.b)];
        let d = g[0][0] + g[1][1];
        let s = |a: usize, b: usize| self.lam * d * if a == b { 1.0 } else { 0.0 } + self.mu * (g[a][b] + g[b][a]);
        [[s(0, 0), s(0, 1)], [s(1, 0), s(1, 1)]]
    }
}

fn traction(s: [[f64; 2]; 2], n: Vec2) -> Vec2 {
    [s[0][0] * n[0] + s[0][1] * n[1], s[1][0] * n[0] + s[1][1] * n[1]]
}

/// Solves the scene's system with the extra particle loads `extra` (MN, at factor 1).
fn solve_with(m: &Model, ghost: Option<&dyn Fn(Vec2) -> Vec2>, extra: &[Vec2]) -> Vec<Vec2> {
    let s = m.system(ghost);
    let mut rhs = s.sys.dofs.reduce(|p| extra[p]);
    for (r, l) in rhs.iter_mut().zip(&s.sys.load) {
        *r += l;
    }
    s.sys.solve_rhs(&rhs, 1.0, None).unwrap_or_else(|e| panic!("solve: {e}")).u
}

/// Issue 13: the quadratic patch test is exact (plane stress): a quadratic field in
/// equilibrium, carried by the clamp's ghosts and applied as tractions on the free boundary
/// and the hole, is reproduced to round-off, on the lattice, on jittered particles and on
/// boundary-conforming particles. (In plane strain the B-bar dilatation is constant in each
/// cell, so a linear dilatation is not reproduced: there the quadratic fields converge at
/// second order instead, `issue13_lifted_lame_tube_converges_at_second_order`.)
#[test]
fn issue13_lifted_quadratic_patch_test_is_exact() {
    let q = Quadratic::new(PlaneMode::Stress);
    for (lattice, jitter, layers) in [("square", 0.0, 0), ("hex", 0.0, 0), ("square", 0.2, 0), ("square", 0.0, 1), ("hex", 0.2, 1)] {
        let yaml = crate::common::block_yaml("lifted", lattice, 16, 12, 3.0, jitter, 11, 3.1)
            .replace("boundary_layers: 0}", &format!("boundary_layers: {layers}}}"));
        let m = model(&fast_solver(yaml));
        let exact = |x: Vec2| q.u(x);
        let loads = lifted(&m).load_of(m.particles.len(), |x, n| traction(q.stress(x), n));
        let u = solve_with(&m, Some(&exact), &loads);
        let err = m.max_rel_error(&u, exact);
        println!("lifted quadratic patch {lattice} jitter {jitter} layers {layers}: max |U - U*| / max |U*| = {err:.1e}");
        assert!(err <= 1e-8, "{lattice} jitter {jitter} layers {layers}: {err:.2e}");
    }
}

/// Issue 13: the tension patch is exact in plane stress and plane strain (the mean
/// dilatation of plane strain is exact for a uniform strain), with symmetry planes or ghosts.
#[test]
fn issue13_lifted_tension_patch_is_exact() {
    for (case, err, serr) in tension_patch_errors("lifted") {
        assert!(err <= 1e-9 && serr <= 1e-9, "{case}: {err:.2e}, {serr:.2e}");
    }
}

/// Issue 13: K is symmetric, and a compatible uniform creep strain in a free body gives no
/// stress (validation C3), in plane stress and strain.
#[test]
fn issue13_lifted_is_symmetric_and_a_compatible_creep_strain_gives_no_stress() {
    use mpscreep_core::fields::CreepStrains;
    for plane in ["stress", "strain"] {
        let yaml = format!(
            "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [0.02, 0.04]}}, holes: [{{circle: {{center: [0.01, 0.02], radius: 0.004}}}}]}}\n\
             particles: {{spacing: 0.002, boundary_layers: 1}}\nkernel: {{scheme: lifted}}\n\
             material: {{plane: {plane}, E: 150000, nu: 0.3}}\nboundary:\n\
             \x20 - {{name: left, edge: left, symmetry: true}}\n  - {{name: bottom, edge: bottom, symmetry: true}}\n"
        );
        let m = model(&yaml);
        let s = m.system(None);
        let k = &s.sys.k;
        let (mut asym, mut big) = (0.0f64, 0.0f64);
        for r in 0..k.n {
            for idx in k.row_ptr[r]..k.row_ptr[r + 1] {
                let c = k.col[idx] as usize;
                let t = (k.row_ptr[c]..k.row_ptr[c + 1]).find(|&j| k.col[j] as usize == r).map(|j| k.val[j]).unwrap_or(0.0);
                asym = asym.max((k.val[idx] - t).abs());
                big = big.max(k.val[idx].abs());
            }
        }
        let ec = [1.0e-3, -4.0e-4, 0.0];
        // The creep state lives at the strain points (three per body particle).
        let n = s.sys.point_count();
        assert_eq!(n, 3 * m.body().len(), "three strain points per body particle");
        let sc = vec![s.sys.elastic.creep_stress(ec); n];
        let sol = s.sys.solve_rhs(&s.sys.creep_rhs(&sc), 1.0, None).expect("solve");
        let strains = CreepStrains { eps_c1: vec![ec; n], eps_c2: vec![[0.0; 3]; n], eps_c3: vec![[0.0; 3]; n] };
        let scale = s.sys.elastic.c_eps(ec).iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let at_points = s.sys.point_fields(sol.u.clone(), Some(&strains));
        let worst_points = at_points.stress.iter().map(|t| t.iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max) / scale;
        let f = s.sys.fields(sol.u, Some(&s.sys.particle_creep(&strains)));
        let worst = m.body().iter().map(|&p| f.stress[p].iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max) / scale;
        assert!(worst_points <= 1e-9, "plane {plane}: C3 at the strain points {worst_points:.2e}");
        println!("lifted plane {plane}: |K - Kᵀ| / max|K| = {:.1e}; C3 max |stress| / |C:eps_c| = {worst:.1e}", asym / big);
        assert!(asym <= 1e-12 * big, "plane {plane}: asymmetry {:.2e}", asym / big);
        assert!(worst <= 1e-9, "plane {plane}: C3 {worst:.2e}");
    }
}

/// The batch creep forces (one contraction per cell, then a gather) are the per-particle sums
/// of B(x_q)ᵀ σ_c,q w_q, for a creep stress that varies from point to point.
#[test]
fn lifted_batch_creep_forces_equal_the_per_particle_sums() {
    let yaml =
        "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.02, 0.04]}, holes: [{circle: {center: [0.01, 0.02], radius: 0.004}}]}\n\
                particles: {spacing: 0.002, boundary_layers: 1}\nkernel: {scheme: lifted}\n\
                material: {plane: stress, E: 150000, nu: 0.3}\nboundary:\n\
                \x20 - {name: left, edge: left, symmetry: true}\n  - {name: bottom, edge: bottom, symmetry: true}\n";
    let m = model(yaml);
    let scheme = lifted(&m);
    let n = scheme.strain_points().expect("lifted has strain points").len();
    let sc: Vec<[f64; 3]> = (0..n).map(|q| [(q as f64 * 0.37).sin(), (q as f64 * 0.11).cos(), 0.3 * (q as f64 * 0.05).sin()]).collect();
    let batch = scheme.creep_forces(m.particles.len(), &sc);
    let scale = batch.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(scale > 0.0);
    for (p, f) in batch.iter().enumerate() {
        let one = scheme.creep_force(p, &sc);
        for a in 0..2 {
            assert!((f[a] - one[a]).abs() <= 1e-12 * scale, "particle {p}: batch {f:?}, per particle {one:?}");
        }
    }
}

/// The quarter tube a = 10 mm, b = 20 mm (plane strain, inner pressure 43.2 MPa, symmetry
/// planes), `nwall` spacings across the wall, one conforming layer, scheme `lifted`, elastic
/// constants `e`, ν = 0.3; `material` adds keys to the material map and `tail` whole sections.
pub(crate) fn tube_yaml(nwall: usize, e: f64, material: &str, tail: &str) -> String {
    let (a, b, p) = (0.01, 0.02, 43.2);
    let l0 = (b - a) / nwall as f64;
    format!(
        "version: 1\n\
         geometry: {{circle: {{center: [0, 0], radius: {b}}}, holes: [{{circle: {{center: [0, 0], radius: {a}}}}}, \
         {{rectangle: {{min: [-0.05, -0.05], max: [0, 0.05]}}}}, {{rectangle: {{min: [-0.05, -0.05], max: [0.05, 0]}}}}]}}\n\
         particles: {{spacing: {l0}, boundary_layers: 1}}\n\
         kernel: {{scheme: lifted}}\n\
         material: {{plane: strain, E: {e}, nu: {NU}{material}}}\n\
         boundary:\n\
         \x20 - {{name: left, edge: {{segment: [[0, {a}], [0, {b}]]}}, symmetry: true}}\n\
         \x20 - {{name: bottom, edge: {{segment: [[{a}, 0], [{b}, 0]]}}, symmetry: true}}\n\
         \x20 - {{name: bore, edge: {{arc: {{center: [0, 0], radius: {a}, from: 0, to: 90}}}}, traction: {{normal: {}}}}}\n{tail}",
        -p
    )
}

/// The quarter tube of [`tube_yaml`], elastic: the largest error of the hoop stress over the
/// bore particles and over the outer-surface particles, relative to Lamé's bore value.
fn tube(nwall: usize) -> (f64, f64) {
    let (a, b, p) = (0.01, 0.02, 43.2);
    let l0 = (b - a) / nwall as f64;
    let yaml = tube_yaml(nwall, E, "", "");
    let m = model(&fast_solver(yaml));
    let s = m.system(None);
    let sol = s.solve();
    let f = s.sys.fields(sol.u, None);
    let hoop = |r: f64| p * a * a * (1.0 + b * b / (r * r)) / (b * b - a * a);
    let ref_a = hoop(a);
    let (mut bore, mut outer) = (0.0f64, 0.0f64);
    for i in m.body() {
        let x = m.particles.position[i];
        let r = norm(x);
        let (c, sn) = (x[0] / r, x[1] / r);
        let st = f.stress[i];
        let stt = st[0] * sn * sn + st[1] * c * c - 2.0 * st[2] * sn * c;
        if (r - a).abs() < 1e-6 * l0 {
            bore = bore.max((stt - hoop(a)).abs() / ref_a);
        } else if (r - b).abs() < 1e-6 * l0 {
            outer = outer.max((stt - hoop(b)).abs() / ref_a);
        }
    }
    (bore, outer)
}

/// Issue 13: Lamé's tube converges at second order at the bore and the outer surface.
#[test]
fn issue13_lifted_lame_tube_converges_at_second_order() {
    let runs: Vec<(usize, (f64, f64))> = [10, 20, 40].iter().map(|&n| (n, tube(n))).collect();
    for (n, (b, o)) in &runs {
        println!("lifted Lamé tube {n} across: bore hoop error {:.3} %, outer {:.3} % (of the bore value)", 100.0 * b, 100.0 * o);
    }
    let order = |k: usize, f: fn(&(f64, f64)) -> f64| (f(&runs[k].1) / f(&runs[k + 1].1)).log2();
    let orders = [order(0, |r| r.0), order(1, |r| r.0), order(0, |r| r.1), order(1, |r| r.1)];
    println!("lifted Lamé tube orders (bore 10→20, 20→40, outer 10→20, 20→40): {orders:.2?}");
    assert!(runs[2].1 .0 < 0.01 && runs[2].1 .1 < 0.01, "40 across: {:?}", runs[2].1);
    assert!((orders[0] + orders[1]) / 2.0 >= 1.5, "bore orders {orders:.2?}");
}

/// Kirsch's stresses (remote σ0 along x, hole radius a at the origin) at x.
fn kirsch(x: Vec2, a: f64, s0: f64) -> [[f64; 2]; 2] {
    let r = norm(x);
    let th = x[1].atan2(x[0]);
    let (q2, q4) = (a * a / (r * r), (a * a / (r * r)).powi(2));
    let (c2, s2) = ((2.0 * th).cos(), (2.0 * th).sin());
    let srr = 0.5 * s0 * (1.0 - q2) + 0.5 * s0 * (1.0 - 4.0 * q2 + 3.0 * q4) * c2;
    let stt = 0.5 * s0 * (1.0 + q2) - 0.5 * s0 * (1.0 + 3.0 * q4) * c2;
    let srt = -0.5 * s0 * (1.0 + 2.0 * q2 - 3.0 * q4) * s2;
    let (c, s) = (th.cos(), th.sin());
    let sxx = srr * c * c + stt * s * s - 2.0 * srt * s * c;
    let syy = srr * s * s + stt * c * c + 2.0 * srt * s * c;
    let sxy = (srr - stt) * s * c + srt * (c * c - s * s);
    [[sxx, sxy], [sxy, syy]]
}

/// The quarter plate W = 4a with a hole of radius a = 10 mm, Kirsch's tractions on the outer
/// edges (plane stress, symmetry planes), a/l0 = `res`, one conforming layer: the largest
/// error of the hoop stress over the hole's particles, and σ_xx at (0, a) (exact 3 σ0), / σ0.
fn plate(res: usize) -> (f64, f64) {
    let (a, s0) = (0.01, 100.0);
    let w = 4.0 * a;
    let l0 = a / res as f64;
    let yaml = format!(
        "version: 1\n\
         geometry: {{rectangle: {{min: [0, 0], max: [{w}, {w}]}}, holes: [{{circle: {{center: [0, 0], radius: {a}}}}}]}}\n\
         particles: {{spacing: {l0}, boundary_layers: 1}}\n\
         kernel: {{scheme: lifted}}\n\
         material: {{plane: stress, E: {E}, nu: {NU}}}\n\
         boundary:\n\
         \x20 - {{name: left, edge: {{segment: [[0, {a}], [0, {w}]]}}, symmetry: true}}\n\
         \x20 - {{name: bottom, edge: {{segment: [[{a}, 0], [{w}, 0]]}}, symmetry: true}}\n"
    );
    let m = model(&fast_solver(yaml));
    let loads = lifted(&m).load_of(m.particles.len(), |x, n| traction(kirsch(x, a, s0), n));
    let u = solve_with(&m, None, &loads);
    let s = m.system(None);
    let f = s.sys.fields(u, None);
    let (mut worst, mut top) = (0.0f64, f64::NAN);
    for i in m.body() {
        let x = m.particles.position[i];
        let r = norm(x);
        if (r - a).abs() < 1e-6 * l0 {
            let (c, sn) = (x[0] / r, x[1] / r);
            let st = f.stress[i];
            let stt = st[0] * sn * sn + st[1] * c * c - 2.0 * st[2] * sn * c;
            let k = kirsch(x, a, s0);
            let ktt = k[0][0] * sn * sn + k[1][1] * c * c - 2.0 * k[0][1] * sn * c;
            worst = worst.max((stt - ktt).abs() / s0);
            if x[0].abs() < 1e-6 * l0 {
                top = st[0] / s0;
            }
        }
    }
    (worst, top)
}

/// Issue 13: Kirsch's plate: the hoop stress along the hole converges (printed with its
/// order; the max-norm order at the hole edge is the open point of issue 13).
#[test]
fn issue13_lifted_kirsch_hole_converges() {
    let runs: Vec<(usize, (f64, f64))> = [5, 10, 20].iter().map(|&n| (n, plate(n))).collect();
    for (n, (w, t)) in &runs {
        println!("lifted Kirsch a/l0 = {n}: max hole hoop error {:.4} σ0, σ_xx(0, a) = {t:.4} σ0 (exact 3)", w);
    }
    let orders: Vec<f64> = runs.windows(2).map(|w| (w[0].1 .0 / w[1].1 .0).log2()).collect();
    println!("lifted Kirsch hole max-norm orders: {orders:.2?}");
    assert!(runs[2].1 .0 < 0.05, "a/l0 = 20: {:.4}", runs[2].1 .0);
    assert!((runs[2].1 .1 - 3.0).abs() < 0.03, "σ_xx(0, a) at a/l0 = 20: {:.4}", runs[2].1 .1);
    assert!(orders.iter().all(|&o| o > 0.9), "orders {orders:.2?}");
}
