//! `implicit`: backward Euler of every unit, with the local update at each particle solved
//! for the end total strain and the global equilibrium iterated at constant stiffness
//! (Anderson acceleration). The iteration limit and tolerance come from the scene
//! (`time.max_iterations`, `time.iteration_tolerance`); a step that does not converge is
//! rejected with the reason.

use rayon::prelude::*;

use super::controller::creep_ratio;
use super::{March, MarchState, Trial};
use crate::error::{Error, Result};
use crate::fields::Fields;
use crate::integrate::{sum3, Integrator};
use crate::material::elastic::equivalent_strain;
use crate::math::{self, Sym2};

impl March<'_> {
    /// Backward Euler: local implicit updates given the end total strain, global equilibrium
    /// iterated at constant stiffness with Anderson acceleration.
    pub(super) fn attempt_implicit(
        &self,
        st: &MarchState,
        fields: &Fields,
        lambda_new: f64,
        dir_new: f64,
        held: Option<f64>,
        t_new: f64,
    ) -> Result<Trial> {
        let t = st.time;
        let dt = t_new - t;
        let fail = |m: String| Error::Numerics { stage: "creep", message: m, time_h: t, step: st.accepted };
        let mut units = st.units.clone();
        let solved = self.fixed_point(st.x.clone(), |x| {
            // Local updates at the strains of x.
            let u = self.sys.dofs.expand(x, dir_new);
            let g = self.sys.point_strains(&u);
            let upd: Vec<std::result::Result<[Sym2; 3], String>> = self
                .own
                .par_iter()
                .with_min_len(512)
                .map(|&p| self.model.implicit_local(&st.units[p], g[p], t_new, dt).map(|r| r.0).map_err(|e| e.0))
                .collect();
            for (k, &p) in self.own.iter().enumerate() {
                let d = upd[k].as_ref().map_err(|m| fail(format!("particle {p}: {m}")))?;
                units[p] = st.units[p].plus(d);
            }
            self.mirror_units(&mut units);
            self.equilibrium(&units, lambda_new, dir_new, held, Some(x))
        })?;
        let Some((x, lambda, _)) = solved else {
            return Err(fail(format!(
                "the implicit step of {dt:.4e} h did not reach equilibrium in time.max_iterations = {} iterations (time.iteration_tolerance = {:.1e})",
                self.time.max_iterations, self.time.iteration_tolerance
            )));
        };
        let f_new = self.fields(&x, dir_new, &units);
        let scale = self.strain_scale(fields);
        let (mut err, mut ratio) = (0.0f64, 0.0f64);
        for &p in &self.own {
            let d_be = [
                math::sub3(units[p].e[0], st.units[p].e[0]),
                math::sub3(units[p].e[1], st.units[p].e[1]),
                math::sub3(units[p].e[2], st.units[p].e[2]),
            ];
            // The stiff unit dynamics (backward Euler against the exact update at the end
            // stress) plus the stress variation over the step (exact updates at the end and
            // at the start stress).
            let end = self.model.increment(Integrator::Exponential, &st.units[p], f_new.stress[p], f_new.stress_zz[p], t, dt);
            let start = self.model.increment(Integrator::Exponential, &st.units[p], fields.stress[p], fields.stress_zz[p], t, dt);
            let e = match (end, start) {
                (Ok(a), Ok(b)) => {
                    let (be, ea, eb) = (sum3(&d_be), sum3(&a), sum3(&b));
                    equivalent_strain(math::sub3(be, ea)) + 0.5 * equivalent_strain(math::sub3(ea, eb))
                }
                _ => f64::INFINITY,
            };
            err = err.max(e);
            ratio = ratio.max(creep_ratio(equivalent_strain(sum3(&d_be)), f_new.von_mises[p], self.model.elastic.e, scale));
        }
        Ok(Trial {
            end_params: None,
            units,
            x,
            lambda,
            dirichlet: dir_new,
            fields: f_new,
            err: err / (self.time.tolerance * scale),
            ratio,
            gain: 0.0,
        })
    }
}

impl March<'_> {
    /// The global equilibrium of an implicit step or stage as the fixed point
    /// $\mathbf{x} = G(\mathbf{x})$, with $G$ the equilibrium at constant (factored elastic)
    /// stiffness of the creep state that the local updates give at the strains of
    /// $\mathbf{x}$ (`map`, returning $G(\mathbf{x})$ and the traction factor). Anderson
    /// acceleration of depth 5; one back-substitution per iteration. Stops when
    /// $\lVert G(\mathbf{x}_k) - \mathbf{x}_k\rVert \le$ `time.iteration_tolerance`
    /// $\lVert G(\mathbf{x}_k)\rVert$ and returns $(G(\mathbf{x}_k), \lambda, k)$ (the state
    /// `map` last computed belongs to that $\mathbf{x}_k$); `None` after
    /// `time.max_iterations` iterations without convergence.
    pub(super) fn fixed_point(
        &self,
        x0: Vec<f64>,
        mut map: impl FnMut(&[f64]) -> Result<(Vec<f64>, f64)>,
    ) -> Result<Option<(Vec<f64>, f64, u64)>> {
        let mut x = x0;
        let mut history_x: Vec<Vec<f64>> = Vec::new();
        let mut history_f: Vec<Vec<f64>> = Vec::new();
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        for iter in 0..self.time.max_iterations {
            let (gx, lambda) = map(&x)?;
            let f: Vec<f64> = gx.iter().zip(&x).map(|(a, b)| a - b).collect();
            let fnorm = norm(&f);
            if fnorm <= self.time.iteration_tolerance * norm(&gx).max(1e-300) {
                return Ok(Some((gx, lambda, iter + 1)));
            }
            // Anderson acceleration (depth 5) on the fixed point x ↦ g(x).
            history_x.push(x.clone());
            history_f.push(f.clone());
            if history_x.len() > 6 {
                history_x.remove(0);
                history_f.remove(0);
            }
            let m = history_x.len() - 1;
            let mut next = gx.clone();
            if m > 0 {
                let df: Vec<Vec<f64>> = (0..m).map(|k| history_f[k + 1].iter().zip(&history_f[k]).map(|(a, b)| a - b).collect()).collect();
                let dg: Vec<Vec<f64>> = (0..m)
                    .map(|k| {
                        let gk1: Vec<f64> = history_x[k + 1].iter().zip(&history_f[k + 1]).map(|(a, b)| a + b).collect();
                        let gk: Vec<f64> = history_x[k].iter().zip(&history_f[k]).map(|(a, b)| a + b).collect();
                        gk1.iter().zip(&gk).map(|(a, b)| a - b).collect()
                    })
                    .collect();
                // normal equations (DFᵀDF + εI) γ = DFᵀ f
                let mut a = vec![vec![0.0; m]; m];
                let mut b = vec![0.0; m];
                for i in 0..m {
                    for j in 0..m {
                        a[i][j] = df[i].iter().zip(&df[j]).map(|(p, q)| p * q).sum();
                    }
                    b[i] = df[i].iter().zip(&f).map(|(p, q)| p * q).sum();
                }
                let tr: f64 = (0..m).map(|i| a[i][i]).sum::<f64>().max(1e-300);
                for (i, row) in a.iter_mut().enumerate() {
                    row[i] += 1e-12 * tr;
                }
                if let Some(gamma) = solve_dense(a, b) {
                    for (k, gk) in gamma.iter().enumerate() {
                        for (n, d) in next.iter_mut().zip(&dg[k]) {
                            *n -= gk * d;
                        }
                    }
                }
            }
            x = next;
        }
        Ok(None)
    }
}

/// Solves a small dense system by Gaussian elimination with partial pivoting; `None` when singular.
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if !(a[p][c].abs() > 0.0) {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c][k] * x[k];
        }
        x[c] = s / a[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
