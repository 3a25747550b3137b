//! Shapes of the body and curves of its boundary.
//!
//! A [`Shape`] is a tree of primitives (rectangle, circle, counter-clockwise polygon) combined
//! by union and difference. Only point membership is needed to place particles; boundary
//! conditions act on [`Curve`]s (segments and circular arcs) that the scene names and that
//! must lie on the boundary of the shape (checked by sampling).

use serde::Serialize;

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Aabb {
    fn empty() -> Self {
        Aabb { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
    fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: [self.min[0].min(o.min[0]), self.min[1].min(o.min[1])],
            max: [self.max[0].max(o.max[0]), self.max[1].max(o.max[1])],
        }
    }
    /// Width and height.
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

/// The body's shape (validated: positive sizes, simple counter-clockwise polygons).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// `min ≤ x ≤ max` componentwise (m).
    Rectangle { min: [f64; 2], max: [f64; 2] },
    /// `|x − center| ≤ radius` (m).
    Circle { center: [f64; 2], radius: f64 },
    /// A simple polygon, vertices counter-clockwise (m).
    Polygon { points: Vec<[f64; 2]> },
    /// Points in any of the shapes.
    Union(Vec<Shape>),
    /// Points of `base` in none of `minus`.
    Difference { base: Box<Shape>, minus: Vec<Shape> },
}

impl Shape {
    /// Whether `p` lies in the closed shape (boundary points count as inside for primitives;
    /// for a difference the subtracted shapes are taken open, so that the rim of a hole belongs
    /// to the body).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.contains_eps(p, 0.0)
    }

    /// Membership with a tolerance: `eps > 0` grows the shape by about `eps`.
    pub fn contains_eps(&self, p: [f64; 2], eps: f64) -> bool {
        match self {
            Shape::Rectangle { min, max } => {
                p[0] >= min[0] - eps && p[0] <= max[0] + eps && p[1] >= min[1] - eps && p[1] <= max[1] + eps
            }
            Shape::Circle { center, radius } => {
                let d = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
                d <= radius + eps
            }
            Shape::Polygon { points } => {
                point_in_polygon(points, p) || (eps > 0.0 && polygon_distance(points, p) <= eps)
            }
            Shape::Union(parts) => parts.iter().any(|s| s.contains_eps(p, eps)),
            Shape::Difference { base, minus } => {
                base.contains_eps(p, eps) && !minus.iter().any(|s| s.interior_contains(p, eps))
            }
        }
    }

    /// Strict interior membership, shrunk by `eps`.
    fn interior_contains(&self, p: [f64; 2], eps: f64) -> bool {
        match self {
            Shape::Rectangle { min, max } => {
                p[0] > min[0] + eps && p[0] < max[0] - eps && p[1] > min[1] + eps && p[1] < max[1] - eps
            }
            Shape::Circle { center, radius } => {
                let d = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt();
                d < radius - eps
            }
            Shape::Polygon { points } => point_in_polygon(points, p) && polygon_distance(points, p) > eps,
            Shape::Union(parts) => parts.iter().any(|s| s.interior_contains(p, eps)),
            Shape::Difference { base, minus } => {
                base.interior_contains(p, eps) && !minus.iter().any(|s| s.contains_eps(p, eps))
            }
        }
    }

    /// Bounding box.
    pub fn bbox(&self) -> Aabb {
        match self {
            Shape::Rectangle { min, max } => Aabb { min: *min, max: *max },
            Shape::Circle { center, radius } => Aabb {
                min: [center[0] - radius, center[1] - radius],
                max: [center[0] + radius, center[1] + radius],
            },
            Shape::Polygon { points } => points.iter().fold(Aabb::empty(), |b, q| b.union(Aabb { min: *q, max: *q })),
            Shape::Union(parts) => parts.iter().fold(Aabb::empty(), |b, s| b.union(s.bbox())),
            Shape::Difference { base, .. } => base.bbox(),
        }
    }

    /// Whether `p` is within `tol` of the boundary: inside the shape grown by `tol` but not in
    /// its interior shrunk by `tol`.
    pub fn on_boundary(&self, p: [f64; 2], tol: f64) -> bool {
        self.contains_eps(p, tol) && !self.interior_contains(p, tol)
    }

    /// The curves of the primitives' outlines (rectangle sides, polygon edges, full circles),
    /// in tree order. Parts of them can lie inside a union or a difference: a point of such a
    /// curve is on the boundary where [`Curve::outward_normal`] is `Some`.
    pub fn outline_curves(&self) -> Vec<Curve> {
        let mut out = Vec::new();
        self.collect_outline(&mut out);
        out
    }

    fn collect_outline(&self, out: &mut Vec<Curve>) {
        match self {
            Shape::Rectangle { min, max } => {
                let c = [*min, [max[0], min[1]], *max, [min[0], max[1]]];
                out.extend((0..4).map(|k| Curve::Segment { a: c[k], b: c[(k + 1) % 4] }));
            }
            Shape::Circle { center, radius } => {
                out.push(Curve::Arc { center: *center, radius: *radius, start: 0.0, end: 2.0 * std::f64::consts::PI })
            }
            Shape::Polygon { points } => {
                let n = points.len();
                out.extend((0..n).map(|k| Curve::Segment { a: points[k], b: points[(k + 1) % n] }));
            }
            Shape::Union(parts) => parts.iter().for_each(|s| s.collect_outline(out)),
            Shape::Difference { base, minus } => {
                base.collect_outline(out);
                minus.iter().for_each(|s| s.collect_outline(out));
            }
        }
    }

    /// Area, estimated by a midpoint rule on an `n × n` grid over the bounding box (used for
    /// reports; exact for rectangles).
    pub fn area_estimate(&self, n: usize) -> f64 {
        if let Shape::Rectangle { min, max } = self {
            return (max[0] - min[0]) * (max[1] - min[1]);
        }
        let b = self.bbox();
        let [w, h] = b.size();
        let (dx, dy) = (w / n as f64, h / n as f64);
        let mut count = 0usize;
        for i in 0..n {
            for j in 0..n {
                if self.contains([b.min[0] + (i as f64 + 0.5) * dx, b.min[1] + (j as f64 + 0.5) * dy]) {
                    count += 1;
                }
            }
        }
        count as f64 * dx * dy
    }
}

/// Even-odd point in polygon test (boundary points count as inside).
pub fn point_in_polygon(points: &[[f64; 2]], p: [f64; 2]) -> bool {
    if polygon_distance(points, p) <= 1e-14 * (1.0 + p[0].abs() + p[1].abs()) {
        return true;
    }
    let mut inside = false;
    let n = points.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (points[i], points[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Distance from `p` to the polygon's edges.
pub fn polygon_distance(points: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| Curve::Segment { a: points[i], b: points[(i + 1) % n] }.distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Signed area (positive for counter-clockwise vertices).
pub fn polygon_signed_area(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
}

/// Whether two non-adjacent edges of the polygon cross.
pub fn polygon_self_intersects(points: &[[f64; 2]]) -> bool {
    let n = points.len();
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    for i in 0..n {
        for j in i + 1..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (a, b) = (points[i], points[(i + 1) % n]);
            let (c, d) = (points[j], points[(j + 1) % n]);
            let d1 = cross(c, d, a);
            let d2 = cross(c, d, b);
            let d3 = cross(a, b, c);
            let d4 = cross(a, b, d);
            if ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0)) && d1 != 0.0 && d2 != 0.0 && d3 != 0.0 && d4 != 0.0 {
                return true;
            }
        }
    }
    false
}

/// A boundary curve: a segment or a circular arc (angles in radians, counter-clockwise from
/// `start` to `end`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Curve {
    Segment { a: [f64; 2], b: [f64; 2] },
    Arc { center: [f64; 2], radius: f64, start: f64, end: f64 },
}

/// The closest point of a curve to a query point.
#[derive(Debug, Clone, Copy)]
pub struct Projection {
    /// The closest point on the curve.
    pub point: [f64; 2],
    /// Arc-length coordinate of that point from the curve's start (m).
    pub s: f64,
    /// Distance from the query point (m).
    pub distance: f64,
    /// Whether the unclamped foot point falls strictly within the curve (not at an end).
    pub interior: bool,
}

impl Curve {
    /// Length (m).
    pub fn length(&self) -> f64 {
        match *self {
            Curve::Segment { a, b } => ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt(),
            Curve::Arc { radius, start, end, .. } => radius * (end - start),
        }
    }

    /// The point at arc length `s` from the start.
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        match *self {
            Curve::Segment { a, b } => {
                let l = self.length();
                let t = if l > 0.0 { s / l } else { 0.0 };
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            }
            Curve::Arc { center, radius, start, .. } => {
                let th = start + s / radius;
                [center[0] + radius * th.cos(), center[1] + radius * th.sin()]
            }
        }
    }

    /// Unit tangent at arc length `s` (direction of increasing `s`).
    pub fn tangent_at(&self, s: f64) -> [f64; 2] {
        match *self {
            Curve::Segment { a, b } => {
                let l = self.length();
                [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
            }
            Curve::Arc { radius, start, .. } => {
                let th = start + s / radius;
                [-th.sin(), th.cos()]
            }
        }
    }

    /// Closest point of the curve to `p`.
    pub fn project(&self, p: [f64; 2]) -> Projection {
        match *self {
            Curve::Segment { a, b } => {
                let d = [b[0] - a[0], b[1] - a[1]];
                let l2 = d[0] * d[0] + d[1] * d[1];
                let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2;
                let interior = t > 0.0 && t < 1.0;
                let tc = t.clamp(0.0, 1.0);
                let q = [a[0] + tc * d[0], a[1] + tc * d[1]];
                let distance = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                Projection { point: q, s: tc * l2.sqrt(), distance, interior }
            }
            Curve::Arc { center, radius, start, end } => {
                let v = [p[0] - center[0], p[1] - center[1]];
                let mut th = v[1].atan2(v[0]);
                // bring th into [start, start + 2π)
                let two_pi = 2.0 * std::f64::consts::PI;
                while th < start {
                    th += two_pi;
                }
                while th >= start + two_pi {
                    th -= two_pi;
                }
                let (thc, interior) = if th <= end {
                    (th, th > start && th < end)
                } else {
                    // past the end: clamp to the nearer end
                    let to_end = th - end;
                    let to_start = start + two_pi - th;
                    (if to_end <= to_start { end } else { start }, false)
                };
                let q = [center[0] + radius * thc.cos(), center[1] + radius * thc.sin()];
                let distance = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                Projection { point: q, s: radius * (thc - start), distance, interior }
            }
        }
    }

    /// Whether the foot of the perpendicular from `p` falls on the curve, within `tol` (m)
    /// of its ends: `p` lies in the strip (or annular sector) directly in front of or behind it.
    pub fn covers(&self, p: [f64; 2], tol: f64) -> bool {
        match *self {
            Curve::Segment { a, b } => {
                let d = [b[0] - a[0], b[1] - a[1]];
                let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let s = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l;
                s >= -tol && s <= l + tol
            }
            Curve::Arc { center, radius, start, end } => {
                if end - start >= 2.0 * std::f64::consts::PI - 1e-12 {
                    return true;
                }
                let v = [p[0] - center[0], p[1] - center[1]];
                let two_pi = 2.0 * std::f64::consts::PI;
                let mut th = v[1].atan2(v[0]);
                while th < start - 1e-12 {
                    th += two_pi;
                }
                while th >= start + two_pi {
                    th -= two_pi;
                }
                let tol_angle = tol / radius;
                th <= end + tol_angle || th >= start + two_pi - tol_angle
            }
        }
    }

    /// The right-hand unit normal `[t_y, −t_x]` of the traversal direction at arc length `s`.
    pub fn right_normal(&self, s: f64) -> [f64; 2] {
        let t = self.tangent_at(s);
        [t[1], -t[0]]
    }

    /// Distance from `p` to the curve.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        self.project(p).distance
    }

    /// Outward normal of `shape` at arc length `s`: the side of the curve on which points just
    /// off it are outside the shape. `None` when both or neither side is outside (the curve is
    /// not on the boundary there).
    pub fn outward_normal(&self, shape: &Shape, s: f64, h: f64) -> Option<[f64; 2]> {
        let q = self.point_at(s);
        let t = self.tangent_at(s);
        let n = [t[1], -t[0]];
        let plus = [q[0] + h * n[0], q[1] + h * n[1]];
        let minus = [q[0] - h * n[0], q[1] - h * n[1]];
        match (shape.contains(plus), shape.contains(minus)) {
            (false, true) => Some(n),
            (true, false) => Some([-n[0], -n[1]]),
            _ => None,
        }
    }
}
