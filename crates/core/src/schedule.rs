//! The load schedule expanded into phases on the time axis.
//!
//! A `load`/`unload` with ramp 0 is a *jump* (an elastic re-equilibration at an instant);
//! with a ramp it is a *ramp* of the load factor, linear in time; a `hold` keeps the load
//! factor (control `load`) or the work-conjugate displacement of the traction edges (control
//! `displacement`) for its duration. Cycles are repeated in place.

use serde::Serialize;

/// What a hold keeps constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum HoldControl {
    /// The load factor (creep at constant load).
    Load,
    /// The work-conjugate displacement of the traction edges (stress relaxation): the
    /// tractions keep their shape and their magnitude follows from the held displacement.
    Displacement,
}

/// A segment of the load schedule. The load factor scales every traction condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Segment {
    /// Change the load factor to `factor`, linearly over `ramp` hours (0: a step).
    Load { factor: f64, ramp: f64 },
    /// Hold for `duration` hours.
    Hold { duration: f64, control: HoldControl },
    /// Change the load factor to 0 over `ramp` hours.
    Unload { ramp: f64 },
    /// Repeat `segments` `count` times.
    Cycles { count: u64, segments: Vec<Segment> },
}

/// Total duration of a schedule (h).
pub fn schedule_end(segments: &[Segment]) -> f64 {
    segments
        .iter()
        .map(|s| match s {
            Segment::Load { ramp, .. } | Segment::Unload { ramp } => *ramp,
            Segment::Hold { duration, .. } => *duration,
            Segment::Cycles { count, segments } => *count as f64 * schedule_end(segments),
        })
        .sum()
}

/// Calls `f` on every segment, cycles included (not expanded).
pub fn visit(segments: &[Segment], f: &mut impl FnMut(&Segment)) {
    for s in segments {
        f(s);
        if let Segment::Cycles { segments, .. } = s {
            visit(segments, f);
        }
    }
}

pub use Segment as LoadSegment;
/// A load schedule.
pub type Schedule = Vec<Segment>;

/// What a phase does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PhaseKind {
    /// The load factor changes instantly to `to` (no creep time).
    Jump { to: f64 },
    /// The load factor goes linearly from `from` to `to` over the phase.
    Ramp { from: f64, to: f64 },
    /// The load factor stays at `factor`.
    HoldLoad { factor: f64 },
    /// The traction edges' work-conjugate displacement stays at its value at the phase start.
    HoldDisplacement,
}

/// A phase of the expanded schedule, on `[start, end]` (h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    pub start: f64,
    pub end: f64,
    /// Index of the cycle this phase belongs to (0 outside cycles) and of the schedule segment.
    pub cycle: u64,
    pub segment: usize,
}

impl Phase {
    /// The load factor at time t (not defined for displacement holds: `None`).
    pub fn factor_at(&self, t: f64) -> Option<f64> {
        match self.kind {
            PhaseKind::Jump { to } => Some(to),
            PhaseKind::HoldLoad { factor } => Some(factor),
            PhaseKind::Ramp { from, to } => {
                let d = self.end - self.start;
                let s = if d > 0.0 { ((t - self.start) / d).clamp(0.0, 1.0) } else { 1.0 };
                Some(from + s * (to - from))
            }
            PhaseKind::HoldDisplacement => None,
        }
    }
    pub fn is_jump(&self) -> bool {
        matches!(self.kind, PhaseKind::Jump { .. })
    }
}

/// Expands a schedule into phases. The first segment (the preload) is a jump at t = 0.
/// Start and end times are accumulated exactly as sums of the segment durations in order.
pub fn expand(segments: &[Segment]) -> Vec<Phase> {
    let mut phases = Vec::new();
    let mut t = 0.0;
    let mut factor = 0.0;
    for (k, s) in segments.iter().enumerate() {
        push(s, k, 0, &mut t, &mut factor, &mut phases);
    }
    phases
}

fn push(s: &Segment, segment: usize, cycle: u64, t: &mut f64, factor: &mut f64, out: &mut Vec<Phase>) {
    match s {
        Segment::Load { factor: to, ramp } => ramp_to(*to, *ramp, segment, cycle, t, factor, out),
        Segment::Unload { ramp } => ramp_to(0.0, *ramp, segment, cycle, t, factor, out),
        Segment::Hold { duration, control } => {
            let kind = match control {
                HoldControl::Load => PhaseKind::HoldLoad { factor: *factor },
                HoldControl::Displacement => PhaseKind::HoldDisplacement,
            };
            out.push(Phase { kind, start: *t, end: *t + duration, cycle, segment });
            *t += duration;
        }
        Segment::Cycles { count, segments } => {
            for c in 0..*count {
                for inner in segments {
                    push(inner, segment, c + 1, t, factor, out);
                }
            }
        }
    }
}

fn ramp_to(to: f64, ramp: f64, segment: usize, cycle: u64, t: &mut f64, factor: &mut f64, out: &mut Vec<Phase>) {
    if ramp == 0.0 {
        out.push(Phase { kind: PhaseKind::Jump { to }, start: *t, end: *t, cycle, segment });
    } else {
        out.push(Phase { kind: PhaseKind::Ramp { from: *factor, to }, start: *t, end: *t + ramp, cycle, segment });
        *t += ramp;
    }
    *factor = to;
}
