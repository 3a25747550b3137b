//! `kernel`: the MPS weight's radius and the discretisation scheme.

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
use mpscreep_core::kernel::{KernelSpec, SchemeKind};
use mpscreep_core::schemes;

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KernelRaw {
    pub radius: Option<f64>,
    pub scheme: Option<String>,
    pub stabilization: Option<f64>,
}

/// `curved`: whether the body's boundary has an arc. The default scheme is the accurate and
/// fast one for the body: `lifted` where the boundary is curved (second order there, elastic
/// and under creep; `consistent` is 8–14 % off at a hole or bore), `consistent` where it is
/// straight (exact for the paper's plates and about 9× faster than `lifted` on the creep
/// plate, docs/verification.md, "Choosing a scheme").
pub fn validate(ctx: &Ctx, raw: Option<&KernelRaw>, curved: bool) -> Result<KernelSpec, SceneError> {
    let default = KernelRaw::default();
    let raw = raw.unwrap_or(&default);
    let scheme = match raw.scheme.as_deref() {
        None if curved => SchemeKind::Lifted,
        None => SchemeKind::Consistent,
        Some(name) => SchemeKind::from_name(name).ok_or_else(|| {
            ctx.err_at("scheme", format!("expected `lifted`, `lsmps`, `variational`, `consistent` or `paper`, got {name:?}"))
        })?,
    };
    let radius =
        ctx.number("radius", raw.radius, Some(schemes::info(scheme).default_radius), 1.0, 6.0, true, false, "units of the spacing")?;
    let stabilization = ctx.number("stabilization", raw.stabilization, Some(1.0), 0.0, 100.0, false, false, "")?;
    Ok(KernelSpec { radius, scheme, stabilization })
}
