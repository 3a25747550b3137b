//! The explicit integrators `euler` and `exponential`: every unit is advanced over the step
//! at the stress frozen at the step's start (forward Euler of the unit rates, or the exact
//! update of each unit at that stress), then equilibrium is solved once with the new creep
//! strains (one back-substitution). `heun` starts from the `exponential` step as its
//! predictor ([`super::heun`]).
//!
//! **Error estimate** (relative to the strain scale of [`March::strain_scale`]): half the
//! equivalent difference between the step's increment and the one the end-of-step stress
//! gives (Heun against Euler for `euler`, the frozen-stress update at the end stress for
//! `exponential`): $\mathcal O(\Delta t^2)$ ([`Integrator::error_order`]).
//!
//! **Stability of fixed steps**: [`March::gain`], the amplification of a stress error by one
//! step, must stay below 2.

use rayon::prelude::*;

use super::controller::creep_ratio;
use super::{March, MarchState, Trial};
use crate::error::{Error, Result};
use crate::fields::Fields;
use crate::integrate::{sum3, Integrator, UnitState};
use crate::material::creep::{Hardening, UnitParams};
use crate::material::elastic::equivalent_strain;
use crate::math::Sym2;

impl March<'_> {
    /// One explicit step from `st` over [t, `t_new`] (`start`: the law's unit parameters at
    /// `fields`' stress when the last accepted step computed them).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn explicit(
        &self,
        st: &MarchState,
        fields: &Fields,
        start: Option<&[Option<UnitParams>]>,
        t_new: f64,
        held: Option<f64>,
        lambda_new: f64,
        dir_new: f64,
    ) -> Result<Trial> {
        let t = st.time;
        let dt = t_new - t;
        let integ = self.time.integrator;
        let fail = |m: String| Error::Numerics { stage: "creep", message: m, time_h: t, step: st.accepted };
        // Explicit increments at the frozen start stress.
        let incs: Vec<std::result::Result<[Sym2; 3], String>> = self
            .own
            .par_iter()
            .with_min_len(1024)
            .enumerate()
            .map(|(k, &p)| {
                self.model
                    .increment_with(integ, &st.units[p], fields.stress[p], fields.stress_zz[p], t, dt, start.map(|c| &c[k]))
                    .map_err(|e| e.0)
            })
            .collect();
        let mut units = st.units.clone();
        for (k, &p) in self.own.iter().enumerate() {
            let d = incs[k].as_ref().map_err(|m| fail(format!("particle {p}: {m}")))?;
            units[p] = st.units[p].plus(d);
        }
        self.mirror_units(&mut units);
        let (x, lambda) = self.equilibrium(&units, lambda_new, dir_new, held, Some(&st.x))?;
        let f_new = self.fields(&x, dir_new, &units);
        if integ == Integrator::Heun {
            return self.heun(st, fields, &incs, x, f_new, lambda_new, dir_new, held, t_new);
        }
        // Error estimate, creep ratio and (fixed steps) explicit gain.
        let scale = self.strain_scale(fields);
        let keep = integ == Integrator::Exponential && self.model.hardening == Hardening::Units;
        let per: Vec<(f64, f64, f64, Option<UnitParams>)> = self
            .own
            .par_iter()
            .enumerate()
            .with_min_len(1024)
            .map(|(k, &p)| {
                let mut end = None;
                let d0 = incs[k].as_ref().expect("checked");
                let d1 = match integ {
                    Integrator::Euler => self
                        .model
                        .rates(&units[p], f_new.stress[p], f_new.stress_zz[p], t_new)
                        .map(|r| r.map(|v| [v[0] * dt, v[1] * dt, v[2] * dt])),
                    _ => {
                        let q = self.model.params_at(f_new.stress[p], f_new.stress_zz[p]);
                        let d = self.model.increment_with(integ, &st.units[p], f_new.stress[p], f_new.stress_zz[p], t, dt, Some(&q));
                        end = q;
                        d
                    }
                };
                let err = match d1 {
                    Ok(d1) => {
                        let (a, b) = (sum3(d0), sum3(&d1));
                        0.5 * equivalent_strain([b[0] - a[0], b[1] - a[1], b[2] - a[2]])
                    }
                    Err(_) => f64::INFINITY,
                };
                let inc = equivalent_strain(sum3(d0));
                let ratio = creep_ratio(inc, fields.von_mises[p], self.model.elastic.e, scale);
                let gain =
                    if self.time.fixed_step { self.gain(integ, &st.units[p], fields.stress[p], fields.stress_zz[p], t, dt) } else { 0.0 };
                (err, ratio, gain, end)
            })
            .collect();
        let (mut err, mut ratio, mut gain) = (0.0f64, 0.0f64, 0.0f64);
        let mut end_params = Vec::with_capacity(if keep { per.len() } else { 0 });
        for (e, r, g, q) in per {
            err = err.max(e);
            ratio = ratio.max(r);
            gain = gain.max(g);
            if keep {
                end_params.push(q);
            }
        }
        Ok(Trial {
            end_params: keep.then_some(end_params),
            units,
            x,
            lambda,
            dirichlet: dir_new,
            fields: f_new,
            err: err / (self.time.tolerance * scale),
            ratio,
            gain,
        })
    }

    /// The explicit step's amplification of a stress error at one particle:
    /// $r_{max}\Delta t$ (euler) + $3\mu\,\partial\Delta\varepsilon_{eq}/\partial\sigma_{eq}$; the step is stable below 2.
    pub(super) fn gain(&self, integ: Integrator, s: &UnitState, sigma: Sym2, szz: f64, t: f64, dt: f64) -> f64 {
        let (n, seq) = crate::material::elastic::flow_direction(sigma, szz);
        if seq <= 0.0 {
            return 0.0;
        }
        let proj = |q: f64| -> f64 {
            let f = q / seq;
            match self.model.increment(integ, s, [sigma[0] * f, sigma[1] * f, sigma[2] * f], szz * f, t, dt) {
                Ok(d) => {
                    let e = sum3(&d);
                    let nzz = -(n[0] + n[1]);
                    let ezz = -(e[0] + e[1]);
                    (2.0 / 3.0) * (n[0] * e[0] + n[1] * e[1] + nzz * ezz + 2.0 * n[2] * e[2])
                }
                Err(_) => f64::NAN,
            }
        };
        let h = 1e-5 * seq;
        let d = (proj(seq + h) - proj(seq - h)) / (2.0 * h);
        let internal = match (integ, self.model.hardening, self.model.law.units(seq)) {
            (Integrator::Euler, Hardening::Units, Some(p)) => p.r1.max(p.r2) * dt,
            _ => 0.0,
        };
        let g = internal + 3.0 * self.model.elastic.mu * d.abs();
        if g.is_finite() {
            g
        } else {
            f64::INFINITY
        }
    }
}
