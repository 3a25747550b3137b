//! Stage 1, `generate`: lattice points clipped to the geometry, ghost layers behind clamped
//! and displaced edges, mirror particles behind symmetry planes, named groups, volumes.
//!
//! Body particles are the lattice points inside the shape, in row-major lattice order; then
//! come the ghosts (kind `Fixed`) and the mirrors (kind `Mirror`). Ghost layers reach
//! $\lceil r_e/l_0 \rceil$ spacings behind their edge; mirrors image every particle within
//! that depth of a symmetry plane (planes taken in scene order, so corner images of earlier
//! mirrors are made too). The result is deterministic: same scene, same particles, same order.

use crate::boundary::{BoundaryKind, Selection};
use crate::error::{Error, Result};
use crate::geometry::{edge_normal, Curve, Shape};
use crate::kernel::Lattice;
use crate::kernel::{cell_area, row_spacing};
use crate::math::{self, Vec2, IDENTITY};
use crate::particles::{Kind, ParticleSet};
use crate::problem::Problem;
use crate::{conforming, voronoi};

/// A small deterministic generator (SplitMix64), so that jittered particle sets never depend
/// on a library's version.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The lattice point of index (i, j).
fn lattice_point(lattice: Lattice, anchor: Vec2, l0: f64, i: i64, j: i64) -> Vec2 {
    match lattice {
        Lattice::Square => [anchor[0] + i as f64 * l0, anchor[1] + j as f64 * l0],
        Lattice::Hex => {
            let h = row_spacing(lattice, l0);
            let shift = if j.rem_euclid(2) == 1 { 0.5 } else { 0.0 };
            [anchor[0] + (i as f64 + shift) * l0, anchor[1] + j as f64 * h]
        }
    }
}

/// Fraction of the brick cell `[x ± l0/2] × [y ± h/2]` of `p` inside the shape (1 for a cell
/// whose corners and centre are all inside; otherwise a 16 × 16 midpoint rule).
fn cell_fraction(shape: &Shape, p: Vec2, l0: f64, h: f64) -> f64 {
    let corners = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]];
    let all_in = corners.iter().all(|c| shape.contains([p[0] + c[0] * l0, p[1] + c[1] * h]));
    let all_in =
        all_in && [[0.0, -0.5], [0.5, 0.0], [0.0, 0.5], [-0.5, 0.0]].iter().all(|c| shape.contains([p[0] + c[0] * l0, p[1] + c[1] * h]));
    if all_in {
        return 1.0;
    }
    let n = 16;
    let mut count = 0;
    for a in 0..n {
        for b in 0..n {
            let q = [p[0] + ((a as f64 + 0.5) / n as f64 - 0.5) * l0, p[1] + ((b as f64 + 0.5) / n as f64 - 0.5) * h];
            if shape.contains(q) {
                count += 1;
            }
        }
    }
    count as f64 / (n * n) as f64
}

/// Whether `q` lies directly behind `curve` (outside the body) within `depth`.
fn behind(shape: &Shape, curve: &Curve, q: Vec2, depth: f64, tol: f64) -> bool {
    if !curve.covers(q, tol) {
        return false;
    }
    let pr = curve.project(q);
    if pr.distance > depth + tol || pr.distance < tol {
        return false;
    }
    let b = shape.bbox().size();
    let h = 1e-7 * b[0].max(b[1]);
    match curve.outward_normal(shape, pr.s, h) {
        Some(n) => math::dot(math::sub(q, pr.point), n) > 0.0,
        None => false,
    }
}

/// The default lattice anchor: cell-centred in the bounding box, so that straight edges on the
/// box lie half a spacing from the nearest row and column, which makes them mirror lines of the
/// lattice. Rows of the hexagonal lattice are mirror lines only through their points, so with
/// a horizontal symmetry plane the hex lattice puts a row on the first such plane.
pub fn default_anchor(problem: &Problem) -> Vec2 {
    let l0 = problem.particles.spacing;
    let lattice = problem.particles.lattice;
    let h = row_spacing(lattice, l0);
    let bb = problem.geometry.bbox();
    let mut anchor = [bb.min[0] + 0.5 * l0, bb.min[1] + 0.5 * h];
    if lattice == Lattice::Hex {
        for bc in problem.boundary {
            if let (BoundaryKind::Symmetry, Some(Curve::Segment { a, b })) = (&bc.kind, bc.curve()) {
                if (a[1] - b[1]).abs() <= 1e-12 * (a[0] - b[0]).abs() {
                    anchor[1] = a[1];
                    break;
                }
            }
        }
    }
    anchor
}

/// The anchor with boundary-conforming layers: a lattice point on the bounding box's
/// lower-left corner, so that straight edges on the box are lattice rows and columns and the
/// conforming layers on them coincide with the lattice (on the hex lattice a horizontal
/// symmetry plane still takes a row, as in [`default_anchor`]).
pub fn conforming_anchor(problem: &Problem) -> Vec2 {
    let bb = problem.geometry.bbox();
    let d = default_anchor(problem);
    let y = if problem.particles.lattice == Lattice::Hex && d[1] != bb.min[1] + 0.5 * row_spacing(Lattice::Hex, problem.particles.spacing) {
        d[1]
    } else {
        bb.min[1]
    };
    [bb.min[0], y]
}

/// Generates the particle set of a problem.
pub fn generate(problem: &Problem) -> Result<ParticleSet> {
    let shape = &problem.geometry;
    let spec = &problem.particles;
    let l0 = spec.spacing;
    let lattice = spec.lattice;
    let h = row_spacing(lattice, l0);
    let thickness = problem.material.thickness;
    let depth = problem.kernel.radius.ceil() * l0;
    let tol = 1e-9 * l0;
    let bb = shape.bbox();
    // The lattice is periodic: move the anchor by whole periods next to the bounding box.
    let anchor = {
        let a = spec.anchor.unwrap_or_else(|| if spec.boundary_layers > 0 { conforming_anchor(problem) } else { default_anchor(problem) });
        let period_y = match lattice {
            Lattice::Square => l0,
            Lattice::Hex => 2.0 * h,
        };
        [bb.min[0] + (a[0] - bb.min[0]).rem_euclid(l0), bb.min[1] + (a[1] - bb.min[1]).rem_euclid(period_y)]
    };

    // Index range covering the bounding box grown by the ghost depth and one spacing.
    let margin = depth + 2.0 * l0;
    let i0 = ((bb.min[0] - margin - anchor[0]) / l0).floor() as i64 - 1;
    let i1 = ((bb.max[0] + margin - anchor[0]) / l0).ceil() as i64 + 1;
    let j0 = ((bb.min[1] - margin - anchor[1]) / h).floor() as i64 - 1;
    let j1 = ((bb.max[1] + margin - anchor[1]) / h).ceil() as i64 + 1;

    let mut position: Vec<Vec2> = Vec::new();
    let mut volume = Vec::new();
    let mut normal: Vec<Vec2> = Vec::new();
    let mut outside: Vec<Vec2> = Vec::new();
    let area = cell_area(lattice, l0);
    let layers = spec.boundary_layers as usize;
    // Boundary-conforming layers on the free and loaded boundary, then the lattice blended in.
    let conforming = (layers > 0).then(|| {
        let held = conforming::held_curves(problem.boundary);
        let pieces = conforming::free_pieces(shape, &held, tol);
        let (c, grid) = conforming::place(&pieces, &held, layers, l0, h, |q| shape.contains_eps(q, tol));
        (c, grid, pieces, held)
    });
    if let Some((c, ..)) = &conforming {
        position.extend_from_slice(&c.position);
        normal.extend_from_slice(&c.normal);
    }
    let n_conforming = position.len();
    for j in j0..=j1 {
        for i in i0..=i1 {
            let p = lattice_point(lattice, anchor, l0, i, j);
            if shape.contains(p) {
                if let Some((_, grid, pieces, held)) = &conforming {
                    if conforming::keeps_lattice_point(p, grid, pieces, held, layers, l0, h) {
                        position.push(p);
                        normal.push([0.0; 2]);
                    }
                    continue;
                }
                let f = cell_fraction(shape, p, l0, h);
                if f <= 0.0 {
                    continue;
                }
                position.push(p);
                normal.push([0.0; 2]);
                volume.push(area * f * thickness);
            } else {
                outside.push(p);
            }
        }
    }
    if position.is_empty() {
        return Err(Error::model("geometry", "no lattice point lies inside the geometry (is it empty, or thinner than the spacing?)"));
    }
    let n_body = position.len();

    // Jitter of interior lattice particles (more than one spacing from the boundary and, with
    // conforming layers, staying the minimum distance away from them).
    if spec.jitter > 0.0 {
        let mut rng = SplitMix64::new(spec.seed);
        for p in position[n_conforming..].iter_mut() {
            let dx = rng.symmetric() * spec.jitter * l0;
            let dy = rng.symmetric() * spec.jitter * l0;
            let deep = (0..8).all(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_4;
                shape.contains([p[0] + 1.01 * l0 * a.cos(), p[1] + 1.01 * l0 * a.sin()])
            });
            if deep {
                let q = [p[0] + dx, p[1] + dy];
                let clear =
                    conforming.as_ref().is_none_or(|(_, grid, ..)| grid.nearest(q).is_none_or(|(_, d)| d >= conforming::MIN_DISTANCE * l0));
                if shape.contains(q) && clear {
                    *p = q;
                }
            }
        }
    }
    // Volumes of a conforming set: its Voronoi cells clipped to the shape.
    if conforming.is_some() {
        let cells = voronoi::clipped_areas(&position, shape, l0).map_err(|g| {
            Error::model(
                "particles.boundary_layers",
                format!(
                    "the particle set has a gap near ({:.6}, {:.6}) m, more than {} spacings from particle {} at ({:.6}, {:.6}): \
                     the conforming layers and the lattice do not cover the body there (a sliver narrower than the layers?); \
                     use fewer boundary_layers or a finer spacing",
                    g.point[0], g.point[1], 2, g.particle, position[g.particle][0], position[g.particle][1]
                ),
            )
        })?;
        volume = cells.into_iter().map(|a| a * thickness).collect();
    }

    let n_bc = problem.boundary.len();
    let mut groups = vec![0u32; n_body];
    let mut kind = vec![Kind::Free; n_body];
    let mut partner: Vec<u32> = (0..n_body as u32).collect();
    let mut reflection = vec![IDENTITY; n_body];
    let mut roller = vec![[0.0; 2]; n_body];

    // Region conditions fix body particles; edge conditions collect ghosts.
    for (k, bc) in problem.boundary.iter().enumerate() {
        let bit = 1u32 << k;
        match (&bc.on, &bc.kind) {
            (Selection::Region(region), BoundaryKind::Clamp | BoundaryKind::Displacement(_)) => {
                let mut any = false;
                for (p, x) in position[..n_body].iter().enumerate() {
                    if region.contains(*x) {
                        kind[p] = Kind::Fixed;
                        groups[p] |= bit;
                        any = true;
                    }
                }
                if !any {
                    return Err(Error::model(
                        format!("boundary[{k}].region"),
                        format!("boundary condition `{}`: its region contains no particle", bc.name),
                    ));
                }
            }
            (Selection::Edge { curve, .. }, BoundaryKind::Traction(_)) => {
                let re = problem.kernel.radius * l0;
                for (p, x) in position[..n_body].iter().enumerate() {
                    if curve.covers(*x, tol) && curve.distance(*x) < re {
                        groups[p] |= bit;
                    }
                }
            }
            _ => {}
        }
    }
    // With conforming layers the lattice has points on straight ghost edges: they take the
    // edge's prescribed displacement (the first such edge at a corner).
    if conforming.is_some() {
        for (k, bc) in problem.boundary.iter().enumerate() {
            if !bc.makes_ghosts() {
                continue;
            }
            let curve = bc.curve().expect("edge condition");
            for p in n_conforming..n_body {
                if curve.covers(position[p], tol) && curve.distance(position[p]) <= tol {
                    if kind[p] == Kind::Free {
                        kind[p] = Kind::Fixed;
                    }
                    groups[p] |= 1u32 << k;
                }
            }
        }
    }
    let mut claimed: Vec<Option<usize>> = vec![None; outside.len()];
    for (k, bc) in problem.boundary.iter().enumerate() {
        if !bc.makes_ghosts() {
            continue;
        }
        let curve = bc.curve().expect("edge condition");
        let bit = 1u32 << k;
        let mut count = 0;
        for (oi, q) in outside.iter().enumerate() {
            if !behind(shape, curve, *q, depth, tol) {
                continue;
            }
            count += 1;
            // A point behind two edges (a corner) keeps the first edge's value.
            if let Some(existing) = claimed[oi] {
                groups[existing] |= bit;
                continue;
            }
            claimed[oi] = Some(position.len());
            position.push(*q);
            volume.push(area * thickness);
            groups.push(bit);
            kind.push(Kind::Fixed);
            partner.push(position.len() as u32 - 1);
            reflection.push(IDENTITY);
            roller.push([0.0, 0.0]);
            normal.push([0.0, 0.0]);
        }
        if count == 0 {
            return Err(Error::model(
                format!("boundary[{k}].edge"),
                format!("boundary condition `{}`: no lattice point lies behind its edge (is the edge on the outer boundary?)", bc.name),
            ));
        }
    }

    // Mirror particles behind symmetry planes.
    for (k, bc) in problem.boundary.iter().enumerate() {
        if !matches!(bc.kind, BoundaryKind::Symmetry) {
            continue;
        }
        let bit = 1u32 << k;
        let curve = bc.curve().expect("symmetry on an edge");
        let (a, b) = match curve {
            Curve::Segment { a, b } => (*a, *b),
            Curve::Arc { .. } => unreachable!("validated: symmetry planes are straight"),
        };
        let n = edge_normal(shape, curve);
        let s = math::reflection(n);
        let len = math::norm(math::sub(b, a));
        let t = math::scale(math::sub(b, a), 1.0 / len);
        let existing = position.len();
        let mut made = 0;
        for p in 0..existing {
            let x = position[p];
            let d = math::dot(math::sub(x, a), n); // < 0 inside
            let along = math::dot(math::sub(x, a), t);
            if along < -depth - tol || along > len + depth + tol {
                continue;
            }
            if d.abs() <= tol {
                if kind[p] == Kind::Free {
                    roller[p] = n;
                    groups[p] |= bit;
                }
                continue;
            }
            if d > 0.0 || -d > depth + tol {
                continue;
            }
            let m = math::sub(x, math::scale(n, 2.0 * d));
            let (src, refl) = if kind[p] == Kind::Mirror { (partner[p], math::mat_mul(&s, &reflection[p])) } else { (p as u32, s) };
            if kind[p] == Kind::Free && -d < depth + tol {
                groups[p] |= bit;
            }
            position.push(m);
            volume.push(volume[p]);
            groups.push(bit);
            kind.push(Kind::Mirror);
            partner.push(src);
            reflection.push(refl);
            roller.push([0.0, 0.0]);
            normal.push(math::mat_vec(&s, normal[p]));
            made += 1;
        }
        if made == 0 {
            return Err(Error::model(
                format!("boundary[{k}].edge"),
                format!("symmetry condition `{}`: no particle lies within reach of its plane", bc.name),
            ));
        }
    }

    // Named particle groups (bits after the boundary conditions).
    for (g, group) in spec.groups.iter().enumerate() {
        let bit = 1u32 << (n_bc + g);
        let mut any = false;
        for p in 0..n_body {
            if group.region.contains(position[p]) {
                groups[p] |= bit;
                any = true;
            }
        }
        if !any {
            return Err(Error::model(
                format!("particles.groups[{g}].region"),
                format!("particle group `{}`: its region contains no particle", group.name),
            ));
        }
    }

    Ok(ParticleSet {
        position,
        volume,
        groups,
        group_names: problem.group_names(),
        kind,
        partner,
        reflection,
        roller,
        normal,
        spacing: l0,
        lattice,
    })
}
