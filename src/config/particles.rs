//! `particles`: spacing, lattice, jitter and named particle groups.

use serde::{Deserialize, Serialize};

use super::geometry::{self as geo_cfg, ShapeRaw};
use super::{check_name, Ctx};
use crate::error::SceneError;
use mpscreep_core::geometry::Shape;
use mpscreep_core::kernel::Lattice;
use mpscreep_core::particles::{Group, ParticleSpec};

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesRaw {
    pub spacing: Option<f64>,
    pub lattice: Option<String>,
    pub jitter: Option<f64>,
    pub seed: Option<u64>,
    pub anchor: Option<[f64; 2]>,
    pub boundary_layers: Option<f64>,
    pub groups: Option<Vec<GroupRaw>>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GroupRaw {
    pub name: Option<String>,
    pub region: Option<ShapeRaw>,
}

/// `default_layers`: the conforming layers of a scene that does not set `boundary_layers`
/// (one where the boundary is curved and the scheme allows them, else none).
pub fn validate(ctx: &Ctx, raw: Option<&ParticlesRaw>, geometry: &Shape, default_layers: u32) -> Result<ParticleSpec, SceneError> {
    let raw = raw.ok_or_else(|| ctx.err("missing: expected a section with at least `spacing` (m)"))?;
    let spacing = ctx.positive("spacing", raw.spacing, None, "m")?;
    let size = geometry.bbox().size();
    let smallest = size[0].min(size[1]);
    if spacing > smallest / 2.0 {
        return Err(ctx.err_at(
            "spacing",
            format!("expected a spacing of at most half the body's smaller extent ({:.6} m), got {spacing}", smallest / 2.0),
        ));
    }
    // Cells along each side, then their product: (w h) / l0² overflows to inf / inf = NaN for
    // sizes and spacings near the largest double, and NaN passed every comparison (issue 15).
    let cells = (size[0] / spacing) * (size[1] / spacing);
    if !cells.is_finite() || cells > 5.0e7 {
        return Err(ctx.err_at("spacing", format!("{spacing} m gives about {cells:.2e} particles; more than 5e7 is refused")));
    }
    let lattice = match raw.lattice.as_deref() {
        None | Some("square") => Lattice::Square,
        Some("hex") => Lattice::Hex,
        Some(other) => return Err(ctx.err_at("lattice", format!("expected `square` or `hex`, got {other:?}"))),
    };
    let jitter = ctx.number("jitter", raw.jitter, Some(0.0), 0.0, 0.45, false, true, "fraction of the spacing")?;
    let seed = raw.seed.unwrap_or(0);
    let anchor = match raw.anchor {
        None => None,
        Some(a) => {
            let a = ctx.vec2("anchor", Some(a), "m")?;
            // Moving the anchor by whole spacings leaves the lattice as it is, so a point far
            // away only costs precision (and overflows the lattice index range): refuse it.
            let bb = geometry.bbox();
            let reach = size[0].max(size[1]);
            let inside = (0..2).all(|k| a[k] >= bb.min[k] - reach && a[k] <= bb.max[k] + reach);
            if !inside {
                return Err(ctx.err_at(
                    "anchor",
                    format!(
                        "expected a point within the body's bounding box enlarged by its size ([{}, {}] to [{}, {}] m), got [{}, {}]",
                        bb.min[0] - reach,
                        bb.min[1] - reach,
                        bb.max[0] + reach,
                        bb.max[1] + reach,
                        a[0],
                        a[1]
                    ),
                ));
            }
            Some(a)
        }
    };
    let boundary_layers = match raw.boundary_layers {
        None => default_layers,
        Some(k) if k.fract() == 0.0 && (0.0..=4.0).contains(&k) => k as u32,
        Some(k) => return Err(ctx.err_at("boundary_layers", format!("expected a whole number from 0 to 4 (layers), got {k}"))),
    };
    let mut groups = Vec::new();
    for (i, g) in raw.groups.iter().flatten().enumerate() {
        let c = ctx.key("groups").index(i);
        let name = c.required("name", &g.name, "a group name")?;
        check_name(&c.key("name"), &name)?;
        if groups.iter().any(|h: &Group| h.name == name) {
            return Err(c.err_at("name", format!("the group name {name:?} is used twice")));
        }
        let region =
            geo_cfg::validate(&c.key("region"), g.region.as_ref().ok_or_else(|| c.err_at("region", "missing: expected a shape"))?)?;
        groups.push(Group { name, region });
    }
    Ok(ParticleSpec { spacing, lattice, jitter, seed, anchor, boundary_layers, groups })
}
