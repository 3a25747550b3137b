//! `solver`: the linear solver of the preload and creep stages.

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
use mpscreep_core::solve::{LinearMethod, LuLibrary, PreconditionerKind, SolverSpec};

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SolverRaw {
    pub linear: Option<String>,
    pub preconditioner: Option<String>,
    pub lu: Option<String>,
    pub residual_tolerance: Option<f64>,
    pub iterative_tolerance: Option<f64>,
    pub max_iterations: Option<u64>,
}

pub fn validate(ctx: &Ctx, raw: Option<&SolverRaw>) -> Result<SolverSpec, SceneError> {
    let default = SolverRaw::default();
    let raw = raw.unwrap_or(&default);
    let linear = match raw.linear.as_deref() {
        None | Some("direct") => LinearMethod::Direct,
        Some("iterative") => LinearMethod::Iterative,
        Some(o) => return Err(ctx.err_at("linear", format!("expected `direct` or `iterative`, got {o:?}"))),
    };
    let preconditioner = match raw.preconditioner.as_deref() {
        None | Some("amg") => PreconditionerKind::Amg,
        Some("ilu0") => PreconditionerKind::Ilu0,
        Some(o) => return Err(ctx.err_at("preconditioner", format!("expected `amg` or `ilu0`, got {o:?}"))),
    };
    let lu = match raw.lu.as_deref() {
        None | Some("faer") => LuLibrary::Faer,
        Some("umfpack") if cfg!(feature = "suitesparse") => LuLibrary::Umfpack,
        Some("umfpack") => {
            return Err(
                ctx.err_at("lu", "`umfpack` needs a build with the cargo feature `suitesparse` (on by default); this build has faer only")
            )
        }
        Some(o) => return Err(ctx.err_at("lu", format!("expected `faer` or `umfpack`, got {o:?}"))),
    };
    let residual_tolerance = ctx.number("residual_tolerance", raw.residual_tolerance, Some(1e-8), 0.0, 1e-2, true, false, "")?;
    let iterative_tolerance = ctx.number("iterative_tolerance", raw.iterative_tolerance, Some(1e-10), 0.0, 1e-2, true, false, "")?;
    let max_iterations = raw.max_iterations.unwrap_or(20000);
    if max_iterations == 0 {
        return Err(ctx.err_at("max_iterations", "expected an integer >= 1"));
    }
    Ok(SolverSpec { linear, lu, preconditioner, residual_tolerance, iterative_tolerance, max_iterations })
}
