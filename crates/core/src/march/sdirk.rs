//! `trbdf2` and `sdirk2`: L-stable, second-order, diagonally implicit Runge–Kutta steps of
//! the creep units with an embedded error estimate (issue 14).
//!
//! The units' ODE is $\dot{\mathbf{y}} = \mathbf{f}(t, \mathbf{y}, \sigma)$ (1/h; the unit strains
//! $\mathbf{y}$ of every particle, integrate.rs) with the stress $\sigma(\mathbf{y})$ given by
//! the global equilibrium. A stage $i$ of a step $h$ (h) from $\mathbf{y}_n$ solves
//!
//! $$\mathbf{Y}_i = \mathbf{B}_i + a_{ii}\,h\,\mathbf{f}(t_n + c_i h, \mathbf{Y}_i, \sigma_i),\qquad
//! \mathbf{B}_i = \mathbf{y}_n + h \textstyle\sum_{j<i} a_{ij}\,\mathbf{F}_j,$$
//!
//! i.e. a backward-Euler step of length $a_{ii}h$ from the base $\mathbf{B}_i$: at each
//! particle by Newton for the stage stress given the stage's total strain
//! ([`crate::integrate::CreepModel::implicit_local`], the local solve of `implicit`), and
//! globally by the Anderson-accelerated fixed point at constant elastic stiffness
//! ([`March::fixed_point`]: one back-substitution per iteration, the factorisation of the
//! preload reused, never refactorised). The stage derivative is
//! $\mathbf{F}_i = (\mathbf{Y}_i - \mathbf{B}_i)/(a_{ii}h)$, with no further rate evaluation.
//! Both methods are stiffly accurate ($\mathbf{y}_{n+1} = \mathbf{Y}_s$) and L-stable
//! ($R(\infty) = 0$); the load factor of a stage is that of its time $t_n + c_i h$ (ramps).
//!
//! - `trbdf2` (Bank et al. 1985; Hosea & Shampine 1996): the ESDIRK form of the trapezoidal
//!   rule to $t_n + \gamma h$ followed by BDF2, $\gamma = 2 - \sqrt2$, $d = \gamma/2$,
//!   $w = \sqrt2/4$: $c = (0, \gamma, 1)$, $A = \big[(0,0,0), (d,d,0), (w,w,d)\big]$. The first
//!   stage is explicit: $\mathbf{F}_1$ are the unit rates at the step's start stress. The
//!   embedded estimate is Hosea & Shampine's third-order companion
//!   $\hat b = \big((1-w)/3,\ (3w+1)/3,\ d/3\big)$, so the estimate
//!   $\mathbf{e} = h\sum_i (b_i - \hat b_i)\,\mathbf{F}_i$ is the local error of the
//!   second-order solution itself, $\mathcal O(h^3)$ ([`Integrator::error_order`] 3).
//! - `sdirk2` (Alexander 1977): $\gamma = 1 - 1/\sqrt2$, $c = (\gamma, 1)$,
//!   $A = \big[(\gamma, 0), (1-\gamma, \gamma)\big]$, with the first-order companion
//!   $\hat b = (1, 0)$: $\mathbf{e} = \gamma h(\mathbf{F}_2 - \mathbf{F}_1)$, $\mathcal O(h^2)$
//!   (error order 2: the step control sees a first-order estimate).
//!
//! The error of a step is $\max_p \lVert \sum_u \mathbf{e}_{p,u} \rVert_{eq}$ over the own
//! particles (the equivalent of the total creep-strain estimate), relative to
//! `time.tolerance` × the largest elastic strain ([`March::strain_scale`]); the creep ratio
//! is that of the step's total increment at the end stress, as for `implicit`. The
//! accumulated equivalent creep strain $\bar\varepsilon$ (strain hardening) grows by the
//! equivalent norms of the stage increments (exact for proportional flow).
//!
//! A stage whose local Newton solve fails, or whose equilibrium iteration does not reach
//! `time.iteration_tolerance` within `time.max_iterations`, fails the attempt with the
//! reason (a [`Error::Numerics`]): the march rejects the step and tries a quarter of it.

use rayon::prelude::*;

use super::controller::creep_ratio;
use super::{March, MarchState, Trial};
use crate::error::{Error, Result};
use crate::fields::Fields;
use crate::integrate::{sum3, Integrator, LocalStart, UnitState};
use crate::material::elastic::equivalent_strain;
use crate::math::{self, Sym2};
use crate::schedule::Phase;

/// A local stage update at one particle, or why it failed.
type LocalSolve = std::result::Result<([Sym2; 3], LocalStart), String>;

/// The Butcher tableau of a stiffly accurate DIRK method of at most three stages (the first
/// possibly explicit) with an embedded companion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Tableau {
    /// Number of stages.
    pub stages: usize,
    /// Stage times, fractions of the step.
    pub c: [f64; 3],
    /// The coefficients $a_{ij}$ (lower triangle and diagonal); the last row is $b$.
    pub a: [[f64; 3]; 3],
    /// The embedded companion's weights $\hat b$.
    pub b_hat: [f64; 3],
}

impl Tableau {
    /// TR-BDF2 as an ESDIRK (explicit first stage), with its third-order companion.
    pub fn trbdf2() -> Tableau {
        let s2 = std::f64::consts::SQRT_2;
        let g = 2.0 - s2;
        let d = 0.5 * g;
        let w = 0.25 * s2;
        Tableau {
            stages: 3,
            c: [0.0, g, 1.0],
            a: [[0.0; 3], [d, d, 0.0], [w, w, d]],
            b_hat: [(1.0 - w) / 3.0, (3.0 * w + 1.0) / 3.0, d / 3.0],
        }
    }

    /// Alexander's two-stage SDIRK2, with the first-order companion $\hat b = (1, 0)$.
    pub fn sdirk2() -> Tableau {
        let g = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
        Tableau { stages: 2, c: [g, 1.0, 0.0], a: [[g, 0.0, 0.0], [1.0 - g, g, 0.0], [0.0; 3]], b_hat: [1.0, 0.0, 0.0] }
    }

    /// The tableau of an integrator (`None` for the others).
    pub fn of(integrator: Integrator) -> Option<Tableau> {
        match integrator {
            Integrator::TrBdf2 => Some(Tableau::trbdf2()),
            Integrator::Sdirk2 => Some(Tableau::sdirk2()),
            _ => None,
        }
    }

    /// The weights $b$ (the last row: stiffly accurate).
    pub fn b(&self) -> [f64; 3] {
        self.a[self.stages - 1]
    }
}

impl March<'_> {
    /// One DIRK step from `st` over [t, `t_new`] in `phase` (the stage load factors follow
    /// the phase; `held`: the work-conjugate displacement of a displacement hold).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn attempt_dirk(
        &self,
        tab: &Tableau,
        st: &MarchState,
        fields: &Fields,
        phase: &Phase,
        held: Option<f64>,
        lambda_new: f64,
        t_new: f64,
    ) -> Result<Trial> {
        let t = st.time;
        let h = t_new - t;
        let fail = |m: String| Error::Numerics { stage: "creep", message: m, time_h: t, step: st.accepted };
        let n_own = self.own.len();
        // Stage derivatives F_i at every own particle.
        let mut derivs: Vec<Vec<[Sym2; 3]>> = Vec::with_capacity(tab.stages);
        let mut units = st.units.clone();
        let mut x = st.x.clone();
        let mut lambda = st.load_factor;
        let mut dir = st.dirichlet_factor;
        let mut x_prev_stage: Option<(f64, Vec<f64>)> = None;
        for i in 0..tab.stages {
            let ci = tab.c[i];
            let ti = t + ci * h;
            let aii = tab.a[i][i];
            if aii == 0.0 {
                // Explicit stage (only the first, at the start): the rates at the start stress.
                let f: Vec<std::result::Result<[Sym2; 3], String>> = self
                    .own
                    .par_iter()
                    .with_min_len(1024)
                    .map(|&p| self.model.rates(&st.units[p], fields.stress[p], fields.stress_zz[p], t).map_err(|e| e.0))
                    .collect();
                let mut fi = Vec::with_capacity(n_own);
                for (k, &p) in self.own.iter().enumerate() {
                    fi.push(*f[k].as_ref().map_err(|m| fail(format!("particle {p}: {m}")))?);
                }
                derivs.push(fi);
                continue;
            }
            // The load of the stage.
            let lam_i = if i + 1 == tab.stages { lambda_new } else { phase.factor_at(ti).unwrap_or(st.load_factor) };
            let dir_i = if held.is_some() { st.dirichlet_factor } else { lam_i };
            // The base B_i of every own particle.
            let base: Vec<UnitState> = self
                .own
                .iter()
                .enumerate()
                .map(|(k, &p)| {
                    let mut e = [[0.0; 3]; 3];
                    for (j, fj) in derivs.iter().enumerate() {
                        let c = h * tab.a[i][j];
                        for (u, eu) in e.iter_mut().enumerate() {
                            for (q, v) in eu.iter_mut().enumerate() {
                                *v += c * fj[k][u][q];
                            }
                        }
                    }
                    if derivs.is_empty() {
                        st.units[p]
                    } else {
                        st.units[p].plus(&e)
                    }
                })
                .collect();
            let dt_i = aii * h;
            // The guess: linear extrapolation in time of the unknowns of the last stages.
            let guess: Vec<f64> = match &x_prev_stage {
                Some((cp, xp)) if *cp > 0.0 => {
                    let r = ci / cp;
                    st.x.iter().zip(xp).map(|(a, b)| a + r * (b - a)).collect()
                }
                _ => x.clone(),
            };
            let mut incs: Vec<[Sym2; 3]> = vec![[[0.0; 3]; 3]; n_own];
            // The local solutions of the last iteration: the next iteration's Newton starts.
            let mut local: Option<Vec<LocalStart>> = None;
            let solved = self.fixed_point(guess, |xk| {
                let u = self.sys.dofs.expand(xk, dir_i);
                let g = self.sys.point_strains(&u);
                let upd: Vec<LocalSolve> = self
                    .own
                    .par_iter()
                    .enumerate()
                    .with_min_len(512)
                    .map(|(k, &p)| {
                        let start = local.as_ref().map(|l| &l[k]);
                        self.model.implicit_local_from(&base[k], g[p], ti, dt_i, start).map_err(|e| e.0)
                    })
                    .collect();
                let mut ys = Vec::with_capacity(n_own);
                for (k, &p) in self.own.iter().enumerate() {
                    let (d, y) = upd[k].as_ref().map_err(|m| fail(format!("stage {} of {}, particle {p}: {m}", i + 1, tab.stages)))?;
                    units[p] = base[k].plus(d);
                    incs[k] = *d;
                    ys.push(*y);
                }
                local = Some(ys);
                self.mirror_units(&mut units);
                self.equilibrium(&units, lam_i, dir_i, held, Some(xk))
            })?;
            let Some((xi, lam, _iterations)) = solved else {
                return Err(fail(format!(
                    "stage {} of {} of the {:?} step of {h:.4e} h did not reach equilibrium in time.max_iterations = {} iterations \
                     (time.iteration_tolerance = {:.1e})",
                    i + 1,
                    tab.stages,
                    self.time.integrator,
                    self.time.max_iterations,
                    self.time.iteration_tolerance
                )));
            };
            let inv = 1.0 / dt_i;
            derivs.push(incs.iter().map(|d| d.map(|u| u.map(|v| v * inv))).collect());
            x_prev_stage = Some((ci, xi.clone()));
            x = xi;
            lambda = lam;
            dir = dir_i;
        }
        let f_new = self.fields(&x, dir, &units);
        let scale = self.strain_scale(fields);
        let (b, b_hat) = (tab.b(), tab.b_hat);
        let (mut err, mut ratio) = (0.0f64, 0.0f64);
        for (k, &p) in self.own.iter().enumerate() {
            let mut e: Sym2 = [0.0; 3];
            for (i, fi) in derivs.iter().enumerate() {
                let c = h * (b[i] - b_hat[i]);
                let s = sum3(&fi[k]);
                for q in 0..3 {
                    e[q] += c * s[q];
                }
            }
            err = err.max(equivalent_strain(e));
            let total = math::sub3(units[p].total(), st.units[p].total());
            ratio = ratio.max(creep_ratio(equivalent_strain(total), f_new.von_mises[p], self.model.elastic.e, scale));
        }
        if !err.is_finite() {
            err = f64::INFINITY;
        }
        Ok(Trial {
            end_params: None,
            units,
            x,
            lambda,
            dirichlet: dir,
            fields: f_new,
            err: err / (self.time.tolerance * scale),
            ratio,
            gain: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions of both tableaux (consistency, order 2 of $b$; order 1 of the
    /// first-order companion, order 3 of TR-BDF2's) and L-stability: the stability function
    /// $R(z) = 1 + z\,b^T(I - zA)^{-1}\mathbf 1$ vanishes at $z \to -\infty$.
    #[test]
    fn tableaux_have_their_orders_and_are_l_stable() {
        for (tab, hat_order) in [(Tableau::trbdf2(), 3), (Tableau::sdirk2(), 1)] {
            let s = tab.stages;
            let (b, bh, c) = (tab.b(), tab.b_hat, tab.c);
            for i in 0..s {
                let row: f64 = (0..s).map(|j| tab.a[i][j]).sum();
                assert!((row - c[i]).abs() < 1e-15, "row sum {i}");
            }
            let sum = |w: &[f64; 3], k: i32| (0..s).map(|i| w[i] * c[i].powi(k)).sum::<f64>();
            assert!((sum(&b, 0) - 1.0).abs() < 1e-15 && (sum(&b, 1) - 0.5).abs() < 1e-15);
            assert!((sum(&bh, 0) - 1.0).abs() < 1e-15);
            if hat_order >= 3 {
                assert!((sum(&bh, 1) - 0.5).abs() < 1e-15 && (sum(&bh, 2) - 1.0 / 3.0).abs() < 1e-15);
                // the 3rd-order tree b̂ᵀ A c = 1/6
                let bac: f64 = (0..s).map(|i| bh[i] * (0..s).map(|j| tab.a[i][j] * c[j]).sum::<f64>()).sum();
                assert!((bac - 1.0 / 6.0).abs() < 1e-15, "{bac}");
            }
            // R(z) by forward substitution of (I − zA) k = z 1.
            let r = |z: f64| {
                let mut y = [0.0; 3];
                for i in 0..s {
                    let rhs = 1.0 + z * (0..i).map(|j| tab.a[i][j] * y[j]).sum::<f64>();
                    y[i] = rhs / (1.0 - z * tab.a[i][i]);
                }
                y[s - 1]
            };
            assert!(r(-1e12).abs() < 1e-10, "R(-inf) = {}", r(-1e12));
            for z in [-0.1, -1.0, -10.0, -1e3] {
                assert!(r(z).abs() <= 1.0, "A-stable on the real axis: R({z}) = {}", r(z));
            }
            // second order: R(z) − e^z = O(z³), the ratio of the errors at z and z/2 is 8
            let e = |z: f64| r(z) - z.exp();
            let q = e(-2e-2) / e(-1e-2);
            assert!((q - 8.0).abs() < 0.1, "error ratio {q}");
        }
    }
}
