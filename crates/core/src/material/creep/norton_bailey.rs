//! `norton-bailey`: $\varepsilon = A \sigma^n (\alpha t)^m$, $0 < m \le 1$.
//!
//! $\sigma$ in MPa, $t$ in h, $A$ in 1/(MPa$^n$ h$^m$), strain as a fraction. The law has no
//! unit decomposition ([`CreepLaw::units`] is `None`); its rate
//! $\partial\varepsilon/\partial t = m A\sigma^n\alpha^m t^{m-1}$ goes entirely into the third
//! (steady) slot of [`CreepLaw::rate_terms`]. For $m < 1$ that rate is infinite at $t = 0$:
//! a march should take its first increment as $\varepsilon(\sigma, \Delta t) - \varepsilon(\sigma, 0)$
//! (the strain is finite and continuous).

use std::sync::Arc;

use serde::Serialize;

use super::params::{keys, wrong_law, Kind, Law, Param, ParamError, Params, Range};
use super::{clean_stress, CreepLaw, Hardening, LawSpec, UnitParams, STRESS_CEILING, VALUE_CAP};

/// `norton-bailey`: $\varepsilon = A \sigma^n (\alpha t)^m$, $\sigma$ in MPa, $t$ in h.
/// Serialises to the law's keys of the flat `material.creep` map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NortonBaileySpec {
    /// $A$ (1/(MPa$^n$ h$^m$)), > 0.
    #[serde(rename = "A")]
    pub a: f64,
    /// $n$ (dimensionless), > 0.
    pub n: f64,
    /// $m$ (dimensionless), in (0, 1].
    pub m: f64,
}

/// The keys of `norton-bailey` (besides `law`, `alpha`, `hardening`).
pub const PARAMS: [Param; 3] = [
    Param {
        key: "A",
        kind: Kind::Number,
        unit: "1/(MPa^n h^m), strain as a fraction",
        range: Some(Range::POSITIVE),
        default: None,
        doc: "prefactor $A$",
    },
    Param { key: "n", kind: Kind::Number, unit: "stress exponent", range: Some(Range::POSITIVE), default: None, doc: "stress exponent $n$" },
    Param {
        key: "m",
        kind: Kind::Number,
        unit: "time exponent",
        range: Some(Range { lo: 0.0, hi: 1.0, open_lo: true, open_hi: false }),
        default: None,
        doc: "time exponent $m$",
    },
];

/// The registry entry of `norton-bailey`: no unit decomposition, strain hardening by default.
pub const LAW: Law = Law {
    name: "norton-bailey",
    summary: "primary creep, A σ^n (α t)^m",
    params: &PARAMS,
    default_hardening: Hardening::Strain,
    has_units: false,
    validate,
    build,
};

/// Validates the keys of `norton-bailey` (the temperature is not needed).
fn validate(p: &Params, _temperature_c: f64) -> Result<LawSpec, ParamError> {
    p.only_keys(&keys(&PARAMS), "law `norton-bailey`")?;
    let [a, n, m] = &PARAMS;
    Ok(LawSpec::NortonBailey(NortonBaileySpec { a: p.param(a)?, n: p.param(n)?, m: p.param(m)? }))
}

fn build(spec: &LawSpec, _temperature_c: f64, alpha: f64) -> Result<Arc<dyn CreepLaw>, String> {
    match spec {
        LawSpec::NortonBailey(s) => Ok(Arc::new(NortonBailey::from_spec(s, alpha)?)),
        other => Err(wrong_law("norton-bailey", other)),
    }
}

/// The Norton–Bailey law.
#[derive(Debug, Clone, PartialEq)]
pub struct NortonBailey {
    a: f64,
    n: f64,
    m: f64,
    alpha: f64,
    limit: f64,
}

impl NortonBailey {
    /// The law with $A > 0$, $n > 0$, $m \in (0, 1]$ and the rate factor $\alpha > 0$.
    pub fn new(a: f64, n: f64, m: f64, alpha: f64) -> Result<NortonBailey, String> {
        let ok = a > 0.0 && a.is_finite() && n > 0.0 && n.is_finite() && m > 0.0 && m <= 1.0 && alpha > 0.0 && alpha.is_finite();
        if !ok {
            return Err(format!(
                "norton-bailey: expected A > 0, n > 0, 0 < m ≤ 1, alpha > 0, got A = {a}, n = {n}, m = {m}, alpha = {alpha}"
            ));
        }
        // A σ^n ≤ VALUE_CAP
        let limit = ((VALUE_CAP.ln() - a.ln()) / n).exp().min(STRESS_CEILING);
        Ok(NortonBailey { a, n, m, alpha, limit })
    }

    /// The law of a spec with the rate factor $\alpha$.
    pub fn from_spec(spec: &NortonBaileySpec, alpha: f64) -> Result<NortonBailey, String> {
        NortonBailey::new(spec.a, spec.n, spec.m, alpha)
    }

    /// $A\sigma^n$.
    fn k(&self, sigma: f64) -> f64 {
        self.a * clean_stress(sigma).powf(self.n)
    }
}

impl CreepLaw for NortonBailey {
    fn name(&self) -> &'static str {
        "norton-bailey"
    }

    /// `None`: no unit decomposition.
    fn units(&self, _sigma: f64) -> Option<UnitParams> {
        None
    }

    /// `None`: no unit decomposition.
    fn units_derivative(&self, _sigma: f64) -> Option<UnitParams> {
        None
    }

    /// $A\sigma^n(\alpha t)^m$; 0 for $t \le 0$.
    fn strain(&self, sigma: f64, t: f64) -> f64 {
        let k = self.k(sigma);
        if k == 0.0 || t.is_nan() || t <= 0.0 {
            return 0.0;
        }
        k * (self.alpha * t).powf(self.m)
    }

    /// $[0, 0, m A\sigma^n \alpha^m t^{m-1}]$; at $t = 0$: $A\sigma^n\alpha$ for $m = 1$, $\infty$
    /// for $m < 1$ (0 at $\sigma = 0$).
    fn rate_terms(&self, sigma: f64, t: f64) -> [f64; 3] {
        let k = self.k(sigma);
        let r = if k == 0.0 {
            0.0
        } else if self.m == 1.0 {
            k * self.alpha
        } else if t > 0.0 {
            if t.is_infinite() {
                0.0
            } else {
                self.m * k * self.alpha * (self.alpha * t).powf(self.m - 1.0)
            }
        } else {
            f64::INFINITY
        };
        [0.0, 0.0, r]
    }

    /// $t^* = (\varepsilon/(A\sigma^n))^{1/m}/\alpha$ ($\infty$ at $\sigma = 0$).
    fn time_at_strain(&self, sigma: f64, eps: f64) -> f64 {
        if eps.is_nan() || eps <= 0.0 {
            return 0.0;
        }
        let k = self.k(sigma);
        if k == 0.0 {
            return f64::INFINITY;
        }
        (eps / k).powf(1.0 / self.m) / self.alpha
    }

    /// $(10^{100}/A)^{1/n}$, at most $10^6$ MPa.
    fn stress_limit(&self) -> f64 {
        self.limit
    }
}
