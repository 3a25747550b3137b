//! Unit tests of the kernel constants (`kernel`), the neighbour table (`stages::neighbors`),
//! the particle operators (`operators`) and the geometry (`geometry`, particle placement of
//! `stages::generate`). Every reference is computed here: direct lattice sums, brute-force
//! neighbour searches, closed forms.

use crate::common;

use common::model;
use mpscreep::config::Lattice;
use mpscreep::stages::neighbors;
use mpscreep_core::geometry::{Curve, Shape};
use mpscreep_core::kernel::{cell_area, lattice_constants, lattice_offsets, row_spacing, weight};
use mpscreep_core::math::Vec2;
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::neighbors::{moment_inverses, GradientWeight};
use mpscreep_core::operators::{deficit, displacement_gradients, div_rot, strain};
use mpscreep_core::particles::Kind;

const SQRT3: f64 = 1.732_050_807_568_877_2;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

/// Direct lattice sum over the points i a1 + j a2 (|i|, |j| ≤ 8) within `re` of the origin:
/// (count, Σ w, Σ r² w, Σ w e eᵀ).
fn direct_sums(a1: Vec2, a2: Vec2, re: f64) -> (usize, f64, f64, [f64; 3]) {
    let (mut count, mut n0, mut m2, mut ee) = (0usize, 0.0, 0.0, [0.0; 3]);
    for i in -8i32..=8 {
        for j in -8i32..=8 {
            if i == 0 && j == 0 {
                continue;
            }
            let p = [i as f64 * a1[0] + j as f64 * a2[0], i as f64 * a1[1] + j as f64 * a2[1]];
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            if r >= re {
                continue;
            }
            let w = re / r - 1.0;
            count += 1;
            n0 += w;
            m2 += r * r * w;
            ee[0] += w * p[0] * p[0] / (r * r);
            ee[1] += w * p[1] * p[1] / (r * r);
            ee[2] += w * p[0] * p[1] / (r * r);
        }
    }
    (count, n0, m2, ee)
}

// ---------------------------------------------------------------- kernel -------------------

#[test]
fn weight_is_re_over_r_minus_one_inside_and_zero_outside() {
    let re = 2.1;
    assert_eq!(weight(1.0, re), 1.1);
    assert!(close(weight(0.7, re), 2.0, 1e-15));
    assert_eq!(weight(re, re), 0.0);
    assert_eq!(weight(3.0, re), 0.0);
    assert_eq!(weight(0.0, re), 0.0);
    assert_eq!(weight(-1.0, re), 0.0);
    // continuous at r_e from below
    assert!(weight(re * (1.0 - 1e-12), re) < 1e-11);
}

#[test]
fn square_lattice_constants_match_physics_table() {
    // physics.md §2 (6 decimals).
    for (re, nb, n0, lambda0) in [(2.1, 12, 6.539697, 1.388351), (2.5, 20, 11.015340, 1.894040), (3.1, 28, 18.976417, 2.448472)] {
        let c = lattice_constants(Lattice::Square, re, 1.0);
        assert_eq!(c.neighbours, nb, "r_e = {re}");
        assert!((c.n0 - n0).abs() < 6e-7, "r_e = {re}: n0 = {} vs {n0}", c.n0);
        assert!((c.lambda0 - lambda0).abs() < 6e-7, "r_e = {re}: λ0 = {} vs {lambda0}", c.lambda0);
        // n0 is dimensionless, λ0 scales with l0².
        let c2 = lattice_constants(Lattice::Square, re, 0.003);
        assert_eq!(c2.n0, c.n0);
        assert!(close(c2.lambda0, c.lambda0 * 9e-6, 1e-14));
    }
}

#[test]
fn lattice_constants_equal_direct_lattice_sums_square_and_hex() {
    for re in [1.5, 2.1, 2.5, 3.1, 4.0] {
        for (lattice, a1, a2) in [(Lattice::Square, [1.0, 0.0], [0.0, 1.0]), (Lattice::Hex, [1.0, 0.0], [0.5, SQRT3 / 2.0])] {
            let (count, n0, m2, _) = direct_sums(a1, a2, re);
            let c = lattice_constants(lattice, re, 1.0);
            assert_eq!(c.neighbours, count, "{lattice:?} r_e = {re}");
            assert!(close(c.n0, n0, 1e-13), "{lattice:?} r_e = {re}: n0 {} vs {n0}", c.n0);
            assert!(close(c.lambda0, m2 / n0, 1e-13), "{lattice:?} r_e = {re}: λ0 {} vs {}", c.lambda0, m2 / n0);
        }
    }
}

#[test]
fn hex_lattice_constants_by_neighbour_shells() {
    // Shells of the triangular lattice: distance² and multiplicity.
    let shells = [(1.0, 6), (3.0, 6), (4.0, 6), (7.0, 12), (9.0, 6), (12.0, 6), (13.0, 12)];
    for (re, expected_count) in [(2.1, 18), (2.5, 18), (3.1, 36)] {
        let (mut count, mut n0, mut m2) = (0, 0.0, 0.0);
        for (d2, k) in shells {
            let r: f64 = f64::sqrt(d2);
            if r < re {
                count += k;
                n0 += k as f64 * (re / r - 1.0);
                m2 += k as f64 * d2 * (re / r - 1.0);
            }
        }
        assert_eq!(count, expected_count);
        let c = lattice_constants(Lattice::Hex, re, 1.0);
        assert_eq!(c.neighbours, count, "r_e = {re}");
        assert!(close(c.n0, n0, 1e-13), "r_e = {re}: n0 {} vs {n0}", c.n0);
        assert!(close(c.lambda0, m2 / n0, 1e-13), "r_e = {re}");
    }
}

#[test]
fn second_moment_of_the_ideal_lattice_is_n0_over_d_times_identity() {
    for re in [2.1, 2.5, 3.1] {
        for (a1, a2) in [([1.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [0.5, SQRT3 / 2.0])] {
            let (_, n0, _, ee) = direct_sums(a1, a2, re);
            assert!(close(ee[0], n0 / 2.0, 1e-13) && close(ee[1], n0 / 2.0, 1e-13), "r_e = {re}: {ee:?}");
            assert!(ee[2].abs() < 1e-13 * n0);
        }
    }
}

#[test]
fn lattice_offsets_are_the_symmetric_neighbour_set() {
    for lattice in [Lattice::Square, Lattice::Hex] {
        for re in [2.1, 3.1] {
            let pts = lattice_offsets(lattice, re);
            assert_eq!(pts.len(), lattice_constants(lattice, re, 1.0).neighbours);
            for p in &pts {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                assert!(r > 0.5 && r < re);
                assert!(pts.iter().any(|q| (q[0] + p[0]).abs() < 1e-12 && (q[1] + p[1]).abs() < 1e-12), "{p:?} has no opposite");
            }
        }
    }
}

#[test]
fn cell_area_and_row_spacing() {
    assert_eq!(cell_area(Lattice::Square, 0.002), 0.002 * 0.002);
    assert!(close(cell_area(Lattice::Hex, 0.002), SQRT3 / 2.0 * 4e-6, 1e-15));
    assert_eq!(row_spacing(Lattice::Square, 0.002), 0.002);
    assert!(close(row_spacing(Lattice::Hex, 0.002), SQRT3 / 2.0 * 0.002, 1e-15));
}

// ---------------------------------------------------------------- neighbour table ----------

/// A jittered plate with a hole, a clamp, a symmetry plane and a traction edge: ghosts,
/// mirrors and body particles all take part in the neighbour search.
fn jittered_yaml(lattice: &str, spacing: f64) -> String {
    format!(
        "version: 1\n\
         geometry: {{rectangle: {{min: [0, 0], max: [0.04, 0.03]}}, holes: [{{circle: {{center: [0.02, 0.015], radius: 0.006}}}}]}}\n\
         particles: {{spacing: {spacing}, lattice: {lattice}, jitter: 0.1, seed: 7}}\n\
         kernel: {{radius: 2.1, scheme: consistent}}\n\
         material: {{E: 200000, nu: 0.3}}\n\
         boundary:\n  - {{name: left, edge: left, clamp: true}}\n  - {{name: bottom, edge: bottom, symmetry: true}}\n  \
         - {{name: right, edge: right, traction: [10, 0]}}\n"
    )
}

fn brute_force(x: &[Vec2], re: f64) -> Vec<Vec<u32>> {
    let re2 = re * re;
    (0..x.len())
        .map(|i| {
            (0..x.len()).filter(|&j| j != i && (x[j][0] - x[i][0]).powi(2) + (x[j][1] - x[i][1]).powi(2) < re2).map(|j| j as u32).collect()
        })
        .collect()
}

#[test]
fn neighbour_table_is_exactly_the_pairs_closer_than_re() {
    for lattice in ["square", "hex"] {
        let m = model(&jittered_yaml(lattice, 0.001));
        let (p, t) = (&m.particles, &m.table);
        let (free, fixed, mirror) = p.counts();
        assert!(free > 0 && fixed > 0 && mirror > 0, "the scene must have all kinds: {:?}", p.counts());
        assert!(close(t.re, 2.1 * 0.001, 1e-15));
        let reference = brute_force(&p.position, t.re);
        assert_eq!(t.len(), p.len());
        assert_eq!(t.offsets.len(), p.len() + 1);
        assert_eq!(t.offsets[0], 0);
        assert_eq!(*t.offsets.last().unwrap() as usize, t.nnz());
        for (i, want) in reference.iter().enumerate() {
            assert_eq!(t.of(i), &want[..], "{lattice}: neighbours of particle {i}");
        }
    }
}

#[test]
fn neighbour_table_is_sorted_and_symmetric() {
    let m = model(&jittered_yaml("square", 0.001));
    let t = &m.table;
    for i in 0..t.len() {
        let nb = t.of(i);
        assert!(nb.windows(2).all(|w| w[0] < w[1]), "list of {i} not strictly increasing");
        for &j in nb {
            assert_ne!(j as usize, i);
            assert!(t.of(j as usize).binary_search(&(i as u32)).is_ok(), "{j} ∈ N({i}) but {i} ∉ N({j})");
        }
    }
}

#[test]
fn neighbour_table_constants_are_the_lattice_constants() {
    for (lattice, kind) in [("square", Lattice::Square), ("hex", Lattice::Hex)] {
        let m = model(&jittered_yaml(lattice, 0.001));
        let c = lattice_constants(kind, 2.1, 0.001);
        assert_eq!(m.table.n0, c.n0);
        assert_eq!(m.table.lambda0, c.lambda0);
        assert_eq!(m.table.minv.len(), m.particles.len());
    }
}

#[test]
fn neighbour_table_does_not_depend_on_the_number_of_threads() {
    // Enough particles (> 1024 per parallel chunk) that two threads really split the work.
    let m = model(&jittered_yaml("hex", 0.0004));
    assert!(m.particles.len() > 4096, "{} particles", m.particles.len());
    let build = |threads: usize| -> NeighborTable {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| neighbors::build(&m.particles, &m.scene.kernel).unwrap())
    };
    let one = build(1);
    let two = build(2);
    assert!(one == two, "the tables built with 1 and 2 threads differ");
    assert!(one == m.table);
}

// ---------------------------------------------------------------- operators ----------------

#[test]
fn corrected_gradient_is_exact_for_linear_fields_at_every_particle() {
    let a = [[3.0e-3, -1.5e-3], [0.7e-3, 2.0e-3]];
    let c = [1e-4, -2e-4];
    for lattice in ["square", "hex"] {
        let m = model(&jittered_yaml(lattice, 0.001));
        let x = &m.particles.position;
        let u: Vec<Vec2> = x.iter().map(|p| [a[0][0] * p[0] + a[0][1] * p[1] + c[0], a[1][0] * p[0] + a[1][1] * p[1] + c[1]]).collect();
        for gw in [GradientWeight::WOverR2, GradientWeight::W] {
            let inv = moment_inverses(x, &m.table, gw);
            let minv: Vec<_> = inv.iter().map(|v| v.unwrap_or([[0.0; 2]; 2])).collect();
            let g = displacement_gradients(x, &m.table, &minv, gw, &u);
            for i in 0..x.len() {
                if m.particles.kind[i] == Kind::Mirror && inv[i].is_none() {
                    continue;
                }
                assert!(inv[i].is_some(), "{lattice} {gw:?}: particle {i} ({:?}) has no moment inverse", m.particles.kind[i]);
                for r in 0..2 {
                    for s in 0..2 {
                        assert!((g[i][r][s] - a[r][s]).abs() < 1e-10 * 3e-3, "{lattice} {gw:?} particle {i}: ∇U = {:?}", g[i]);
                    }
                }
                let (d, rot) = div_rot(&g[i]);
                assert!((d - (a[0][0] + a[1][1])).abs() < 1e-12 && (rot - (a[1][0] - a[0][1])).abs() < 1e-12);
                let e = strain(&g[i]);
                assert!((e[2] - 0.5 * (a[0][1] + a[1][0])).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn moment_matrix_of_collinear_neighbours_has_no_inverse() {
    // Three particles on a line: the middle one's neighbourhood does not span the plane.
    let x = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    let table = NeighborTable {
        offsets: vec![0, 1, 3, 4],
        index: vec![1, 0, 2, 1],
        re: 2.1,
        n0: 1.0,
        lambda0: 1.0,
        scheme: mpscreep::config::SchemeKind::Consistent,
        minv: Vec::new(),
    };
    for gw in [GradientWeight::WOverR2, GradientWeight::W] {
        assert!(moment_inverses(&x, &table, gw).iter().all(|m| m.is_none()));
    }
}

#[test]
fn deficit_vanishes_in_the_interior_and_measures_the_missing_rows_at_a_surface() {
    // A free square-lattice block (clamped at the bottom so that it is a valid scene).
    let l0 = 0.001;
    let m = model(&format!(
        "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [0.016, 0.016]}}}}\nparticles: {{spacing: {l0}}}\n\
         material: {{E: 1, nu: 0.3}}\nboundary:\n  - {{name: b, edge: bottom, clamp: true}}\n"
    ));
    let re = 2.1;
    // Missing offsets of a particle k rows below the top (k = 1, 2, 3): those with r_y ≥ k.
    let missing = |k: f64| -> f64 {
        lattice_offsets(Lattice::Square, re)
            .iter()
            .filter(|p| p[1] >= k - 1e-9)
            .map(|p| weight((p[0] * p[0] + p[1] * p[1]).sqrt(), re) * p[1] / (p[0] * p[0] + p[1] * p[1]))
            .sum::<f64>()
            / l0
    };
    let scale = lattice_constants(Lattice::Square, re, l0).n0 / l0;
    let mut checked = [0usize; 3];
    for i in m.body() {
        let x = m.particles.position[i];
        let md = deficit(&m.particles.position, &m.table, i);
        let (from_side, from_top) = (x[0].min(0.016 - x[0]), 0.016 - x[1]);
        if from_side > re * l0 && from_top > re * l0 {
            assert!(md[0].abs().max(md[1].abs()) < 1e-12 * scale, "interior particle {x:?}: m = {md:?}");
            checked[0] += 1;
        } else if from_side > re * l0 {
            let k = (from_top / l0 + 0.5).round();
            assert!(md[0].abs() < 1e-12 * scale, "{x:?}: tangential deficit {md:?}");
            assert!(close(md[1], -missing(k), 1e-12), "{x:?}: m_y = {} vs {}", md[1], -missing(k));
            checked[1] += 1;
        } else {
            // near a side or a corner: the deficit points inwards
            let inward = [if x[0] < 0.008 { 1.0 } else { -1.0 }, -1.0];
            assert!(md[0] * inward[0] >= -1e-12 * scale, "{x:?}: m = {md:?}");
            checked[2] += 1;
        }
    }
    assert!(checked.iter().all(|&c| c > 0), "{checked:?}");
}

// ---------------------------------------------------------------- geometry -----------------

#[test]
fn segment_projection_length_and_outward_normal() {
    let shape = Shape::Rectangle { min: [0.0, 0.0], max: [2.0, 1.0] };
    // The top side, traversed right to left (body on the left).
    let top = Curve::Segment { a: [2.0, 1.0], b: [0.0, 1.0] };
    assert_eq!(top.length(), 2.0);
    let pr = top.project([0.5, 0.7]);
    assert!(close(pr.s, 1.5, 1e-15) && close(pr.distance, 0.3, 1e-14) && pr.interior);
    let pr = top.project([-1.0, 1.0]);
    assert_eq!(pr.point, [0.0, 1.0]);
    assert!(!pr.interior && close(pr.distance, 1.0, 1e-15));
    assert!(top.covers([1.0, 5.0], 1e-9) && !top.covers([2.1, 0.5], 1e-9));
    assert_eq!(top.outward_normal(&shape, 1.0, 1e-7), Some([0.0, 1.0]));
    // A segment across the body is not on its boundary.
    let inside = Curve::Segment { a: [0.0, 0.5], b: [2.0, 0.5] };
    assert_eq!(inside.outward_normal(&shape, 1.0, 1e-7), None);
}

#[test]
fn arc_geometry_and_hole_rim_normal() {
    let plate = Shape::Difference {
        base: Box::new(Shape::Rectangle { min: [-2.0, -2.0], max: [2.0, 2.0] }),
        minus: vec![Shape::Circle { center: [0.0, 0.0], radius: 1.0 }],
    };
    // The rim of the hole belongs to the body, its centre does not.
    assert!(plate.contains([1.0, 0.0]) && !plate.contains([0.0, 0.0]) && plate.contains([1.5, 1.5]));
    let quarter = Curve::Arc { center: [0.0, 0.0], radius: 1.0, start: 0.0, end: std::f64::consts::FRAC_PI_2 };
    assert!(close(quarter.length(), std::f64::consts::FRAC_PI_2, 1e-15));
    let q = quarter.point_at(std::f64::consts::FRAC_PI_4);
    assert!(close(q[0], std::f64::consts::FRAC_1_SQRT_2, 1e-15) && close(q[1], std::f64::consts::FRAC_1_SQRT_2, 1e-15));
    let pr = quarter.project([2.0, 2.0]);
    assert!(close(pr.distance, 8f64.sqrt() - 1.0, 1e-14) && close(pr.s, std::f64::consts::FRAC_PI_4, 1e-14));
    // The body's outward normal on a hole rim points into the hole.
    let n = quarter.outward_normal(&plate, std::f64::consts::FRAC_PI_4, 1e-7).unwrap();
    assert!(close(n[0], -std::f64::consts::FRAC_1_SQRT_2, 1e-9) && close(n[1], -std::f64::consts::FRAC_1_SQRT_2, 1e-9));
    assert!(quarter.covers([3.0, 0.5], 1e-9) && !quarter.covers([-0.5, -3.0], 1e-9));
}

#[test]
fn polygon_orientation_and_self_intersection() {
    use mpscreep_core::geometry::{point_in_polygon, polygon_self_intersects, polygon_signed_area};
    let ccw = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
    assert!(close(polygon_signed_area(&ccw), 2.0, 1e-15));
    let mut cw = ccw;
    cw.reverse();
    assert!(close(polygon_signed_area(&cw), -2.0, 1e-15));
    assert!(!polygon_self_intersects(&ccw));
    assert!(polygon_self_intersects(&[[0.0, 0.0], [2.0, 1.0], [2.0, 0.0], [0.0, 1.0]]));
    assert!(point_in_polygon(&ccw, [1.0, 0.5]) && point_in_polygon(&ccw, [2.0, 0.5]) && !point_in_polygon(&ccw, [2.5, 0.5]));
}

#[test]
fn generated_particles_ghosts_and_mirrors() {
    for (lattice, kind) in [("square", Lattice::Square), ("hex", Lattice::Hex)] {
        let l0 = 0.001;
        let (w, h) = (0.012, 0.02);
        let m = model(&format!(
            "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [{w}, {h}]}}}}\nparticles: {{spacing: {l0}, lattice: {lattice}}}\n\
             material: {{E: 1, nu: 0.3, thickness: 0.5}}\nboundary:\n  - {{name: b, edge: bottom, clamp: true}}\n  \
             - {{name: l, edge: left, symmetry: true}}\n"
        ));
        let p = &m.particles;
        let re = 2.1 * l0;
        let depth = 3.0 * l0; // ceil(r_e / l0) layers
        let mut body_volume = 0.0;
        for i in 0..p.len() {
            let x = p.position[i];
            match p.kind[i] {
                Kind::Free => {
                    assert!(x[0] >= -1e-12 && x[0] <= w + 1e-12 && x[1] >= -1e-12 && x[1] <= h + 1e-12, "{x:?}");
                    body_volume += p.volume[i];
                    assert_eq!(p.partner[i] as usize, i);
                    if x[0].abs() < 1e-12 {
                        assert_eq!(p.roller[i], [-1.0, 0.0], "particle on the symmetry plane at {x:?}");
                    } else {
                        assert_eq!(p.roller[i], [0.0, 0.0]);
                    }
                }
                Kind::Fixed => {
                    assert!(x[1] < 0.0 && x[1] > -depth - 1e-12 && x[0] >= -1e-12 && x[0] <= w + 1e-12, "ghost at {x:?}");
                    assert!(close(p.volume[i], cell_area(kind, l0) * 0.5, 1e-12));
                }
                Kind::Mirror => {
                    let q = p.position[p.partner[i] as usize];
                    assert!(close(x[0], -q[0], 1e-12) && (x[1] - q[1]).abs() < 1e-15, "mirror {x:?} of {q:?}");
                    assert!(x[0] < 0.0 && x[0] > -depth - 1e-12);
                    assert_eq!(p.reflection[i], [[-1.0, 0.0], [0.0, 1.0]]);
                    assert_eq!(p.volume[i], p.volume[p.partner[i] as usize]);
                }
            }
        }
        // Every body particle near the clamp sees at least one ghost; every free particle
        // near the symmetry plane at least one mirror.
        for i in m.body() {
            let x = p.position[i];
            let kinds: Vec<Kind> = m.table.of(i).iter().map(|&j| p.kind[j as usize]).collect();
            if x[1] < 0.5 * re {
                assert!(kinds.contains(&Kind::Fixed), "{x:?} sees no ghost");
            }
            if x[0] > 1e-12 && x[0] < 0.5 * re {
                assert!(kinds.contains(&Kind::Mirror), "{x:?} sees no mirror");
            }
        }
        if kind == Lattice::Square {
            // Cell-centred lattice: every cell is whole, the volumes add up to the area × thickness.
            assert!(close(body_volume, w * h * 0.5, 1e-12), "{body_volume}");
        } else {
            assert!(close(body_volume, w * h * 0.5, 0.02), "{body_volume}");
        }
    }
}

/// Issue 15: the boundary pieces of a lone rectangle, circle or counter-clockwise polygon are
/// taken from its outline directly (the general path cost O(n²) for a polygon of n vertices);
/// they are the pieces the general path finds (here through a union of the one shape).
#[test]
fn issue15_boundary_pieces_of_a_primitive_match_the_general_path() {
    use mpscreep_core::geometry::{Curve, Shape};
    let shapes = [
        Shape::Rectangle { min: [0.0, 0.0], max: [2.0, 1.0] },
        Shape::Circle { center: [0.5, -0.2], radius: 0.3 },
        Shape::Polygon { points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]] },
    ];
    let ends = |c: &Curve| {
        let l = c.length();
        (c.point_at(0.0), c.point_at(l), l)
    };
    for s in shapes {
        let fast = s.boundary_pieces();
        let general = Shape::Union(vec![s.clone()]).boundary_pieces();
        assert_eq!(fast.len(), general.len(), "{s:?}");
        for (a, b) in fast.iter().zip(&general) {
            let ((a0, a1, la), (b0, b1, lb)) = (ends(&a.curve), ends(&b.curve));
            let d = |x: [f64; 2], y: [f64; 2]| (x[0] - y[0]).hypot(x[1] - y[1]);
            assert!(d(a0, b0) < 1e-12 && d(a1, b1) < 1e-12 && (la - lb).abs() < 1e-12 && a.reversed == b.reversed, "{s:?}: {a:?} vs {b:?}");
        }
        assert!((s.area() - Shape::Union(vec![s.clone()]).area()).abs() < 1e-12);
    }
}

/// Issue 15: the quadtree crossing test of `polygon_self_intersects` agrees with the pairwise
/// test of every edge with every other on random polygons (star-shaped ones, which are simple,
/// and random walks, which mostly cross; grid-snapped ones with touching and collinear edges).
#[test]
fn issue15_quadtree_crossing_test_matches_the_pairwise_test() {
    use mpscreep_core::geometry::polygon_self_intersects;
    let pairwise = |p: &[[f64; 2]]| {
        let n = p.len();
        let o = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        (0..n).any(|i| {
            (i + 1..n).any(|j| {
                if j == i + 1 || (i == 0 && j == n - 1) {
                    return false;
                }
                let (a, b, c, d) = (p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]);
                let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
                (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0) && d1 != 0.0 && d2 != 0.0 && d3 != 0.0 && d4 != 0.0
            })
        })
    };
    let mut state = 15u64;
    let mut rnd = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut crossing, mut simple) = (0, 0);
    for case in 0..3000 {
        let n = 4 + (rnd() * 60.0) as usize;
        let pts: Vec<[f64; 2]> = match case % 3 {
            0 => (0..n)
                .map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / n as f64;
                    let r = 0.2 + rnd();
                    [r * t.cos(), r * t.sin()]
                })
                .collect(),
            1 => (0..n).map(|_| [rnd(), rnd()]).collect(),
            _ => (0..n).map(|_| [(rnd() * 4.0).floor(), (rnd() * 4.0).floor()]).collect(),
        };
        let want = pairwise(&pts);
        assert_eq!(polygon_self_intersects(&pts), want, "case {case}: {pts:?}");
        if want {
            crossing += 1;
        } else {
            simple += 1;
        }
    }
    assert!(crossing > 500 && simple > 500, "{crossing} crossing, {simple} simple");
}
