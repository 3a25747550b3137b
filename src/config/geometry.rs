//! `geometry`: the body as a shape tree (rectangle, circle, polygon, union, difference, holes).

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
pub use mpscreep_core::geometry::Shape;

/// Raw shape: exactly one of `rectangle`, `circle`, `polygon`, `union`, `difference`, with
/// optional `holes` subtracted from it.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeRaw {
    pub rectangle: Option<RectangleRaw>,
    pub circle: Option<CircleRaw>,
    pub polygon: Option<PolygonRaw>,
    pub union: Option<Vec<ShapeRaw>>,
    pub difference: Option<DifferenceRaw>,
    pub holes: Option<Vec<ShapeRaw>>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleRaw {
    pub min: Option<[f64; 2]>,
    pub max: Option<[f64; 2]>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CircleRaw {
    pub center: Option<[f64; 2]>,
    pub radius: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonRaw {
    pub points: Option<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DifferenceRaw {
    pub base: Option<Box<ShapeRaw>>,
    pub minus: Option<Vec<ShapeRaw>>,
}

/// The largest coordinate (and radius) magnitude a shape may have (m): far beyond any
/// structure, and small enough that no derived size (areas, squared distances, particle
/// counts) overflows (issue 15: a rectangle of [1e308, 1e308] gave NaN counts).
pub const MAX_COORDINATE: f64 = 1e12;

/// Refuses a point beyond [`MAX_COORDINATE`] at the key of `c`.
fn ordinary(c: &Ctx, x: [f64; 2]) -> Result<(), SceneError> {
    if x.iter().all(|v| v.abs() <= MAX_COORDINATE) {
        return Ok(());
    }
    Err(c.err(format!(
        "expected coordinates of at most {} m in magnitude, got [{}, {}]",
        super::show_number(MAX_COORDINATE),
        super::show_number(x[0]),
        super::show_number(x[1])
    )))
}

/// Validates a shape tree.
pub fn validate(ctx: &Ctx, raw: &ShapeRaw) -> Result<Shape, SceneError> {
    let mut given = Vec::new();
    if raw.rectangle.is_some() {
        given.push("rectangle");
    }
    if raw.circle.is_some() {
        given.push("circle");
    }
    if raw.polygon.is_some() {
        given.push("polygon");
    }
    if raw.union.is_some() {
        given.push("union");
    }
    if raw.difference.is_some() {
        given.push("difference");
    }
    if given.len() != 1 {
        return Err(ctx.err(format!(
            "expected exactly one of rectangle, circle, polygon, union, difference; got {}",
            if given.is_empty() { "none".to_string() } else { given.join(", ") }
        )));
    }
    let shape = if let Some(r) = &raw.rectangle {
        let c = ctx.key("rectangle");
        let min = c.vec2("min", r.min, "m")?;
        let max = c.vec2("max", r.max, "m")?;
        ordinary(&c.key("min"), min)?;
        ordinary(&c.key("max"), max)?;
        if !(max[0] > min[0] && max[1] > min[1]) {
            return Err(c.err_at("max", format!("expected max > min in both x and y, got min {min:?}, max {max:?}")));
        }
        Shape::Rectangle { min, max }
    } else if let Some(c0) = &raw.circle {
        let c = ctx.key("circle");
        let center = c.vec2("center", c0.center, "m")?;
        let radius = c.positive("radius", c0.radius, None, "m")?;
        ordinary(&c.key("center"), center)?;
        if center[0].abs().max(center[1].abs()) + radius > MAX_COORDINATE {
            return Err(c.err_at(
                "radius",
                format!(
                    "expected the circle within {} m of the origin, got radius {}",
                    super::show_number(MAX_COORDINATE),
                    super::show_number(radius)
                ),
            ));
        }
        Shape::Circle { center, radius }
    } else if let Some(p) = &raw.polygon {
        let c = ctx.key("polygon");
        let points = c.required("points", &p.points, "a list of at least 3 points [x, y] (m)")?;
        if points.len() < 3 {
            return Err(c.err_at("points", format!("expected at least 3 points, got {}", points.len())));
        }
        for (i, q) in points.iter().enumerate() {
            if !q[0].is_finite() || !q[1].is_finite() {
                return Err(c.key("points").index(i).err("expected finite coordinates (m)"));
            }
            ordinary(&c.key("points").index(i), *q)?;
        }
        let area = mpscreep_core::geometry::polygon_signed_area(&points);
        if !area.is_finite() {
            return Err(c.err_at(
                "points",
                format!("the polygon's area overflows ({}): expected coordinates of ordinary size (m)", super::show_number(area)),
            ));
        }
        if area.abs() < 1e-300 {
            return Err(c.err_at("points", "the polygon has zero area"));
        }
        if mpscreep_core::geometry::polygon_self_intersects(&points) {
            return Err(c.err_at("points", "the polygon intersects itself"));
        }
        // Store counter-clockwise.
        let mut points = points;
        if area < 0.0 {
            points.reverse();
        }
        Shape::Polygon { points }
    } else if let Some(list) = &raw.union {
        let c = ctx.key("union");
        if list.is_empty() {
            return Err(c.err("expected a list of at least one shape"));
        }
        let parts = list.iter().enumerate().map(|(i, s)| validate(&c.index(i), s)).collect::<Result<Vec<_>, _>>()?;
        Shape::Union(parts)
    } else {
        let d = raw.difference.as_ref().expect("checked above");
        let c = ctx.key("difference");
        let base = d.base.as_ref().ok_or_else(|| c.err_at("base", "missing: expected a shape"))?;
        let base = validate(&c.key("base"), base)?;
        let minus = d.minus.as_ref().ok_or_else(|| c.err_at("minus", "missing: expected a list of shapes"))?;
        let minus = minus.iter().enumerate().map(|(i, s)| validate(&c.key("minus").index(i), s)).collect::<Result<Vec<_>, _>>()?;
        Shape::Difference { base: Box::new(base), minus }
    };
    let shape = match &raw.holes {
        None => shape,
        Some(h) if h.is_empty() => shape,
        Some(h) => {
            let c = ctx.key("holes");
            let minus = h.iter().enumerate().map(|(i, s)| validate(&c.index(i), s)).collect::<Result<Vec<_>, _>>()?;
            Shape::Difference { base: Box::new(shape), minus }
        }
    };
    let b = shape.bbox();
    // Coordinates near the largest double give an infinite extent (and NaN particle counts
    // downstream): refuse them here, where they were written (issue 15).
    let size = b.size();
    if !(b.min.iter().chain(&b.max).chain(&size).all(|x| x.is_finite())) {
        return Err(ctx.err(format!(
            "the shape's extent overflows (bounding box [{}, {}] to [{}, {}] m, size [{}, {}] m): expected coordinates of ordinary size (m)",
            super::show_number(b.min[0]),
            super::show_number(b.min[1]),
            super::show_number(b.max[0]),
            super::show_number(b.max[1]),
            super::show_number(size[0]),
            super::show_number(size[1])
        )));
    }
    if !(b.max[0] > b.min[0] && b.max[1] > b.min[1]) {
        return Err(ctx.err("the shape is empty"));
    }
    Ok(shape)
}
