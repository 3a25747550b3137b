//! The validated `material.creep` of the scene: the law-independent keys (`alpha`,
//! `hardening`) and the law's own spec ([`LawSpec`], one variant per registered law).

use serde::Serialize;

use super::LawSpec;

/// How the creep strain hardens (how a law is generalised to varying stress).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Hardening {
    /// The unit model: two hardening (Kelvin) units
    /// $\dot\varepsilon_k = r_k(\sigma)\,(C_k(\sigma) - \varepsilon_k)$, $k = 1, 2$, and one
    /// steady (Maxwell) unit $\dot\varepsilon_3 = \dot\varepsilon_m(\sigma)$. Default for the
    /// Blackburn-type laws and Norton; not available for Norton–Bailey.
    Units,
    /// Time hardening: $\dot\varepsilon_c = \partial_t \varepsilon(\sigma, t)$ at the current time.
    Time,
    /// Strain hardening: $\dot\varepsilon_c = \partial_t \varepsilon(\sigma, t^*)$ with
    /// $\varepsilon(\sigma, t^*) = \varepsilon_c$. Default for Norton–Bailey.
    Strain,
}

/// Validated `material.creep`.
///
/// Serialises to the raw flat layout: `law`, the law's own keys, `alpha`, `hardening`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreepSpec {
    /// The law and its coefficients (the key `law` and the law's own keys).
    #[serde(flatten)]
    pub law: LawSpec,
    /// Rate factor $\alpha$ in $(0, 1000]$, default 1: multiplies $r_1$, $r_2$,
    /// $\dot\varepsilon_m$ (Norton: $\dot\varepsilon$; Norton–Bailey: scales the time,
    /// $\varepsilon = A\sigma^n(\alpha t)^m$).
    pub alpha: f64,
    /// Hardening rule; default `units` (`strain` for Norton–Bailey).
    pub hardening: Hardening,
}

impl CreepSpec {
    /// The value of the key `law`.
    pub fn law_name(&self) -> &'static str {
        self.law.name()
    }
}
