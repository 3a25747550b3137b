//! `heun`: Heun's predictor–corrector on the exact unit updates (second order, two solves a
//! step). The predictor is the `exponential` step ([`super::explicit`]).

use rayon::prelude::*;

use super::controller::creep_ratio;
use super::{Increment, March, MarchState, Trial};
use crate::error::{Error, Result};
use crate::fields::Fields;
use crate::integrate::{sum3, Integrator};
use crate::material::creep::{Hardening, UnitParams};
use crate::material::elastic::equivalent_strain;
use crate::math::{self, Sym2};

impl March<'_> {
    /// Heun's method on the exponential updates (the trapezoidal rule along the stress path).
    /// With $D(\sigma)$ the exact increment of the units over the step at the frozen stress σ
    /// (the `exponential` update), $\sigma_n$ the start stress and $\sigma_p$ the stress after
    /// the predictor $D(\sigma_n)$, the step is
    /// $\Delta\varepsilon_c = \tfrac12\big(D(\sigma_n) + D(\sigma_p)\big)$: second order in Δt, at the
    /// cost of a second solve (for the corrected state). The local error is estimated by one
    /// more corrector pass, $\tfrac12\lVert D(\sigma_c) - D(\sigma_p)\rVert_{eq}$ with $\sigma_c$ the
    /// corrected end stress, $\mathcal O(\Delta t^3)$: [`Integrator::error_order`] gives the step
    /// control that order. The real stability interval is Euler's ($\rho\,\Delta t \le 2$).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn heun(
        &self,
        st: &MarchState,
        fields: &Fields,
        predictor: &[std::result::Result<[Sym2; 3], String>],
        x_pred: Vec<f64>,
        f_pred: Fields,
        lambda_new: f64,
        dir_new: f64,
        held: Option<f64>,
        t_new: f64,
    ) -> Result<Trial> {
        let t = st.time;
        let dt = t_new - t;
        let fail = |m: String| Error::Numerics { stage: "creep", message: m, time_h: t, step: st.accepted };
        let exp = Integrator::Exponential;
        // D(σ) at every own particle, with the law's unit parameters at σ (kept for the next
        // step's predictor when σ is the corrected end stress).
        let keep = self.model.hardening == Hardening::Units;
        let at = |stress: &[Sym2], stress_zz: &[f64]| -> (Vec<Increment>, Vec<Option<UnitParams>>) {
            self.own
                .par_iter()
                .with_min_len(1024)
                .map(|&p| {
                    let q = if keep { self.model.params_at(stress[p], stress_zz[p]) } else { None };
                    let d =
                        self.model.increment_with(exp, &st.units[p], stress[p], stress_zz[p], t, dt, keep.then_some(&q)).map_err(|e| e.0);
                    (d, q)
                })
                .unzip()
        };
        let (at_pred, _) = at(&f_pred.stress, &f_pred.stress_zz);
        let mut units = st.units.clone();
        let mut mean = Vec::with_capacity(self.own.len());
        for (k, &p) in self.own.iter().enumerate() {
            let d0 = predictor[k].as_ref().expect("checked by the predictor");
            let d1 = at_pred[k].as_ref().map_err(|m| fail(format!("particle {p}: {m}")))?;
            let d: [Sym2; 3] = std::array::from_fn(|u| std::array::from_fn(|c| 0.5 * (d0[u][c] + d1[u][c])));
            units[p] = st.units[p].plus(&d);
            mean.push(d);
        }
        self.mirror_units(&mut units);
        let (x, lambda) = self.equilibrium(&units, lambda_new, dir_new, held, Some(&x_pred))?;
        let f_new = self.fields(&x, dir_new, &units);
        let (at_corr, end_params) = at(&f_new.stress, &f_new.stress_zz);
        let scale = self.strain_scale(fields);
        let (mut err, mut ratio) = (0.0f64, 0.0f64);
        for (k, &p) in self.own.iter().enumerate() {
            let e = match (&at_corr[k], &at_pred[k]) {
                (Ok(a), Ok(b)) => 0.5 * equivalent_strain(math::sub3(sum3(a), sum3(b))),
                _ => f64::INFINITY,
            };
            err = err.max(e);
            ratio = ratio.max(creep_ratio(equivalent_strain(sum3(&mean[k])), fields.von_mises[p], self.model.elastic.e, scale));
        }
        let gain = if self.time.fixed_step {
            self.own.iter().map(|&p| self.gain(exp, &st.units[p], fields.stress[p], fields.stress_zz[p], t, dt)).fold(0.0, f64::max)
        } else {
            0.0
        };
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
}
