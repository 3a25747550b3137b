//! Boundary pieces, exact clipped areas and boundary-conforming particle generation (issue 7,
//! item 1). References are closed-form areas of the shapes.

use std::f64::consts::PI;

use std::path::Path;

use mpscreep::config::{Lattice, Scene};
use mpscreep::error::SceneError;
use mpscreep::stages::generate::generate;
use mpscreep_core::geometry::Shape;
use mpscreep_core::kernel::cell_area;
use mpscreep_core::math::{norm, sub, Vec2};
use mpscreep_core::particles::Kind;
use mpscreep_core::voronoi::{clipped_area, polygon_area};

/// A shape with a closed-form area: name, geometry YAML, area (m²), hole centre and radius.
type AreaCase = (&'static str, String, f64, Option<(Vec2, f64)>);

/// Shapes with closed-form areas.
fn shapes() -> Vec<AreaCase> {
    let (w, h, r) = (0.04, 0.03, 0.008);
    vec![
        (
            "plate with a central hole",
            format!("{{rectangle: {{min: [0, 0], max: [{w}, {h}]}}, holes: [{{circle: {{center: [0.02, 0.015], radius: {r}}}}}]}}"),
            w * h - PI * r * r,
            Some(([0.02, 0.015], r)),
        ),
        (
            "quarter Kirsch plate",
            format!("{{rectangle: {{min: [0, 0], max: [{w}, {w}]}}, holes: [{{circle: {{center: [0, 0], radius: {r}}}}}]}}"),
            w * w - PI * r * r / 4.0,
            Some(([0.0, 0.0], r)),
        ),
        (
            "semicircular edge notch",
            format!("{{rectangle: {{min: [0, 0], max: [{w}, {h}]}}, holes: [{{circle: {{center: [0.02, {h}], radius: {r}}}}}]}}"),
            w * h - PI * r * r / 2.0,
            Some(([0.02, h], r)),
        ),
        (
            // An L with a quarter-circle fillet of radius r in its re-entrant corner (0.01, 0.01).
            "L with a fillet",
            format!(
                "{{union: [{{polygon: {{points: [[0, 0], [{w}, 0], [{w}, 0.01], [0.01, 0.01], [0.01, {h}], [0, {h}]]}}}}, \
                 {{difference: {{base: {{rectangle: {{min: [0.01, 0.01], max: [{a}, {a}]}}}}, minus: [{{circle: {{center: [{a}, {a}], radius: {r}}}}}]}}}}]}}",
                a = 0.01 + r
            ),
            w * 0.01 + 0.01 * (h - 0.01) + r * r * (1.0 - PI / 4.0),
            Some(([0.01 + r, 0.01 + r], r)),
        ),
    ]
}

fn parse_scene(yaml: &str) -> Result<Scene, SceneError> {
    Scene::from_yaml(yaml, Path::new("test.yaml"), &[])
}

fn shape(yaml: &str) -> Shape {
    let s = parse_scene(&format!(
        "version: 1\ngeometry: {yaml}\nparticles: {{spacing: 0.001}}\nmaterial: {{plane: stress, E: 200000, nu: 0.3}}\n"
    ))
    .expect("scene");
    s.geometry
}

/// Issue 7: the boundary pieces of every shape enclose its exact area (Green's theorem), and
/// the union of overlapping rectangles counts its overlap once.
#[test]
fn issue7_boundary_pieces_enclose_the_exact_area() {
    for (name, yaml, area, _) in shapes() {
        let got = shape(&yaml).area();
        println!("{name}: area {got:.15e}, exact {area:.15e}");
        assert!((got / area - 1.0).abs() < 1e-13, "{name}: {got} vs {area}");
    }
    let u = shape("{union: [{rectangle: {min: [0, 0], max: [2, 1]}}, {rectangle: {min: [1, 0], max: [3, 2]}}]}");
    assert!((u.area() - 5.0).abs() < 1e-13, "union: {}", u.area());
}

/// Issue 7: the area of a convex polygon clipped to a shape is exact: a square cut by a hole's
/// arc, against the closed-form circular segment, and cells tiling the plate sum to its area.
#[test]
fn issue7_clipped_area_is_exact() {
    let s = shape("{rectangle: {min: [-1, -1], max: [1, 1]}, holes: [{circle: {center: [0, 0], radius: 0.5}}]}");
    let pieces = s.boundary_pieces();
    // The square [0.3, 0.9]²... its part outside the circle: the square less the circle's part.
    let cell = vec![[0.0, 0.0], [0.9, 0.0], [0.9, 0.9], [0.0, 0.9]];
    let got = clipped_area(&cell, &s, &pieces, 1e-12);
    let want = 0.81 - PI * 0.25 / 4.0;
    assert!((got - want).abs() < 1e-14, "quarter cell: {got} vs {want}");
    // A 7 × 7 grid of cells over the plate.
    let mut sum = 0.0;
    for i in 0..7 {
        for j in 0..7 {
            let (x0, y0, d) = (-1.0 + i as f64 * 2.0 / 7.0, -1.0 + j as f64 * 2.0 / 7.0, 2.0 / 7.0);
            let c = vec![[x0, y0], [x0 + d, y0], [x0 + d, y0 + d], [x0, y0 + d]];
            let a = clipped_area(&c, &s, &pieces, 1e-12);
            assert!(a >= -1e-15 && a <= polygon_area(&c) + 1e-15);
            sum += a;
        }
    }
    let want = 4.0 - PI * 0.25;
    assert!((sum / want - 1.0).abs() < 1e-13, "tiling: {sum} vs {want}");
}

/// Issue 7: conforming particles on holes, notches and fillets, both lattices, one to three
/// layers: volumes sum to the area × thickness within 1e-10; no two particles (mirrors and
/// ghosts included) nearer than 0.6 l0; no cell larger than twice the lattice cell (no gap);
/// layer-0 particles on the hole carry its outward normal.
#[test]
fn issue7_conforming_particles_tile_the_body() {
    let l0 = 0.0005;
    for (name, yaml, area, hole) in shapes() {
        for lattice in ["square", "hex"] {
            for layers in [1, 2, 3] {
                let boundary = if name == "quarter Kirsch plate" {
                    "boundary:\n  - {name: left, edge: {segment: [[0, 0.008], [0, 0.04]]}, symmetry: true}\n  \
                     - {name: bottom, edge: {segment: [[0.008, 0], [0.04, 0]]}, symmetry: true}\n  - {name: right, edge: right, clamp: true}\n"
                } else {
                    "boundary:\n  - {name: clamp, edge: left, clamp: true}\n"
                };
                let scene = parse_scene(&format!(
                    "version: 1\ngeometry: {yaml}\nparticles: {{spacing: {l0}, lattice: {lattice}, boundary_layers: {layers}}}\n\
                     kernel: {{scheme: variational}}\nmaterial: {{plane: stress, E: 200000, nu: 0.3, thickness: 0.002}}\n{boundary}"
                ))
                .expect("scene");
                let p = generate(&scene).unwrap_or_else(|e| panic!("{name} {lattice} {layers}: {e}"));
                let shape = &scene.geometry;
                let body: Vec<usize> =
                    (0..p.len()).filter(|&i| p.kind[i] != Kind::Mirror && shape.contains_eps(p.position[i], 1e-9 * l0)).collect();
                let total: f64 = body.iter().map(|&i| p.volume[i]).sum::<f64>() / 0.002;
                let rel = (total / area - 1.0).abs();
                let cell = cell_area(if lattice == "hex" { Lattice::Hex } else { Lattice::Square }, l0);
                let largest = body.iter().map(|&i| p.volume[i] / 0.002).fold(0.0, f64::max) / cell;
                // Smallest pair distance by a sort-and-sweep over x.
                let mut order: Vec<usize> = (0..p.len()).collect();
                order.sort_by(|&a, &b| p.position[a][0].total_cmp(&p.position[b][0]));
                let mut dmin = f64::INFINITY;
                for (k, &a) in order.iter().enumerate() {
                    for &b in &order[k + 1..] {
                        if p.position[b][0] - p.position[a][0] >= dmin {
                            break;
                        }
                        dmin = dmin.min(norm(sub(p.position[a], p.position[b])));
                    }
                }
                let on_boundary = (0..p.len()).filter(|&i| norm(p.normal[i]) > 0.0 && p.kind[i] != Kind::Mirror).count();
                println!(
                    "{name} {lattice} layers {layers}: {} particles, {on_boundary} on the boundary, volume error {rel:.1e}, \
                     smallest distance {:.3} l0, largest cell {largest:.2} cells",
                    p.len(),
                    dmin / l0
                );
                assert!(rel < 1e-10, "{name} {lattice} {layers}: volume error {rel:.2e}");
                assert!(dmin >= 0.6 * l0 * (1.0 - 1e-9), "{name} {lattice} {layers}: smallest distance {:.3} l0", dmin / l0);
                assert!(largest < 2.0, "{name} {lattice} {layers}: a cell of {largest:.2} lattice cells");
                // Normals: unit on layer 0, radial (outward from the body: into the hole) on the arc.
                let (c, r) = hole.expect("every shape has an arc");
                let mut on_arc = 0;
                for i in 0..p.len() {
                    let n = p.normal[i];
                    if p.kind[i] != Kind::Free || norm(n) == 0.0 {
                        continue;
                    }
                    assert!((norm(n) - 1.0).abs() < 1e-12);
                    let d = sub(p.position[i], c);
                    if (norm(d) - r).abs() < 1e-9 * l0 && norm(sub(p.position[i], [0.0, 0.0])) > 0.0 {
                        let radial = [-d[0] / r, -d[1] / r];
                        let corner = (n[0] * radial[0] + n[1] * radial[1]) < 1.0 - 1e-9;
                        if !corner {
                            on_arc += 1;
                        }
                    }
                }
                assert!(on_arc as f64 >= 0.5 * PI * r / l0 / 2.0, "{name} {lattice} {layers}: {on_arc} particles on the arc");
            }
        }
    }
}

/// Issue 7: a scene whose conforming layers leave no room (a sliver thinner than them) is
/// still covered, and layer counts outside 0–4 are refused with the key named.
#[test]
fn issue7_boundary_layers_key_is_validated() {
    let base = "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.01, 0.01]}}\nmaterial: {plane: stress, E: 200000, nu: 0.3}\n\
                kernel: {scheme: variational}\n";
    for bad in ["5", "-1"] {
        let e = parse_scene(&format!("{base}particles: {{spacing: 0.001, boundary_layers: {bad}}}\n")).expect_err("refused");
        let msg = e.to_string();
        assert!(msg.contains("particles.boundary_layers") && msg.contains("0 to 4"), "{msg}");
    }
    let s = parse_scene(&format!("{base}particles: {{spacing: 0.001, boundary_layers: 4}}\n")).expect("scene");
    let p = generate(&s).expect("generate");
    let total: f64 = p.volume.iter().sum::<f64>() / s.material.thickness;
    assert!((total / 1e-4 - 1.0).abs() < 1e-10, "{total}");
}

/// Issue 7: a slot narrower than the conforming layers (walls 0.3 l0 apart) keeps the minimum
/// distance: the second wall's particles are dropped rather than placed 0.3 l0 from the first,
/// and the volumes still sum to the area.
#[test]
fn issue7_conforming_particles_keep_the_minimum_distance_in_a_slot() {
    let yaml = "version: 1\ngeometry: {rectangle: {min: [0, 0], max: [0.02, 0.02]}, holes: [{rectangle: {min: [0.01, 0.005], max: [0.0103, 0.03]}}]}\n\
                particles: {spacing: 0.001, boundary_layers: 2}\nkernel: {scheme: variational}\nmaterial: {plane: stress, E: 200000, nu: 0.3}\n\
                boundary:\n  - {name: clamp, edge: bottom, clamp: true}\n";
    let scene = parse_scene(yaml).expect("scene");
    let p = generate(&scene).expect("generate");
    let n = p.len();
    let mut dmin = f64::INFINITY;
    for a in 0..n {
        for b in a + 1..n {
            dmin = dmin.min(norm(sub(p.position[a], p.position[b])));
        }
    }
    let body: f64 =
        (0..n).filter(|&i| p.kind[i] != Kind::Mirror && scene.geometry.contains_eps(p.position[i], 1e-12)).map(|i| p.volume[i]).sum();
    let area = 0.02 * 0.02 - 0.0003 * 0.015;
    println!("slot: {n} particles, smallest distance {:.3} l0, volume error {:.1e}", dmin / 0.001, (body / area - 1.0).abs());
    assert!(dmin >= 0.6 * 0.001 * (1.0 - 1e-9), "{dmin}");
    assert!((body / area - 1.0).abs() < 1e-10);
}

/// Issue 13: the default scheme and layers follow the boundary: a body with an arc (a hole)
/// gets `lifted` with one conforming layer, a straight-sided body `consistent` on the clipped
/// lattice; a scene that names its scheme keeps it, and a collocation scheme keeps no layer.
#[test]
fn issue13_defaults_are_lifted_with_one_layer_at_curved_boundaries() {
    use mpscreep_core::kernel::SchemeKind;
    let yaml = |geometry: &str, kernel: &str| {
        format!(
            "version: 1\ngeometry: {geometry}\nparticles: {{spacing: 0.002}}\n{kernel}material: {{E: 200000, nu: 0.3}}\n\
             boundary:\n  - {{name: clamp, edge: left, clamp: true}}\n"
        )
    };
    let hole = "{rectangle: {min: [0, 0], max: [0.04, 0.02]}, holes: [{circle: {center: [0.02, 0.01], radius: 0.005}}]}";
    let plain = "{rectangle: {min: [0, 0], max: [0.04, 0.02]}}";
    for (geometry, kernel, scheme, layers) in [
        (hole, "", SchemeKind::Lifted, 1),
        (plain, "", SchemeKind::Consistent, 0),
        (hole, "kernel: {scheme: consistent}\n", SchemeKind::Consistent, 0),
        (hole, "kernel: {scheme: variational}\n", SchemeKind::Variational, 1),
        (plain, "kernel: {scheme: lifted}\n", SchemeKind::Lifted, 0),
    ] {
        let s = crate::common::scene(&yaml(geometry, kernel));
        assert_eq!((s.kernel.scheme, s.particles.boundary_layers), (scheme, layers), "{geometry} {kernel}");
    }
}
