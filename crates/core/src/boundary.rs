//! Boundary conditions applied to a particle set: the prescribed displacement of every fixed
//! particle and the traction force on every loaded particle (physics.md §4).
//!
//! **Tractions.** Two distributions, chosen by the scheme ([`TractionRule`]):
//! - *deficit* (`consistent`): $\mathbf{f}_i = \frac{2d}{n^0}\lvert\mathbf{m}_i\cdot\mathbf{n}\rvert V_i\,\bar{\mathbf{t}}(s_i)$ on every body particle within
//!   $r_e$ of the edge, $\mathbf{m}_i$ the deficit vector, $\mathbf{n}$ the outward normal at the
//!   particle's foot point $s_i$. For a uniform stress σ these are exactly the forces
//!   $-\frac{2d}{n^0}V_i\,\sigma\mathbf{m}_i$ the discrete operator needs, so the tension patch is exact.
//!   On a lattice-aligned edge every interior column receives exactly $\bar{\mathbf t}\,l_0 b$; at a corner
//!   with a *free* edge the deficit is shared with that edge and the resultant falls short by a
//!   fixed amount per corner (about 0.15 l0 of edge length on the square lattice, r_e = 2.1 l0),
//!   so the relative shortfall shrinks like l0/L. Corners at symmetry planes or ghost layers
//!   have none;
//! - *outer row* (`variational`): $\mathbf{f}_i = \bar{\mathbf{t}}(s_i)\,\ell_i\,b$ on the outer row of
//!   particles, $\ell_i$ the particle's share of the edge length (a one-dimensional Voronoi
//!   partition of the foot points). The outer row is every particle within
//!   $\max(d_{\min} + h/2,\ h/2 + l_0/4)$ of the edge, $d_{\min}$ the distance of the nearest
//!   particle and $h$ the row spacing (l0 square, $\tfrac{\sqrt3}{2}l_0$ hex): on the hex lattice the
//!   outermost row can lie up to one row spacing inside an edge that is not the anchored one;
//! - *outer-row density* (`paper`): the same particles, with the load taken as a force density
//!   over a whole outer cell, $\mathbf{f}_i = \frac{V_i}{l_0 h b}\,\bar{\mathbf{t}}(s_i)\,\ell_i\,b$. The paper's
//!   collocation rows are $V_i$ times a density computed with the full-lattice constants, so a
//!   clipped outer cell (hex rows near an edge, curved edges) must carry the load density
//!   $\bar{\mathbf t}/h$, not the nodal force (which overloads it by 1/(cell fraction)).
//!
//! The outer-row resultant of a uniform traction equals traction × edge length × thickness to
//! round-off (validation E4); so does the deficit resultant on edges without free corners. A
//! parabolic profile is scaled to its exact resultant. The resultant the run reports is the
//! integral of the traction over the edge ([`nominal_resultant`]), the load the user applied,
//! which the deficit and density forces do not sum to on clipped cells (their sum scales with
//! the rows, so the solution is unaffected).

use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

use crate::error::{Error, Result};
use crate::geometry::{edge_normal, Curve, Shape};
use crate::kernel::row_spacing;
use crate::math::{self, Vec2};
use crate::neighbors::NeighborTable;
use crate::operators::deficit;
use crate::particles::{Kind, ParticleSet};

/// How a traction is distributed over the particles of its edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TractionRule {
    /// $F_i = (2d/n^0)\,\lvert \mathbf{m}_i\cdot\mathbf{n}\rvert\, \bar{\mathbf{t}}$ on every particle within $r_e$ of the edge.
    Deficit,
    /// Nodal forces $\bar{\mathbf{t}}\,\ell_i\, b$ on the outer row ($\ell_i$ the edge length of particle i).
    OuterRow,
    /// The outer row's load as a force density over a whole outer cell:
    /// $\frac{V_i}{l_0 h b}\,\bar{\mathbf{t}}\,\ell_i\, b$ ($h$ the row spacing).
    OuterRowDensity,
    /// Traction rows (`lsmps`): every surface particle's row is $c_i\,\sigma(\mathbf{x}_f)\cdot\mathbf{n}$
    /// at its foot point $\mathbf{x}_f$ ([`surface_feet`]), and its load
    /// $c_i\,\bar{\mathbf t}(\mathbf{x}_f)$, $c_i = V_i/l_0$ ([`traction_row_scale`]).
    Collocated,
}

/// The scale $c_i = V_i / l_0$ (m²) of a traction row and of its load: the row is then a force
/// of the size of a body row's.
#[inline]
pub fn traction_row_scale(volume: f64, spacing: f64) -> f64 {
    volume / spacing
}

/// The body as the boundary rules see it: its shape, its thickness (m) and its boundary
/// conditions (condition k is bit k of every particle's group mask).
#[derive(Debug, Clone, Copy)]
pub struct Body<'a> {
    pub shape: &'a Shape,
    pub conditions: &'a [BoundaryCondition],
    pub thickness: f64,
}

/// A side of the geometry's bounding box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
    Bottom,
    Top,
}

/// How the scene named an edge (kept for the resolved scene).
#[derive(Debug, Clone, PartialEq)]
pub enum EdgeSelector {
    /// A side of the bounding box: `left`, `right`, `bottom`, `top`.
    Side(Side),
    /// `{segment: [[x0, y0], [x1, y1]]}` (m).
    Segment([[f64; 2]; 2]),
    /// `{arc: {center, radius, from, to}}` (m, degrees, counter-clockwise from `from` to `to`).
    Arc { center: [f64; 2], radius: f64, from_deg: f64, to_deg: f64 },
    /// `{circle: {center, radius}}`: a whole circle, for example the rim of a hole.
    Circle { center: [f64; 2], radius: f64 },
}

/// Where a condition acts.
#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// Particles along a boundary curve (and ghost or mirror particles behind it).
    Edge { selector: EdgeSelector, curve: Curve },
    /// The body's particles inside a region (for `clamp` and `displacement`).
    Region(Shape),
}

/// Traction on an edge.
#[derive(Debug, Clone, PartialEq)]
pub enum Traction {
    /// Constant vector t̄ (MPa): `traction: [tx, ty]`.
    Uniform([f64; 2]),
    /// Constant normal traction p (MPa), positive in tension (along the outward normal):
    /// `traction: {normal: p}`.
    Normal(f64),
    /// Parabolic profile over a straight edge, zero at its ends, with the given resultant
    /// force (MN, over the whole thickness): `traction: {parabolic: {resultant: [Fx, Fy]}}`.
    Parabolic { resultant: [f64; 2] },
}

/// The kind of a condition.
#[derive(Debug, Clone, PartialEq)]
pub enum BoundaryKind {
    /// U = 0 on ghost layers behind the edge (or on the region's particles).
    Clamp,
    /// U = the given vector (m) on ghost layers behind the edge (or on the region's particles).
    Displacement([f64; 2]),
    /// A symmetry (roller) plane through a straight edge: mirror particles behind it.
    Symmetry,
    /// A traction on the edge's particles, scaled by the load schedule's factor.
    Traction(Traction),
}

/// A validated boundary condition.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryCondition {
    pub name: String,
    pub on: Selection,
    pub kind: BoundaryKind,
}

impl BoundaryCondition {
    /// The boundary curve of an edge condition.
    pub fn curve(&self) -> Option<&Curve> {
        match &self.on {
            Selection::Edge { curve, .. } => Some(curve),
            Selection::Region(_) => None,
        }
    }
    /// Whether the condition creates ghost particles (clamp or displacement on an edge).
    pub fn makes_ghosts(&self) -> bool {
        matches!(self.on, Selection::Edge { .. }) && matches!(self.kind, BoundaryKind::Clamp | BoundaryKind::Displacement(_))
    }
}

impl Serialize for BoundaryCondition {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("name", &self.name)?;
        match &self.on {
            Selection::Edge { selector, .. } => match selector {
                EdgeSelector::Side(side) => m.serialize_entry("edge", side)?,
                EdgeSelector::Segment(seg) => m.serialize_entry("edge", &Seg { segment: *seg })?,
                EdgeSelector::Arc { center, radius, from_deg, to_deg } => {
                    m.serialize_entry("edge", &ArcOut { arc: ArcBody { center: *center, radius: *radius, from: *from_deg, to: *to_deg } })?
                }
                EdgeSelector::Circle { center, radius } => {
                    m.serialize_entry("edge", &CircOut { circle: CircBody { center: *center, radius: *radius } })?
                }
            },
            Selection::Region(shape) => m.serialize_entry("region", shape)?,
        }
        match &self.kind {
            BoundaryKind::Clamp => m.serialize_entry("clamp", &true)?,
            BoundaryKind::Symmetry => m.serialize_entry("symmetry", &true)?,
            BoundaryKind::Displacement(u) => m.serialize_entry("displacement", u)?,
            BoundaryKind::Traction(Traction::Uniform(t)) => m.serialize_entry("traction", t)?,
            BoundaryKind::Traction(Traction::Normal(p)) => m.serialize_entry("traction", &NormalOut { normal: *p })?,
            BoundaryKind::Traction(Traction::Parabolic { resultant }) => {
                m.serialize_entry("traction", &ParabolicOut { parabolic: ParabolicBody { resultant: *resultant } })?
            }
        }
        m.end()
    }
}

#[derive(Serialize)]
struct Seg {
    segment: [[f64; 2]; 2],
}
#[derive(Serialize)]
struct ArcBody {
    center: [f64; 2],
    radius: f64,
    from: f64,
    to: f64,
}
#[derive(Serialize)]
struct ArcOut {
    arc: ArcBody,
}
#[derive(Serialize)]
struct CircBody {
    center: [f64; 2],
    radius: f64,
}
#[derive(Serialize)]
struct CircOut {
    circle: CircBody,
}
#[derive(Serialize)]
struct NormalOut {
    normal: f64,
}
#[derive(Serialize)]
struct ParabolicBody {
    resultant: [f64; 2],
}
#[derive(Serialize)]
struct ParabolicOut {
    parabolic: ParabolicBody,
}

/// The prescribed displacement (m, at load factor 1) of every particle: the value of the first
/// clamp or displacement condition among its groups, zero for the others.
pub fn prescribed_displacements(conditions: &[BoundaryCondition], particles: &ParticleSet) -> Vec<Vec2> {
    (0..particles.len())
        .map(|p| {
            if particles.kind[p] != Kind::Fixed {
                return [0.0; 2];
            }
            for (k, bc) in conditions.iter().enumerate() {
                if particles.groups[p] & (1 << k) == 0 {
                    continue;
                }
                match bc.kind {
                    BoundaryKind::Clamp => return [0.0; 2],
                    BoundaryKind::Displacement(u) => return u,
                    _ => {}
                }
            }
            [0.0; 2]
        })
        .collect()
}

/// The loaded particles of one traction condition with their weights (m², summing to the
/// edge length × thickness) and foot points.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedEdge {
    pub name: String,
    pub particles: Vec<u32>,
    pub weights: Vec<f64>,
    /// Arc length of each particle's foot point on the edge (m).
    pub s: Vec<f64>,
    /// Outward normal at the foot point.
    pub normal: Vec<Vec2>,
    pub curve: Curve,
    /// The rule the weights follow.
    pub rule: TractionRule,
}

/// The loaded particles and weights of every traction condition.
pub fn loaded_edges(body: Body, particles: &ParticleSet, table: &NeighborTable, rule: TractionRule) -> Result<Vec<LoadedEdge>> {
    let feet = if rule == TractionRule::Collocated { surface_feet(body.shape, body.conditions, particles, table) } else { Vec::new() };
    loaded_edges_with(body, particles, table, rule, &feet)
}

/// [`loaded_edges`] with the surface feet already found ([`surface_feet`]; read by the
/// collocated rule only).
pub fn loaded_edges_with(
    body: Body,
    particles: &ParticleSet,
    table: &NeighborTable,
    rule: TractionRule,
    feet: &[Vec<Foot>],
) -> Result<Vec<LoadedEdge>> {
    let l0 = particles.spacing;
    let thickness = body.thickness;
    let shape = body.shape;
    let size = shape.bbox().size();
    let h = 1e-7 * size[0].max(size[1]);
    let mut out = Vec::new();
    for (k, bc) in body.conditions.iter().enumerate() {
        let (BoundaryKind::Traction(_), Selection::Edge { curve, .. }) = (&bc.kind, &bc.on) else { continue };
        let bit = 1u32 << k;
        let in_group = |p: usize| particles.kind[p] == Kind::Free && particles.groups[p] & bit != 0;
        let row = row_spacing(particles.lattice, l0);
        let reach = match rule {
            TractionRule::Deficit | TractionRule::Collocated => table.re,
            TractionRule::OuterRow | TractionRule::OuterRowDensity => {
                let nearest = (0..particles.len())
                    .filter(|&p| in_group(p))
                    .map(|p| curve.project(particles.position[p]).distance)
                    .fold(f64::INFINITY, f64::min);
                (0.5 * row + 0.25 * l0).max(nearest + 0.5 * row)
            }
        };
        let fallback = edge_normal(shape, curve);
        let mut edge = LoadedEdge {
            name: bc.name.clone(),
            particles: Vec::new(),
            weights: Vec::new(),
            s: Vec::new(),
            normal: Vec::new(),
            curve: *curve,
            rule,
        };
        if rule == TractionRule::Collocated {
            // The surface particles whose traction row has a foot point on this curve: on it,
            // with its normal across it (a corner particle on the boundary has the same point
            // as the foot of both its edges).
            let tol = 1e-9 * l0;
            let on_curve = |f: &&Foot| {
                let pr = curve.project(f.point);
                pr.distance <= tol && math::dot(f.normal, curve.tangent_at(pr.s)).abs() < 1e-9
            };
            for (p, fs) in feet.iter().enumerate() {
                for f in fs.iter().filter(on_curve) {
                    edge.particles.push(p as u32);
                    edge.s.push(curve.project(f.point).s);
                    edge.normal.push(f.normal);
                    edge.weights.push(traction_row_scale(particles.volume[p], l0));
                }
            }
        }
        for p in 0..particles.len() {
            if rule == TractionRule::Collocated || !in_group(p) {
                continue;
            }
            let pr = curve.project(particles.position[p]);
            if pr.distance >= reach {
                continue;
            }
            let n = curve.outward_normal(shape, pr.s, h).unwrap_or(fallback);
            edge.particles.push(p as u32);
            edge.s.push(pr.s);
            edge.normal.push(n);
        }
        if edge.particles.is_empty() {
            return Err(Error::model(
                format!("boundary[{k}]"),
                format!("traction condition `{}`: no particle lies along its edge", bc.name),
            ));
        }
        let length = curve.length();
        match rule {
            TractionRule::Collocated => {}
            TractionRule::Deficit => {
                let d = 2.0;
                for (k, &p) in edge.particles.iter().enumerate() {
                    let m = deficit(&particles.position, table, p as usize);
                    edge.weights.push(2.0 * d / table.n0 * math::dot(m, edge.normal[k]).abs() * particles.volume[p as usize]);
                }
                let sum: f64 = edge.weights.iter().sum();
                if !(sum > 0.0) {
                    return Err(Error::model(
                        format!("boundary[{k}]"),
                        format!(
                            "traction condition `{}`: its particles have no neighbour deficit towards the edge (is it a free surface?)",
                            bc.name
                        ),
                    ));
                }
            }
            TractionRule::OuterRow | TractionRule::OuterRowDensity => {
                let closed = matches!(curve, Curve::Arc { start, end, .. } if end - start >= 2.0 * std::f64::consts::PI - 1e-12);
                let mut order: Vec<usize> = (0..edge.s.len()).collect();
                order.sort_by(|&a, &b| edge.s[a].total_cmp(&edge.s[b]).then(a.cmp(&b)));
                let m = order.len();
                let mut w = vec![0.0; m];
                for (r, &k) in order.iter().enumerate() {
                    let s = edge.s[k];
                    let lo = if r == 0 {
                        if closed {
                            0.5 * (edge.s[order[m - 1]] - length + s)
                        } else {
                            0.0
                        }
                    } else {
                        0.5 * (edge.s[order[r - 1]] + s)
                    };
                    let hi = if r + 1 == m {
                        if closed {
                            0.5 * (s + edge.s[order[0]] + length)
                        } else {
                            length
                        }
                    } else {
                        0.5 * (s + edge.s[order[r + 1]])
                    };
                    w[k] = (hi - lo) * thickness;
                    if rule == TractionRule::OuterRowDensity {
                        w[k] *= particles.volume[edge.particles[k] as usize] / (l0 * row * thickness);
                    }
                }
                edge.weights = w;
            }
        }
        out.push(edge);
    }
    Ok(out)
}

/// The traction of the condition a loaded edge belongs to.
fn traction_of<'a>(conditions: &'a [BoundaryCondition], edge: &LoadedEdge) -> Option<&'a Traction> {
    match conditions.iter().find(|b| b.name == edge.name).map(|b| &b.kind) {
        Some(BoundaryKind::Traction(t)) => Some(t),
        _ => None,
    }
}

/// The traction forces (MN, at load factor 1) of every loaded edge, aligned with its particles.
pub fn edge_forces(body: Body, edges: &[LoadedEdge]) -> Vec<Vec<Vec2>> {
    let mut out = Vec::new();
    for e in edges {
        let Some(t) = traction_of(body.conditions, e) else {
            out.push(vec![[0.0; 2]; e.particles.len()]);
            continue;
        };
        let length = e.curve.length();
        let thickness = body.thickness;
        let value = |k: usize| -> Vec2 {
            match t {
                Traction::Uniform(v) => *v,
                Traction::Normal(p) => math::scale(e.normal[k], *p),
                Traction::Parabolic { resultant } => {
                    let s = e.s[k];
                    let shape = 6.0 * s * (length - s) / (length * length * length * thickness);
                    math::scale(*resultant, shape)
                }
            }
        };
        let mut forces: Vec<Vec2> = (0..e.particles.len()).map(|k| math::scale(value(k), e.weights[k])).collect();
        // Collocated rows take the traction at their foot points as it is.
        if let (Traction::Parabolic { resultant }, false) = (t, e.rule == TractionRule::Collocated) {
            let total = forces.iter().fold([0.0; 2], |a, b| math::add(a, *b));
            let rn = math::norm(*resultant);
            let tn = math::dot(total, *resultant) / rn.max(1e-300);
            if rn > 0.0 && tn.abs() > 0.0 {
                let c = rn / tn;
                forces.iter_mut().for_each(|v| *v = math::scale(*v, c));
            }
        }
        out.push(forces);
    }
    out
}

/// The resultant (MN, at load factor 1) of the traction of an edge as the user applied it,
/// $\int_{\text{edge}} \bar{\mathbf t}(s)\,b\,ds$: exact for uniform and parabolic tractions, and a
/// 3-point Gauss quadrature on 256 pieces of the edge for a normal pressure on a curve.
pub fn nominal_resultant(body: Body, edge: &LoadedEdge) -> Vec2 {
    let Some(t) = traction_of(body.conditions, edge) else {
        return [0.0; 2];
    };
    let b = body.thickness;
    let length = edge.curve.length();
    match t {
        Traction::Uniform(v) => math::scale(*v, length * b),
        Traction::Parabolic { resultant } => *resultant,
        Traction::Normal(p) => {
            let shape = body.shape;
            let size = shape.bbox().size();
            let h = 1e-7 * size[0].max(size[1]);
            let fallback = edge_normal(shape, &edge.curve);
            let pieces = 256;
            let ds = length / pieces as f64;
            let gauss = [(-(0.6f64).sqrt(), 5.0 / 9.0), (0.0, 8.0 / 9.0), ((0.6f64).sqrt(), 5.0 / 9.0)];
            let mut r = [0.0; 2];
            for k in 0..pieces {
                let mid = (k as f64 + 0.5) * ds;
                for (xi, wt) in gauss {
                    let s = mid + 0.5 * ds * xi;
                    let n = edge.curve.outward_normal(shape, s, h).unwrap_or(fallback);
                    r = math::add(r, math::scale(n, p * b * 0.5 * ds * wt));
                }
            }
            r
        }
    }
}

/// The traction force (MN, at load factor 1) on every particle: the sum over the edges.
pub fn traction_forces(particles: &ParticleSet, edges: &[LoadedEdge], forces: &[Vec<Vec2>]) -> Vec<Vec2> {
    let mut f = vec![[0.0; 2]; particles.len()];
    for (e, fe) in edges.iter().zip(forces) {
        for (k, &p) in e.particles.iter().enumerate() {
            f[p as usize] = math::add(f[p as usize], fe[k]);
        }
    }
    f
}

/// A foot point of a surface particle's traction row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// The nearest point of the free or loaded boundary (m).
    pub point: Vec2,
    /// The outward unit normal of the shape there.
    pub normal: Vec2,
}

/// The foot points of every particle's traction row (empty for particles that have none).
///
/// A body particle is on a free or loaded surface when it is the body particle nearest to the
/// nearest point $\mathbf{x}_f$ of that surface (within $r_e$): $\mathbf{x}_f$ lies in its Voronoi
/// cell. That selects the outer row whatever the lattice, its offset from the edge or the
/// curvature (rows half a spacing in, hex rows up to a row spacing in, clipped lattices around
/// holes). Surfaces are the outlines of the shape, less the curves of clamp, displacement and
/// symmetry conditions (their ghosts and mirrors carry the field across them; the corner of
/// a free edge with such a curve stays on the free edge). A particle
/// equally near two surfaces (a corner) has both feet: its row is the sum of both conditions.
pub fn surface_feet(shape: &Shape, conditions: &[BoundaryCondition], particles: &ParticleSet, table: &NeighborTable) -> Vec<Vec<Foot>> {
    use rayon::prelude::*;
    let l0 = particles.spacing;
    let size = shape.bbox().size();
    let h = 1e-7 * size[0].max(size[1]);
    let tol = 1e-9 * l0;
    let outline = shape.outline_curves();
    let held: Vec<&Curve> =
        conditions.iter().filter(|bc| bc.makes_ghosts() || matches!(bc.kind, BoundaryKind::Symmetry)).filter_map(|bc| bc.curve()).collect();
    let x = &particles.position;
    (0..particles.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|i| {
            if particles.kind[i] != Kind::Free {
                return Vec::new();
            }
            let mut candidates: Vec<(f64, Foot)> = Vec::new();
            for c in &outline {
                let pr = c.project(x[i]);
                // A foot on a held curve running along this outline (not merely crossing it at a
                // corner) has its field carried by ghosts or mirrors.
                let t = c.tangent_at(pr.s);
                if pr.distance >= table.re || held.iter().any(|e| e.runs_along(pr.point, t, tol)) {
                    continue;
                }
                if let Some(normal) = c.outward_normal(shape, pr.s, h) {
                    candidates.push((pr.distance, Foot { point: pr.point, normal }));
                }
            }
            let nearest = candidates.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
            let mut feet: Vec<Foot> = Vec::new();
            for (d, f) in candidates {
                let same = |g: &Foot| math::norm(math::sub(g.point, f.point)) <= tol && math::dot(g.normal, f.normal) > 1.0 - 1e-12;
                if d > nearest + tol || feet.iter().any(same) {
                    continue;
                }
                let nearer = table
                    .of(i)
                    .iter()
                    .any(|&j| particles.kind[j as usize] == Kind::Free && math::norm(math::sub(x[j as usize], f.point)) < d - tol);
                if !nearer {
                    feet.push(f);
                }
            }
            feet
        })
        .collect()
}
