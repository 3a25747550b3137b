//! Quadrature on the clipped Voronoi cells of the body particles (the sub-cell Galerkin
//! schemes, issue 13).
//!
//! The cell of body particle $i$ is its Voronoi cell among the body particles only (mirror and
//! fixed particles are no generators),
//! $C_i = \{\mathbf{y} : |\mathbf{y} - \mathbf{x}_i| \le |\mathbf{y} - \mathbf{x}_j|\ \forall j \text{ free}\}$
//! ([`crate::voronoi::cell_tagged`]), clipped to the *polygonal* domain $\Omega_h$: $\Omega$
//! with every circular boundary piece replaced by the polyline of
//! $n_k = \max(\lceil L_k / c \rceil, \lceil 2\Delta\theta_k / \pi \rceil)$ chords between points
//! uniform in angle over the whole piece ($L_k$ its length, $\Delta\theta_k$ its angle, $c$ the
//! largest chord), vertices on the arc ([`polygonal_boundary`]). A point is in $\Omega_h$ when it
//! is in $\Omega$, except in the circular segments between the chords and their arcs (in
//! $\Omega_h$ exactly when the body lies outside the circle), and the cells' edges are cut where
//! they cross the chords. The subdivision belongs to the piece, not to a cell, so the
//! cells $\Omega_i = C_i \cap \Omega_h$ tile $\Omega_h$ without gaps or overlaps:
//! $\sum_i |\Omega_i| = |\Omega_h|$ to round-off, and $|\Omega_h| - |\Omega| = O(c^2)$.
//!
//! $\partial\Omega_i$ is a set of oriented straight sub-edges $\mathbf{a}\to\mathbf{b}$
//! ($\Omega_i$ on their left, [`crate::voronoi::clipped_boundary`]), each a part of the
//! bisector of $\mathbf{x}_i$ and a body particle $\mathbf{x}_j$ ([`Across::Cell`]) or of a
//! chord of boundary piece $k$ ([`Across::Boundary`]).
//!
//! **Volume points.** The signed fan of triangles $T = (\mathbf{x}_i, \mathbf{a}, \mathbf{b})$
//! over the sub-edges, with signed areas
//! $|T| = \tfrac12 (\mathbf{a} - \mathbf{x}_i) \times (\mathbf{b} - \mathbf{x}_i)$, covers
//! $\Omega_i$ once (in the sense of the winding number, so also when $\Omega_i$ is not
//! star-shaped with respect to $\mathbf{x}_i$, or $\mathbf{x}_i \notin \Omega_i$). Per triangle
//! the three points of barycentric coordinates $(\tfrac23, \tfrac16, \tfrac16)$ and
//! permutations, weights $|T|/3$:
//! $$ \int_{\Omega_i} f\,dA \approx \sum_{q \in i} w_q f(\mathbf{x}_q), $$
//! exact for polynomials of degree 2. Triangles with $|T| < 10^{-14} l_0^2$ are skipped. (A
//! particle on a convex arc lies outside $\Omega_h$ unless it is a chord vertex; the signed fan
//! still integrates over $\Omega_i$.)
//!
//! **Edge points.** Two Gauss points per sub-edge, $\mathbf{x}_e = \mathbf{a} + t(\mathbf{b} -
//! \mathbf{a})$ with $t = \tfrac12 \mp \tfrac{1}{2\sqrt3}$, weights
//! $w_e = \tfrac12 |\mathbf{b} - \mathbf{a}|$ and the outward unit normal
//! $\mathbf{n} = (b_y - a_y, -(b_x - a_x)) / |\mathbf{b} - \mathbf{a}|$:
//! $$ \oint_{\partial\Omega_i} g\,ds \approx \sum_{e \in i} w_e\, g(\mathbf{x}_e), $$
//! exact for polynomials of degree 3 along each sub-edge. Together the two rules satisfy the
//! divergence theorem $\sum_q w_q\, \partial_c m(\mathbf{x}_q) = \sum_e w_e\, m(\mathbf{x}_e)\, n_{c,e}$
//! exactly for every polynomial $m$ of degree $\le 3$ (then $\partial_c m$ has degree 2).
//!
//! An interior sub-edge of cell $i$ across from $j$ is the same segment as the sub-edge of cell
//! $j$ across from $i$, traversed the other way: the same points and weights, opposite normals.

use rayon::prelude::*;

use crate::geometry::{Curve, Piece, Shape};
use crate::math::{self, Vec2};
use crate::neighbors::find_neighbors;
use crate::particles::{Kind, ParticleSet};
use crate::voronoi::{cell_tagged, clipped_boundary, Gap, Polygon, Side};

/// Half-width of the starting box of a cell, in spacings (as [`crate::voronoi`]).
const BOX: f64 = 2.0;

/// At most this many chords per boundary piece (a guard against a vanishing `chord`).
const MAX_CHORDS: f64 = 1e6;

/// What lies across an edge point of a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Across {
    /// The cell of another body particle (index into the ParticleSet).
    Cell(u32),
    /// The domain boundary: index into `shape.boundary_pieces()`.
    Boundary(u32),
}

/// A quadrature point on the boundary of a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgePoint {
    /// Position (m).
    pub x: Vec2,
    /// Length weight (m): Gauss weight × sub-edge length.
    pub w: f64,
    /// Outward unit normal of the cell (for arcs: of the chord).
    pub n: Vec2,
    pub across: Across,
}

/// Volume and edge quadrature of every body particle's clipped cell.
#[derive(Debug, Clone, Default)]
pub struct Cells {
    /// Volume points of particle i: `qx[q_start[i]..q_start[i+1]]` (len = `particles.len() + 1`; empty ranges for non-body particles).
    pub q_start: Vec<usize>,
    pub qx: Vec<Vec2>,
    /// Area weights (m², thickness NOT included), signed (fan triangles may be negative).
    pub qw: Vec<f64>,
    /// Edge points of particle i: `edges[e_start[i]..e_start[i+1]]`.
    pub e_start: Vec<usize>,
    pub edges: Vec<EdgePoint>,
}

impl Cells {
    /// Indices into `qx`, `qw` of the volume points of particle `i`.
    pub fn volume_points(&self, i: usize) -> std::ops::Range<usize> {
        self.q_start[i]..self.q_start[i + 1]
    }
    /// Indices into `edges` of the edge points of particle `i`.
    pub fn edge_points(&self, i: usize) -> std::ops::Range<usize> {
        self.e_start[i]..self.e_start[i + 1]
    }
    /// Σ of the cell's area weights (m²).
    pub fn area(&self, i: usize) -> f64 {
        self.qw[self.volume_points(i)].iter().sum()
    }
}

/// A straight piece of the polygonal domain's boundary, traversed with the domain on its left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord {
    pub a: Vec2,
    pub b: Vec2,
    /// The boundary piece it replaces (index into `shape.boundary_pieces()`).
    pub piece: u32,
}

/// A circular boundary piece and its chords, for the membership test of the polygonal domain.
struct Polyline {
    center: Vec2,
    radius: f64,
    /// Start angle and angle per chord (rad), in the curve's counter-clockwise parametrisation.
    start: f64,
    step: f64,
    /// Vertices in the curve's parametrisation (`n + 1` of them).
    vertex: Vec<Vec2>,
    /// Whether the whole circle (the chords wrap around).
    full: bool,
    /// Whether the piece is traversed clockwise (the body outside the circle).
    reversed: bool,
}

impl Polyline {
    /// Membership in $\Omega_h$ of a point in the circular segment between one of the chords
    /// and the arc (`None` elsewhere): inside exactly when the body lies outside the circle.
    fn lens(&self, y: Vec2) -> Option<bool> {
        let v = math::sub(y, self.center);
        if math::norm(v) > self.radius {
            return None;
        }
        let n = self.vertex.len() - 1;
        let t = (v[1].atan2(v[0]) - self.start).rem_euclid(2.0 * std::f64::consts::PI);
        let m = (t / self.step).floor() as i64;
        for k in [m - 1, m, m + 1] {
            let k = if self.full {
                k.rem_euclid(n as i64) as usize
            } else if k < 0 || k >= n as i64 {
                continue;
            } else {
                k as usize
            };
            let (a, b) = (self.vertex[k], self.vertex[k + 1]);
            let d = math::sub(b, a);
            // The arc bulges to the right of the counter-clockwise chord.
            if d[0] * (y[1] - a[1]) - d[1] * (y[0] - a[0]) < 0.0 {
                return Some(self.reversed);
            }
        }
        None
    }
}

/// Number of chords of a piece: at most `chord` long, at most a quarter turn each.
fn chord_count(piece: &Piece, chord: f64) -> usize {
    match piece.curve {
        Curve::Segment { .. } => 1,
        Curve::Arc { start, end, .. } => {
            let by_length = (piece.length() / chord).ceil();
            let by_angle = ((end - start) / std::f64::consts::FRAC_PI_2).ceil();
            by_length.max(by_angle).clamp(1.0, MAX_CHORDS) as usize
        }
    }
}

/// The boundary of the polygonal domain $\Omega_h$: every segment piece as it is, every arc
/// piece as the polyline through points uniform in angle over the whole piece (on the arc),
/// chords at most `chord` (m) long and at most a quarter turn; in the order of the pieces and
/// along their traversal. $|\Omega_h| = \tfrac12 \sum (a_x b_y - a_y b_x)$ over the chords.
pub fn polygonal_boundary(pieces: &[Piece], chord: f64) -> Vec<Chord> {
    let mut out = Vec::new();
    for (k, p) in pieces.iter().enumerate() {
        match p.curve {
            Curve::Segment { .. } => out.push(Chord { a: p.point_at(0.0), b: p.point_at(p.length()), piece: k as u32 }),
            Curve::Arc { .. } => {
                let v = arc_vertices(&p.curve, chord_count(p, chord));
                let n = v.len() - 1;
                for m in 0..n {
                    let (a, b) = if p.reversed { (v[n - m], v[n - m - 1]) } else { (v[m], v[m + 1]) };
                    out.push(Chord { a, b, piece: k as u32 });
                }
            }
        }
    }
    out
}

/// `n + 1` points of an arc uniform in angle, in its counter-clockwise parametrisation.
fn arc_vertices(c: &Curve, n: usize) -> Vec<Vec2> {
    let l = c.length();
    (0..=n).map(|m| c.point_at(l * m as f64 / n as f64)).collect()
}

/// An oriented straight sub-edge of a cell's boundary, the cell on its left.
struct SubEdge {
    a: Vec2,
    b: Vec2,
    across: Across,
}

/// One cell's points.
struct CellPoints {
    qx: Vec<Vec2>,
    qw: Vec<f64>,
    edges: Vec<EdgePoint>,
}

/// The fan and edge quadrature of the cell of `c` with the boundary `sub`.
fn quadrature(c: Vec2, sub: &[SubEdge], l0: f64) -> CellPoints {
    const BARY: [[f64; 3]; 3] = [[2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0], [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0]];
    let g = 0.5 / 3f64.sqrt();
    let mut out = CellPoints {
        qx: Vec::with_capacity(3 * sub.len()),
        qw: Vec::with_capacity(3 * sub.len()),
        edges: Vec::with_capacity(2 * sub.len()),
    };
    for e in sub {
        let (a, b) = (e.a, e.b);
        let area = 0.5 * ((a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0]));
        if area.abs() >= 1e-14 * l0 * l0 {
            for l in BARY {
                out.qx.push([l[0] * c[0] + l[1] * a[0] + l[2] * b[0], l[0] * c[1] + l[1] * a[1] + l[2] * b[1]]);
                out.qw.push(area / 3.0);
            }
        }
        let d = math::sub(b, a);
        let len = math::norm(d);
        let n = [d[1] / len, -d[0] / len];
        for t in [0.5 - g, 0.5 + g] {
            out.edges.push(EdgePoint { x: [a[0] + t * d[0], a[1] + t * d[1]], w: 0.5 * len, n, across: e.across });
        }
    }
    out
}

/// The volume and edge quadrature of the clipped Voronoi cell of every body particle
/// (module docs). `chord` (m): the largest chord of the polygonal arcs (the scheme passes
/// $l_0/4$; at most $10^6$ chords per piece). A cell that still reaches its starting box
/// (half-width $2 l_0$) inside the domain is a hole in the particle set: an error naming the
/// particle (index into `particles`) and the point. Deterministic whatever the number of
/// threads.
pub fn build(particles: &ParticleSet, shape: &Shape, chord: f64) -> Result<Cells, Gap> {
    let l0 = particles.spacing;
    let body: Vec<usize> = (0..particles.len()).filter(|&p| particles.kind[p] == Kind::Free).collect();
    let x: Vec<Vec2> = body.iter().map(|&p| particles.position[p]).collect();
    let pieces = shape.boundary_pieces();
    let chords = polygonal_boundary(&pieces, chord);
    let arcs: Vec<Polyline> = pieces
        .iter()
        .filter_map(|p| match p.curve {
            Curve::Arc { center, radius, start, end } => {
                let n = chord_count(p, chord);
                Some(Polyline {
                    center,
                    radius,
                    start,
                    step: (end - start) / n as f64,
                    vertex: arc_vertices(&p.curve, n),
                    full: end - start >= 2.0 * std::f64::consts::PI * (1.0 - 1e-12),
                    reversed: p.reversed,
                })
            }
            Curve::Segment { .. } => None,
        })
        .collect();
    // Largest distance of the polygonal domain's boundary from Ω's (the largest sagitta).
    let sagitta = arcs.iter().map(|a| a.radius * (1.0 - (0.5 * a.step).cos())).fold(0.0, f64::max);
    let inside_h = |y: Vec2| arcs.iter().find_map(|a| a.lens(y)).unwrap_or_else(|| shape.contains(y));
    let half = BOX * l0;
    let eps = 1e-9 * l0;
    let tol = 1e-3 * eps;
    let (offsets, index) = if x.is_empty() { (vec![0], Vec::new()) } else { find_neighbors(&x, 3.0 * half) };
    let dist_to_boundary = |c: Vec2| pieces.iter().map(|p| p.curve.distance(c)).fold(f64::INFINITY, f64::min);

    let per_cell: Vec<Result<CellPoints, Gap>> = (0..x.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|b| {
            let near = &index[offsets[b] as usize..offsets[b + 1] as usize];
            let (poly, tags) = cell_tagged(&x, b, near, half);
            let c = x[b];
            let gap = |point: Vec2| Gap { particle: body[b], point };
            let radius = poly.iter().map(|v| math::norm(math::sub(*v, c))).fold(0.0, f64::max);
            for v in &poly {
                let on_box = (v[0] - c[0]).abs().max((v[1] - c[1]).abs()) >= half * (1.0 - 1e-9);
                if on_box && shape.contains(*v) {
                    return Err(gap(*v));
                }
            }
            let across_edge = |k: usize, a: Vec2, b: Vec2| match tags[k] {
                Some(j) => Ok(Across::Cell(body[j as usize] as u32)),
                None => Err(gap(math::scale(math::add(a, b), 0.5))),
            };
            let n = poly.len();
            let mut sub = Vec::with_capacity(n + 4);
            if dist_to_boundary(c) > radius + sagitta + eps {
                // The whole cell lies inside Ω_h.
                for k in 0..n {
                    let (a, b) = (poly[k], poly[(k + 1) % n]);
                    if math::norm(math::sub(b, a)) > tol {
                        sub.push(SubEdge { a, b, across: across_edge(k, a, b)? });
                    }
                }
            } else {
                let local = near_chords(&poly, &chords, eps);
                let local_pieces: Vec<Piece> =
                    local.iter().map(|ch| Piece { curve: Curve::Segment { a: ch.a, b: ch.b }, reversed: false }).collect();
                let mut curves = Vec::new();
                clipped_boundary(&poly, inside_h, &local_pieces, eps, &mut curves);
                for s in curves {
                    match s.side {
                        Side::Edge(k) => {
                            let edge = Curve::Segment { a: poly[k], b: poly[(k + 1) % n] };
                            let (a, b) = (edge.point_at(s.s0), edge.point_at(s.s1));
                            sub.push(SubEdge { a, b, across: across_edge(k, a, b)? });
                        }
                        Side::Piece(m) => {
                            let p = &local_pieces[m];
                            sub.push(SubEdge { a: p.point_at(s.s0), b: p.point_at(s.s1), across: Across::Boundary(local[m].piece) });
                        }
                    }
                }
            }
            Ok(quadrature(c, &sub, l0))
        })
        .collect();

    let mut cells =
        Cells { q_start: Vec::with_capacity(particles.len() + 1), e_start: Vec::with_capacity(particles.len() + 1), ..Default::default() };
    cells.q_start.push(0);
    cells.e_start.push(0);
    let mut next = body.iter().zip(per_cell).peekable();
    for p in 0..particles.len() {
        if let Some((_, points)) = next.next_if(|(&q, _)| q == p) {
            let points = points?;
            cells.qx.extend(points.qx);
            cells.qw.extend(points.qw);
            cells.edges.extend(points.edges);
        }
        cells.q_start.push(cells.qx.len());
        cells.e_start.push(cells.edges.len());
    }
    Ok(cells)
}

/// The chords whose bounding boxes meet the polygon's (grown by `eps`): all that can cross
/// its edges or lie inside it.
fn near_chords(poly: &Polygon, chords: &[Chord], eps: f64) -> Vec<Chord> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for v in poly {
        for d in 0..2 {
            lo[d] = lo[d].min(v[d] - eps);
            hi[d] = hi[d].max(v[d] + eps);
        }
    }
    chords.iter().filter(|c| (0..2).all(|d| c.a[d].max(c.b[d]) >= lo[d] && c.a[d].min(c.b[d]) <= hi[d])).copied().collect()
}

/// $|\Omega_h|$ (m²): the area enclosed by [`polygonal_boundary`].
pub fn polygonal_area(chords: &[Chord]) -> f64 {
    0.5 * chords.iter().map(|c| c.a[0] * c.b[1] - c.a[1] * c.b[0]).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::SplitMix64;
    use crate::kernel::Lattice;
    use std::f64::consts::FRAC_PI_2;

    fn set(position: Vec<Vec2>, kind: Vec<Kind>, l0: f64) -> ParticleSet {
        let n = position.len();
        ParticleSet {
            volume: vec![l0 * l0; n],
            groups: vec![0; n],
            group_names: Vec::new(),
            partner: (0..n as u32).collect(),
            reflection: vec![[[1.0, 0.0], [0.0, 1.0]]; n],
            roller: vec![[0.0, 0.0]; n],
            normal: vec![[0.0, 0.0]; n],
            spacing: l0,
            lattice: Lattice::Square,
            position,
            kind,
        }
    }

    fn body(position: Vec<Vec2>, l0: f64) -> ParticleSet {
        let n = position.len();
        set(position, vec![Kind::Free; n], l0)
    }

    /// The unit square, a jittered cell-centred lattice 10 across, with a layer of particles on
    /// its sides.
    fn square() -> (ParticleSet, Shape) {
        let l0 = 0.1;
        let mut rng = SplitMix64::new(7);
        let mut x = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                x.push([(i as f64 + 0.5 + 0.3 * rng.symmetric()) * l0, (j as f64 + 0.5 + 0.3 * rng.symmetric()) * l0]);
            }
        }
        for k in 0..=10 {
            let t = k as f64 * l0;
            x.extend([[t, 0.0], [t, 1.0]]);
            if k > 0 && k < 10 {
                x.extend([[0.0, t], [1.0, t]]);
            }
        }
        (body(x, l0), Shape::Rectangle { min: [0.0, 0.0], max: [1.0, 1.0] })
    }

    /// A quarter plate 1 m wide with a hole of radius 0.3 m: the square lattice (spacing 0.05 m,
    /// a point on the corner, points on the symmetry planes) farther than l0/2 from the hole,
    /// and one conforming layer on the hole.
    fn plate() -> (ParticleSet, Shape) {
        let (w, a, l0) = (1.0, 0.3, 0.05);
        let mut x = Vec::new();
        for i in 0..=20 {
            for j in 0..=20 {
                let p = [i as f64 * l0, j as f64 * l0];
                if math::norm(p) > a + 0.5 * l0 && p[0] <= w && p[1] <= w {
                    x.push(p);
                }
            }
        }
        let n = (FRAC_PI_2 * a / l0).round() as usize;
        for k in 0..=n {
            let th = FRAC_PI_2 * k as f64 / n as f64;
            x.push([a * th.cos(), a * th.sin()]);
        }
        let shape = Shape::Difference {
            base: Box::new(Shape::Rectangle { min: [0.0, 0.0], max: [w, w] }),
            minus: vec![Shape::Circle { center: [0.0, 0.0], radius: a }],
        };
        (body(x, l0), shape)
    }

    /// A quarter of the tube 0.5 m ≤ r ≤ 1 m: rings of particles 1/16 m apart, on both arcs
    /// and on the symmetry planes.
    fn tube() -> (ParticleSet, Shape) {
        let (a, b, m) = (0.5, 1.0, 8);
        let h = (b - a) / m as f64;
        let mut x = Vec::new();
        for k in 0..=m {
            let r = a + k as f64 * h;
            let n = (FRAC_PI_2 * r / h).round() as usize;
            for j in 0..=n {
                let th = FRAC_PI_2 * j as f64 / n as f64;
                x.push([r * th.cos(), r * th.sin()]);
            }
        }
        let shape = Shape::Difference {
            base: Box::new(Shape::Circle { center: [0.0, 0.0], radius: b }),
            minus: vec![
                Shape::Circle { center: [0.0, 0.0], radius: a },
                Shape::Rectangle { min: [-2.0, -2.0], max: [0.0, 2.0] },
                Shape::Rectangle { min: [-2.0, -2.0], max: [2.0, 0.0] },
            ],
        };
        (body(x, h), shape)
    }

    /// A square plate with a whole hole in the middle (one arc piece all around, its chords
    /// wrapping): a hex lattice jittered by 0.2 l0 farther than l0/2 from the hole, and a ring
    /// on the hole.
    fn holed() -> (ParticleSet, Shape) {
        let (a, l0) = (0.3, 0.1);
        let mut rng = SplitMix64::new(11);
        let mut x = Vec::new();
        for j in -12..=12 {
            for i in -12..=12 {
                let p = [
                    (i as f64 + 0.5 * (j & 1) as f64 + 0.2 * rng.symmetric()) * l0,
                    (j as f64 * 0.75f64.sqrt() + 0.2 * rng.symmetric()) * l0,
                ];
                if math::norm(p) > a + 0.5 * l0 && p[0].abs() < 1.0 && p[1].abs() < 1.0 {
                    x.push(p);
                }
            }
        }
        let n = (4.0 * FRAC_PI_2 * a / l0).round() as usize;
        for k in 0..n {
            let th = 4.0 * FRAC_PI_2 * (k as f64 + 0.3) / n as f64;
            x.push([a * th.cos(), a * th.sin()]);
        }
        let shape = Shape::Difference {
            base: Box::new(Shape::Rectangle { min: [-1.0, -1.0], max: [1.0, 1.0] }),
            minus: vec![Shape::Circle { center: [0.0, 0.0], radius: a }],
        };
        (body(x, l0), shape)
    }

    fn cases() -> Vec<(&'static str, ParticleSet, Shape)> {
        let (s, ss) = square();
        let (p, ps) = plate();
        let (t, ts) = tube();
        let (h, hs) = holed();
        vec![("square", s, ss), ("plate", p, ps), ("tube", t, ts), ("holed", h, hs)]
    }

    fn built(ps: &ParticleSet, shape: &Shape) -> Cells {
        build(ps, shape, 0.25 * ps.spacing).unwrap()
    }

    #[test]
    fn pieces_of_the_test_shapes() {
        for (name, _, shape) in cases() {
            let pieces = shape.boundary_pieces();
            let arcs = pieces.iter().filter(|p| matches!(p.curve, Curve::Arc { .. })).count();
            let expected = match name {
                "square" => (4, 0),
                "plate" | "holed" => (5, 1),
                _ => (4, 2),
            };
            assert_eq!((pieces.len(), arcs), expected, "{name}");
        }
    }

    /// Σ_i |Ω_i| = |Ω_h| to round-off; |Ω_h| − |Ω| is the signed sum of the circular segments
    /// between the chords and the arcs, (R²/2)(Δθ − sin Δθ) each: O(chord²).
    #[test]
    fn cells_tile_the_polygonal_domain() {
        for (name, ps, shape) in cases() {
            let chord = 0.25 * ps.spacing;
            let cells = build(&ps, &shape, chord).unwrap();
            let total: f64 = (0..ps.len()).map(|i| cells.area(i)).sum();
            let pieces = shape.boundary_pieces();
            let ah = polygonal_area(&polygonal_boundary(&pieces, chord));
            assert!((total - ah).abs() <= 1e-12 * ah, "{name}: Σ areas {total} vs |Ω_h| {ah}");
            let mut lens = 0.0;
            let mut bound = 0.0;
            for p in &pieces {
                if let Curve::Arc { radius, start, end, .. } = p.curve {
                    let n = chord_count(p, chord) as f64;
                    let d = (end - start) / n;
                    assert!(2.0 * radius * (0.5 * d).sin() <= chord * (1.0 + 1e-12));
                    let sign = if p.reversed { 1.0 } else { -1.0 };
                    lens += sign * n * 0.5 * radius * radius * (d - d.sin());
                    bound += p.length() * chord * chord / (8.0 * radius);
                }
            }
            let exact = shape.area();
            assert!((ah - exact - lens).abs() <= 1e-12 * exact, "{name}: |Ω_h| − |Ω| = {} vs {lens}", ah - exact);
            assert!((total - exact).abs() <= bound + 1e-12 * exact, "{name}: {total} vs exact {exact}, bound {bound}");
            if name != "square" {
                assert!((total - exact).abs() > 1e-3 * bound, "{name}: the chords should show");
            }
        }
    }

    /// Per cell: the boundary is closed (Σ w n = 0) and the two rules satisfy the divergence
    /// theorem exactly for every monomial of degree ≤ 3 (in ξ = (x − x_i)/l0); degree 4 not.
    #[test]
    fn divergence_theorem_per_cell() {
        // m(ξ) = ξ^p η^q and its gradient.
        let monomial = |p: i32, q: i32, xi: Vec2| {
            let f = |t: f64, k: i32| if k < 0 { 0.0 } else { t.powi(k) };
            let v = f(xi[0], p) * f(xi[1], q);
            let dx = if p > 0 { p as f64 * f(xi[0], p - 1) * f(xi[1], q) } else { 0.0 };
            let dy = if q > 0 { q as f64 * f(xi[0], p) * f(xi[1], q - 1) } else { 0.0 };
            (v, [dx, dy])
        };
        for (name, ps, shape) in cases() {
            let cells = built(&ps, &shape);
            let l0 = ps.spacing;
            let mut worst_deg4: f64 = 0.0;
            for i in 0..ps.len() {
                let c = ps.position[i];
                let local = |x: Vec2| [(x[0] - c[0]) / l0, (x[1] - c[1]) / l0];
                let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
                for e in &cells.edges[cells.edge_points(i)] {
                    sx += e.w * e.n[0];
                    sy += e.w * e.n[1];
                    sw += e.w;
                }
                assert!(sw > 0.0 && sx.abs().max(sy.abs()) <= 1e-13 * sw, "{name} cell {i}: Σ w n = ({sx}, {sy}), Σ w = {sw}");
                for deg in 1..=4 {
                    for p in 0..=deg {
                        let q = deg - p;
                        for dir in 0..2 {
                            let (mut lhs, mut rhs, mut scale) = (0.0, 0.0, 0.0);
                            for k in cells.volume_points(i) {
                                // ∂_c m(x) = ∂_c m(ξ) / l0; compare l0 × both sides.
                                let t = cells.qw[k] * monomial(p, q, local(cells.qx[k])).1[dir];
                                lhs += t;
                                scale += t.abs();
                            }
                            for e in &cells.edges[cells.edge_points(i)] {
                                let t = e.w * l0 * monomial(p, q, local(e.x)).0 * e.n[dir];
                                rhs += t;
                                scale += t.abs();
                            }
                            let err = (lhs - rhs).abs() / scale;
                            if deg <= 3 {
                                assert!(err <= 1e-12, "{name} cell {i}: m = ξ^{p} η^{q}, ∂_{dir}: {lhs} vs {rhs}");
                            } else {
                                worst_deg4 = worst_deg4.max(err);
                            }
                        }
                    }
                }
            }
            assert!(worst_deg4 > 1e-8, "{name}: degree 4 should not be exact ({worst_deg4:e})");
        }
    }

    /// Every interior edge point of cell i across from j is an edge point of cell j across
    /// from i: the same position and weight, the opposite normal.
    #[test]
    fn neighbours_share_their_edges() {
        for (name, ps, shape) in cases() {
            let cells = built(&ps, &shape);
            let mut count = 0;
            for i in 0..ps.len() {
                for e in &cells.edges[cells.edge_points(i)] {
                    let Across::Cell(j) = e.across else { continue };
                    let j = j as usize;
                    assert!(j != i && ps.kind[j] == Kind::Free);
                    let m = cells.edges[cells.edge_points(j)]
                        .iter()
                        .find(|f| math::norm(math::sub(f.x, e.x)) <= 1e-12)
                        .unwrap_or_else(|| panic!("{name}: cell {j} has no point at {:?} of cell {i}", e.x));
                    assert_eq!(m.across, Across::Cell(i as u32), "{name}");
                    assert!((m.w - e.w).abs() <= 1e-12 * ps.spacing, "{name}: w {} vs {}", m.w, e.w);
                    assert!(math::norm(math::add(m.n, e.n)) <= 1e-12, "{name}: n {:?} vs {:?}", m.n, e.n);
                    count += 1;
                }
            }
            assert!(count > 0);
        }
    }

    /// Boundary points lie on their piece: on it for segments (with its outward normal), on a
    /// chord of it for arcs (within the sagitta, inside the circle, the normal within half a
    /// chord's angle of the arc's).
    #[test]
    fn boundary_points_lie_on_their_piece() {
        for (name, ps, shape) in cases() {
            let chord = 0.25 * ps.spacing;
            let cells = build(&ps, &shape, chord).unwrap();
            let pieces = shape.boundary_pieces();
            let mut seen = vec![false; pieces.len()];
            for e in &cells.edges {
                let Across::Boundary(k) = e.across else { continue };
                let p = &pieces[k as usize];
                seen[k as usize] = true;
                let pr = p.curve.project(e.x);
                let normal = p.outward_normal(if p.reversed { p.length() - pr.s } else { pr.s });
                match p.curve {
                    Curve::Segment { .. } => {
                        assert!(pr.distance < 1e-12, "{name}: {:?} is {} off piece {k}", e.x, pr.distance);
                        assert!(math::norm(math::sub(normal, e.n)) < 1e-12, "{name}: normal {:?} vs {normal:?}", e.n);
                    }
                    Curve::Arc { center, radius, start, end } => {
                        let d = (end - start) / chord_count(p, chord) as f64;
                        let sagitta = radius * (1.0 - (0.5 * d).cos());
                        assert!(pr.interior || pr.distance < 1e-12, "{name}: {:?} beyond the ends of piece {k}", e.x);
                        assert!(pr.distance <= sagitta + 1e-12, "{name}: {:?} is {} off piece {k}", e.x, pr.distance);
                        assert!(math::norm(math::sub(e.x, center)) <= radius + 1e-12);
                        assert!(math::dot(normal, e.n) >= (0.5 * d).cos() - 1e-12, "{name}: normal {:?} vs {normal:?}", e.n);
                    }
                }
            }
            assert!(seen.iter().all(|&s| s), "{name}: every piece carries points");
        }
    }

    fn bits(c: &Cells) -> Vec<u64> {
        let mut out: Vec<u64> = c.q_start.iter().chain(&c.e_start).map(|&k| k as u64).collect();
        out.extend(c.qx.iter().flatten().chain(&c.qw).map(|v| v.to_bits()));
        for e in &c.edges {
            out.extend([e.x[0], e.x[1], e.w, e.n[0], e.n[1]].map(f64::to_bits));
            out.extend(match e.across {
                Across::Cell(j) => [0, j as u64],
                Across::Boundary(k) => [1, k as u64],
            });
        }
        out
    }

    #[test]
    fn threads_do_not_change_the_result() {
        for (name, ps, shape) in cases() {
            let run = |threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| built(&ps, &shape));
            assert_eq!(bits(&run(1)), bits(&run(4)), "{name}");
        }
    }

    /// Mirror and fixed particles are no generators and get no points.
    #[test]
    fn only_body_particles_have_cells() {
        let (ps, shape) = plate();
        let n = ps.len();
        let mut x = Vec::new();
        let mut kind = Vec::new();
        for (p, q) in ps.position.iter().enumerate() {
            x.push(*q);
            kind.push(Kind::Free);
            if p % 7 == 0 {
                x.push([-q[0], q[1]]);
                kind.push(Kind::Mirror);
                x.push([q[0] + 0.3 * ps.spacing, q[1] + 0.2 * ps.spacing]);
                kind.push(Kind::Fixed);
            }
        }
        let mixed = set(x, kind.clone(), ps.spacing);
        let (a, b) = (built(&ps, &shape), built(&mixed, &shape));
        let free: Vec<usize> = (0..mixed.len()).filter(|&p| kind[p] == Kind::Free).collect();
        assert_eq!(free.len(), n);
        for (i, &p) in free.iter().enumerate() {
            assert_eq!(a.qw[a.volume_points(i)], b.qw[b.volume_points(p)]);
            assert_eq!(a.qx[a.volume_points(i)], b.qx[b.volume_points(p)]);
            for (e, f) in a.edges[a.edge_points(i)].iter().zip(&b.edges[b.edge_points(p)]) {
                assert_eq!((e.x, e.w, e.n), (f.x, f.w, f.n));
                match (e.across, f.across) {
                    (Across::Cell(j), Across::Cell(k)) => assert_eq!(free[j as usize], k as usize),
                    (g, h) => assert_eq!(g, h),
                }
            }
            assert_eq!(a.edge_points(i).len(), b.edge_points(p).len());
        }
        for p in 0..mixed.len() {
            if kind[p] != Kind::Free {
                assert!(b.volume_points(p).is_empty() && b.edge_points(p).is_empty());
            }
        }
        assert_eq!((b.q_start.len(), b.e_start.len()), (mixed.len() + 1, mixed.len() + 1));
    }

    #[test]
    fn a_hole_in_the_particle_set_is_an_error() {
        let (ps, shape) = square();
        let keep: Vec<Vec2> = ps.position.iter().copied().filter(|p| p[0] < 0.4).collect();
        let err = build(&body(keep, ps.spacing), &shape, 0.025).unwrap_err();
        assert!(shape.contains(err.point) && err.point[0] > 0.4);
        let empty = build(&body(Vec::new(), 0.1), &shape, 0.025).unwrap();
        assert_eq!((empty.q_start, empty.e_start), (vec![0], vec![0]));
    }
}
