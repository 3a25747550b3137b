//! The creep march by the initial-strain method (physics.md §6).
//!
//! The stiffness of the preload is factored once; every step solves
//! $K\mathbf{x} = \lambda(t)\,\mathbf{f} + \mathbf{g}(\sigma_c)$ by one back-substitution, with
//! $\sigma_c = C:\varepsilon_c$ the creep stress of the units' total creep strain and
//! $\mathbf{g}$ the scheme's consistent creep pseudo-force. In a hold with `control:
//! displacement` the load factor follows from the held work-conjugate displacement
//! $\delta = \mathbf{f}\cdot\mathbf{x}$: $\mathbf{x} = \lambda\,\mathbf{x}_1 + \mathbf{x}_c$ with $\mathbf{x}_1 = K^{-1}\mathbf{f}$, so
//! $\lambda = (\delta_0 - \mathbf{f}\cdot\mathbf{x}_c)/(\mathbf{f}\cdot\mathbf{x}_1)$: one more back-substitution at the start.
//!
//! **Integrators and step control** are apart, as MOOSE keeps its `TimeIntegrator` and
//! `TimeStepper`: each integrator (one file: [`explicit`] for `euler` and `exponential`,
//! [`heun`], [`implicit`], [`sdirk`] for `trbdf2` and `sdirk2`) attempts a step and reports its error estimate and creep ratio;
//! the step controller ([`controller`]) accepts or rejects it and sizes the next one. The
//! estimate compares the step's increment with the one the end-of-step stress (and state)
//! would give: Heun against Euler for `euler`, the frozen-stress update at the end stress for
//! `exponential`, forward against backward Euler for `implicit`; `heun` (second order, two
//! solves per step) compares the corrector at the predicted and at the corrected end stress;
//! `trbdf2` and `sdirk2` use their embedded Runge–Kutta companions. A rejected attempt is
//! reported to the observer with its reason ([`Rejection`] or the failed solve's message) and
//! counted by reason in [`CreepSummary::rejections`].
//! Steps land exactly on output times, segment ends and checkpoint times. NaN/Inf, a stress above the law's
//! range, an unstable fixed explicit step or a collapsing step stop the run with a diagnosis;
//! nothing is written from a rejected or failed step.
//!
//! The stage is a pure function of its inputs; outputs go to an [`Observer`] that the
//! pipeline implements (files, progress bars).

mod controller;
mod explicit;
mod heun;
mod implicit;
mod sdirk;

pub use controller::Rejection;
use controller::{Controller, Verdict};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::fields::{CreepStrains, Fields};
use crate::integrate::Integrator;
use crate::integrate::{CreepModel, UnitState};
use crate::material::creep::try_build;
use crate::material::creep::UnitParams;
use crate::material::elastic::{equivalent_strain, von_mises};
use crate::math::{self, Sym2};
use crate::neighbors::NeighborTable;
use crate::particles::{Kind, ParticleSet};
use crate::problem::Problem;
use crate::recovery::SurfaceStress;
use crate::schedule::{expand, Phase, PhaseKind, Segment};
use crate::system::ElasticSystem;
use rayon::prelude::*;

/// Validated `time` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeSpec {
    pub integrator: Integrator,
    /// Local error tolerance of a step, relative to the largest elastic strain, in (0, 0.1]; default 1e-4.
    pub tolerance: f64,
    /// Largest equivalent creep-strain increment per step over the equivalent elastic strain, in (0, 10]; default 0.1.
    pub creep_ratio: f64,
    /// First step (h), > 0; default 1e-3.
    pub first_step: f64,
    /// Largest step (h), ≥ first_step; default 100.
    pub max_step: f64,
    /// Smallest step (h) before the run stops as collapsed, > 0; default 1e-9.
    pub min_step: f64,
    /// Largest number of accepted steps, ≥ 1; default 10000000.
    pub max_steps: u64,
    /// Fixed steps of `max_step` hours with no error control (convergence studies); default false.
    pub fixed_step: bool,
    /// Largest number of equilibrium iterations of an `implicit` step, ≥ 1; default 200.
    #[serde(skip_serializing_if = "is_default_iterations")]
    pub max_iterations: u64,
    /// Relative tolerance of an `implicit` step's equilibrium iteration
    /// ($\lVert x_{k+1} - x_k\rVert \le \mathrm{tol}\,\lVert x_{k+1}\rVert$), in (0, 1e-3]; default 1e-12.
    #[serde(skip_serializing_if = "is_default_iteration_tolerance")]
    pub iteration_tolerance: f64,
}

/// The defaults of the iteration keys are left out of the resolved scene (so that scenes
/// written before the keys existed keep their input hashes).
fn is_default_iterations(n: &u64) -> bool {
    *n == TimeSpec::DEFAULT_MAX_ITERATIONS
}

fn is_default_iteration_tolerance(t: &f64) -> bool {
    *t == TimeSpec::DEFAULT_ITERATION_TOLERANCE
}

impl TimeSpec {
    /// Default of `time.max_iterations`.
    pub const DEFAULT_MAX_ITERATIONS: u64 = 200;
    /// Default of `time.iteration_tolerance`.
    pub const DEFAULT_ITERATION_TOLERANCE: f64 = 1e-12;
}

/// When the creep march writes a restart checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CheckpointEvery {
    /// Every n accepted steps.
    Steps(u64),
    /// Every so many simulated hours.
    Hours(f64),
}

/// History probes: means over a region along an axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct History {
    /// A group name (a boundary condition or a `particles.groups` entry), or `body` for all
    /// particles of the body.
    pub region: String,
    /// The axial direction of the mean stress and strain: `x` or `y`.
    pub axis: Axis,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
}

/// The history series written at every accepted step (in this order).
pub const HISTORY_NAMES: [&str; 9] = [
    "load_factor",
    "stress_axial_mean",
    "strain_total_axial_mean",
    "strain_elastic_axial_mean",
    "strain_creep_axial_mean",
    "stress_von_mises_max",
    "strain_creep_eq_max",
    "time_step",
    "stress_von_mises_surface_max",
];

/// The complete state of the march: a restart checkpoint holds exactly this.
#[derive(Debug, Clone, PartialEq)]
pub struct MarchState {
    /// Simulated time (h).
    pub time: f64,
    /// The step the controller proposes next (h).
    pub step: f64,
    /// Whether the last attempt was rejected (the next accepted step then does not grow).
    pub after_rejection: bool,
    /// The error estimate (relative to the tolerance) of the last accepted step, for the PI
    /// step-size controller.
    pub last_error: f64,
    /// Index of the current phase of the expanded schedule.
    pub phase: usize,
    /// Whether the current phase's start (a jump's re-equilibration, a hold's reference) is done.
    pub phase_started: bool,
    /// Current load factor.
    pub load_factor: f64,
    /// The held work-conjugate displacement of the current displacement hold (MN·m).
    pub held: f64,
    /// The factor of the prescribed displacements (the load factor, frozen during a
    /// displacement hold).
    pub dirichlet_factor: f64,
    /// Creep state of every creep-state point ([`ElasticSystem::point_count`]: the particles,
    /// mirrors holding their partner's mirrored state, or the scheme's strain points).
    pub units: Vec<UnitState>,
    /// Current unknowns.
    pub x: Vec<f64>,
    pub accepted: u64,
    pub rejected: u64,
    /// Output frames written (the preload state at t = 0 is frame 0).
    pub outputs: usize,
    /// History rows written.
    pub history_rows: usize,
    /// Index of the next output time in `output.times`.
    pub next_output: usize,
    /// Largest creep ratio of an accepted step.
    pub max_creep_ratio: f64,
}

/// Why a checkpoint is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckpointReason {
    Interval,
    SegmentEnd,
    /// A stop was requested (`--stop-at`, a signal): the run can be resumed from here.
    Stop,
    Finished,
}

/// Receives what the march produces. Implemented by the pipeline (files, progress).
pub trait Observer {
    /// The error of the observer's own work (writing files); the march's own errors convert
    /// into it.
    type Error: From<Error>;
    /// An output time: the fields, the creep strains and the stresses recovered on the free and
    /// loaded boundary ([`March::surface_stress`]; empty without such a boundary).
    fn output(&mut self, time: f64, fields: &Fields, creep: &CreepStrains, surface: &SurfaceStress) -> Result<(), Self::Error>;
    fn history(&mut self, time: f64, values: &[f64]) -> Result<(), Self::Error>;
    fn checkpoint(&mut self, state: &MarchState, reason: CheckpointReason) -> Result<(), Self::Error>;
    fn progress(&mut self, time: f64, end: f64, state: &MarchState);
    /// A rejected attempt at `time` (h) of `step` hours, and why: the controller's
    /// [`Rejection`], or (`failure`) the message of a failed solve (a local update without a
    /// solution, an equilibrium iteration that did not converge). The march retries smaller.
    fn rejected(&mut self, _time: f64, _step: f64, _reason: Option<Rejection>, _failure: Option<&str>) {}
    /// Whether the march should stop after this accepted step (a checkpoint is written first).
    fn stop_requested(&mut self, _state: &MarchState) -> bool {
        false
    }
}

/// Statistics of a finished march.
#[derive(Debug, Clone, PartialEq)]
pub struct CreepSummary {
    pub accepted: u64,
    pub rejected: u64,
    pub hours: f64,
    pub outputs: usize,
    pub max_creep_ratio: f64,
    /// Smallest and largest accepted step (h).
    pub min_step: f64,
    pub max_step: f64,
    /// Linear solves (back-substitutions) of this run, rejected attempts included.
    pub solves: u64,
    /// Whether the march stopped on request before the end of the schedule.
    pub stopped: bool,
    /// The rejections of this run by reason.
    pub rejections: Rejections,
}

/// The rejected attempts of a run, by reason.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rejections {
    /// The error estimate above the tolerance.
    pub error: u64,
    /// The creep ratio above `time.creep_ratio`.
    pub creep_ratio: u64,
    /// A state that failed the march's checks.
    pub state: u64,
    /// A failed solve (local Newton, equilibrium iteration, a local update without a solution).
    pub failed: u64,
    /// The message of the last failed solve.
    pub last_failure: Option<String>,
}

impl Rejections {
    /// One line: the counts by reason and the last failure's message.
    pub fn describe(&self) -> String {
        let mut s = format!("error {}, creep ratio {}, state {}, failed solve {}", self.error, self.creep_ratio, self.state, self.failed);
        if let Some(m) = &self.last_failure {
            s.push_str(&format!(" (last: {m})"));
        }
        s
    }
}

/// What the march reads besides the problem: the schedule, the time section and what it
/// reports when.
#[derive(Debug, Clone, Copy)]
pub struct MarchSpec<'a> {
    pub time: &'a TimeSpec,
    /// The load schedule (not expanded).
    pub loading: &'a [Segment],
    /// Output times (h), increasing, the end included.
    pub output_times: &'a [f64],
    pub history: &'a History,
    pub checkpoint_every: CheckpointEvery,
}

/// Everything fixed during the march.
pub struct March<'a> {
    pub checkpoint_every: CheckpointEvery,
    pub particles: &'a ParticleSet,
    pub sys: ElasticSystem<'a>,
    pub model: CreepModel,
    pub time: TimeSpec,
    pub phases: Vec<Phase>,
    /// Output times (h), the end included.
    pub times: Vec<f64>,
    /// Reduced traction load (the functional of displacement holds) and K⁻¹ of it.
    f_trac: Vec<f64>,
    x1: Option<Vec<f64>>,
    /// Creep-state points of the history region's body particles, and the axial component.
    region: Vec<usize>,
    axis: usize,
    /// The creep-state points that integrate creep (all but the mirror particles').
    own: Vec<usize>,
    /// The creep-state points of the body.
    body: Vec<usize>,
    pub end: f64,
}

/// The unit increments of one particle over a step, or why they could not be computed.
type Increment = std::result::Result<[Sym2; 3], String>;

/// The result of one attempted step.
struct Trial {
    /// The law's unit parameters at the end stress of every own particle (exponential and
    /// heun), for the next step's start: see [`CreepModel::params_at`].
    end_params: Option<Vec<Option<UnitParams>>>,
    units: Vec<UnitState>,
    x: Vec<f64>,
    lambda: f64,
    dirichlet: f64,
    fields: Fields,
    err: f64,
    ratio: f64,
    gain: f64,
}

impl<'a> March<'a> {
    /// Builds the march: the creep law, the factored system and the expanded schedule.
    pub fn new(
        problem: &Problem,
        spec: MarchSpec,
        particles: &'a ParticleSet,
        table: &'a NeighborTable,
        par: faer::Par,
    ) -> Result<March<'a>> {
        Self::with_factor(problem, spec, particles, table, par, None)
    }

    /// [`March::new`], taking the factorisation of the elastic system from `reuse` (the
    /// preload's of the same run, [`crate::stages::preload::preload_keeping`]) when it is this
    /// system's, so that a fresh run factorises its matrix once.
    pub fn with_factor(
        problem: &Problem,
        spec: MarchSpec,
        particles: &'a ParticleSet,
        table: &'a NeighborTable,
        par: faer::Par,
        reuse: Option<crate::system::Factored>,
    ) -> Result<March<'a>> {
        let march = spec;
        let spec = problem.material.creep.as_ref().ok_or_else(|| Error::Input("the scene has no creep law (material.creep)".into()))?;
        let temperature = problem.material.temperature.ok_or_else(|| Error::Input("material.temperature is required".into()))?;
        let law = try_build(spec, temperature).map_err(|e| Error::Input(format!("material.creep: {e}")))?;
        let time = march.time.clone();
        let (sys, _, _) = crate::preload::system_with(problem, particles, table, par, reuse)?;
        let model = CreepModel { law, hardening: spec.hardening, elastic: sys.elastic };
        let phases = expand(march.loading);
        let end = phases.last().map(|p| p.end).unwrap_or(0.0);
        let f_trac = sys.dofs.reduce(|p| sys.traction[p]);
        let x1 = if phases.iter().any(|p| p.kind == PhaseKind::HoldDisplacement) {
            let mut x = f_trac.clone();
            // the traction part only: prescribed displacements are not scaled in a displacement hold
            let sol = sys.solve_rhs(&x, 1.0, None)?;
            x = sol.x;
            Some(x)
        } else {
            None
        };
        let axis = match march.history.axis {
            Axis::X => 0,
            Axis::Y => 1,
        };
        let bit = particles.group_bit(&march.history.region);
        let points = sys.point_count();
        let in_region = |p: usize| particles.kind[p] == Kind::Free && bit.is_none_or(|b| particles.groups[p] & b != 0);
        let region: Vec<usize> = (0..points).filter(|&q| in_region(sys.point_owner(q).0)).collect();
        let own = if sys.scheme.strain_points().is_some() {
            (0..points).collect()
        } else {
            (0..points).filter(|&p| particles.kind[p] != Kind::Mirror).collect()
        };
        let body = (0..points).filter(|&q| sys.point_is_body(q)).collect();
        Ok(March {
            checkpoint_every: march.checkpoint_every,
            particles,
            sys,
            model,
            time,
            phases,
            times: march.output_times.to_vec(),
            f_trac,
            x1,
            region,
            axis,
            own,
            body,
            end,
        })
    }

    /// The creep stress of every creep-state point (mirrors carry their partner's mirrored tensor).
    fn creep_stress(&self, units: &[UnitState]) -> Vec<Sym2> {
        (0..units.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let e = units[i].total();
                self.model.elastic.creep_stress(e)
            })
            .collect()
    }

    /// Copies the mirrored state of every partner into its mirror particles (when the state
    /// lives at the particles).
    fn mirror_units(&self, units: &mut [UnitState]) {
        let p = self.particles;
        if units.len() != p.len() || self.sys.scheme.strain_points().is_some() {
            return;
        }
        for i in 0..p.len() {
            if p.kind[i] == Kind::Mirror {
                let q = p.partner[i] as usize;
                let s = &p.reflection[i];
                let src = units[q];
                units[i] = UnitState { e: src.e.map(|e| math::sym_transform(s, e)), eq: src.eq };
            }
        }
    }

    /// Equilibrium at load factor `lambda` with the creep state; in a displacement hold
    /// (`held = Some(δ0)`) the traction factor is solved for and the prescribed displacements
    /// keep the factor `dirichlet`. Returns the unknowns and the traction factor.
    fn equilibrium(
        &self,
        units: &[UnitState],
        lambda: f64,
        dirichlet: f64,
        held: Option<f64>,
        guess: Option<&[f64]>,
    ) -> Result<(Vec<f64>, f64)> {
        let sc = self.creep_stress(units);
        let g = self.sys.creep_rhs(&sc);
        match held {
            None => {
                let rhs: Vec<f64> = self.sys.load.iter().zip(&g).map(|(l, g)| lambda * l + g).collect();
                Ok((self.sys.solve_rhs(&rhs, lambda, guess)?.x, lambda))
            }
            Some(delta0) => {
                let x1 = self.x1.as_ref().expect("built for displacement holds");
                // Prescribed displacements keep their value at the hold's load factor.
                let rhs: Vec<f64> = self.sys.load.iter().zip(&self.f_trac).zip(&g).map(|((l, f), g)| dirichlet * (l - f) + g).collect();
                let xc = self.sys.solve_rhs(&rhs, dirichlet, guess)?.x;
                let fx1: f64 = self.f_trac.iter().zip(x1).map(|(a, b)| a * b).sum();
                let fxc: f64 = self.f_trac.iter().zip(&xc).map(|(a, b)| a * b).sum();
                let lam = (delta0 - fxc) / fx1;
                Ok((xc.iter().zip(x1).map(|(c, a)| c + lam * a).collect(), lam))
            }
        }
    }

    /// The work-conjugate displacement δ = f · x of the traction edges.
    fn delta(&self, x: &[f64]) -> f64 {
        self.f_trac.iter().zip(x).map(|(a, b)| a * b).sum()
    }

    /// Fields at the creep-state points for unknowns x (prescribed displacements at factor
    /// `dirichlet`) with creep state `units` ([`ElasticSystem::point_fields`]).
    fn fields(&self, x: &[f64], dirichlet: f64, units: &[UnitState]) -> Fields {
        let u = self.sys.dofs.expand(x, dirichlet);
        self.sys.point_fields(u, Some(&Self::creep_strains(units)))
    }

    /// The particles' fields and creep strains of a state given by its point fields: the
    /// same when the state lives at the particles (`None`), else the scheme's fields at the
    /// particles with the points' creep strains carried there.
    fn particle_view(&self, f: &Fields, units: &[UnitState]) -> Option<(Fields, CreepStrains)> {
        self.sys.scheme.strain_points()?;
        let creep = self.sys.particle_creep(&Self::creep_strains(units));
        Some((self.sys.fields(f.u.clone(), Some(&creep)), creep))
    }

    /// Reports an output time to the observer: the particles' fields, creep strains and
    /// boundary stresses.
    fn output<O: Observer + ?Sized>(&self, obs: &mut O, time: f64, f: &Fields, units: &[UnitState]) -> Result<(), O::Error> {
        match self.particle_view(f, units) {
            None => {
                let creep = Self::creep_strains(units);
                obs.output(time, f, &creep, &self.surface_stress(f, |i| creep.total(i)))
            }
            Some((pf, creep)) => obs.output(time, &pf, &creep, &self.surface_stress(&pf, |i| creep.total(i))),
        }
    }

    pub fn creep_strains(units: &[UnitState]) -> CreepStrains {
        CreepStrains {
            eps_c1: units.iter().map(|s| s.e[0]).collect(),
            eps_c2: units.iter().map(|s| s.e[1]).collect(),
            eps_c3: units.iter().map(|s| s.e[2]).collect(),
        }
    }

    /// The stresses on the free and loaded boundary of a state (particle fields and creep
    /// strains), at the foot points of the surface particles (`mpscreep_core::recovery`,
    /// `SurfaceRecovery::creep_stress`).
    pub fn surface_stress(&self, f: &Fields, eps_c: impl Fn(usize) -> Sym2 + Sync + Send) -> SurfaceStress {
        self.sys.surface.creep_stress(&self.model.elastic, &f.u, eps_c, &f.stress, &f.stress_zz)
    }

    /// The history values of a state (fields at the creep-state points): the means over the
    /// region's points weighted by their volumes, the maxima over the body's particles.
    fn history_values(&self, f: &Fields, units: &[UnitState], lambda: f64, dt: f64) -> Vec<f64> {
        let a = self.axis;
        let comp = |s: &Sym2| s[a];
        let (mut v, mut ss, mut st, mut sc) = (0.0, 0.0, 0.0, 0.0);
        for &q in &self.region {
            let w = self.sys.point_owner(q).1;
            v += w;
            ss += w * comp(&f.stress[q]);
            st += w * comp(&f.strain[q]);
            sc += w * comp(&units[q].total());
        }
        let v = v.max(1e-300);
        let view = self.particle_view(f, units);
        let (vm, ceq, surface) = match &view {
            None => {
                let vm = self.body.iter().map(|&q| f.von_mises[q]).fold(0.0, f64::max);
                let ceq = self.body.iter().map(|&q| equivalent_strain(units[q].total())).fold(0.0, f64::max);
                (vm, ceq, self.surface_stress(f, |i| units[i].total()).peak_von_mises())
            }
            Some((pf, creep)) => {
                let body = || (0..self.particles.len()).filter(|&p| self.particles.kind[p] == Kind::Free);
                let vm = body().map(|p| pf.von_mises[p]).fold(0.0, f64::max);
                let ceq = body().map(|p| equivalent_strain(creep.total(p))).fold(0.0, f64::max);
                (vm, ceq, self.surface_stress(pf, |i| creep.total(i)).peak_von_mises())
            }
        };
        vec![lambda, ss / v, st / v, (st - sc) / v, sc / v, vm, ceq, dt, surface]
    }

    /// The initial state: the preload at t = 0 (jump of the first segment).
    pub fn initial_state(&self) -> Result<MarchState> {
        let units = vec![UnitState::default(); self.sys.point_count()];
        let lambda = match self.phases.first().map(|p| p.kind) {
            Some(PhaseKind::Jump { to }) => to,
            _ => 0.0,
        };
        let (x, lambda) = self.equilibrium(&units, lambda, lambda, None, None)?;
        Ok(MarchState {
            time: 0.0,
            step: self.time.first_step,
            after_rejection: false,
            last_error: 1.0,
            phase: 1,
            phase_started: false,
            load_factor: lambda,
            held: 0.0,
            dirichlet_factor: lambda,
            units,
            x,
            accepted: 0,
            rejected: 0,
            outputs: 0,
            history_rows: 0,
            next_output: 0,
            max_creep_ratio: 0.0,
        })
    }

    /// Adapts a state saved under a schedule whose past agrees with this one (a restart, or
    /// an extension of a finished run: a longer last hold, more cycles): when the last
    /// completed phase continues past the state's time under this schedule, the march goes on
    /// inside it.
    pub fn adopt(&self, mut st: MarchState) -> MarchState {
        if st.phase > 0 {
            if let Some(prev) = self.phases.get(st.phase - 1) {
                if !prev.is_jump() && prev.end > st.time + 1e-12 * self.end.max(1.0) {
                    st.phase -= 1;
                    st.phase_started = true;
                }
            }
        }
        st
    }

    /// One attempted step from `st` over [t, t_new].
    /// `start`: the law's unit parameters at `fields`' stress of every own particle, when the
    /// last accepted step computed them (they are the same numbers; computing them is the
    /// costly part of an exponential increment).
    fn attempt(&self, st: &MarchState, fields: &Fields, start: Option<&[Option<UnitParams>]>, phase: &Phase, t_new: f64) -> Result<Trial> {
        let integ = self.time.integrator;
        let held = match phase.kind {
            PhaseKind::HoldDisplacement => Some(st.held),
            _ => None,
        };
        let lambda_new = phase.factor_at(t_new).unwrap_or(st.load_factor);
        let dir_new = if held.is_some() { st.dirichlet_factor } else { lambda_new };
        if integ == Integrator::Implicit {
            return self.attempt_implicit(st, fields, lambda_new, dir_new, held, t_new);
        }
        if let Some(tab) = sdirk::Tableau::of(integ) {
            return self.attempt_dirk(&tab, st, fields, phase, held, lambda_new, t_new);
        }
        self.explicit(st, fields, start, t_new, held, lambda_new, dir_new)
    }

    /// The strain scale of the error tolerance: the largest elastic strain σ_eq/E of the body.
    fn strain_scale(&self, f: &Fields) -> f64 {
        let vm = self.body.iter().map(|&q| f.von_mises[q]).fold(0.0, f64::max);
        (vm / self.model.elastic.e).max(1e-12)
    }

    /// Checks a trial for non-finite values and stresses outside the law's range.
    fn check(&self, trial: &Trial, t: f64, step: u64) -> Result<()> {
        let limit = self.model.law.stress_limit();
        let at = |q: usize| self.particles.position[self.sys.point_owner(q).0];
        for (p, u) in trial.fields.u.iter().enumerate() {
            if u.iter().any(|v| !v.is_finite()) {
                let x = self.particles.position[p];
                return Err(Error::Numerics {
                    stage: "creep",
                    message: format!("non-finite displacement or stress at particle {p} ({:.6}, {:.6})", x[0], x[1]),
                    time_h: t,
                    step,
                });
            }
        }
        for q in 0..trial.fields.von_mises.len() {
            let vm = trial.fields.von_mises[q];
            let (p, x) = (self.sys.point_owner(q).0, at(q));
            if !vm.is_finite() {
                return Err(Error::Numerics {
                    stage: "creep",
                    message: format!("non-finite displacement or stress at particle {p} ({:.6}, {:.6})", x[0], x[1]),
                    time_h: t,
                    step,
                });
            }
            if self.particles.kind[p] != Kind::Mirror && vm > limit {
                return Err(Error::Numerics {
                    stage: "creep",
                    message: format!(
                        "von Mises stress {vm:.4} MPa at particle {p} ({:.6}, {:.6}) exceeds the range of the {} law ({limit:.4} MPa)",
                        x[0],
                        x[1],
                        self.model.law.name()
                    ),
                    time_h: t,
                    step,
                });
            }
        }
        Ok(())
    }

    /// Runs the march from `state` (a fresh [`March::initial_state`] or a restart) to the end.
    pub fn run<O: Observer + ?Sized>(&self, mut st: MarchState, obs: &mut O) -> Result<CreepSummary, O::Error> {
        let mut fields = self.fields(&st.x, st.dirichlet_factor, &st.units);
        // The unit parameters at `fields`' stress, when the last accepted step computed them.
        let mut start_params: Option<Vec<Option<UnitParams>>> = None;
        if st.outputs == 0 && st.history_rows == 0 {
            self.output(obs, 0.0, &fields, &st.units)?;
            st.outputs = 1;
            obs.history(0.0, &self.history_values(&fields, &st.units, st.load_factor, 0.0))?;
            st.history_rows = 1;
        }
        let (mut min_step, mut max_step) = (f64::INFINITY, 0.0f64);
        let solves0 = self.sys.solve_count();
        let mut stopped = false;
        let mut rejections = Rejections::default();
        let eps_t = 1e-12 * self.end.max(1.0);
        let control = Controller { time: &self.time };
        while st.phase < self.phases.len() {
            let phase = self.phases[st.phase];
            if phase.is_jump() {
                let to = phase.factor_at(phase.start).unwrap_or(0.0);
                let (x, lam) = self.equilibrium(&st.units, to, to, None, Some(&st.x))?;
                st.x = x;
                st.load_factor = lam;
                st.dirichlet_factor = to;
                fields = self.fields(&st.x, to, &st.units);
                start_params = None;
                obs.history(st.time, &self.history_values(&fields, &st.units, st.load_factor, 0.0))?;
                st.history_rows += 1;
                st.phase += 1;
                st.phase_started = false;
                obs.checkpoint(&st, CheckpointReason::SegmentEnd)?;
                continue;
            }
            if !st.phase_started {
                if phase.kind == PhaseKind::HoldDisplacement {
                    st.held = self.delta(&st.x);
                }
                st.phase_started = true;
            }
            if st.time >= phase.end - eps_t {
                st.phase += 1;
                st.phase_started = false;
                obs.checkpoint(&st, CheckpointReason::SegmentEnd)?;
                continue;
            }
            if st.accepted >= self.time.max_steps {
                return Err(O::Error::from(Error::Numerics {
                    stage: "creep",
                    message: format!("reached time.max_steps = {} before the end of the schedule ({} h)", self.time.max_steps, self.end),
                    time_h: st.time,
                    step: st.accepted,
                }));
            }
            // The next event: phase end, output time, checkpoint time.
            let mut event = phase.end;
            while st.next_output < self.times.len() && self.times[st.next_output] <= st.time + eps_t {
                st.next_output += 1;
            }
            if let Some(&to) = self.times.get(st.next_output) {
                event = event.min(to);
            }
            let dt_wanted = control.wanted(&st);
            let (t_new, landed) =
                if st.time + dt_wanted >= event - 1e-9 * dt_wanted { (event, true) } else { (st.time + dt_wanted, false) };
            let dt = t_new - st.time;
            let trial = self.attempt(&st, &fields, start_params.as_deref(), &phase, t_new);
            let trial = match trial {
                Ok(tr) => tr,
                Err(e) if !self.time.fixed_step && matches!(e, Error::Numerics { .. }) => {
                    let message = match &e {
                        Error::Numerics { message, .. } => message.clone(),
                        _ => unreachable!("matched above"),
                    };
                    obs.rejected(st.time, dt, None, Some(&message));
                    rejections.failed += 1;
                    rejections.last_failure = Some(message);
                    st.rejected += 1;
                    st.after_rejection = true;
                    st.step = control.after_failure(dt);
                    if st.step < self.time.min_step {
                        return Err(e.into());
                    }
                    continue;
                }
                Err(e) => return Err(e.into()),
            };
            if self.time.fixed_step {
                if trial.gain > 2.0 {
                    return Err(O::Error::from(Error::Numerics {
                        stage: "creep",
                        message: format!(
                            "the fixed {:?} step of {dt:.4e} h is unstable: it amplifies stress errors by {:.3} (> 2); \
                             use a smaller time.max_step, automatic steps (fixed_step: false) or the implicit integrator",
                            self.time.integrator, trial.gain
                        ),
                        time_h: st.time,
                        step: st.accepted,
                    }));
                }
                self.check(&trial, t_new, st.accepted)?;
            } else {
                let valid = || self.check(&trial, t_new, st.accepted).is_ok();
                match control.judge(&st, trial.err, trial.ratio, valid, dt, landed) {
                    Verdict::Accept { next, error } => {
                        st.after_rejection = false;
                        st.last_error = error;
                        st.step = next;
                    }
                    Verdict::Reject { next, reason } => {
                        obs.rejected(st.time, dt, Some(reason), None);
                        match reason {
                            Rejection::Error => rejections.error += 1,
                            Rejection::CreepRatio => rejections.creep_ratio += 1,
                            Rejection::State => rejections.state += 1,
                        }
                        st.rejected += 1;
                        st.after_rejection = true;
                        st.step = next;
                        if st.step < self.time.min_step {
                            self.check(&trial, t_new, st.accepted)?;
                            return Err(O::Error::from(Error::Numerics {
                            stage: "creep",
                            message: format!(
                                "the step collapsed below time.min_step = {:.1e} h (error estimate {:.3e} of the tolerance, creep ratio {:.3e})",
                                self.time.min_step, trial.err, trial.ratio
                            ),
                            time_h: st.time,
                            step: st.accepted,
                        }));
                        }
                        continue;
                    }
                }
            }
            // Accept.
            let t_prev = st.time;
            st.time = if landed { event } else { t_new };
            st.units = trial.units;
            st.x = trial.x;
            st.load_factor = trial.lambda;
            st.dirichlet_factor = trial.dirichlet;
            st.accepted += 1;
            st.max_creep_ratio = st.max_creep_ratio.max(trial.ratio);
            min_step = min_step.min(dt);
            max_step = max_step.max(dt);
            fields = trial.fields;
            start_params = trial.end_params;
            obs.history(st.time, &self.history_values(&fields, &st.units, st.load_factor, dt))?;
            st.history_rows += 1;
            if let Some(&to) = self.times.get(st.next_output) {
                if (st.time - to).abs() <= eps_t {
                    self.output(obs, st.time, &fields, &st.units)?;
                    st.outputs += 1;
                    st.next_output += 1;
                }
            }
            // Checkpoints on a fixed grid of steps or hours (they never change the steps).
            let due = match self.checkpoint_every {
                CheckpointEvery::Steps(n) => st.accepted.is_multiple_of(n),
                CheckpointEvery::Hours(h) => (st.time / h).floor() > (t_prev / h).floor(),
            };
            if due {
                obs.checkpoint(&st, CheckpointReason::Interval)?;
            }
            obs.progress(st.time, self.end, &st);
            if obs.stop_requested(&st) {
                obs.checkpoint(&st, CheckpointReason::Stop)?;
                stopped = true;
                break;
            }
        }
        if !stopped {
            obs.checkpoint(&st, CheckpointReason::Finished)?;
        }
        Ok(CreepSummary {
            accepted: st.accepted,
            rejected: st.rejected,
            hours: st.time,
            outputs: st.outputs,
            max_creep_ratio: st.max_creep_ratio,
            min_step: if min_step.is_finite() { min_step } else { 0.0 },
            max_step,
            solves: self.sys.solve_count() - solves0,
            stopped,
            rejections,
        })
    }
}

/// Von Mises of a stress with σ_zz (re-exported for the pipeline's summaries).
pub fn equivalent(s: Sym2, szz: f64) -> f64 {
    von_mises(s, szz)
}

/// An observer that keeps everything in memory (tests, benchmarks, studies).
#[derive(Debug, Default, Clone)]
pub struct MemoryObserver {
    pub outputs: Vec<(f64, Fields, CreepStrains)>,
    /// The boundary stresses of every output (same order as `outputs`).
    pub surfaces: Vec<SurfaceStress>,
    pub history: Vec<(f64, Vec<f64>)>,
    pub checkpoints: Vec<(MarchState, CheckpointReason)>,
    /// Keep the march states of checkpoints (memory heavy for big runs).
    pub keep_checkpoints: bool,
    /// The rejected attempts: time (h), step (h), the controller's reason or the failure's message.
    pub rejected: Vec<(f64, f64, Option<Rejection>, Option<String>)>,
}

impl MemoryObserver {
    /// The history series `name` (one of [`HISTORY_NAMES`]) with its times.
    pub fn series(&self, name: &str) -> Option<(Vec<f64>, Vec<f64>)> {
        let k = HISTORY_NAMES.iter().position(|n| *n == name)?;
        Some(self.history.iter().map(|(t, v)| (*t, v[k])).unzip())
    }
    /// The value of a history series at exactly time `t` (the last row at that time).
    pub fn at(&self, name: &str, t: f64) -> Option<f64> {
        let k = HISTORY_NAMES.iter().position(|n| *n == name)?;
        self.history.iter().rev().find(|(tt, _)| *tt == t).map(|(_, v)| v[k])
    }
}

impl Observer for MemoryObserver {
    type Error = Error;
    fn output(&mut self, time: f64, fields: &Fields, creep: &CreepStrains, surface: &SurfaceStress) -> Result<()> {
        self.outputs.push((time, fields.clone(), creep.clone()));
        self.surfaces.push(surface.clone());
        Ok(())
    }
    fn history(&mut self, time: f64, values: &[f64]) -> Result<()> {
        self.history.push((time, values.to_vec()));
        Ok(())
    }
    fn checkpoint(&mut self, state: &MarchState, reason: CheckpointReason) -> Result<()> {
        if self.keep_checkpoints {
            self.checkpoints.push((state.clone(), reason));
        }
        Ok(())
    }
    fn progress(&mut self, _time: f64, _end: f64, _state: &MarchState) {}
    fn rejected(&mut self, time: f64, step: f64, reason: Option<Rejection>, failure: Option<&str>) {
        self.rejected.push((time, step, reason, failure.map(str::to_string)));
    }
}
