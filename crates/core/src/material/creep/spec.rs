//! The validated parameters of every creep law (`material.creep` of the scene).

use serde::Serialize;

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

/// The unit of the stresses of a user `blackburn`/`form: sinh` law (`stress_unit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
pub enum StressUnit {
    /// Pounds per square inch; 1 psi = 0.00689476 MPa (the factor of the ORNL transcription).
    #[serde(rename = "psi")]
    Psi,
    /// Megapascal.
    #[serde(rename = "MPa")]
    Mpa,
}

impl StressUnit {
    /// MPa per unit.
    pub fn to_mpa(self) -> f64 {
        match self {
            StressUnit::Psi => crate::material::creep::PSI_MPA,
            StressUnit::Mpa => 1.0,
        }
    }
}

/// The unit of the strains of a user `blackburn`/`form: sinh` law (`strain_unit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum StrainUnit {
    /// Percent (the ORNL convention): the code divides by 100.
    Percent,
    /// Fraction (m/m).
    Fraction,
}

impl StrainUnit {
    /// Fraction per unit.
    pub fn to_fraction(self) -> f64 {
        match self {
            StrainUnit::Percent => 0.01,
            StrainUnit::Fraction => 1.0,
        }
    }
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

/// A validated creep law with its coefficients; serialised with the tag `law`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "law")]
pub enum LawSpec {
    /// `ornl-304h`: the ORNL Blackburn equation for type 304(H), no coefficients.
    #[serde(rename = "ornl-304h")]
    Ornl304h,
    /// `blackburn`: user coefficients, sinh form or tables.
    #[serde(rename = "blackburn")]
    Blackburn(BlackburnSpec),
    /// `norton`: $\dot\varepsilon = A \sigma^n e^{-Q/(RT)}$.
    #[serde(rename = "norton")]
    Norton(NortonSpec),
    /// `norton-bailey`: $\varepsilon = A \sigma^n t^m$.
    #[serde(rename = "norton-bailey")]
    NortonBailey(NortonBaileySpec),
}

impl LawSpec {
    /// The value of the key `law`.
    pub fn name(&self) -> &'static str {
        match self {
            LawSpec::Ornl304h => "ornl-304h",
            LawSpec::Blackburn(_) => "blackburn",
            LawSpec::Norton(_) => "norton",
            LawSpec::NortonBailey(_) => "norton-bailey",
        }
    }
}

/// `blackburn`: the form of the user coefficients; serialised with the tag `form`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "form", rename_all = "lowercase")]
pub enum BlackburnSpec {
    /// `form: sinh`: constants of the ORNL functional form.
    Sinh(SinhSpec),
    /// `form: table`: unit parameters tabulated against stress at one or more temperatures.
    Table(TableSpec),
}

/// `blackburn`/`form: sinh`: the functional form of the ORNL 304(H) equation with user
/// constants. With $\sigma$ in `stress_unit`, strains in `strain_unit`, $T$ in K:
///
/// $\dot\varepsilon_m = A [\sinh(\beta_e\sigma/n_e)]^{n_e} e^{-Q/(RT)}$,
/// $r_2 = B [\sinh(\beta_r\sigma/n_r)]^{n_r} e^{-Q/(RT)}$,
/// $r_1 = D [\sinh(\beta_r\sigma/n_r)]^{n_r} e^{-Q/(RT)}$,
/// $C_2 = C\,\dot\varepsilon_m / r_2$,
/// $C_1 = \max(G + H\sigma, 0)$ for $\sigma \ge \sigma_{crit}$, else 0,
/// $\beta_r = a_r + b_r T$, $\beta_e = a_e + b_e T$.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SinhSpec {
    /// $A$ (strain_unit/h), > 0: steady-rate constant.
    #[serde(rename = "A")]
    pub a: f64,
    /// $B$ (1/h), > 0: rate constant of the second primary unit.
    #[serde(rename = "B")]
    pub b: f64,
    /// $C$ (dimensionless), ≥ 0: $C_2 = C\dot\varepsilon_m/r_2$.
    #[serde(rename = "C")]
    pub c: f64,
    /// $D$ (1/h), > 0: rate constant of the first primary unit.
    #[serde(rename = "D")]
    pub d: f64,
    /// $G$ (strain_unit), finite: intercept of $C_1$.
    #[serde(rename = "G")]
    pub g: f64,
    /// $H$ (strain_unit per stress_unit), ≥ 0: slope of $C_1$.
    #[serde(rename = "H")]
    pub h: f64,
    /// $[a_r, b_r]$: $\beta_r = a_r + b_r T$ (1/stress_unit, $T$ in K), > 0 at the temperature.
    pub beta_r: [f64; 2],
    /// $n_r$ (dimensionless), > 0.
    pub n_r: f64,
    /// $[a_e, b_e]$: $\beta_e = a_e + b_e T$ (1/stress_unit, $T$ in K), > 0 at the temperature.
    pub beta_e: [f64; 2],
    /// $n_e$ (dimensionless), ≥ $n_r$ (so that $C_2$ stays bounded as $\sigma \to 0$).
    pub n_e: f64,
    /// $Q$, ≥ 0, in the energy unit of `R` (cal/mol with R = 1.987, J/mol with R = 8.314).
    #[serde(rename = "Q")]
    pub q: f64,
    /// $R$, > 0, gas constant in the unit of `Q` per K.
    #[serde(rename = "R")]
    pub r: f64,
    /// $\sigma_{crit}$ (stress_unit), ≥ 0, default 0: below it $C_1 = 0$.
    pub sigma_crit: f64,
    /// Unit of $\sigma$, $\beta$, $H$, $\sigma_{crit}$: `psi` or `MPa` (required).
    pub stress_unit: StressUnit,
    /// Unit of $A$, $G$, $H$ (and so of $C_1$, $C_2$, $\dot\varepsilon_m$): `percent` or `fraction` (required).
    pub strain_unit: StrainUnit,
}

/// `blackburn`/`form: table`: unit parameters against stress at several temperatures.
/// Interpolated log–log in stress and linearly in temperature (see
/// [`crate::material::creep::blackburn::TableLaw`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableSpec {
    /// Table temperatures (°C), strictly increasing; the scene temperature must lie in
    /// $[T_1, T_n]$.
    pub temperatures: Vec<f64>,
    /// One table per temperature, in the same order.
    pub tables: Vec<StressTable>,
}

/// One table of `blackburn`/`form: table`: the unit parameters at the table's stresses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StressTable {
    /// Stresses (MPa), > 0, strictly increasing, at least 2.
    pub stress: Vec<f64>,
    /// $C_1$ (fraction), ≥ 0.
    #[serde(rename = "C1")]
    pub c1: Vec<f64>,
    /// $r_1$ (1/h), > 0.
    pub r1: Vec<f64>,
    /// $C_2$ (fraction), ≥ 0.
    #[serde(rename = "C2")]
    pub c2: Vec<f64>,
    /// $r_2$ (1/h), > 0.
    pub r2: Vec<f64>,
    /// $\dot\varepsilon_m$ (1/h), > 0.
    pub edot_m: Vec<f64>,
}

/// `norton`: $\dot\varepsilon = \alpha A \sigma^n e^{-Q/(RT)}$, $R = 8.314462618$ J/(mol K),
/// $T$ in K, $\sigma$ in MPa.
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

/// `norton-bailey`: $\varepsilon = A \sigma^n (\alpha t)^m$, $\sigma$ in MPa, $t$ in h.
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
