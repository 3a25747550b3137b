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
}

impl SchemeKind {
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Paper => "paper",
            SchemeKind::Consistent => "consistent",
            SchemeKind::Variational => "variational",
        }
    }
}

/// Validated `kernel` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KernelSpec {
    /// r_e / l0, in (1, 6]; default 2.1.
    pub radius: f64,
    pub scheme: SchemeKind,
    /// Pair stabilisation factor α of the `variational` scheme, in [0, 100]; default 1.
    pub stabilization: f64,
}

pub fn validate(ctx: &Ctx, raw: Option<&KernelRaw>) -> Result<KernelSpec, SceneError> {
    let default = KernelRaw::default();
    let raw = raw.unwrap_or(&default);
    let radius = ctx.number("radius", raw.radius, Some(2.1), 1.0, 6.0, true, false, "units of the spacing")?;
    let scheme = match raw.scheme.as_deref() {
        None | Some("consistent") => SchemeKind::Consistent,
        Some("paper") => SchemeKind::Paper,
        Some("variational") => SchemeKind::Variational,
        Some(other) => {
            return Err(ctx.err_at("scheme", format!("expected `paper`, `consistent` or `variational`, got {other:?}")))
        }
    };
    let stabilization = ctx.number("stabilization", raw.stabilization, Some(1.0), 0.0, 100.0, false, false, "")?;
    Ok(KernelSpec { radius, scheme, stabilization })
}
