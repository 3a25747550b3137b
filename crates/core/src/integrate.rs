//! Time integration of the creep units at one particle (physics.md §5–6).
//!
//! Every particle carries three creep strain tensors (trace-free; `[xx, yy, xy]` with
//! $\varepsilon_{zz} = -(\varepsilon_{xx}+\varepsilon_{yy})$) and the accumulated equivalent creep
//! strain $\bar\varepsilon$ (for strain hardening). With the flow direction
//! $\mathbf{n} = \tfrac32 \mathbf{s}/\sigma_{eq}$ (von Mises, $\mathbf{n}:\mathbf{n} = 3/2$):
//!
//! - **units** (the paper's Blackburn splitting, tensor form of eq. 3-10):
//!   $\dot\varepsilon_k = r_k(\sigma_{eq})\,\big(C_k(\sigma_{eq})\,\mathbf{n} - \varepsilon_k\big)$ for the hardening units k = 1, 2,
//!   $\dot\varepsilon_3 = \dot\varepsilon_m(\sigma_{eq})\,\mathbf{n}$ for the steady unit;
//! - **time** hardening: each term of $\partial_t \varepsilon(\sigma_{eq}, t)$ along $\mathbf{n}$, at the creep time t;
//! - **strain** hardening: the same at $t^*$ with $\varepsilon(\sigma_{eq}, t^*) = \bar\varepsilon$.
//!
//! Integrators over a step $\Delta t$:
//! - `euler`: the rates at the step's start, stress frozen (the paper);
//! - `exponential`: the exact solution at the frozen stress of the step's start
//!   ($\varepsilon_k \leftarrow C_k\mathbf{n} + (\varepsilon_k - C_k\mathbf{n})e^{-r_k\Delta t}$; time and strain hardening: the exact
//!   increment of each term along the curve);
//! - `heun`: the mean of the `exponential` updates at the start stress and at the stress of
//!   the exponential predictor (second order; the corrector needs a second global solve, so
//!   it lives in [`crate::stages::creep`]; here every non-Euler increment is exponential);
//! - `implicit`: backward Euler, the rates at the step's end, solved locally by Newton for
//!   the end stress given the end total strain ([`CreepModel::implicit_local`]).

use serde::Serialize;

use std::sync::Arc;

use crate::material::creep::Hardening;
use crate::material::creep::{CreepLaw, UnitParams};
use crate::material::elastic::{equivalent_strain, flow_direction, Elastic};
use crate::math::Sym2;

/// Time integrator of the creep units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Forward Euler with the stress frozen over the step (the paper).
    Euler,
    /// Exact update of each unit at the frozen stress of the step's start.
    Exponential,
    /// Backward Euler of every unit with the global equilibrium iterated at constant stiffness.
    Implicit,
    /// Heun's predictor–corrector on the exponential updates: the mean of the exact unit
    /// updates at the start stress and at the stress the exponential predictor gives at the
    /// step's end (the trapezoidal rule along the stress path; second order, two solves per step).
    Heun,
    /// TR-BDF2 (the trapezoidal rule to γh, then BDF2; γ = 2 − √2) as an ESDIRK: L-stable,
    /// second order, with an embedded third-order estimate; each implicit stage solved like
    /// `implicit` (crates/core/src/march/sdirk.rs).
    #[serde(rename = "trbdf2")]
    TrBdf2,
    /// Alexander's two-stage SDIRK2 (γ = 1 − 1/√2): L-stable, second order, with an embedded
    /// first-order estimate (crates/core/src/march/sdirk.rs).
    Sdirk2,
}

impl Integrator {
    /// Order of the local error of a step: $\mathcal O(\Delta t^{k})$, the exponent the step
    /// control uses.
    pub fn error_order(self) -> f64 {
        match self {
            Integrator::Heun | Integrator::TrBdf2 => 3.0,
            _ => 2.0,
        }
    }
}

/// Creep state of one particle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnitState {
    /// The strains of the two hardening units and of the steady unit.
    pub e: [Sym2; 3],
    /// Accumulated equivalent creep strain $\bar\varepsilon = \int \dot\varepsilon_{eq}\,dt$.
    pub eq: f64,
}

impl UnitState {
    /// Total creep strain.
    #[inline]
    pub fn total(&self) -> Sym2 {
        let e = &self.e;
        [e[0][0] + e[1][0] + e[2][0], e[0][1] + e[1][1] + e[2][1], e[0][2] + e[1][2] + e[2][2]]
    }
    /// The state after an increment of the three units.
    #[inline]
    pub fn plus(&self, d: &[Sym2; 3]) -> UnitState {
        let mut s = *self;
        for k in 0..3 {
            for c in 0..3 {
                s.e[k][c] += d[k][c];
            }
        }
        s.eq += equivalent_strain(sum3(d));
        s
    }
}

#[inline]
pub fn sum3(d: &[Sym2; 3]) -> Sym2 {
    [d[0][0] + d[1][0] + d[2][0], d[0][1] + d[1][1] + d[2][1], d[0][2] + d[1][2] + d[2][2]]
}

#[inline]
fn scale(a: Sym2, s: f64) -> Sym2 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
fn axpy(a: Sym2, s: f64, b: Sym2) -> Sym2 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// The creep law with its hardening rule and the elastic constants.
#[derive(Debug, Clone)]
pub struct CreepModel {
    pub law: Arc<dyn CreepLaw>,
    pub hardening: Hardening,
    pub elastic: Elastic,
}

/// The solution of a local implicit update, to start a nearby one
/// ([`CreepModel::implicit_local_from`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalStart {
    /// The unknowns $[\sigma_{xx}, \sigma_{yy}, \sigma_{xy}, \sigma_{zz}]$ (MPa) and $E\,\Delta\bar\varepsilon$ (MPa).
    pub y: [f64; 5],
    /// The last finite-difference Jacobian of the residual (MPa per MPa), when one was computed.
    pub jacobian: Option<[[f64; 5]; 5]>,
}

/// Why a local update failed.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalFailure(pub String);

impl CreepModel {
    fn units(&self, seq: f64) -> Result<UnitParams, LocalFailure> {
        self.law
            .units(seq)
            .ok_or_else(|| LocalFailure(format!("the {} law has no unit decomposition (use hardening: time or strain)", self.law.name())))
    }

    /// The creep time at which the rates are evaluated: t (time hardening) or t* (strain).
    fn hardening_time(&self, seq: f64, eq: f64, t: f64) -> f64 {
        match self.hardening {
            Hardening::Strain => self.law.time_at_strain(seq, eq),
            _ => t,
        }
    }

    /// The rates of the three units.
    pub fn rates(&self, s: &UnitState, sigma: Sym2, szz: f64, t: f64) -> Result<[Sym2; 3], LocalFailure> {
        let (n, seq) = flow_direction(sigma, szz);
        let out = match self.hardening {
            Hardening::Units => {
                let p = self.units(seq)?;
                [scale(axpy(scale(s.e[0], -1.0), p.c1, n), p.r1), scale(axpy(scale(s.e[1], -1.0), p.c2, n), p.r2), scale(n, p.edot_m)]
            }
            _ => {
                if seq <= 0.0 {
                    return Ok([[0.0; 3]; 3]);
                }
                let th = self.hardening_time(seq, s.eq, t);
                if !th.is_finite() {
                    return Ok([[0.0; 3]; 3]);
                }
                let r = self.law.rate_terms(seq, th);
                [scale(n, r[0]), scale(n, r[1]), scale(n, r[2])]
            }
        };
        check_finite(&out, "creep rate")?;
        Ok(out)
    }

    /// Explicit increment (euler or exponential) over [t, t + dt] at the frozen stress σ.
    pub fn increment(
        &self,
        integrator: Integrator,
        s: &UnitState,
        sigma: Sym2,
        szz: f64,
        t: f64,
        dt: f64,
    ) -> Result<[Sym2; 3], LocalFailure> {
        self.increment_with(integrator, s, sigma, szz, t, dt, None)
    }

    /// The law's unit parameters at the equivalent stress of σ, the costly part of an
    /// exponential increment (transcendental functions of σ_eq). A pure function of σ, so a
    /// caller may keep it for a later increment at the same stress (the creep march does:
    /// the end stress of a step is the start stress of the next one).
    pub fn params_at(&self, sigma: Sym2, szz: f64) -> Option<UnitParams> {
        self.law.units(flow_direction(sigma, szz).1)
    }

    /// [`CreepModel::increment`] with the unit parameters at σ given (`params`: the result of
    /// [`CreepModel::params_at`] for the same σ; None computes them). Bit-identical to
    /// `increment`.
    #[allow(clippy::too_many_arguments)]
    pub fn increment_with(
        &self,
        integrator: Integrator,
        s: &UnitState,
        sigma: Sym2,
        szz: f64,
        t: f64,
        dt: f64,
        params: Option<&Option<UnitParams>>,
    ) -> Result<[Sym2; 3], LocalFailure> {
        if integrator == Integrator::Euler {
            let r = self.rates(s, sigma, szz, t)?;
            return Ok([scale(r[0], dt), scale(r[1], dt), scale(r[2], dt)]);
        }
        let (n, seq) = flow_direction(sigma, szz);
        let out = match self.hardening {
            Hardening::Units => {
                let p = match params {
                    Some(Some(p)) => *p,
                    _ => self.units(seq)?,
                };
                // ε_k + (C_k n − ε_k)(1 − e^{−r_k dt})
                let f1 = -(-p.r1 * dt).exp_m1();
                let f2 = -(-p.r2 * dt).exp_m1();
                [scale(axpy(scale(s.e[0], -1.0), p.c1, n), f1), scale(axpy(scale(s.e[1], -1.0), p.c2, n), f2), scale(n, p.edot_m * dt)]
            }
            _ => {
                if seq <= 0.0 {
                    return Ok([[0.0; 3]; 3]);
                }
                let th = self.hardening_time(seq, s.eq, t);
                if !th.is_finite() {
                    return Ok([[0.0; 3]; 3]);
                }
                match params.copied().unwrap_or_else(|| self.law.units(seq)) {
                    Some(p) => {
                        let d1 = p.c1 * (-p.r1 * th).exp() * -(-p.r1 * dt).exp_m1();
                        let d2 = p.c2 * (-p.r2 * th).exp() * -(-p.r2 * dt).exp_m1();
                        [scale(n, d1), scale(n, d2), scale(n, p.edot_m * dt)]
                    }
                    None => {
                        let d = self.law.strain(seq, th + dt) - self.law.strain(seq, th);
                        [[0.0; 3], [0.0; 3], scale(n, d)]
                    }
                }
            }
        };
        check_finite(&out, "creep increment")?;
        Ok(out)
    }

    /// Backward-Euler increment with the rates at stress σ and (for strain hardening) the
    /// accumulated strain `eq_end` at the step's end.
    fn be_increment(&self, s: &UnitState, sigma: Sym2, szz: f64, t_end: f64, dt: f64, eq_end: f64) -> Result<[Sym2; 3], LocalFailure> {
        let (n, seq) = flow_direction(sigma, szz);
        match self.hardening {
            Hardening::Units => {
                let p = self.units(seq)?;
                // ε_k' = (ε_k + dt r_k C_k n)/(1 + dt r_k)  ⇒  Δ = dt r_k (C_k n − ε_k)/(1 + dt r_k)
                let g1 = p.r1 * dt / (1.0 + p.r1 * dt);
                let g2 = p.r2 * dt / (1.0 + p.r2 * dt);
                Ok([scale(axpy(scale(s.e[0], -1.0), p.c1, n), g1), scale(axpy(scale(s.e[1], -1.0), p.c2, n), g2), scale(n, p.edot_m * dt)])
            }
            _ => {
                if seq <= 0.0 {
                    return Ok([[0.0; 3]; 3]);
                }
                let th = self.hardening_time(seq, eq_end, t_end);
                if !th.is_finite() {
                    return Ok([[0.0; 3]; 3]);
                }
                let r = self.law.rate_terms(seq, th);
                Ok([scale(n, r[0] * dt), scale(n, r[1] * dt), scale(n, r[2] * dt)])
            }
        }
    }

    /// Backward Euler at one particle: given the total strain at the step's end, finds the
    /// end stress σ and the unit increments with
    /// $\sigma = C:(\varepsilon - \varepsilon_{c,n} - \Delta\varepsilon_c(\sigma))$ by Newton's method
    /// (finite-difference Jacobian, backtracking). Unknowns: σ_xx, σ_yy, σ_xy, σ_zz (plane strain)
    /// and the equivalent increment (strain hardening).
    pub fn implicit_local(&self, s: &UnitState, eps: Sym2, t_end: f64, dt: f64) -> Result<([Sym2; 3], Sym2, f64), LocalFailure> {
        self.implicit_local_from(s, eps, t_end, dt, None).map(|(d, l)| (d, [l.y[0], l.y[1], l.y[2]], l.y[3]))
    }

    /// [`CreepModel::implicit_local`] from the solution `start` of a nearby solve (the last
    /// equilibrium iteration's at this particle): its unknowns start the iteration and its
    /// Jacobian the chord method (a full step with it while the residual at least halves, a
    /// fresh finite-difference Jacobian otherwise). `None`, or a start whose residual is not
    /// finite: Newton from the elastic trial stress, as `implicit_local`. Returns the unit
    /// increments and the solution (the next call's start).
    pub fn implicit_local_from(
        &self,
        s: &UnitState,
        eps: Sym2,
        t_end: f64,
        dt: f64,
        start: Option<&LocalStart>,
    ) -> Result<([Sym2; 3], LocalStart), LocalFailure> {
        let el = &self.elastic;
        let ec = s.total();
        let (trial, szz_trial) = el.stress(eps, ec);
        let e_mod = el.e;
        // y = [σxx, σyy, σxy, σzz, E·Δeq]
        let resid = |y: &[f64; 5]| -> Result<([f64; 5], [Sym2; 3]), LocalFailure> {
            let sig = [y[0], y[1], y[2]];
            let d = self.be_increment(s, sig, y[3], t_end, dt, s.eq + y[4] / e_mod)?;
            let dt_c = sum3(&d);
            let (st, szz) = el.stress(eps, axpy(ec, 1.0, dt_c));
            let r = [y[0] - st[0], y[1] - st[1], y[2] - st[2], y[3] - szz, y[4] - e_mod * equivalent_strain(dt_c)];
            Ok((r, d))
        };
        let norm = |r: &[f64; 5]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let scale_s = (trial[0].abs() + trial[1].abs() + trial[2].abs() + szz_trial.abs()).max(1e-12 * e_mod);
        let mut y = [trial[0], trial[1], trial[2], szz_trial, 0.0];
        let (mut r, mut d) = match start.map(|st| resid(&st.y)) {
            Some(Ok((r0, d0))) if r0.iter().all(|v| v.is_finite()) => {
                y = start.expect("matched").y;
                (r0, d0)
            }
            _ => resid(&y)?,
        };
        // With a start, the chord method first: the start's Jacobian (or the last one) while
        // a full step at least halves the residual, a fresh Jacobian and the line search
        // otherwise. Without one, Newton with a fresh Jacobian at every iterate.
        let chord = start.is_some();
        let mut jac: Option<[[f64; 5]; 5]> = start.and_then(|st| st.jacobian);
        let mut fresh = false;
        for _ in 0..60 {
            let rn = norm(&r);
            if rn <= 1e-11 * scale_s {
                return Ok((d, LocalStart { y, jacobian: jac }));
            }
            let j = match jac {
                Some(j) if chord => j,
                _ => {
                    // Finite-difference Jacobian.
                    let mut j = [[0.0; 5]; 5];
                    for c in 0..5 {
                        let h = 1e-7 * (y[c].abs() + 1e-3 * scale_s);
                        let mut yp = y;
                        yp[c] += h;
                        let (rp, _) = resid(&yp)?;
                        for row in 0..5 {
                            j[row][c] = (rp[row] - r[row]) / h;
                        }
                    }
                    fresh = true;
                    jac = Some(j);
                    j
                }
            };
            let Some(step) = solve5(j, r) else {
                return Err(LocalFailure("singular local Jacobian in the implicit creep update".into()));
            };
            if chord && !fresh {
                let mut yn = y;
                for c in 0..5 {
                    yn[c] -= step[c];
                }
                match resid(&yn) {
                    Ok((rn2, dn)) if norm(&rn2) <= 0.5 * rn => {
                        (y, r, d) = (yn, rn2, dn);
                    }
                    _ => jac = None,
                }
                continue;
            }
            fresh = false;
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let mut yn = y;
                for c in 0..5 {
                    yn[c] -= alpha * step[c];
                }
                if let Ok((rn2, dn)) = resid(&yn) {
                    if norm(&rn2) < (1.0 - 1e-4 * alpha) * rn || norm(&rn2) <= 1e-11 * scale_s {
                        y = yn;
                        r = rn2;
                        d = dn;
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                return Err(LocalFailure(format!("the implicit creep update did not converge (residual {:.3e} MPa)", rn)));
            }
        }
        Err(LocalFailure(format!("the implicit creep update did not converge in 60 iterations (residual {:.3e} MPa)", norm(&r))))
    }
}

fn check_finite(d: &[Sym2; 3], what: &str) -> Result<(), LocalFailure> {
    if d.iter().flatten().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LocalFailure(format!("the {what} is not finite")))
    }
}

/// Solves a 5×5 system by Gaussian elimination with partial pivoting.
fn solve5(mut a: [[f64; 5]; 5], mut b: [f64; 5]) -> Option<[f64; 5]> {
    for c in 0..5 {
        let p = (c..5).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if !(a[p][c].abs() > 0.0) {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..5 {
            let f = a[r][c] / a[c][c];
            for k in c..5 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 5];
    for c in (0..5).rev() {
        let mut s = b[c];
        for k in c + 1..5 {
            s -= a[c][k] * x[k];
        }
        x[c] = s / a[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
