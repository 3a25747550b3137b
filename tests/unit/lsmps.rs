//! Unit tests of the `lsmps` building blocks (issue 7): the quadratic least-squares
//! derivatives (`operators::quadratic`), the refusal of degenerate fits, the surface particles
//! and their foot points (`boundary::surface_feet`), the scene key. References are computed
//! here from closed forms.

use crate::common;

use common::{model, tension_yaml, TensionLayout};
use mpscreep_core::boundary::surface_feet;
use mpscreep_core::operators::quadratic::{self, gradient_at, DX, DXX, DXY, DY, DYY};
use mpscreep_core::particles::Kind;

const L0: f64 = 0.001;

fn block(lattice: &str, jitter: f64, radius: f64) -> String {
    format!(
        "version: 1\ngeometry: {{rectangle: {{min: [0, 0], max: [0.016, 0.012]}}, holes: [{{circle: {{center: [0.008, 0.006], radius: 0.003}}}}]}}\n\
         particles: {{spacing: {L0}, lattice: {lattice}, jitter: {jitter}, seed: 9, boundary_layers: 0}}\nkernel: {{radius: {radius}, scheme: lsmps}}\n\
         material: {{E: 200000, nu: 0.3}}\nboundary:\n  - {{name: clamp, edge: left, clamp: true}}\n"
    )
}

/// Issue 7: the five derivatives of a quadratic field are exact at every body and ghost
/// particle of a jittered set with a hole, and the Taylor gradient at any offset is the
/// field's gradient there.
#[test]
fn issue7_quadratic_fit_is_exact_for_quadratic_fields() {
    let f = |x: [f64; 2]| 3.0 * x[0] * x[0] - 2.0 * x[0] * x[1] + 5.0 * x[1] * x[1] + 0.7 * x[0] - 0.2 * x[1] + 0.1;
    let grad = |x: [f64; 2]| [6.0 * x[0] - 2.0 * x[1] + 0.7, -2.0 * x[0] + 10.0 * x[1] - 0.2];
    for lattice in ["square", "hex"] {
        for radius in [2.1, 3.1] {
            let m = model(&block(lattice, 0.2, radius));
            let x = &m.particles.position;
            let mut w = Vec::new();
            let mut worst: f64 = 0.0;
            let mut fitted = 0;
            for i in 0..x.len() {
                if m.particles.kind[i] == Kind::Mirror {
                    continue;
                }
                let rcond = quadratic::weights(x, &m.table, i, &mut w);
                if w.is_empty() {
                    assert!(m.particles.kind[i] == Kind::Fixed, "{lattice} {radius}: body particle {i} has no fit (rcond {rcond:.1e})");
                    continue;
                }
                fitted += 1;
                let mut d = [0.0; 5];
                for (k, &j) in m.table.of(i).iter().enumerate() {
                    for c in 0..5 {
                        d[c] += w[k][c] * (f(x[j as usize]) - f(x[i]));
                    }
                }
                let g = grad(x[i]);
                let want = [g[0], g[1], 6.0, -2.0, 10.0];
                for c in [DX, DY, DXX, DXY, DYY] {
                    worst = worst.max((d[c] - want[c]).abs() / 10.0);
                }
                // The gradient of the Taylor polynomial half a spacing away.
                let delta = [0.4 * L0, -0.3 * L0];
                let mut b = [0.0; 2];
                for (k, &j) in m.table.of(i).iter().enumerate() {
                    let v = gradient_at(&w[k], delta);
                    b[0] += v[0] * (f(x[j as usize]) - f(x[i]));
                    b[1] += v[1] * (f(x[j as usize]) - f(x[i]));
                }
                let gd = grad([x[i][0] + delta[0], x[i][1] + delta[1]]);
                worst = worst.max((b[0] - gd[0]).abs().max((b[1] - gd[1]).abs()) / 10.0);
            }
            println!("quadratic fit {lattice} r_e = {radius}: {fitted} fits, worst relative error {worst:.1e}");
            assert!(worst < 1e-8, "{lattice} {radius}: {worst:.2e}");
        }
    }
}

/// Issue 7: a strip two particles thick has only two rows, on which y and y² cannot be told
/// apart: the scheme refuses it with a model error that names a particle and the remedy.
#[test]
fn issue7_degenerate_fit_is_a_model_error_naming_the_particle() {
    let yaml = "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.02, 0.001]}}\nparticles: {spacing: 0.0005}\n\
                kernel: {scheme: lsmps}\nmaterial: {E: 200000, nu: 0.3}\nboundary:\n  - {name: clamp, edge: left, clamp: true}\n";
    let m = model(yaml);
    let err = match mpscreep::stages::preload::system(&m.scene, &m.particles, &m.table, faer::Par::Seq) {
        Err(e) => e,
        Ok(_) => panic!("a degenerate particle set was accepted"),
    };
    let text = err.to_string();
    println!("{text}");
    assert!(matches!(err, mpscreep::Error::Core(mpscreep_core::Error::Model { .. })), "{err:?}");
    assert!(text.contains("kernel.radius") && text.contains("quadratic moment matrix") && text.contains("particle 0 at ("), "{text}");
    assert_eq!(err.exit_code(), 2);
}

/// Issue 7: the traction rows are the outer row of free and loaded edges only (none along
/// symmetry planes), with feet on the boundary and outward normals; the corner particle
/// carries both edges. On the hex lattice the top row lies 0.76 l0 inside the edge and is
/// still selected.
#[test]
fn issue7_surface_particles_are_the_outer_row_of_free_and_loaded_edges() {
    for lattice in ["square", "hex"] {
        let m = model(&tension_yaml(TensionLayout::Symmetry, "lsmps", lattice, "stress", 10, 100.0));
        let feet = surface_feet(&m.scene.geometry, &m.scene.boundary, &m.particles, &m.table);
        let body = m.body();
        let x = &m.particles.position;
        let top = body.iter().map(|&p| x[p][1]).fold(f64::NEG_INFINITY, f64::max);
        let right_of = |y: f64| body.iter().filter(|&&p| (x[p][1] - y).abs() < 1e-9).map(|&p| x[p][0]).fold(f64::NEG_INFINITY, f64::max);
        for &p in &body {
            let on_top = (x[p][1] - top).abs() < 1e-9;
            let on_right = (x[p][0] - right_of(x[p][1])).abs() < 1e-9;
            let got = feet[p].len();
            assert!((got > 0) == (on_top || on_right), "{lattice}: particle {p} at {:?}: {got} feet, top {on_top}, right {on_right}", x[p]);
            if on_top && on_right && lattice == "square" {
                assert_eq!(got, 2, "square corner: both edges");
            }
            for f in &feet[p] {
                // The foot is on the top edge (y = 0.02) or on the right edge (x = 0.01).
                let on_edge = ((f.point[1] - 0.02).abs() < 1e-12 && f.normal == [0.0, 1.0])
                    || ((f.point[0] - 0.01).abs() < 1e-12 && f.normal == [1.0, 0.0]);
                assert!(on_edge, "{lattice}: particle {p}: foot {f:?}");
            }
        }
    }
    let m = model(&tension_yaml(TensionLayout::Ghost, "lsmps", "hex", "stress", 40, 100.0));
    let feet = surface_feet(&m.scene.geometry, &m.scene.boundary, &m.particles, &m.table);
    let top = m.body().iter().map(|&p| m.particles.position[p][1]).fold(f64::NEG_INFINITY, f64::max);
    assert!(0.08 - top > 0.68 * L0, "the case has its top row deep inside the edge");
    for p in m.body() {
        let on_top = (m.particles.position[p][1] - top).abs() < 1e-9;
        let top_feet = feet[p].iter().filter(|f| f.normal == [0.0, 1.0]).count();
        // A top-row particle on a side edge (hex rows put one at x = 0) has only that nearer foot.
        let on_side = feet[p].iter().any(|f| f.normal[1] == 0.0 && (f.point[0] - m.particles.position[p][0]).abs() < 1e-12);
        if !(on_top && on_side) {
            assert_eq!(top_feet, on_top as usize, "hex particle {p} at {:?}", m.particles.position[p]);
        }
    }
}

/// Issue 7: `kernel.scheme: lsmps` is accepted, and its default radius is 3.1 (2.1 for the
/// other schemes); an explicit radius is kept.
#[test]
fn issue7_scene_key_and_default_radius() {
    let base = "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.02, 0.02]}}\nparticles: {spacing: 0.001}\nmaterial: {E: 200000, nu: 0.3}\n";
    let s = common::scene(&format!("{base}kernel: {{scheme: lsmps}}\n"));
    assert_eq!(s.kernel.scheme, mpscreep::config::SchemeKind::Lsmps);
    assert_eq!(s.kernel.radius, 3.1);
    assert_eq!(common::scene(&format!("{base}kernel: {{scheme: lsmps, radius: 2.5}}\n")).kernel.radius, 2.5);
    assert_eq!(common::scene(&format!("{base}kernel: {{scheme: variational}}\n")).kernel.radius, 2.1);
    assert!(s.to_yaml().contains("lsmps"));
}
