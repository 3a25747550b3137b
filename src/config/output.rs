//! `output`: run directory, fields, output times, checkpoints and history probes.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
use mpscreep_core::boundary::BoundaryCondition;
use mpscreep_core::fields::Field;
use mpscreep_core::march::{Axis, CheckpointEvery, History};
use mpscreep_core::particles::ParticleSpec;
use mpscreep_core::schedule::Segment;

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputRaw {
    pub dir: Option<String>,
    pub fields: Option<Vec<String>>,
    pub times: Option<Vec<f64>>,
    pub checkpoint_every: Option<CheckpointRaw>,
    pub history: Option<HistoryRaw>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointRaw {
    pub steps: Option<u64>,
    pub hours: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryRaw {
    pub region: Option<String>,
    pub axis: Option<String>,
}

/// Validated `output` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputSpec {
    /// The run directory; default `runs/<scene file name without extension>`.
    pub dir: PathBuf,
    pub fields: Vec<Field>,
    /// Output times of the creep march (h), increasing, > 0; the end time is always added.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub times: Vec<f64>,
    pub checkpoint_every: CheckpointEvery,
    pub history: History,
}

impl OutputSpec {
    pub fn wants(&self, f: Field) -> bool {
        self.fields.contains(&f)
    }
}

pub fn validate(
    ctx: &Ctx,
    raw: Option<&OutputRaw>,
    file: &Path,
    boundary: &[BoundaryCondition],
    particles: &ParticleSpec,
    loading: &[Segment],
) -> Result<OutputSpec, SceneError> {
    let default = OutputRaw::default();
    let raw = raw.unwrap_or(&default);
    let dir = match &raw.dir {
        Some(d) if d.trim().is_empty() => return Err(ctx.err_at("dir", "expected a directory path, got an empty string")),
        Some(d) => PathBuf::from(d),
        None => {
            let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
            PathBuf::from("runs").join(stem)
        }
    };
    let mut fields = Vec::new();
    match &raw.fields {
        None => fields.extend(Field::ALL),
        Some(list) => {
            for (i, f) in list.iter().enumerate() {
                let field = Field::from_name(f).ok_or_else(|| {
                    let names: Vec<&str> = Field::ALL.iter().map(|g| g.name()).collect();
                    ctx.key("fields").index(i).err(format!("unknown field {f:?}; expected one of {}", names.join(", ")))
                })?;
                if !fields.contains(&field) {
                    fields.push(field);
                }
            }
            fields.sort();
        }
    }
    let mut times = raw.times.clone().unwrap_or_default();
    for (i, t) in times.iter().enumerate() {
        if !t.is_finite() || *t <= 0.0 {
            return Err(ctx.key("times").index(i).err(format!("expected a time > 0 (h), got {t}")));
        }
        if i > 0 && *t <= times[i - 1] {
            return Err(ctx.key("times").index(i).err(format!("expected increasing times (h), got {} after {}", t, times[i - 1])));
        }
    }
    let end = mpscreep_core::schedule::schedule_end(loading);
    if let Some(last) = times.last() {
        if *last > end * (1.0 + 1e-12) {
            return Err(ctx.err_at("times", format!("the last output time {last} h is after the end of the load schedule ({end} h)")));
        }
    }
    if end > 0.0 && times.last().is_none_or(|l| (l - end).abs() > 1e-9 * end) {
        times.push(end);
    }
    let checkpoint_every = match &raw.checkpoint_every {
        None => CheckpointEvery::Steps(100),
        Some(c) => match (c.steps, c.hours) {
            (Some(n), None) if n >= 1 => CheckpointEvery::Steps(n),
            (None, Some(h)) => CheckpointEvery::Hours(ctx.key("checkpoint_every").positive("hours", Some(h), None, "h")?),
            _ => return Err(ctx.err_at("checkpoint_every", "expected {steps: n} (n ≥ 1) or {hours: h} (h > 0)")),
        },
    };
    let hraw = raw.history.clone().unwrap_or_default();
    let region = hraw.region.unwrap_or_else(|| "body".into());
    if region != "body" && !boundary.iter().any(|b| b.name == region) && !particles.groups.iter().any(|g| g.name == region) {
        return Err(ctx.key("history").err_at(
            "region",
            format!("unknown region {region:?}: expected `body`, a boundary condition's name or a particles.groups name"),
        ));
    }
    let axis = match hraw.axis.as_deref() {
        None | Some("y") => Axis::Y,
        Some("x") => Axis::X,
        Some(o) => return Err(ctx.key("history").err_at("axis", format!("expected `x` or `y`, got {o:?}"))),
    };
    Ok(OutputSpec { dir, fields, times, checkpoint_every, history: History { region, axis } })
}
