//! `material`: plane mode, elastic constants, thickness, temperature and the creep law.

use serde::{Deserialize, Serialize};

use super::creep::{self, CreepRaw};
use super::Ctx;
use crate::error::SceneError;
use mpscreep_core::material::{Material, PlaneMode};

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialRaw {
    pub plane: Option<String>,
    #[serde(rename = "E")]
    pub e: Option<f64>,
    pub nu: Option<f64>,
    pub thickness: Option<f64>,
    pub temperature: Option<f64>,
    pub creep: Option<CreepRaw>,
}

pub fn validate(ctx: &Ctx, raw: Option<&MaterialRaw>) -> Result<Material, SceneError> {
    let raw = raw.ok_or_else(|| ctx.err("missing: expected a section with at least E (MPa) and nu"))?;
    let plane = match raw.plane.as_deref() {
        None | Some("stress") => PlaneMode::Stress,
        Some("strain") => PlaneMode::Strain,
        Some(other) => return Err(ctx.err_at("plane", format!("expected `stress` or `strain`, got {other:?}"))),
    };
    let e = ctx.positive("E", raw.e, None, "MPa")?;
    let nu = ctx.number("nu", raw.nu, None, -1.0, 0.5, true, true, "")?;
    let thickness = ctx.positive("thickness", raw.thickness, Some(1.0), "m")?;
    let temperature = match raw.temperature {
        None => None,
        Some(t) => Some(ctx.number("temperature", Some(t), None, -273.15, 2000.0, true, false, "°C")?),
    };
    let creep = match &raw.creep {
        None => None,
        Some(c) => {
            let t = temperature.ok_or_else(|| ctx.err_at("temperature", "missing: a creep law needs the temperature (°C)"))?;
            Some(creep::validate(&ctx.key("creep"), c, t)?)
        }
    };
    Ok(Material { plane, e, nu, thickness, temperature, creep })
}
