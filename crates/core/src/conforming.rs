//! Boundary-conforming particles (issue 7, item 1; `particles.boundary_layers`).
//!
//! Layer 0 lies on the boundary pieces themselves (segments and circular arcs of the free and
//! loaded boundary, [`crate::geometry::Shape::boundary_pieces`]), sampled at the spacing
//! nearest to $l_0$ that divides each piece, each particle with its outward normal. Layers
//! $k = 1, \dots, L-1$ lie on the offset curves at depth $k\,h$ ($h$ the lattice's row
//! spacing; an arc of radius $r$ offsets to $r \mp k h$), sampled the same way. Points are
//! accepted layer by layer, outer first, and a point nearer than $d_{\min} = 0.6\,l_0$ to one
//! already accepted is dropped (two pieces' end points at a corner merge into one particle
//! whose normal is the mean of theirs). The interior lattice keeps the points at least
//! $d_{\min}$ from every conforming particle and at least $(L-1)h + d_{\min}$ from the
//! conforming pieces, so no two particles are nearer than $d_{\min}$ and the layers blend
//! into the lattice without a gap wider than about $1.6\,l_0$.
//!
//! Clamped and displaced edges keep the lattice (their ghost layers need it) and symmetry
//! planes keep their mirrors: conforming points within $d_{\min}$ of a ghost edge are
//! dropped, and those within $d_{\min}/2$ of a symmetry plane but not on it (their mirror
//! image would be too near).

use std::collections::HashMap;

use crate::boundary::{BoundaryCondition, BoundaryKind};
use crate::geometry::{Curve, Piece, Shape};
use crate::math::{self, Vec2};

/// The smallest distance between two particles, in spacings.
pub const MIN_DISTANCE: f64 = 0.6;

/// A curve whose field ghosts or mirrors carry: conforming particles keep away from it.
#[derive(Debug, Clone, Copy)]
pub struct Held {
    pub curve: Curve,
    /// A symmetry plane (particles on it are allowed), else a ghost edge.
    pub symmetry: bool,
}

/// The conforming particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Conforming {
    pub position: Vec<Vec2>,
    /// The outward unit normal of layer-0 particles, `[0, 0]` for deeper layers.
    pub normal: Vec<Vec2>,
}

/// A uniform bucket grid of points (cell size `cell`), for nearest-distance queries.
#[derive(Debug, Clone)]
pub struct PointGrid {
    cell: f64,
    buckets: HashMap<(i64, i64), Vec<usize>>,
    points: Vec<Vec2>,
}

impl PointGrid {
    pub fn new(cell: f64) -> Self {
        PointGrid { cell, buckets: HashMap::new(), points: Vec::new() }
    }
    fn key(&self, p: Vec2) -> (i64, i64) {
        ((p[0] / self.cell).floor() as i64, (p[1] / self.cell).floor() as i64)
    }
    pub fn insert(&mut self, p: Vec2) -> usize {
        let k = self.key(p);
        self.points.push(p);
        let i = self.points.len() - 1;
        self.buckets.entry(k).or_default().push(i);
        i
    }
    /// The nearest point within `cell` of `p`, with its distance.
    pub fn nearest(&self, p: Vec2) -> Option<(usize, f64)> {
        let (cx, cy) = self.key(p);
        let mut best: Option<(usize, f64)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &i in self.buckets.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    let d = math::norm(math::sub(self.points[i], p));
                    if d <= self.cell && best.is_none_or(|b| d < b.1) {
                        best = Some((i, d));
                    }
                }
            }
        }
        best
    }
}

/// The offset of a piece at depth `d` into the body (`None` when an arc shrinks away), as a
/// point-and-normal sampler over the fraction `f ∈ [0, 1]` and its length.
fn offset(piece: &Piece, d: f64, l0: f64) -> Option<(f64, impl Fn(f64) -> (Vec2, Vec2) + '_)> {
    let l = piece.length();
    let length = match piece.curve {
        Curve::Segment { .. } => l,
        Curve::Arc { radius, start, end, .. } => {
            // The body is on the centre side of a counter-clockwise traversal.
            let r = if piece.reversed { radius + d } else { radius - d };
            if r < 0.5 * l0 {
                return None;
            }
            r * (end - start)
        }
    };
    Some((length, move |f: f64| {
        let s = f * l;
        let n = piece.outward_normal(s);
        (math::sub(piece.point_at(s), math::scale(n, d)), n)
    }))
}

/// Places the conforming particles of `pieces` (the free and loaded boundary): `layers`
/// layers `step` apart, spacing about `l0`; `inside` tells whether a point is in the body.
/// Returns them with the grid of their positions (for [`keeps_lattice_point`]).
pub fn place(pieces: &[Piece], held: &[Held], layers: usize, l0: f64, step: f64, inside: impl Fn(Vec2) -> bool) -> (Conforming, PointGrid) {
    let dmin = MIN_DISTANCE * l0;
    let merge = 1e-6 * l0;
    let mut grid = PointGrid::new(l0);
    let mut out = Conforming::default();
    // On a symmetry plane means within the tolerance the mirror generation uses for rollers.
    let on_plane = 1e-9 * l0;
    let near_held = |q: Vec2| {
        held.iter().any(|h| {
            let d = h.curve.distance(q);
            if h.symmetry {
                d > on_plane && d < 0.5 * dmin
            } else {
                d < dmin
            }
        })
    };
    for k in 0..layers {
        let depth = k as f64 * step;
        for piece in pieces {
            let Some((length, at)) = offset(piece, depth, l0) else { continue };
            let closed = matches!(piece.curve, Curve::Arc { start, end, .. } if end - start >= 2.0 * std::f64::consts::PI - 1e-12);
            let n = ((length / l0).round() as usize).max(1);
            let count = if closed { n } else { n + 1 };
            for j in 0..count {
                let (q, normal) = at(j as f64 / n as f64);
                if !inside(q) || near_held(q) {
                    continue;
                }
                match grid.nearest(q) {
                    Some((i, d)) if d <= merge => {
                        if k == 0 {
                            out.normal[i] = math::add(out.normal[i], normal);
                        }
                    }
                    Some((_, d)) if d < dmin => {}
                    _ => {
                        grid.insert(q);
                        out.position.push(q);
                        out.normal.push(if k == 0 { normal } else { [0.0; 2] });
                    }
                }
            }
        }
    }
    for n in out.normal.iter_mut() {
        let l = math::norm(*n);
        if l > 0.0 {
            *n = math::scale(*n, 1.0 / l);
        }
    }
    (out, grid)
}

/// Whether the interior lattice keeps point `q`: at least $d_{\min}$ from every conforming
/// particle (`grid`) and $(L-1)h + d_{\min}$ from the conforming pieces, or within $d_{\min}$
/// of a ghost edge (the lattice carries those edges).
pub fn keeps_lattice_point(q: Vec2, grid: &PointGrid, pieces: &[Piece], held: &[Held], layers: usize, l0: f64, step: f64) -> bool {
    let dmin = MIN_DISTANCE * l0;
    if grid.nearest(q).is_some_and(|(_, d)| d < dmin) {
        return false;
    }
    if held.iter().any(|h| !h.symmetry && h.curve.distance(q) < dmin) {
        return true;
    }
    let reach = (layers as f64 - 1.0) * step + dmin;
    pieces.iter().all(|p| p.curve.distance(q) >= reach)
}

/// The curves whose fields ghosts (clamp, displacement) or mirrors (symmetry) carry.
pub fn held_curves(conditions: &[BoundaryCondition]) -> Vec<Held> {
    conditions
        .iter()
        .filter(|bc| bc.makes_ghosts() || matches!(bc.kind, BoundaryKind::Symmetry))
        .filter_map(|bc| bc.curve().map(|c| Held { curve: *c, symmetry: matches!(bc.kind, BoundaryKind::Symmetry) }))
        .collect()
}

/// The free and loaded boundary: the shape's boundary pieces that do not run along a held curve.
pub fn free_pieces(shape: &Shape, held: &[Held], tol: f64) -> Vec<Piece> {
    shape
        .boundary_pieces()
        .into_iter()
        .filter(|p| {
            let s = 0.5 * p.length();
            let (m, t) = (p.point_at(s), p.tangent_at(s));
            !held.iter().any(|h| h.curve.runs_along(m, t, tol))
        })
        .collect()
}

/// Whether the body's boundary has a circular arc anywhere (a hole, fillet, notch or bore).
pub fn has_curved_boundary(shape: &Shape) -> bool {
    // Without a circle in the tree no piece is an arc (and the pieces of a large polygon are
    // not cheap, issue 15).
    fn has_circle(s: &Shape) -> bool {
        match s {
            Shape::Circle { .. } => true,
            Shape::Rectangle { .. } | Shape::Polygon { .. } => false,
            Shape::Union(parts) => parts.iter().any(has_circle),
            Shape::Difference { base, minus } => has_circle(base) || minus.iter().any(has_circle),
        }
    }
    has_circle(shape) && shape.boundary_pieces().iter().any(|p| matches!(p.curve, Curve::Arc { .. }))
}

/// Whether the free and loaded boundary has a circular arc (a hole, fillet or notch).
pub fn has_curved_free_boundary(shape: &Shape, conditions: &[BoundaryCondition], spacing: f64) -> bool {
    let held = held_curves(conditions);
    let tol = 1e-9 * spacing;
    free_pieces(shape, &held, tol).iter().any(|p| matches!(p.curve, Curve::Arc { .. }))
}
