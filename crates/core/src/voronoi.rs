//! Particle volumes from a Voronoi partition clipped to the geometry (issue 7, item 1).
//!
//! The cell of body particle $i$ is $C_i = \{\mathbf{y} : |\mathbf{y} - \mathbf{x}_i| \le |\mathbf{y} - \mathbf{x}_j|\ \forall j\}$,
//! built by clipping a box of half-width $2 l_0$ with the bisectors of the neighbours within
//! $6 l_0$, and its volume is $V_i = b\,|C_i \cap \Omega|$ ($b$ the thickness). The area of the
//! intersection is exact, by Green's theorem,
//! $$ |C_i\cap\Omega| = \tfrac12 \oint_{\partial(C_i\cap\Omega)} (x\,dy - y\,dx), $$
//! the boundary being the parts of the cell's edges inside $\Omega$ and the parts of
//! $\Omega$'s boundary pieces inside the cell (segments and circular arcs integrate in closed
//! form). The cells tile the plane, so the volumes sum to $b\,|\Omega|$ to round-off.

use rayon::prelude::*;

use crate::geometry::{Curve, Piece, Shape};
use crate::math::{self, Vec2};
use crate::neighbors::find_neighbors;

/// Half-width of the starting box of a cell, in spacings: a point of the body farther than
/// this from every particle (along x or y) is a gap.
const BOX: f64 = 2.0;

/// A convex polygon, counter-clockwise.
pub type Polygon = Vec<Vec2>;

/// Clips the convex polygon to the half-plane $(\mathbf{y} - \mathbf{m})\cdot\mathbf{d} \le 0$.
/// `tags[k]` names what made the edge from vertex `k` to `k + 1`; the edge along the cut line
/// gets `tag`.
fn clip<T: Copy>(poly: &Polygon, tags: &[T], m: Vec2, d: Vec2, tag: T) -> (Polygon, Vec<T>) {
    let mut out = Vec::with_capacity(poly.len() + 1);
    let mut out_tags = Vec::with_capacity(poly.len() + 1);
    let n = poly.len();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let (fa, fb) = (math::dot(math::sub(a, m), d), math::dot(math::sub(b, m), d));
        if fa <= 0.0 {
            out.push(a);
            // From a vertex on the cut line the kept boundary runs along it when b is cut off.
            out_tags.push(if fa == 0.0 && fb > 0.0 { tag } else { tags[k] });
        }
        if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
            let t = fa / (fa - fb);
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            out_tags.push(if fa < 0.0 { tag } else { tags[k] });
        }
    }
    (out, out_tags)
}

/// Area of a simple polygon (positive counter-clockwise).
pub fn polygon_area(poly: &[Vec2]) -> f64 {
    let n = poly.len();
    0.5 * (0..n).map(|k| poly[k][0] * poly[(k + 1) % n][1] - poly[k][1] * poly[(k + 1) % n][0]).sum::<f64>()
}

/// The Voronoi cell of `x[i]` among `x[j]`, `j` in `near` (which must hold every particle
/// within twice the cell's radius), inside the box of half-width `half` around `x[i]`.
pub fn cell(x: &[Vec2], i: usize, near: &[u32], half: f64) -> Polygon {
    cell_tagged(x, i, near, half).0
}

/// [`cell`] with the generator across every edge: `tags[k]` is `Some(j)` when the edge from
/// vertex `k` to `k + 1` lies on the bisector of `x[i]` and `x[j]`, `None` on the starting box.
pub fn cell_tagged(x: &[Vec2], i: usize, near: &[u32], half: f64) -> (Polygon, Vec<Option<u32>>) {
    let c = x[i];
    let mut poly = vec![[c[0] - half, c[1] - half], [c[0] + half, c[1] - half], [c[0] + half, c[1] + half], [c[0] - half, c[1] + half]];
    let mut tags = vec![None; 4];
    let mut order: Vec<(f64, usize)> = near.iter().map(|&j| (math::norm(math::sub(x[j as usize], c)), j as usize)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (dist, j) in order {
        let radius = poly.iter().map(|v| math::norm(math::sub(*v, c))).fold(0.0, f64::max);
        if dist > 2.0 * radius {
            break;
        }
        let d = math::sub(x[j], c);
        let m = math::scale(math::add(x[j], c), 0.5);
        (poly, tags) = clip(&poly, &tags, m, d, Some(j as u32));
    }
    (poly, tags)
}

/// Which curve a [`SubCurve`] runs along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Edge `k` of the polygon (from vertex `k` to `k + 1`).
    Edge(usize),
    /// Boundary piece `k` (of the `pieces` passed to [`clipped_boundary`]).
    Piece(usize),
}

/// An oriented part of $\partial(P \cap \Omega)$: arc lengths `s0 < s1` along an edge of $P$
/// (in its direction) or along a boundary piece (in its traversal direction). Both run
/// counter-clockwise around $P \cap \Omega$ (the region on their left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubCurve {
    pub side: Side,
    pub s0: f64,
    pub s1: f64,
}

/// The boundary of $P \cap \Omega$ for a convex counter-clockwise polygon $P$, appended to
/// `out`: the parts of $P$'s edges inside $\Omega$ (edges first, in order), then the parts of
/// the boundary pieces strictly inside $P$ (pieces in order). $\Omega$ is given by `inside`
/// (membership, tested $\varepsilon$ = `eps` off the edges' sub-segments) and `pieces` (its
/// boundary, each traversed with $\Omega$ on its left); sub-curves shorter than $10^{-3}\varepsilon$
/// are dropped.
pub fn clipped_boundary(poly: &Polygon, inside: impl Fn(Vec2) -> bool, pieces: &[Piece], eps: f64, out: &mut Vec<SubCurve>) {
    let n = poly.len();
    let tol = 1e-3 * eps;
    // The cell's edges inside the shape.
    let mut s = Vec::new();
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let edge = Curve::Segment { a, b };
        let l = edge.length();
        if l <= tol {
            continue;
        }
        s.clear();
        s.extend([0.0, l]);
        for p in pieces {
            crate::geometry::crossings(&edge, &p.curve, tol, &mut s);
        }
        s.sort_by(f64::total_cmp);
        let inward = [-(b[1] - a[1]) / l, (b[0] - a[0]) / l];
        for w in s.windows(2) {
            if w[1] - w[0] <= tol {
                continue;
            }
            let m = edge.point_at(0.5 * (w[0] + w[1]));
            if inside([m[0] + eps * inward[0], m[1] + eps * inward[1]]) {
                out.push(SubCurve { side: Side::Edge(k), s0: w[0], s1: w[1] });
            }
        }
    }
    // The shape's boundary inside the cell.
    let strictly_inside = |m: Vec2| {
        (0..n).all(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let d = math::sub(b, a);
            let l = math::norm(d);
            l <= tol || (d[0] * (m[1] - a[1]) - d[1] * (m[0] - a[0])) / l > eps
        })
    };
    for (kp, p) in pieces.iter().enumerate() {
        let l = p.length();
        s.clear();
        s.extend([0.0, l]);
        for k in 0..n {
            p.crossings(&Curve::Segment { a: poly[k], b: poly[(k + 1) % n] }, tol, &mut s);
        }
        s.sort_by(f64::total_cmp);
        for w in s.windows(2) {
            if w[1] - w[0] <= tol {
                continue;
            }
            if strictly_inside(p.point_at(0.5 * (w[0] + w[1]))) {
                out.push(SubCurve { side: Side::Piece(kp), s0: w[0], s1: w[1] });
            }
        }
    }
}

/// $|P \cap \Omega|$ for a convex counter-clockwise polygon $P$ (m², exact up to round-off).
/// `pieces` are the shape's [`Shape::boundary_pieces`]; `eps` (m) is the tolerance of the
/// inside tests (about 1e-9 of the spacing).
pub fn clipped_area(poly: &Polygon, shape: &Shape, pieces: &[Piece], eps: f64) -> f64 {
    let mut sub = Vec::new();
    clipped_boundary(poly, |p| shape.contains(p), pieces, eps, &mut sub);
    let n = poly.len();
    let twice: f64 = sub.iter().fold(0.0, |twice, c| {
        twice
            + match c.side {
                Side::Edge(k) => {
                    let edge = Curve::Segment { a: poly[k], b: poly[(k + 1) % n] };
                    let (p, q) = (edge.point_at(c.s0), edge.point_at(c.s1));
                    p[0] * q[1] - p[1] * q[0]
                }
                Side::Piece(k) => pieces[k].green(c.s0, c.s1),
            }
    });
    0.5 * twice
}

/// A point of the body that no particle's cell reaches (a gap in the particle set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// The particle whose cell reaches its starting box there.
    pub particle: usize,
    pub point: Vec2,
}

/// The clipped Voronoi areas $|C_i \cap \Omega|$ (m²) of the points `x` (all inside the
/// shape), spacing `l0`. A cell that still touches its starting box inside the shape means a
/// hole in the particle set more than $2 l_0$ across: an error naming it.
pub fn clipped_areas(x: &[Vec2], shape: &Shape, l0: f64) -> Result<Vec<f64>, Gap> {
    let pieces = shape.boundary_pieces();
    let half = BOX * l0;
    let (offsets, index) = find_neighbors(x, 3.0 * half);
    let eps = 1e-9 * l0;
    let dist_to_boundary = |c: Vec2| pieces.iter().map(|p| p.curve.distance(c)).fold(f64::INFINITY, f64::min);
    (0..x.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| {
            let near = &index[offsets[i] as usize..offsets[i + 1] as usize];
            let poly = cell(x, i, near, half);
            let c = x[i];
            let radius = poly.iter().map(|v| math::norm(math::sub(*v, c))).fold(0.0, f64::max);
            for v in &poly {
                let on_box = (v[0] - c[0]).abs().max((v[1] - c[1]).abs()) >= half * (1.0 - 1e-9);
                if on_box && shape.contains(*v) {
                    return Err(Gap { particle: i, point: *v });
                }
            }
            if dist_to_boundary(c) > radius + eps {
                Ok(polygon_area(&poly))
            } else {
                Ok(clipped_area(&poly, shape, &pieces, eps))
            }
        })
        .collect()
}
