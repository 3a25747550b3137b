//! `material.creep`: the creep law and its parameters (interface; filled in by the creep-law work).

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CreepRaw {
    pub law: Option<String>,
    pub alpha: Option<f64>,
    pub hardening: Option<String>,
}

/// How the creep strain hardens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Hardening {
    Units,
    Time,
    Strain,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreepSpec {
    pub law: String,
    pub alpha: f64,
    pub hardening: Hardening,
}

pub fn validate(ctx: &Ctx, raw: &CreepRaw, _temperature_c: f64) -> Result<CreepSpec, SceneError> {
    let law = ctx.required("law", &raw.law, "a creep law")?;
    let alpha = ctx.positive("alpha", raw.alpha, Some(1.0), "")?;
    Ok(CreepSpec { law, alpha, hardening: Hardening::Units })
}
