//! Elastic verification, validation.md E1–E4 (docs/verification.md, "Elastic", reports the
//! numbers). Every reference is computed here: rigid and linear fields, the Navier operator of
//! a quadratic field, the uniaxial-stress solution, Timoshenko & Goodier's cantilever, exact
//! load resultants. Bounds on the schemes that are not exact are regression bounds: the value
//! measured when the test was written (docs/verification.md) with a margin.
//!
//! Sign convention: the library's stiffness is K = −V ∂L/∂U, so a row force is
//! K_p U = −V_p L_p(U) with L the discrete μ∇²U + (λ+μ)∇D; equilibrium is K U = f_ext.

use crate::common::{
    cantilever_yaml, fast_solver, model, norm, plane_constants, tension_yaml, timoshenko_goodier, uniaxial, Model, TensionLayout,
};
use mpscreep::config::PlaneMode;
use mpscreep_core::kernel::weight;
use mpscreep_core::math::Vec2;

const SCHEMES: [&str; 3] = ["paper", "consistent", "variational"];
const LATTICES: [&str; 2] = ["square", "hex"];
const E: f64 = 200000.0;
const NU: f64 = 0.3;
const L0: f64 = 0.001;

// ------------------------------------------------------------------ helpers ---------------

/// A block `nx` × `ny` l0 clamped on the left (ghost layers), free elsewhere, optionally with a
/// centred hole of radius `hole` l0 and jittered interior particles.
fn block_yaml(scheme: &str, lattice: &str, nx: usize, ny: usize, hole: f64, jitter: f64) -> String {
    crate::common::block_yaml(scheme, lattice, nx, ny, hole, jitter, 3, 2.1)
}

/// Centroid of the body particles.
fn centroid(m: &Model) -> Vec2 {
    let b = m.body();
    let s = b.iter().fold([0.0; 2], |a, &p| [a[0] + m.particles.position[p][0], a[1] + m.particles.position[p][1]]);
    [s[0] / b.len() as f64, s[1] / b.len() as f64]
}

/// The deficit vector Σ_j (w/r) t_ij of particle i, from the table (independent of
/// `operators::deficit`).
fn deficit_of(m: &Model, i: usize) -> Vec2 {
    let x = &m.particles.position;
    let mut d = [0.0; 2];
    for &j in m.table.of(i) {
        let r = [x[j as usize][0] - x[i][0], x[j as usize][1] - x[i][1]];
        let r2 = r[0] * r[0] + r[1] * r[1];
        let w = weight(r2.sqrt(), m.table.re);
        d[0] += w * r[0] / r2;
        d[1] += w * r[1] / r2;
    }
    d
}

/// Body particles whose neighbourhood and whose neighbours' neighbourhoods are complete
/// (zero deficit): the lattice interior of a two-ring stencil.
fn two_ring_interior(m: &Model) -> Vec<usize> {
    let tol = 1e-9 * m.table.n0 / m.particles.spacing;
    let full = |i: usize| norm(deficit_of(m, i)) < tol;
    m.body().into_iter().filter(|&p| full(p) && m.table.of(p).iter().all(|&j| full(j as usize))).collect()
}

fn max_norm(f: &[Vec2], set: &[usize]) -> f64 {
    set.iter().map(|&p| norm(f[p])).fold(0.0, f64::max)
}

/// Lamé constants of plane stress, computed here.
fn lame_plane_stress() -> (f64, f64) {
    (E * NU / (1.0 - NU * NU), E / (2.0 * (1.0 + NU)))
}

// ------------------------------------------------------------------ E1: rigid motions -----

/// max over body particles of |K U| for a rigid translation and a rigid rotation, relative to
/// max |K U| of a unit strain field u = (x − x_c, 0) of the same size; also the rotation's
/// maximum over the two-ring interior.
struct RigidResidual {
    translation: f64,
    rotation: f64,
    rotation_interior: f64,
    interior_count: usize,
}

fn rigid_residuals(m: &Model) -> RigidResidual {
    let scheme = m.scheme();
    let c = centroid(m);
    let strain = m.field(|x| [x[0] - c[0], 0.0]);
    let size = m.body().iter().map(|&p| norm(strain[p])).fold(0.0, f64::max);
    let reference = max_norm(&m.apply(scheme.as_ref(), &strain), &m.body());
    let t = m.apply(scheme.as_ref(), &m.field(|_| [0.8 * size, -0.6 * size]));
    let r = m.apply(scheme.as_ref(), &m.field(|x| [-(x[1] - c[1]), x[0] - c[0]]));
    let interior = two_ring_interior(m);
    RigidResidual {
        translation: max_norm(&t, &m.body()) / reference,
        rotation: max_norm(&r, &m.body()) / reference,
        rotation_interior: max_norm(&r, &interior) / reference,
        interior_count: interior.len(),
    }
}

#[test]
fn e1_rigid_motions_cost_no_force_consistent_and_variational() {
    for scheme in ["consistent", "variational"] {
        for lattice in LATTICES {
            for (hole, jitter) in [(0.0, 0.0), (0.0, 0.1), (3.0, 0.0), (3.0, 0.1)] {
                let m = model(&block_yaml(scheme, lattice, 16, 12, hole, jitter));
                let r = rigid_residuals(&m);
                let what = format!("{scheme} {lattice} hole {hole} jitter {jitter}");
                println!("E1 {what}: translation {:.1e}, rotation {:.1e}", r.translation, r.rotation);
                assert!(r.translation <= 1e-12, "{what}: rigid translation residual {:.2e}", r.translation);
                assert!(r.rotation <= 1e-12, "{what}: rigid rotation residual {:.2e}", r.rotation);
            }
        }
    }
}

#[test]
fn e1_paper_translation_is_free_but_rotation_costs_force_at_surfaces() {
    for lattice in LATTICES {
        for (hole, jitter) in [(0.0, 0.0), (3.0, 0.0), (0.0, 0.1)] {
            let m = model(&block_yaml("paper", lattice, 16, 12, hole, jitter));
            let r = rigid_residuals(&m);
            let what = format!("paper {lattice} hole {hole} jitter {jitter}");
            println!(
                "E1 {what}: translation {:.1e}, rotation {:.3} (max over body), {:.1e} (two-ring interior, {} particles)",
                r.translation, r.rotation, r.rotation_interior, r.interior_count
            );
            assert!(r.translation <= 1e-12, "{what}: rigid translation residual {:.2e}", r.translation);
            // The documented failure: a rigid rotation of the surface rows costs force of the
            // order of a unit strain's surface forces (measured 0.3–0.4, docs/verification.md).
            assert!(r.rotation > 0.1, "{what}: paper was expected to fail the rotation test at surfaces ({:.2e})", r.rotation);
            if jitter == 0.0 && hole == 0.0 {
                assert!(r.interior_count > 20, "{what}: {} interior particles", r.interior_count);
                assert!(r.rotation_interior <= 1e-12, "{what}: interior rotation residual {:.2e}", r.rotation_interior);
            }
        }
    }
}

#[test]
fn e1_translation_along_a_symmetry_plane_costs_no_force() {
    // Mirror particles carry the mirror image of the field: a translation along the plane is
    // its own image, so every row (mirrors in the stencil included) must vanish.
    for scheme in SCHEMES {
        for lattice in LATTICES {
            let m = model(
                &tension_yaml(TensionLayout::Symmetry, scheme, lattice, "stress", 10, 100.0)
                    .replace("  - {name: left, edge: left, symmetry: true}\n", ""),
            );
            assert!(m.particles.counts().2 > 0);
            let s = m.scheme();
            let c = centroid(&m);
            let reference = max_norm(&m.apply(s.as_ref(), &m.field(|x| [x[0] - c[0], 0.0])), &m.body());
            let f = m.apply(s.as_ref(), &m.field(|_| [0.01, 0.0]));
            let rel = max_norm(&f, &m.body()) / reference;
            assert!(rel <= 1e-12, "{scheme} {lattice}: translation along the plane: {rel:.2e}");
        }
    }
}

// ------------------------------------------------------------------ operator exactness ----

/// A linear field with stretch, shear and rotation: U = A (x − x_c) + c.
const A: [[f64; 2]; 2] = [[1.0e-3, -0.4e-3], [0.9e-3, -0.6e-3]];

fn linear(c: Vec2) -> impl Fn(Vec2) -> Vec2 {
    move |x| {
        let d = [x[0] - c[0], x[1] - c[1]];
        [A[0][0] * d[0] + A[0][1] * d[1] + 2e-4, A[1][0] * d[0] + A[1][1] * d[1] - 1e-4]
    }
}

/// σ = C : sym A (plane stress), [xx, yy, xy].
fn linear_stress() -> [f64; 3] {
    let (lam, mu) = lame_plane_stress();
    let (exx, eyy, exy) = (A[0][0], A[1][1], 0.5 * (A[0][1] + A[1][0]));
    [lam * (exx + eyy) + 2.0 * mu * exx, lam * (exx + eyy) + 2.0 * mu * eyy, 2.0 * mu * exy]
}

#[test]
fn linear_fields_consistent_rows_equal_the_deficit_forces_everywhere() {
    // For a linear U* with stress σ the consistent operator is exact at every particle:
    // K_p U* = −(2d/n0) V_p σ m_p (m_p the deficit), surfaces, corners and jitter included.
    let s = linear_stress();
    for lattice in LATTICES {
        for (hole, jitter) in [(0.0, 0.0), (3.0, 0.0), (3.0, 0.1)] {
            let m = model(&block_yaml("consistent", lattice, 16, 12, hole, jitter));
            let scheme = m.scheme();
            let f = m.apply(scheme.as_ref(), &m.field(linear(centroid(&m))));
            let n0 = m.table.n0;
            let expected: Vec<Vec2> = (0..m.particles.len())
                .map(|p| {
                    let d = deficit_of(&m, p);
                    let k = -4.0 / n0 * m.particles.volume[p];
                    [k * (s[0] * d[0] + s[2] * d[1]), k * (s[2] * d[0] + s[1] * d[1])]
                })
                .collect();
            let scale = max_norm(&expected, &m.body());
            let worst = m.body().iter().map(|&p| norm([f[p][0] - expected[p][0], f[p][1] - expected[p][1]])).fold(0.0, f64::max);
            assert!(worst <= 1e-10 * scale, "{lattice} hole {hole} jitter {jitter}: {:.2e}", worst / scale);
        }
    }
}

#[test]
fn linear_fields_interior_rows_vanish_and_columns_carry_the_traction() {
    // Square block 16 × 16 l0 clamped at the bottom (the ghosts carry the field), free top
    // and sides. For a uniform stress σ: rows vanish in the two-ring interior, and the row
    // forces of the upper half of every column far from the sides add up to σ·n l0 t with
    // n = (0, 1): the traction of the free top edge over one column (exact by translation
    // invariance along the rows).
    let s = linear_stress();
    for scheme in ["consistent", "variational", "paper"] {
        for lattice in LATTICES {
            let yaml = block_yaml(scheme, lattice, 16, 16, 0.0, 0.0).replace("edge: left", "edge: bottom");
            let m = model(&yaml);
            let sch = m.scheme();
            let f = m.apply(sch.as_ref(), &m.field(linear([0.008, 0.008])));
            let interior = two_ring_interior(&m);
            let column_force = [s[2] * L0, s[1] * L0]; // thickness 1
            let scale = norm(column_force);
            let inner = max_norm(&f, &interior);
            if scheme == "paper" {
                // paper is exact for linear fields only in the interior.
                assert!(inner <= 1e-11 * scale, "paper {lattice}: interior rows {:.2e}", inner / scale);
                continue;
            }
            assert!(interior.len() > 20);
            assert!(inner <= 1e-11 * scale, "{scheme} {lattice}: interior rows {:.2e}", inner / scale);
            if lattice == "hex" {
                continue; // hex columns are staggered: no per-column identity
            }
            let mut columns = 0;
            for k in 5..11 {
                let xc = (k as f64 + 0.5) * L0;
                let mut sum = [0.0; 2];
                for p in m.body() {
                    let x = m.particles.position[p];
                    if (x[0] - xc).abs() < 1e-9 && x[1] > 0.008 {
                        sum[0] += f[p][0];
                        sum[1] += f[p][1];
                    }
                }
                let err = norm([sum[0] - column_force[0], sum[1] - column_force[1]]) / scale;
                assert!(err <= 1e-10, "{scheme}: column at x = {xc}: {sum:?} vs {column_force:?} ({err:.1e})");
                columns += 1;
            }
            assert_eq!(columns, 6);
        }
    }
}

#[test]
fn quadratic_fields_interior_rows_equal_the_navier_operator_paper_and_consistent() {
    // u = a1 x² + a2 xy + a3 y², v = b1 x² + b2 xy + b3 y² (x relative to the centre, m):
    // Navier N = μ∇²U + (λ+μ)∇D = (μ(2a1 + 2a3) + (λ+μ)(2a1 + b2), μ(2b1 + 2b3) + (λ+μ)(a2 + 2b3)),
    // and in the two-ring interior of an ideal lattice K_p U = −V_p N to round-off.
    let (a1, a2, a3, b1, b2, b3) = (0.3, -0.7, 0.5, 0.2, 0.9, -0.4);
    let (lam, mu) = lame_plane_stress();
    let navier = [mu * (2.0 * a1 + 2.0 * a3) + (lam + mu) * (2.0 * a1 + b2), mu * (2.0 * b1 + 2.0 * b3) + (lam + mu) * (a2 + 2.0 * b3)];
    for scheme in ["paper", "consistent"] {
        for lattice in LATTICES {
            let m = model(&block_yaml(scheme, lattice, 16, 16, 0.0, 0.0));
            let c = [0.008, 0.008];
            let u = m.field(|x| {
                let (x, y) = (x[0] - c[0], x[1] - c[1]);
                [a1 * x * x + a2 * x * y + a3 * y * y, b1 * x * x + b2 * x * y + b3 * y * y]
            });
            let sch = m.scheme();
            let f = m.apply(sch.as_ref(), &u);
            let interior = two_ring_interior(&m);
            assert!(interior.len() > 20, "{scheme} {lattice}: {} interior particles", interior.len());
            let mut worst: f64 = 0.0;
            for &p in &interior {
                let v = m.particles.volume[p];
                let e = [f[p][0] + v * navier[0], f[p][1] + v * navier[1]];
                worst = worst.max(norm(e) / (v * norm(navier)));
            }
            println!("quadratic {scheme} {lattice}: max |K U + V N| / |V N| = {worst:.1e} over {} particles", interior.len());
            assert!(worst <= 1e-8, "{scheme} {lattice}: {worst:.2e}");
        }
    }
}

// ------------------------------------------------------------------ E2: tension patch -----

/// Max relative error of the tension patch (σ = 100 MPa), with the exact field on any ghosts.
fn tension_error(layout: TensionLayout, scheme: &str, lattice: &str, plane: PlaneMode, n: usize) -> f64 {
    let sigma = 100.0;
    let plane_name = if plane == PlaneMode::Stress { "stress" } else { "strain" };
    let m = model(&fast_solver(tension_yaml(layout, scheme, lattice, plane_name, n, sigma)));
    let exact = |x: Vec2| uniaxial(plane, E, NU, sigma, x);
    let s = m.system(Some(&exact));
    let sol = s.solve();
    m.max_rel_error(&sol.u, exact)
}

#[test]
fn e2_tension_patch_consistent_is_exact() {
    for layout in [TensionLayout::Symmetry, TensionLayout::Ghost] {
        for lattice in LATTICES {
            for plane in [PlaneMode::Stress, PlaneMode::Strain] {
                for n in [10, 20] {
                    let e = tension_error(layout, "consistent", lattice, plane, n);
                    assert!(e <= 1e-10, "{layout:?} {lattice} {plane:?} n = {n}: error {e:.2e}");
                }
            }
        }
    }
}

/// Regression bounds of the schemes that are not exact: (layout, lattice, scheme, bound at
/// n = 10, bound at n = 20), for plane stress and plane strain alike. The measured values are
/// in docs/verification.md; the bounds are the larger of the two planes' × 1.3. (The `paper`
/// hex values dropped from 0.86 / 0.47 and 0.025 / 0.108 when its outer-row load became a force
/// density, see `issue2_paper_outer_row_load_is_a_force_density_on_clipped_cells`.)
const TENSION_BOUNDS: [(TensionLayout, &str, &str, f64, f64); 8] = [
    (TensionLayout::Symmetry, "square", "paper", 6.5e-2, 3.8e-2),
    (TensionLayout::Symmetry, "square", "variational", 4.3e-2, 3.1e-2),
    (TensionLayout::Symmetry, "hex", "paper", 6.4e-2, 1.5e-2),
    (TensionLayout::Symmetry, "hex", "variational", 1.45e-2, 1.05e-2),
    (TensionLayout::Ghost, "square", "paper", 8.2e-2, 4.5e-2),
    (TensionLayout::Ghost, "square", "variational", 3.0e-2, 2.1e-2),
    (TensionLayout::Ghost, "hex", "paper", 3.3e-2, 1.5e-2),
    (TensionLayout::Ghost, "hex", "variational", 3.15e-2, 1.85e-2),
];

#[test]
fn e2_tension_patch_paper_and_variational_within_documented_bounds() {
    let mut results = Vec::new();
    for (layout, lattice, scheme, b10, b20) in TENSION_BOUNDS {
        for plane in [PlaneMode::Stress, PlaneMode::Strain] {
            let e10 = tension_error(layout, scheme, lattice, plane, 10);
            let e20 = tension_error(layout, scheme, lattice, plane, 20);
            println!("E2 {layout:?} {lattice} {scheme} {plane:?}: n = 10: {e10:.3e}, n = 20: {e20:.3e}");
            results.push((layout, lattice, scheme, plane, e10, e20, b10, b20));
        }
    }
    for (layout, lattice, scheme, plane, e10, e20, b10, b20) in results {
        assert!(e10 <= b10 && e20 <= b20, "{layout:?} {lattice} {scheme} {plane:?}: {e10:.3e}, {e20:.3e} (bounds {b10:.1e}, {b20:.1e})");
        // Not exact: an error far below the documented one would mean a changed scheme.
        assert!(e10 > 1e-4 && e20 > 1e-4);
        if lattice == "square" {
            assert!(e20 < e10, "{layout:?} {scheme} {plane:?}: not converging ({e10:.3e} → {e20:.3e})");
        }
    }
}

#[test]
fn e2_plane_strain_uses_the_plane_strain_constants() {
    // The plane-strain patch converges to u = −ν' σ x / E', v = σ y / E' with
    // E' = E/(1−ν²), ν' = ν/(1−ν), and is far from the plane-stress solution.
    let (eb, nub) = plane_constants(PlaneMode::Strain, E, NU);
    assert!((eb - E / 0.91).abs() < 1e-9 * E && (nub - 0.3 / 0.7).abs() < 1e-15);
    let sigma = 100.0;
    let m = model(&fast_solver(tension_yaml(TensionLayout::Symmetry, "consistent", "square", "strain", 10, sigma)));
    let s = m.system(None);
    let sol = s.solve();
    let e_strain = m.max_rel_error(&sol.u, |x| [-nub * sigma * x[0] / eb, sigma * x[1] / eb]);
    let e_stress = m.max_rel_error(&sol.u, |x| [-NU * sigma * x[0] / E, sigma * x[1] / E]);
    assert!(e_strain <= 1e-10, "{e_strain:.2e}");
    assert!(e_stress > 0.05, "{e_stress:.2e}");
    // Stress recovery: uniform σ_yy = σ, σ_zz = ν(σ_xx + σ_yy) in plane strain.
    let fields = s.sys.fields(sol.u.clone(), None);
    for p in m.body() {
        let s = fields.stress[p];
        assert!((s[1] - sigma).abs() < 1e-8 * sigma && s[0].abs() < 1e-8 * sigma && s[2].abs() < 1e-8 * sigma, "{s:?}");
        assert!((fields.stress_zz[p] - NU * sigma).abs() < 1e-8 * sigma, "σ_zz = {}", fields.stress_zz[p]);
    }
}

// ------------------------------------------------------------------ E3: cantilever --------

const LOAD: f64 = 0.1; // MN (per metre of thickness), downwards

fn tg(x: Vec2) -> Vec2 {
    timoshenko_goodier(x, -LOAD, 0.8, 0.1, E, NU).0
}

/// Tip ratio of the cantilever with the exact field (or U = 0) on the clamp ghosts.
fn cantilever_ratio(scheme: &str, nh: usize, exact_ghosts: bool) -> f64 {
    let m = model(&fast_solver(cantilever_yaml(scheme, nh, LOAD)));
    let s = if exact_ghosts { m.system(Some(&tg)) } else { m.system(None) };
    // The parabolic load has the exact resultant.
    let r = s.resultant(0);
    assert!(r[0].abs() < 1e-14 && (r[1] + LOAD).abs() < 1e-13 * LOAD, "{scheme} nh = {nh}: resultant {r:?}");
    let sol = s.solve();
    m.tip_ratio(&sol.u, tg)
}

#[test]
fn e3_closed_form_is_the_timoshenko_goodier_solution() {
    // The closed form satisfies its own boundary conditions: σ_xy = ∂u/∂y·μ + ∂v/∂x·μ equals
    // the parabolic shear, u = v = ∂v/∂x = 0 at the clamp centre, resultant P.
    let (p, l, d) = (-LOAD, 0.8, 0.1);
    let mu = E / (2.0 * (1.0 + NU));
    let h = 1e-6;
    for &(x, y) in &[(0.3, 0.02), (0.8, -0.04), (0.5, 0.0)] {
        let du_dy = (tg([x, y + h])[0] - tg([x, y - h])[0]) / (2.0 * h);
        let dv_dx = (tg([x + h, y])[1] - tg([x - h, y])[1]) / (2.0 * h);
        let sxy = timoshenko_goodier([x, y], p, l, d, E, NU).1;
        assert!((mu * (du_dy + dv_dx) - sxy).abs() < 1e-6 * sxy.abs().max(1.0), "({x}, {y})");
    }
    // The clamp of this form (Augarde & Deeks 2008): u = v = 0 at the centre of the clamped
    // end and u = 0 at its corners; σ_xx = −P (L − x) y / I and σ_yy = 0 (plane stress).
    assert!(norm(tg([0.0, 0.0])) < 1e-15);
    assert!(tg([0.0, d / 2.0])[0].abs() < 1e-15 && tg([0.0, -d / 2.0])[0].abs() < 1e-15);
    let i = d * d * d / 12.0;
    for &(x, y) in &[(0.2, 0.03), (0.6, -0.01)] {
        let exx = (tg([x + h, y])[0] - tg([x - h, y])[0]) / (2.0 * h);
        let eyy = (tg([x, y + h])[1] - tg([x, y - h])[1]) / (2.0 * h);
        let sxx = E / (1.0 - NU * NU) * (exx + NU * eyy);
        let syy = E / (1.0 - NU * NU) * (eyy + NU * exx);
        let expected = -p * (l - x) * y / i;
        assert!(
            (sxx - expected).abs() < 1e-6 * expected.abs() && syy.abs() < 1e-6 * expected.abs(),
            "({x}, {y}): {sxx} vs {expected}, {syy}"
        );
    }
    let n = 2000;
    let total: f64 =
        (0..n).map(|k| timoshenko_goodier([l, -d / 2.0 + (k as f64 + 0.5) * d / n as f64], p, l, d, E, NU).1 * d / n as f64).sum();
    assert!((total - p).abs() < 1e-6 * LOAD);
    // Tip deflection: the beam value P L³/(3 E I) plus the shear term (4 + 5ν) P D² L/(24 E I).
    let tip = p * l * l * l / (3.0 * E * i) + (4.0 + 5.0 * NU) * p * d * d * l / (24.0 * E * i);
    assert!((tg([l, 0.0])[1] - tip).abs() < 1e-12 * tip.abs());
}

#[test]
fn e3_cantilever_consistent_within_3_percent_at_20_particles() {
    let r10 = cantilever_ratio("consistent", 10, true);
    let r20 = cantilever_ratio("consistent", 20, true);
    println!("E3 consistent (exact ghosts): {r10:.4}, {r20:.4}");
    assert!((r20 - 1.0).abs() <= 0.03, "tip ratio at 20: {r20:.4}");
    assert!((r10 - 1.0).abs() <= 0.03, "tip ratio at 10: {r10:.4}");
}

#[test]
fn e3_cantilever_paper_is_far_too_stiff_and_variational_converges() {
    let p10 = cantilever_ratio("paper", 10, true);
    let p20 = cantilever_ratio("paper", 20, true);
    let v10 = cantilever_ratio("variational", 10, true);
    let v20 = cantilever_ratio("variational", 20, true);
    println!("E3 paper: {p10:.4}, {p20:.4}; variational: {v10:.4}, {v20:.4}");
    // paper: 6 % and 11 % of the exact deflection (measured 0.0606, 0.1123).
    assert!(p10 > 0.04 && p10 < 0.08 && p20 > 0.09 && p20 < 0.14, "{p10:.4}, {p20:.4}");
    // variational: from below, 0.960 and 0.988 measured.
    assert!(v10 > 0.95 && v10 < 1.0 && v20 > v10 && v20 < 1.0, "{v10:.4}, {v20:.4}");
}

#[test]
fn e3_cantilever_with_zero_clamp_as_in_the_config() {
    // configs/cantilever.yaml: U = 0 on the ghosts, a stiffer clamp than the closed form's.
    let c10 = cantilever_ratio("consistent", 10, false);
    let c20 = cantilever_ratio("consistent", 20, false);
    let v10 = cantilever_ratio("variational", 10, false);
    println!("E3 U = 0 clamp: consistent {c10:.4}, {c20:.4}; variational (10) {v10:.4}");
    // measured 1.0371, 1.0349 and 0.9781
    assert!((c10 - 1.0).abs() < 0.05 && (c20 - 1.0).abs() < 0.045, "{c10:.4}, {c20:.4}");
    assert!((v10 - 1.0).abs() < 0.03, "{v10:.4}");
}

#[test]
#[ignore = "release: long verification run"]
fn e3_cantilever_refinement_every_scheme() {
    let mut table = Vec::new();
    for scheme in SCHEMES {
        // `paper` only to nh = 40: its answer is far too stiff at every spacing, which 40
        // shows as well as 80; the nh = 80 level (5·10⁴ particles, faer's LU: 35 s of CPU
        // for `consistent`, measured) is the costliest of the test.
        let levels: &[usize] = if scheme == "paper" { &[10, 20, 40] } else { &[10, 20, 40, 80] };
        for exact in [true, false] {
            let r: Vec<f64> = levels.iter().map(|&nh| cantilever_ratio(scheme, nh, exact)).collect();
            let shown: Vec<String> = levels.iter().zip(&r).map(|(n, v)| format!("{n}: {v:.5}")).collect();
            println!("E3 {scheme} exact ghosts {exact}: {}", shown.join(", "));
            table.push((scheme, exact, r));
        }
    }
    for (scheme, exact, r) in &table {
        let e: Vec<f64> = r.iter().map(|v| (v - 1.0).abs()).collect();
        match (*scheme, *exact) {
            ("consistent", true) => {
                // Not monotone (1.017, 1.025, 1.017, 1.0096): the error at 40 is no worse than at
                // 10 and the finest is the best.
                assert!(e[2] <= e[0] + 1e-4 && e[3] < e[2] && e[3] < e[1], "{r:?}");
                assert!(e[1] <= 0.03 && e[3] <= 0.015, "{r:?}");
            }
            ("consistent", false) => assert!(e[3] < e[2] && e[2] < e[1] && e[3] < 0.02, "{r:?}"),
            ("variational", _) => assert!(e[3] < e[2] && e[2] < e[1] && e[1] < e[0] && e[3] < 0.003, "{r:?}"),
            ("paper", _) => assert!(r.windows(2).all(|w| w[1] > w[0]) && r[2] < 0.4, "paper: far too stiff {r:?}"),
            _ => unreachable!(),
        }
    }
}

// ------------------------------------------------------------------ E4: load resultants ---

/// Generic scene text with the given geometry, lattice, scheme and boundary list.
fn scene_yaml(geometry: &str, lattice: &str, scheme: &str, thickness: f64, boundary: &str) -> String {
    format!(
        "version: 1\ngeometry: {geometry}\nparticles: {{spacing: {L0}, lattice: {lattice}}}\n\
         kernel: {{radius: 2.1, scheme: {scheme}}}\nmaterial: {{E: {E}, nu: {NU}, thickness: {thickness}}}\nboundary:\n{boundary}"
    )
}

/// The resultant (MN) of the traction condition named `name`.
/// The forces t̄ ℓ_i b of the outer-row partition of a loaded edge. For `paper`
/// (`OuterRowDensity`) the library's forces carry the cell fraction V_i / (l0 h b) on top of
/// them, which is divided out here (it is checked by
/// `issue2_paper_outer_row_load_is_a_force_density_on_clipped_cells`).
fn partition_forces(m: &Model, name: &str) -> Vec<Vec2> {
    let (edges, forces) = m.loads();
    let k = edges.iter().position(|e| e.name == name).expect("loaded edge");
    let density = m.scheme().traction_rule() == mpscreep_core::boundary::TractionRule::OuterRowDensity;
    let h = mpscreep_core::kernel::row_spacing(m.particles.lattice, m.particles.spacing);
    let cell = m.particles.spacing * h * m.scene.material.thickness;
    forces[k]
        .iter()
        .zip(&edges[k].particles)
        .map(|(f, &p)| {
            let c = if density { cell / m.particles.volume[p as usize] } else { 1.0 };
            [c * f[0], c * f[1]]
        })
        .collect()
}

fn resultant(m: &Model, name: &str) -> Vec2 {
    partition_forces(m, name).iter().fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]])
}

#[test]
fn e4_outer_row_resultants_are_exact_on_every_edge_kind() {
    let t = [30.0, -70.0]; // MPa
    let b = 0.25; // thickness (m)
    let rect = "{rectangle: {min: [0, 0], max: [0.012, 0.02]}}";
    let plate = "{rectangle: {min: [0, 0], max: [0.03, 0.03]}, holes: [{circle: {center: [0.015, 0.015], radius: 0.006}}]}";
    let trapezoid = "{polygon: {points: [[0, 0], [0.02, 0], [0.02, 0.012], [0, 0.019]]}}";
    let clamp_bottom = "  - {name: c, edge: bottom, clamp: true}\n";
    let cases: Vec<(&str, String, f64)> = vec![
        ("top side", format!("{clamp_bottom}  - {{name: t, edge: top, traction: [{}, {}]}}\n", t[0], t[1]), 0.012),
        ("right side", format!("{clamp_bottom}  - {{name: t, edge: right, traction: [{}, {}]}}\n", t[0], t[1]), 0.02),
        ("left side", format!("{clamp_bottom}  - {{name: t, edge: left, traction: [{}, {}]}}\n", t[0], t[1]), 0.02),
        (
            "bottom side",
            format!("  - {{name: c, edge: top, clamp: true}}\n  - {{name: t, edge: bottom, traction: [{}, {}]}}\n", t[0], t[1]),
            0.012,
        ),
        (
            "segment of a side",
            format!("{clamp_bottom}  - {{name: t, edge: {{segment: [[0.0093, 0.02], [0.0021, 0.02]]}}, traction: [{}, {}]}}\n", t[0], t[1]),
            0.0072,
        ),
    ];
    for scheme in ["paper", "variational"] {
        for lattice in LATTICES {
            for (what, bc, length) in &cases {
                let m = model(&scene_yaml(rect, lattice, scheme, b, bc));
                let r = resultant(&m, "t");
                let exact = [t[0] * length * b, t[1] * length * b];
                let err = norm([r[0] - exact[0], r[1] - exact[1]]) / norm(exact);
                assert!(err < 1e-13, "{scheme} {lattice} {what}: {r:?} vs {exact:?} ({err:.1e})");
            }
            // A slanted polygon edge.
            let slant = ((0.02f64).powi(2) + (0.007f64).powi(2)).sqrt();
            let m = model(&scene_yaml(
                trapezoid,
                lattice,
                scheme,
                b,
                &format!("{clamp_bottom}  - {{name: t, edge: {{segment: [[0.02, 0.012], [0, 0.019]]}}, traction: [{}, {}]}}\n", t[0], t[1]),
            ));
            let r = resultant(&m, "t");
            let exact = [t[0] * slant * b, t[1] * slant * b];
            assert!(norm([r[0] - exact[0], r[1] - exact[1]]) < 1e-13 * norm(exact), "{scheme} {lattice} slanted: {r:?} vs {exact:?}");
            // An arc of a hole with a uniform vector traction: exact.
            let radius = 0.006;
            let m = model(&scene_yaml(
                plate,
                lattice,
                scheme,
                b,
                &format!(
                    "  - {{name: c, edge: left, clamp: true}}\n  - {{name: t, edge: {{arc: {{center: [0.015, 0.015], radius: {radius}, from: 20, to: 110}}}}, traction: [{}, {}]}}\n",
                    t[0], t[1]
                ),
            ));
            let arc = radius * 90f64.to_radians();
            let r = resultant(&m, "t");
            let exact = [t[0] * arc * b, t[1] * arc * b];
            assert!(norm([r[0] - exact[0], r[1] - exact[1]]) < 1e-13 * norm(exact), "{scheme} {lattice} arc: {r:?} vs {exact:?}");
            // The whole rim with a normal pressure: Σ |f| = |p| 2πR b exactly, and the
            // resultant approaches ∫ p n ds = 0 (a quadrature, not round-off).
            let p: f64 = -50.0;
            let m = model(&scene_yaml(
                plate,
                lattice,
                scheme,
                b,
                &format!("  - {{name: c, edge: left, clamp: true}}\n  - {{name: t, edge: {{circle: {{center: [0.015, 0.015], radius: {radius}}}}}, traction: {{normal: {p}}}}}\n"),
            ));
            let magnitude: f64 = partition_forces(&m, "t").iter().map(|f| norm(*f)).sum();
            let full = p.abs() * 2.0 * std::f64::consts::PI * radius * b;
            assert!((magnitude - full).abs() < 1e-13 * full, "{scheme} {lattice} circle: Σ|f| = {magnitude} vs {full}");
            let r = resultant(&m, "t");
            println!("E4 {scheme} {lattice} circle, normal pressure: |resultant| / (|p| 2πR b) = {:.1e}", norm(r) / full);
            // Zero by symmetry on the square lattice (the hole is centred on a lattice symmetry
            // point); a quadrature error on the hex lattice (measured 1.8e-3).
            let bound = if lattice == "square" { 1e-12 } else { 5e-3 };
            assert!(norm(r) < bound * full, "{scheme} {lattice}: {r:?}");
            // A quarter of the rim with the normal pressure against the exact ∫ p n ds:
            // n = −(cos θ, sin θ) on the rim, ∫ over [0°, 90°] = −R (1, 1).
            let m = model(&scene_yaml(
                plate,
                lattice,
                scheme,
                b,
                &format!(
                    "  - {{name: c, edge: left, clamp: true}}\n  - {{name: t, edge: {{arc: {{center: [0.015, 0.015], radius: {radius}, from: 0, to: 90}}}}, traction: {{normal: {p}}}}}\n"
                ),
            ));
            let r = resultant(&m, "t");
            let exact = [-p * radius * b, -p * radius * b];
            let err = norm([r[0] - exact[0], r[1] - exact[1]]) / norm(exact);
            println!("E4 {scheme} {lattice} quarter rim, normal pressure: relative error {err:.2e} (R = 6 l0)");
            assert!(err < 2e-2, "{scheme} {lattice} quarter arc: {r:?} vs {exact:?} ({err:.2e})");
        }
    }
}

#[test]
fn e4_deficit_resultant_is_exact_between_symmetry_planes_and_ghosts() {
    let t = [20.0, 100.0];
    let b = 0.5;
    for lattice in LATTICES {
        for (what, supports) in [
            ("symmetry | symmetry", "  - {name: l, edge: left, symmetry: true}\n  - {name: r, edge: right, symmetry: true}\n  - {name: c, edge: bottom, clamp: true}\n"),
            ("symmetry | ghosts", "  - {name: l, edge: left, symmetry: true}\n  - {name: r, edge: right, clamp: true}\n  - {name: c, edge: bottom, clamp: true}\n"),
            ("ghosts | ghosts", "  - {name: l, edge: left, clamp: true}\n  - {name: r, edge: right, clamp: true}\n"),
        ] {
            let m = model(&scene_yaml(
                "{rectangle: {min: [0, 0], max: [0.012, 0.02]}}",
                lattice,
                "consistent",
                b,
                &format!("{supports}  - {{name: t, edge: top, traction: [{}, {}]}}\n", t[0], t[1]),
            ));
            let r = resultant(&m, "t");
            let exact = [t[0] * 0.012 * b, t[1] * 0.012 * b];
            let err = norm([r[0] - exact[0], r[1] - exact[1]]) / norm(exact);
            assert!(err < 1e-12, "{lattice} {what}: {r:?} vs {exact:?} ({err:.1e})");
        }
    }
}

/// The deficit resultant's shortfall on the top edge (in units of edge length, l0) for a
/// width of `nx` l0 and `corners` free corners (2: free sides; 1: left symmetry plane).
fn deficit_shortfall(lattice: &str, nx: usize, corners: usize) -> f64 {
    let w = nx as f64 * L0;
    let left = if corners == 1 { "  - {name: l, edge: left, symmetry: true}\n" } else { "" };
    let m = model(&scene_yaml(
        &format!("{{rectangle: {{min: [0, 0], max: [{w}, 0.02]}}}}"),
        lattice,
        "consistent",
        1.0,
        &format!("{left}  - {{name: c, edge: bottom, clamp: true}}\n  - {{name: t, edge: top, traction: [0, 100]}}\n"),
    ));
    let r = resultant(&m, "t");
    assert!(r[0].abs() < 1e-12 * r[1], "a normal traction has no tangential resultant: {r:?}");
    (100.0 * w - r[1]) / 100.0 / L0
}

#[test]
fn e4_deficit_resultant_falls_short_by_a_fixed_amount_per_free_corner() {
    // A corner effect: the shortfall (in l0 of edge length) does not depend on the edge length,
    // and two free corners fall short twice as much as one (the other end on a symmetry plane).
    for lattice in LATTICES {
        let two: Vec<f64> = [8, 12, 24].iter().map(|&n| deficit_shortfall(lattice, n, 2)).collect();
        let one: Vec<f64> = [8, 12, 24].iter().map(|&n| deficit_shortfall(lattice, n, 1)).collect();
        println!("E4 consistent {lattice}: shortfall (l0 of edge length) with 2 free corners {two:?}, with 1 {one:?}");
        let per_corner = two[0] / 2.0;
        assert!(per_corner > 0.01 && per_corner < 0.3, "{lattice}: {per_corner}");
        for (k, (s2, s1)) in two.iter().zip(&one).enumerate() {
            assert!((s2 / 2.0 - per_corner).abs() < 1e-9, "{lattice} width {k}: {} vs {per_corner}", s2 / 2.0);
            assert!((s1 - per_corner).abs() < 1e-9, "{lattice} width {k}, one corner: {s1} vs {per_corner}");
        }
    }
}

// ------------------------------------------------------------------ bad scenes ------------

/// The message of the core's `Error::Model` that building the system of `yaml` must return.
fn system_error(yaml: &str) -> String {
    let m = model(yaml);
    let msg = match mpscreep::stages::preload::system(&m.scene, &m.particles, &m.table, faer::Par::Seq) {
        Err(e @ mpscreep::Error::Core(mpscreep_core::Error::Model { .. })) => e.to_string(),
        Err(e) => panic!("expected a model error, got {e:?}"),
        Ok(_) => panic!("an unsupported body was accepted"),
    };
    msg
}

#[test]
fn unsupported_body_is_refused() {
    let rect = "{rectangle: {min: [0, 0], max: [0.01, 0.02]}}";
    for scheme in SCHEMES {
        let msg = system_error(&scene_yaml(rect, "square", scheme, 1.0, "  - {name: t, edge: top, traction: [0, 100]}\n"));
        assert!(msg.contains("support"), "{msg}");
    }
    let msg = system_error(&scene_yaml(
        rect,
        "square",
        "consistent",
        1.0,
        "  - {name: b, edge: bottom, symmetry: true}\n  - {name: t, edge: top, traction: [0, 100]}\n",
    ));
    assert!(msg.contains("translation"), "one symmetry plane: {msg}");
    // Two parallel planes leave the translation along them free.
    let msg = system_error(&scene_yaml(
        rect,
        "square",
        "variational",
        1.0,
        "  - {name: l, edge: left, symmetry: true}\n  - {name: r, edge: right, symmetry: true}\n  - {name: t, edge: top, traction: [10, 100]}\n",
    ));
    assert!(msg.contains("translation"), "two parallel planes: {msg}");
}

// ------------------------------------------------- regressions of issue 2 (found by these tests) ----------

/// Issue 2 regression (boundary.rs, `loaded_edges`, outer-row rules): the outer row was
/// searched within half a row spacing + l0/4 of the edge (0.683 l0 on the hex lattice), but the
/// hex lattice's outermost row can lie up to one row spacing (0.866 l0) inside an edge that is
/// not the anchored one. Here the top row of an 80 l0 high hex patch is 0.76 l0 below the top
/// edge; `paper` and `variational` refused the scene ("no particle lies along its edge"). The
/// loaded particles must be exactly the top row, and the partition exact.
#[test]
fn issue2_outer_row_finds_the_top_row_of_a_hex_lattice() {
    for scheme in ["paper", "variational"] {
        let m = model(&tension_yaml(TensionLayout::Ghost, scheme, "hex", "stress", 40, 100.0));
        let top = m.body().iter().map(|&p| m.particles.position[p][1]).fold(f64::NEG_INFINITY, f64::max);
        let gap = 0.08 - top;
        assert!(gap > 0.68 * L0 && gap < 0.87 * L0, "gap {gap}");
        let edges = mpscreep_core::boundary::loaded_edges(m.scene.problem().body(), &m.particles, &m.table, m.scheme().traction_rule())
            .unwrap_or_else(|e| panic!("{scheme}: a valid hex scene is refused: {e}"));
        let mut loaded: Vec<usize> = edges[0].particles.iter().map(|&p| p as usize).collect();
        loaded.sort();
        let row: Vec<usize> = m.body().iter().copied().filter(|&p| (m.particles.position[p][1] - top).abs() < 0.1 * L0).collect();
        assert_eq!(loaded, row, "{scheme}: the loaded particles are not the top row");
        let r = resultant(&m, "top");
        assert!((r[1] - 100.0 * 0.04).abs() < 1e-12 && r[0].abs() < 1e-12, "{scheme}: {r:?}");
    }
}

/// Issue 2 regression (boundary.rs, `TractionRule::OuterRowDensity`, used by `paper`): the
/// outer-row load was the nodal force t̄ ℓ_i b, but the collocation rows of `paper` are force
/// densities scaled by the particle's *clipped* volume V_i (K_i = −V_i ∂L_i/∂U). Where the outer
/// cells are clipped by the loaded edge (here the hex lattice's top row lies 0.19 h below the
/// edge, cell fraction 0.69) the load density t̄ ℓ b / V_i was 1/0.69 times t̄/h. The library's
/// load must now be the density f_i = V_i t̄ / h, and the error drop from 0.47 (measured with
/// the nodal load) to that of the density load.
#[test]
fn issue2_paper_outer_row_load_is_a_force_density_on_clipped_cells() {
    let sigma = 100.0;
    let m = model(&fast_solver(tension_yaml(TensionLayout::Symmetry, "paper", "hex", "stress", 20, sigma)));
    let exact = |x: Vec2| uniaxial(PlaneMode::Stress, E, NU, sigma, x);
    let s = m.system(None);
    let e_library = m.max_rel_error(&s.solve().u, exact);
    let h = mpscreep_core::kernel::row_spacing(m.particles.lattice, L0);
    let (edges, forces) = m.loads();
    let mut density = vec![[0.0; 2]; m.particles.len()];
    let mut clipped = 0;
    for (&p, f) in edges[0].particles.iter().zip(&forces[0]) {
        let v = m.particles.volume[p as usize];
        density[p as usize] = [0.0, sigma * v / h];
        // Interior columns: ℓ_i = l0, so f_i = V_i t̄ / h exactly.
        let x = m.particles.position[p as usize][0];
        if x > 1.5 * L0 && x < 0.01 - 1.5 * L0 {
            assert!((f[1] - sigma * v / h).abs() < 1e-12 * sigma * v / h, "f = {f:?}, V t/h = {}", sigma * v / h);
            if v < 0.9 * L0 * h {
                clipped += 1;
            }
        }
    }
    assert!(clipped > 0, "the case must have clipped outer cells");
    let prescribed = vec![[0.0; 2]; m.particles.len()];
    let sys = mpscreep_core::system::ElasticSystem::new(
        &m.particles,
        &m.table,
        m.scheme(),
        m.elastic(),
        &prescribed,
        density,
        &m.scene.solver,
        faer::Par::Seq,
    )
    .unwrap();
    let e_density = m.max_rel_error(&sys.solve(1.0, None).unwrap().u, exact);
    println!("paper hex tension n = 20: error {e_library:.3e} with the library's load, {e_density:.3e} with the density t/h");
    assert!(
        e_library <= 2.0 * e_density && e_library < 0.05,
        "paper's outer-row load on clipped cells: error {e_library:.3e}, {e_density:.3e} with the density t̄/h"
    );
}

/// Issue 2 regression (`stages::preload::preload` → `resultants`, printed in the run log): the
/// deficit weights carry the particle's clipped volume V_i. The collocation solution does not
/// depend on that (each row and its load are scaled alike, and the tension patch stays exact),
/// but the reported resultant was Σ f_i, short when the loaded rows are clipped cells: here the
/// hex lattice's top row lies 0.08 l0 below the edge and the preload reported 0.65 MN for a
/// 1 MN load. The reported resultant is now the integral of the traction.
#[test]
fn issue2_reported_resultant_is_the_applied_load_on_clipped_outer_cells() {
    let sigma = 100.0;
    let m = model(&fast_solver(tension_yaml(TensionLayout::Symmetry, "consistent", "hex", "stress", 10, sigma)));
    let out = mpscreep::stages::preload::preload(&m.scene, &m.particles, &m.table, faer::Par::Seq).unwrap();
    let err = m.max_rel_error(&out.fields.u, |x| uniaxial(PlaneMode::Stress, E, NU, sigma, x));
    assert!(err < 1e-10, "the solution itself is exact: {err:.2e}");
    let (name, r) = &out.resultants[0];
    assert_eq!(name, "top");
    let exact = sigma * 0.01 * 1.0; // σ × width × thickness (MN)
    assert!((r[1] - exact).abs() < 1e-12 * exact && r[0].abs() < 1e-12, "reported resultant {r:?}, applied {exact} MN");
}
