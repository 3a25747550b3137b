//! `loading` (the load schedule) and `time` (the creep march's integrator and step control).

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
use mpscreep_core::boundary::{BoundaryCondition, BoundaryKind};
use mpscreep_core::integrate::Integrator;
use mpscreep_core::march::TimeSpec;
use mpscreep_core::material::Material;
use mpscreep_core::schedule::{schedule_end, visit, HoldControl, Segment};

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentRaw {
    pub load: Option<LoadRaw>,
    pub hold: Option<HoldRaw>,
    pub unload: Option<UnloadRaw>,
    pub cycles: Option<CyclesRaw>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadRaw {
    pub factor: Option<f64>,
    pub ramp: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HoldRaw {
    pub duration: Option<f64>,
    pub control: Option<String>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UnloadRaw {
    pub ramp: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CyclesRaw {
    pub count: Option<u64>,
    pub segments: Option<Vec<SegmentRaw>>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeRaw {
    pub integrator: Option<String>,
    pub tolerance: Option<f64>,
    pub creep_ratio: Option<f64>,
    pub first_step: Option<f64>,
    pub max_step: Option<f64>,
    pub min_step: Option<f64>,
    pub max_steps: Option<u64>,
    pub fixed_step: Option<bool>,
    pub max_iterations: Option<u64>,
    pub iteration_tolerance: Option<f64>,
}

fn segment(ctx: &Ctx, raw: &SegmentRaw, depth: usize) -> Result<Segment, SceneError> {
    let n = [raw.load.is_some(), raw.hold.is_some(), raw.unload.is_some(), raw.cycles.is_some()].iter().filter(|b| **b).count();
    if n != 1 {
        return Err(ctx.err("expected exactly one of `load`, `hold`, `unload`, `cycles`"));
    }
    if let Some(l) = &raw.load {
        let c = ctx.key("load");
        let factor = c.number("factor", l.factor, Some(1.0), -1e3, 1e3, false, false, "")?;
        let ramp = c.number("ramp", l.ramp, Some(0.0), 0.0, f64::INFINITY, false, true, "h")?;
        return Ok(Segment::Load { factor, ramp });
    }
    if let Some(h) = &raw.hold {
        let c = ctx.key("hold");
        let duration = c.positive("duration", h.duration, None, "h")?;
        let control = match h.control.as_deref() {
            None | Some("load") => HoldControl::Load,
            Some("displacement") => HoldControl::Displacement,
            Some(o) => return Err(c.err_at("control", format!("expected `load` or `displacement`, got {o:?}"))),
        };
        return Ok(Segment::Hold { duration, control });
    }
    if let Some(u) = &raw.unload {
        let c = ctx.key("unload");
        let ramp = c.number("ramp", u.ramp, Some(0.0), 0.0, f64::INFINITY, false, true, "h")?;
        return Ok(Segment::Unload { ramp });
    }
    let cy = raw.cycles.as_ref().expect("checked");
    let c = ctx.key("cycles");
    if depth > 0 {
        return Err(c.err("cycles cannot be nested"));
    }
    let count = c.required("count", &cy.count, "a number of cycles ≥ 1")?;
    if count == 0 || count > 1_000_000 {
        return Err(c.err_at("count", format!("expected an integer in [1, 1000000], got {count}")));
    }
    let list = c.required("segments", &cy.segments, "a list of segments")?;
    if list.is_empty() {
        return Err(c.err_at("segments", "expected at least one segment"));
    }
    let segments =
        list.iter().enumerate().map(|(i, s)| segment(&c.key("segments").index(i), s, depth + 1)).collect::<Result<Vec<_>, _>>()?;
    Ok(Segment::Cycles { count, segments })
}

pub fn validate(
    ctx: &Ctx,
    raw: Option<&[SegmentRaw]>,
    time: Option<&TimeRaw>,
    material: &Material,
    boundary: &[BoundaryCondition],
) -> Result<(Vec<Segment>, Option<TimeSpec>), SceneError> {
    let has_creep = material.creep.is_some();
    if !has_creep {
        if raw.is_some_and(|r| !r.is_empty()) {
            return Err(ctx.err_at("loading", "a load schedule needs a creep law (material.creep)"));
        }
        if time.is_some() {
            return Err(ctx.err_at("time", "the `time` section needs a creep law (material.creep)"));
        }
        return Ok((Vec::new(), None));
    }
    let c = ctx.key("loading");
    let list = raw.filter(|r| !r.is_empty()).ok_or_else(|| c.err("missing: a creep scene needs a load schedule (a list of segments)"))?;
    let segments = list.iter().enumerate().map(|(i, s)| segment(&c.index(i), s, 0)).collect::<Result<Vec<_>, _>>()?;
    match segments.first() {
        Some(Segment::Load { ramp, .. }) if *ramp == 0.0 => {}
        _ => {
            return Err(c
                .index(0)
                .err("the schedule must start with a step load (`load: {factor: f}` with ramp 0): it is the elastic preload"))
        }
    }
    let has_traction = boundary.iter().any(|b| matches!(b.kind, BoundaryKind::Traction(_)));
    let mut any_disp_hold = false;
    visit(&segments, &mut |s| {
        if let Segment::Hold { control: HoldControl::Displacement, .. } = s {
            any_disp_hold = true;
        }
    });
    if any_disp_hold && !has_traction {
        return Err(c.err("a hold with `control: displacement` needs a traction condition whose displacement it holds"));
    }
    let end = schedule_end(&segments);
    if end <= 0.0 {
        return Err(c.err("the schedule has zero duration: add a `hold`"));
    }
    // Negated on purpose: a NaN duration is refused too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(end <= 1e8) {
        return Err(c.err(format!("the schedule lasts {} h; more than 1e8 h (11 400 years) is refused", super::show_number(end))));
    }
    let t = time.cloned().unwrap_or_default();
    let tc = ctx.key("time");
    let integrator = match t.integrator.as_deref() {
        None | Some("exponential") => Integrator::Exponential,
        Some("euler") => Integrator::Euler,
        Some("implicit") => Integrator::Implicit,
        Some("heun") => Integrator::Heun,
        Some("trbdf2") => Integrator::TrBdf2,
        Some("sdirk2") => Integrator::Sdirk2,
        Some(o) => {
            return Err(
                tc.err_at("integrator", format!("expected `euler`, `exponential`, `heun`, `implicit`, `trbdf2` or `sdirk2`, got {o:?}"))
            )
        }
    };
    let tolerance = tc.number("tolerance", t.tolerance, Some(1e-4), 0.0, 0.1, true, false, "")?;
    let creep_ratio = tc.number("creep_ratio", t.creep_ratio, Some(0.1), 0.0, 10.0, true, false, "")?;
    let first_step = tc.positive("first_step", t.first_step, Some(1e-3), "h")?;
    let max_step = tc.positive("max_step", t.max_step, Some(100.0), "h")?;
    if max_step < first_step {
        return Err(tc.err_at("max_step", format!("expected max_step ≥ first_step ({first_step} h), got {max_step}")));
    }
    let min_step = tc.positive("min_step", t.min_step, Some(1e-9), "h")?;
    if min_step > first_step {
        return Err(tc.err_at("min_step", format!("expected min_step ≤ first_step ({first_step} h), got {min_step}")));
    }
    let max_steps = t.max_steps.unwrap_or(10_000_000);
    if max_steps == 0 {
        return Err(tc.err_at("max_steps", "expected an integer ≥ 1"));
    }
    let fixed_step = t.fixed_step.unwrap_or(false);
    let max_iterations = t.max_iterations.unwrap_or(TimeSpec::DEFAULT_MAX_ITERATIONS);
    if max_iterations == 0 {
        return Err(tc.err_at("max_iterations", "expected an integer ≥ 1"));
    }
    let iteration_tolerance =
        tc.number("iteration_tolerance", t.iteration_tolerance, Some(TimeSpec::DEFAULT_ITERATION_TOLERANCE), 0.0, 1e-3, true, false, "")?;
    Ok((
        segments,
        Some(TimeSpec {
            integrator,
            tolerance,
            creep_ratio,
            first_step,
            max_step,
            min_step,
            max_steps,
            fixed_step,
            max_iterations,
            iteration_tolerance,
        }),
    ))
}
