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

pub fn validate(ctx: &Ctx, raw: Option<&KernelRaw>) -> Result<KernelSpec, SceneError> {
    let default = KernelRaw::default();
    let raw = raw.unwrap_or(&default);
    let scheme = match raw.scheme.as_deref() {
        None => SchemeKind::Consistent,
        Some(name) => SchemeKind::from_name(name)
            .ok_or_else(|| ctx.err_at("scheme", format!("expected `paper`, `consistent`, `variational` or `lsmps`, got {name:?}")))?,
    };
    let radius =
        ctx.number("radius", raw.radius, Some(schemes::info(scheme).default_radius), 1.0, 6.0, true, false, "units of the spacing")?;
    let stabilization = ctx.number("stabilization", raw.stabilization, Some(1.0), 0.0, 100.0, false, false, "")?;
    Ok(KernelSpec { radius, scheme, stabilization })
}
