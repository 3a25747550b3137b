//! `norton`: steady creep only, $\dot\varepsilon = \alpha A \sigma^n e^{-Q/(RT)}$.
//!
//! $\sigma$ in MPa, $A$ in 1/h per MPa$^n$ (strain as a fraction), $Q$ in J/mol,
//! $R = 8.314462618$ J/(mol K), $T$ in K. As a unit model: $C_1 = C_2 = r_1 = r_2 = 0$ and
//! $\dot\varepsilon_m = \dot\varepsilon$; at constant stress $\varepsilon(t) = \dot\varepsilon t$,
//! so the three hardening rules coincide.

use std::sync::Arc;

use serde::Serialize;

use super::params::{keys, wrong_law, Kind, Law, Param, ParamError, Params, Range};
use super::{clean_stress, CreepLaw, Hardening, LawSpec, UnitParams, KELVIN, R_GAS, STRESS_CEILING, VALUE_CAP};

/// `norton`: $\dot\varepsilon = \alpha A \sigma^n e^{-Q/(RT)}$, $R = 8.314462618$ J/(mol K),
/// $T$ in K, $\sigma$ in MPa. Serialises to the law's keys of the flat `material.creep` map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NortonSpec {
    /// $A$ (1/h per MPa$^n$), > 0.
    #[serde(rename = "A")]
    pub a: f64,
    /// $n$ (dimensionless), > 0.
    pub n: f64,
    /// $Q$ (J/mol), ≥ 0, default 0.
    #[serde(rename = "Q")]
    pub q: f64,
}

/// The keys of `norton` (besides `law`, `alpha`, `hardening`).
pub const PARAMS: [Param; 3] = [
    Param {
        key: "A",
        kind: Kind::Number,
        unit: "1/h per MPa^n, strain as a fraction",
        range: Some(Range::POSITIVE),
        default: None,
        doc: "rate prefactor $A$",
    },
    Param { key: "n", kind: Kind::Number, unit: "stress exponent", range: Some(Range::POSITIVE), default: None, doc: "stress exponent $n$" },
    Param {
        key: "Q",
        kind: Kind::Number,
        unit: "J/mol",
        range: Some(Range::NON_NEGATIVE),
        default: Some(0.0),
        doc: "activation energy $Q$",
    },
];

/// The registry entry of `norton`.
pub const LAW: Law = Law {
    name: "norton",
    summary: "steady creep, A σ^n exp(−Q/(RT))",
    params: &PARAMS,
    default_hardening: Hardening::Units,
    has_units: true,
    validate,
    build,
};

/// Validates the keys of `norton` (the temperature is not needed).
fn validate(p: &Params, _temperature_c: f64) -> Result<LawSpec, ParamError> {
    p.only_keys(&keys(&PARAMS), "law `norton`")?;
    let [a, n, q] = &PARAMS;
    Ok(LawSpec::Norton(NortonSpec { a: p.param(a)?, n: p.param(n)?, q: p.param(q)? }))
}

fn build(spec: &LawSpec, temperature_c: f64, alpha: f64) -> Result<Arc<dyn CreepLaw>, String> {
    match spec {
        LawSpec::Norton(s) => Ok(Arc::new(Norton::from_spec(s, temperature_c, alpha)?)),
        other => Err(wrong_law("norton", other)),
    }
}

/// The Norton law at one temperature.
#[derive(Debug, Clone, PartialEq)]
pub struct Norton {
    /// $k = \alpha A e^{-Q/(RT)}$ (1/h per MPa$^n$).
    k: f64,
    /// $n$.
    n: f64,
    limit: f64,
}

impl Norton {
    /// The law with prefactor $k = \alpha A e^{-Q/(RT)}$ (1/h per MPa$^n$) and exponent $n > 0$.
    pub fn new(k: f64, n: f64) -> Result<Norton, String> {
        if !(k > 0.0 && k.is_finite()) {
            return Err(format!("norton: the rate prefactor alpha·A·exp(−Q/RT) must be finite and > 0, got {k}"));
        }
        if !(n > 0.0 && n.is_finite()) {
            return Err(format!("norton: n must be a finite number > 0, got {n}"));
        }
        // k σ^n ≤ VALUE_CAP  ⇔  σ ≤ (VALUE_CAP/k)^(1/n)
        let limit = ((VALUE_CAP.ln() - k.ln()) / n).exp().min(STRESS_CEILING);
        Ok(Norton { k, n, limit })
    }

    /// The law of a spec at `temperature_c` (°C) with the rate factor $\alpha$.
    pub fn from_spec(spec: &NortonSpec, temperature_c: f64, alpha: f64) -> Result<Norton, String> {
        let tk = temperature_c + KELVIN;
        if tk.is_nan() || tk <= 0.0 {
            return Err(format!("norton: temperature {temperature_c} °C is not above absolute zero"));
        }
        if !(spec.a > 0.0 && spec.q >= 0.0) {
            return Err(format!("norton: expected A > 0 and Q ≥ 0, got A = {}, Q = {}", spec.a, spec.q));
        }
        let k = (alpha.ln() + spec.a.ln() - spec.q / (R_GAS * tk)).exp();
        Norton::new(k, spec.n)
    }

    /// $\dot\varepsilon(\sigma)$ (1/h).
    pub fn rate(&self, sigma: f64) -> f64 {
        self.k * clean_stress(sigma).powf(self.n)
    }
}

impl CreepLaw for Norton {
    fn name(&self) -> &'static str {
        "norton"
    }

    /// Only the steady unit: $(0, 0, 0, 0, \dot\varepsilon)$.
    fn units(&self, sigma: f64) -> Option<UnitParams> {
        Some(UnitParams { edot_m: self.rate(sigma), ..Default::default() })
    }

    /// $d\dot\varepsilon/d\sigma = n k \sigma^{n-1}$; at $\sigma = 0$: 0 for $n > 1$, $k$ for
    /// $n = 1$, $\infty$ for $n < 1$.
    fn units_derivative(&self, sigma: f64) -> Option<UnitParams> {
        let s = clean_stress(sigma);
        let d = if s > 0.0 {
            self.n * self.k * s.powf(self.n - 1.0)
        } else if self.n > 1.0 {
            0.0
        } else if self.n == 1.0 {
            self.k
        } else {
            f64::INFINITY
        };
        Some(UnitParams { edot_m: d, ..Default::default() })
    }

    /// $\varepsilon = \dot\varepsilon\,t$.
    fn strain(&self, sigma: f64, t: f64) -> f64 {
        UnitParams { edot_m: self.rate(sigma), ..Default::default() }.strain(t)
    }

    /// $[0, 0, \dot\varepsilon]$.
    fn rate_terms(&self, sigma: f64, _t: f64) -> [f64; 3] {
        [0.0, 0.0, self.rate(sigma)]
    }

    /// $t^* = \varepsilon/\dot\varepsilon$ ($\infty$ at $\sigma = 0$).
    fn time_at_strain(&self, sigma: f64, eps: f64) -> f64 {
        if eps.is_nan() || eps <= 0.0 {
            return 0.0;
        }
        let r = self.rate(sigma);
        if r > 0.0 {
            eps / r
        } else {
            f64::INFINITY
        }
    }

    /// $(10^{100}/k)^{1/n}$, at most $10^6$ MPa.
    fn stress_limit(&self) -> f64 {
        self.limit
    }
}
