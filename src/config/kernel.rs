//! `kernel`: the MPS weight's radius and the discretisation scheme.

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KernelRaw {
    pub radius: Option<f64>,
    pub scheme: Option<String>,
    pub stabilization: Option<f64>,
}

/// The discretisation of the Navier operator (physics.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum SchemeKind {
    /// The paper's operators as reconstructed: λ0 Laplacian, d/n0 divergence and rotation.
    Paper,
    /// r² Laplacian, corrected divergence and rotation, deficit traction (default).
    Consistent,
    /// Energy form: corrected deformation gradient plus a pair stabilisation (symmetric).
    Variational,
    /// Least squares on a quadratic Taylor basis (Tamai & Koshizuka 2014): strong-form
    /// Navier rows, traction rows on free and loaded surfaces; second order.
    Lsmps,
}

impl SchemeKind {
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Paper => "paper",
            SchemeKind::Consistent => "consistent",
            SchemeKind::Variational => "variational",
            SchemeKind::Lsmps => "lsmps",
        }
    }

    /// Every scheme, in the order of the documentation.
    pub const ALL: [SchemeKind; 4] = [SchemeKind::Paper, SchemeKind::Consistent, SchemeKind::Variational, SchemeKind::Lsmps];

    /// The scheme of a name (`paper`, `consistent`, `variational`, `lsmps`).
    pub fn from_name(name: &str) -> Option<SchemeKind> {
        SchemeKind::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// The default r_e / l0 of a scheme: 2.1, and 3.1 for `lsmps`, whose quadratic fits need
/// more neighbours than the five they fit (at 2.1 a jittered set gives erratic errors:
/// docs/verification.md, "LSMPS").
pub fn default_radius(scheme: SchemeKind) -> f64 {
    match scheme {
        SchemeKind::Lsmps => 3.1,
        _ => 2.1,
    }
}

/// Validated `kernel` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KernelSpec {
    /// r_e / l0, in (1, 6]; default [`default_radius`] (2.1, 3.1 for `lsmps`).
    pub radius: f64,
    pub scheme: SchemeKind,
    /// Pair stabilisation factor α of the `variational` scheme, in [0, 100]; default 1.
    pub stabilization: f64,
}

pub fn validate(ctx: &Ctx, raw: Option<&KernelRaw>) -> Result<KernelSpec, SceneError> {
    let default = KernelRaw::default();
    let raw = raw.unwrap_or(&default);
    let scheme = match raw.scheme.as_deref() {
        None => SchemeKind::Consistent,
        Some(name) => SchemeKind::from_name(name).ok_or_else(|| {
            ctx.err_at("scheme", format!("expected `paper`, `consistent`, `variational` or `lsmps`, got {name:?}"))
        })?,
    };
    let radius = ctx.number("radius", raw.radius, Some(default_radius(scheme)), 1.0, 6.0, true, false, "units of the spacing")?;
    let stabilization = ctx.number("stabilization", raw.stabilization, Some(1.0), 0.0, 100.0, false, false, "")?;
    Ok(KernelSpec { radius, scheme, stabilization })
}
