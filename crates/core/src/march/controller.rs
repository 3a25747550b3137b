//! The step controller of the creep march (the `TimeStepper` to the integrators'
//! `TimeIntegrator`, in MOOSE's terms): which step to try, whether an attempted step is
//! accepted, and the next step. The integrators only report, for an attempted step, its
//! error estimate relative to the tolerance and its creep ratio ([`creep_ratio`]).
//!
//! **Acceptance.** A step is accepted when its error estimate is within `time.tolerance`
//! (relative to the largest elastic strain σ_eq/E) and its largest creep ratio is at most
//! `time.creep_ratio`.
//!
//! **Next step** (Gustafsson's PI control). With $k$ the order of the local error estimate
//! ([`Integrator::error_order`]: 2 for the first-order methods, 3 for `heun`), $e_n$ the
//! error of the step (in units of the tolerance) and $e_{n-1}$ that of the last accepted
//! step, the error factor is $0.9\,e_n^{-0.7/k}\,e_{n-1}^{0.4/k}$ after an accepted step
//! and $0.9\,e_n^{-1/k}$ (I control) after a rejection; the creep-ratio factor is
//! $0.9\,\rho_{max}/\rho$; the step is multiplied by the smaller of the two, limited to
//! [0.1, 0.5] on a rejection and to [0.2, 2] (at most 1 right after a rejection) on an
//! acceptance. A step shortened to land on an event does not shrink the next proposal.

use super::{MarchState, TimeSpec};

/// What the controller makes of an attempted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Verdict {
    /// Accept the step; try `next` hours next, and remember `error` for the PI control.
    Accept { next: f64, error: f64 },
    /// Reject the step and try again with `next` hours.
    Reject { next: f64, reason: Rejection },
}

/// Why the controller rejected an attempted step whose numerics succeeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// The error estimate exceeds `time.tolerance` (or is not finite).
    Error,
    /// The creep ratio exceeds `time.creep_ratio`.
    CreepRatio,
    /// The state failed the march's checks (non-finite values, a stress above the law's range).
    State,
}

/// The step controller of a march.
#[derive(Debug, Clone, Copy)]
pub(super) struct Controller<'a> {
    pub time: &'a TimeSpec,
}

impl Controller<'_> {
    /// The step to try from `st` (before it is cut to land on the next event).
    pub fn wanted(&self, st: &MarchState) -> f64 {
        if self.time.fixed_step {
            self.time.max_step
        } else {
            st.step.min(self.time.max_step)
        }
    }

    /// The step to try after an attempt of `dt` hours whose numerics failed (a local update
    /// without a solution, an iteration that did not converge).
    pub fn after_failure(&self, dt: f64) -> f64 {
        dt * 0.25
    }

    /// The verdict on an attempted step of `dt` hours with error estimate `err` (relative
    /// to the tolerance) and creep ratio `ratio`; `valid`: whether its state passes the
    /// march's checks (asked only when the estimates accept the step); `landed`: the step
    /// was cut to land on an event.
    pub fn judge(&self, st: &MarchState, err: f64, ratio: f64, valid: impl FnOnce() -> bool, dt: f64, landed: bool) -> Verdict {
        let reason = if !(err <= 1.0) {
            Some(Rejection::Error)
        } else if !(ratio <= self.time.creep_ratio) {
            Some(Rejection::CreepRatio)
        } else if !valid() {
            Some(Rejection::State)
        } else {
            None
        };
        let ok = reason.is_none();
        let k = self.time.integrator.error_order();
        let factor_err = if err > 0.0 {
            if ok && !st.after_rejection {
                0.9 * err.powf(-0.35 * 2.0 / k) * st.last_error.max(1e-4).powf(0.2 * 2.0 / k)
            } else if k == 2.0 {
                0.9 / err.sqrt()
            } else {
                0.9 * err.powf(-1.0 / k)
            }
        } else {
            4.0
        };
        let factor_ratio = if ratio > 0.0 { 0.9 * self.time.creep_ratio / ratio } else { 4.0 };
        let factor = factor_err.min(factor_ratio);
        if let Some(reason) = reason {
            let next = if !(err.is_finite() && ratio.is_finite()) { dt * 0.1 } else { dt * factor.clamp(0.1, 0.5) };
            return Verdict::Reject { next, reason };
        }
        // Hairer & Wanner's safeguard: a step right after a rejection does not grow.
        let grown = dt * factor.clamp(0.2, if st.after_rejection { 1.0 } else { 2.0 });
        let next = if landed { st.step.max(grown).min(self.time.max_step) } else { grown.min(self.time.max_step) };
        Verdict::Accept { next, error: err.max(1e-4) }
    }
}

/// The creep ratio of a particle: its equivalent creep-strain increment over the step
/// $\Delta\varepsilon_{c,eq}$ over its equivalent elastic strain $\sigma_{eq}/E$, the latter
/// bounded below by $10^{-3}$ of the body's largest elastic strain `scale`:
/// $\rho = \Delta\varepsilon_{c,eq} / \max(\sigma_{eq}/E,\ 10^{-3}\,\mathrm{scale})$.
/// The explicit integrators measure $\sigma_{eq}$ at the step's start, `implicit` at its end
/// (the stress the backward Euler step is taken at).
#[inline]
pub(super) fn creep_ratio(increment_eq: f64, von_mises: f64, e: f64, scale: f64) -> f64 {
    let ee = von_mises / e;
    increment_eq / ee.max(1e-3 * scale).max(1e-300)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Integrator;

    fn spec(integrator: Integrator) -> TimeSpec {
        TimeSpec {
            integrator,
            tolerance: 1e-4,
            creep_ratio: 0.1,
            first_step: 1e-3,
            max_step: 100.0,
            min_step: 1e-9,
            max_steps: 1000,
            fixed_step: false,
            max_iterations: 200,
            iteration_tolerance: 1e-12,
        }
    }

    fn state(step: f64, after_rejection: bool, last_error: f64) -> MarchState {
        MarchState {
            time: 0.0,
            step,
            after_rejection,
            last_error,
            phase: 1,
            phase_started: true,
            load_factor: 1.0,
            held: 0.0,
            dirichlet_factor: 1.0,
            units: Vec::new(),
            x: Vec::new(),
            accepted: 0,
            rejected: 0,
            outputs: 1,
            history_rows: 1,
            next_output: 0,
            max_creep_ratio: 0.0,
        }
    }

    /// An error exactly at the tolerance with the same memory keeps the step (up to the
    /// safety factor 0.9), for both error orders.
    #[test]
    fn pi_control_at_the_tolerance_keeps_the_step() {
        for integ in [Integrator::Exponential, Integrator::Heun, Integrator::TrBdf2, Integrator::Sdirk2] {
            let t = spec(integ);
            let c = Controller { time: &t };
            match c.judge(&state(1.0, false, 1.0), 1.0, 0.0, || true, 1.0, false) {
                Verdict::Accept { next, error } => {
                    assert!((next - 0.9).abs() < 1e-15, "{integ:?}: {next}");
                    assert_eq!(error, 1.0);
                }
                v => panic!("{integ:?}: {v:?}"),
            }
        }
    }

    /// An error estimate 16 × the tolerance with a second-order estimate is rejected and
    /// the step divided by 4/0.9 (clamped to [0.1, 0.5]); NaN gives a tenth.
    #[test]
    fn rejection_shrinks_by_the_error_order() {
        let t = spec(Integrator::Exponential);
        let c = Controller { time: &t };
        assert_eq!(
            c.judge(&state(1.0, false, 1.0), 16.0, 0.0, || true, 1.0, false),
            Verdict::Reject { next: 0.9 / 4.0, reason: Rejection::Error }
        );
        assert_eq!(
            c.judge(&state(1.0, false, 1.0), f64::NAN, 0.0, || true, 1.0, false),
            Verdict::Reject { next: 0.1, reason: Rejection::Error }
        );
        // A creep ratio above its limit rejects a step of small error.
        assert!(matches!(
            c.judge(&state(1.0, false, 1.0), 1e-3, 0.2, || true, 1.0, false),
            Verdict::Reject { reason: Rejection::CreepRatio, .. }
        ));
        // An invalid state rejects whatever the estimate.
        assert!(matches!(
            c.judge(&state(1.0, false, 1.0), 1e-3, 0.0, || false, 1.0, false),
            Verdict::Reject { reason: Rejection::State, .. }
        ));
    }

    /// After a rejection the step does not grow; a landed step keeps the proposal.
    #[test]
    fn safeguards_after_rejection_and_landing() {
        let t = spec(Integrator::Exponential);
        let c = Controller { time: &t };
        match c.judge(&state(1.0, true, 1.0), 1e-6, 0.0, || true, 1.0, false) {
            Verdict::Accept { next, .. } => assert_eq!(next, 1.0),
            v => panic!("{v:?}"),
        }
        match c.judge(&state(5.0, false, 1.0), 1.0, 0.0, || true, 0.5, true) {
            Verdict::Accept { next, .. } => assert_eq!(next, 5.0),
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn creep_ratio_is_bounded_below_by_the_body_scale() {
        assert_eq!(creep_ratio(1e-4, 100.0, 1e5, 1e-3), 1e-4 / 1e-3);
        assert_eq!(creep_ratio(1e-4, 0.0, 1e5, 1e-3), 1e-4 / 1e-6);
    }
}
