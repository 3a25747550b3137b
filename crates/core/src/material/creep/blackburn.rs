//! Blackburn-type laws with user coefficients: the sinh form ([`SinhLaw`], also used by
//! `ornl-304h`) and tables of the unit parameters ([`TableLaw`]).
//!
//! ## Sinh form
//! With $\sigma$ in MPa, strains as fractions and every coefficient already converted (see
//! [`SinhCoefficients`]):
//!
//! $r_1 = \alpha D' [\sinh(\beta_r\sigma/n_r)]^{n_r}$,
//! $r_2 = \alpha B' [\sinh(\beta_r\sigma/n_r)]^{n_r}$,
//! $\dot\varepsilon_m = \alpha A' [\sinh(\beta_e\sigma/n_e)]^{n_e}$,
//! $C_2 = C\,\dot\varepsilon_m/r_2 = C (A'/B') [\sinh(\beta_e\sigma/n_e)]^{n_e} / [\sinh(\beta_r\sigma/n_r)]^{n_r}$,
//! $C_1 = \max(G + H\sigma, 0)$ for $\sigma \ge \sigma_{crit}$, else 0,
//!
//! where $X' = X e^{-Q/(RT)}$. Everything is evaluated in logarithms
//! ($\ln\sinh x$ without overflow for large $x$ and without underflow for small $x$), so that
//! $C_2$'s $0/0$ limit at $\sigma \to 0$ is exact: $C_2 \sim \sigma^{n_e - n_r} \to 0$ for
//! $n_e > n_r$, a constant for $n_e = n_r$.
//!
//! ## Tables
//! Each quantity $q \in \{C_1, r_1, C_2, r_2, \dot\varepsilon_m\}$ is given at stresses
//! $\sigma_0 < \dots < \sigma_{N-1}$ for each table temperature. Between two nodes:
//! log–log, $q = q_i (\sigma/\sigma_i)^{p_i}$ with
//! $p_i = \ln(q_{i+1}/q_i) / \ln(\sigma_{i+1}/\sigma_i)$ (linear in $\sigma$ on a segment with a
//! zero strain at a node). Below $\sigma_0$: a power law through the origin,
//! $q = q_0 (\sigma/\sigma_0)^{\max(p_0, 1)}$, so every quantity $\to 0$ as $\sigma \to 0$.
//! Above $\sigma_{N-1}$: the last segment continued (only for robustness: the stress limit is
//! $\sigma_{N-1}$). Between two table temperatures $T_a \le T \le T_b$: linear,
//! $q = (1 - w) q_a(\sigma) + w q_b(\sigma)$, $w = (T - T_a)/(T_b - T_a)$; the stress limit is
//! the smaller top stress of the tables used. $\alpha$ multiplies $r_1, r_2, \dot\varepsilon_m$.

use std::sync::Arc;

use serde::Serialize;

use super::params::{keys, wrong_law, At, Kind, Law, Param, ParamError, Params, Range};
use super::{clean_stress, first_stress_where, too_big, CreepLaw, Hardening, LawSpec, UnitParams, KELVIN, STRESS_CEILING};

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

/// `blackburn`: the form of the user coefficients; serialised with the tag `form` (then the
/// form's keys of the flat `material.creep` map).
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


/// A number key of the documented lists below.
const fn num(key: &'static str, unit: &'static str, range: Option<Range>, default: Option<f64>, doc: &'static str) -> Param {
    Param { key, kind: Kind::Number, unit, range, default, doc }
}

/// The keys of one table of `form: table` (the elements of `tables`).
pub const TABLE_PARAMS: [Param; 6] = [
    Param { key: "stress", kind: Kind::Numbers, unit: "MPa", range: None, default: None, doc: "stresses, > 0, strictly increasing, at least 2" },
    Param { key: "C1", kind: Kind::Numbers, unit: "strain as a fraction", range: None, default: None, doc: "$C_1$, ≥ 0, one per stress" },
    Param { key: "r1", kind: Kind::Numbers, unit: "1/h", range: None, default: None, doc: "$r_1$, > 0, one per stress" },
    Param { key: "C2", kind: Kind::Numbers, unit: "strain as a fraction", range: None, default: None, doc: "$C_2$, ≥ 0, one per stress" },
    Param { key: "r2", kind: Kind::Numbers, unit: "1/h", range: None, default: None, doc: "$r_2$, > 0, one per stress" },
    Param {
        key: "edot_m",
        kind: Kind::Numbers,
        unit: "1/h, strain as a fraction",
        range: None,
        default: None,
        doc: "$\\dot\\varepsilon_m$, > 0, one per stress",
    },
];

/// Every key of `blackburn` (besides `law`, `alpha`, `hardening`): `form`, the keys of
/// `form: sinh`, then those of `form: table`. The units of the sinh form are `stress_unit` and
/// `strain_unit`; the ranges of `A` … `sigma_crit` are checked in [`validate`] with them.
pub const PARAMS: [Param; 18] = [
    Param { key: "form", kind: Kind::Word, unit: "", range: None, default: None, doc: "`sinh` or `table`" },
    num("A", "strain_unit/h", Some(Range::POSITIVE), None, "sinh: steady-rate constant $A$"),
    num("B", "1/h", Some(Range::POSITIVE), None, "sinh: rate constant $B$ of the second primary unit"),
    num("C", "dimensionless", Some(Range::NON_NEGATIVE), None, "sinh: $C_2 = C\\dot\\varepsilon_m/r_2$"),
    num("D", "1/h", Some(Range::POSITIVE), None, "sinh: rate constant $D$ of the first primary unit"),
    num("G", "strain_unit", Some(Range::FINITE), None, "sinh: intercept $G$ of $C_1$"),
    num("H", "strain_unit per stress_unit", Some(Range::NON_NEGATIVE), None, "sinh: slope $H$ of $C_1$"),
    Param { key: "beta_r", kind: Kind::Pair, unit: "1/stress_unit", range: None, default: None, doc: "sinh: $[a_r, b_r]$, $\\beta_r = a_r + b_r T$ > 0 ($T$ in K)" },
    num("n_r", "dimensionless", Some(Range::POSITIVE), None, "sinh: $n_r$"),
    Param { key: "beta_e", kind: Kind::Pair, unit: "1/stress_unit", range: None, default: None, doc: "sinh: $[a_e, b_e]$, $\\beta_e = a_e + b_e T$ > 0 ($T$ in K)" },
    num("n_e", "dimensionless", Some(Range::POSITIVE), None, "sinh: $n_e \\ge n_r$"),
    num("Q", "energy per mol, the unit of R·K", Some(Range::NON_NEGATIVE), None, "sinh: activation energy $Q$"),
    num("R", "the unit of Q per mol K", Some(Range::POSITIVE), None, "sinh: gas constant $R$ (1.987 cal or 8.314 J)"),
    num("sigma_crit", "stress_unit", Some(Range::NON_NEGATIVE), Some(0.0), "sinh: below it $C_1 = 0$"),
    Param { key: "stress_unit", kind: Kind::Word, unit: "", range: None, default: None, doc: "sinh: `psi` or `MPa`" },
    Param { key: "strain_unit", kind: Kind::Word, unit: "", range: None, default: None, doc: "sinh: `percent` or `fraction`" },
    Param { key: "temperatures", kind: Kind::Numbers, unit: "°C", range: None, default: None, doc: "table: table temperatures, increasing" },
    Param {
        key: "tables",
        kind: Kind::Maps { name: "TableRaw", params: &TABLE_PARAMS },
        unit: "",
        range: None,
        default: None,
        doc: "table: one table per temperature",
    },
];

const SINH_KEYS: [&str; 16] = {
    let all = keys(&PARAMS);
    let mut out = [""; 16];
    let mut i = 0;
    while i < 16 {
        out[i] = all[i];
        i += 1;
    }
    out
};
const TABLE_KEYS: [&str; 3] = ["form", "temperatures", "tables"];

/// The registry entry of `blackburn`.
pub const LAW: Law = Law {
    name: "blackburn",
    summary: "Blackburn-type law with user coefficients: the sinh form or tables of the unit parameters",
    params: &PARAMS,
    default_hardening: Hardening::Units,
    has_units: true,
    validate,
    build,
};

/// Validates `blackburn` at the scene temperature (°C): `form` first, then the form's keys.
fn validate(p: &Params, temperature_c: f64) -> Result<LawSpec, ParamError> {
    let form = p.word("form", "`sinh` or `table`")?;
    let spec = match form {
        "sinh" => {
            p.only_keys(&SINH_KEYS, "law `blackburn` with `form: sinh`")?;
            BlackburnSpec::Sinh(sinh(p, temperature_c)?)
        }
        "table" => {
            p.only_keys(&TABLE_KEYS, "law `blackburn` with `form: table`")?;
            BlackburnSpec::Table(table(p, temperature_c)?)
        }
        o => return Err(p.at().err_at("form", format!("expected `sinh` or `table`, got {o:?}"))),
    };
    Ok(LawSpec::Blackburn(spec))
}

fn build(spec: &LawSpec, temperature_c: f64, alpha: f64) -> Result<Arc<dyn CreepLaw>, String> {
    match spec {
        LawSpec::Blackburn(BlackburnSpec::Sinh(s)) => Ok(Arc::new(SinhLaw::from_spec(s, temperature_c, alpha)?)),
        LawSpec::Blackburn(BlackburnSpec::Table(t)) => Ok(Arc::new(TableLaw::from_spec(t, temperature_c, alpha)?)),
        other => Err(wrong_law("blackburn", other)),
    }
}

fn sinh(p: &Params, temperature_c: f64) -> Result<SinhSpec, ParamError> {
    let at = p.at();
    let stress_unit = match p.word("stress_unit", "`psi` or `MPa`")? {
        "psi" => StressUnit::Psi,
        "MPa" => StressUnit::Mpa,
        o => return Err(at.err_at("stress_unit", format!("expected `psi` or `MPa`, got {o:?}"))),
    };
    let strain_unit = match p.word("strain_unit", "`percent` or `fraction`")? {
        "percent" => StrainUnit::Percent,
        "fraction" => StrainUnit::Fraction,
        o => return Err(at.err_at("strain_unit", format!("expected `percent` or `fraction`, got {o:?}"))),
    };
    let su = if stress_unit == StressUnit::Psi { "psi" } else { "MPa" };
    let eu = if strain_unit == StrainUnit::Percent { "%" } else { "fraction" };
    let a = p.positive("A", None, &format!("{eu}/h"))?;
    let b = p.positive("B", None, "1/h")?;
    let c = p.number("C", None, Range::NON_NEGATIVE, "dimensionless")?;
    let d = p.positive("D", None, "1/h")?;
    let g = p.finite("G", None, eu)?;
    let h = p.number("H", None, Range::NON_NEGATIVE, &format!("{eu} per {su}"))?;
    let tk = temperature_c + KELVIN;
    let beta = |key: &str| -> Result<[f64; 2], ParamError> {
        let v = p.pair(key, &format!("[a, b]: beta = a + b·T[K] in 1/{su}"))?;
        let value = v[0] + v[1] * tk;
        if !(value > 0.0 && value.is_finite()) {
            return Err(at.err_at(
                key,
                format!(
                    "beta = a + b·T[K] must be > 0 (1/{su}) at material.temperature = {temperature_c} °C \
                     ({tk} K), got {} + {}·{tk} = {value}",
                    v[0], v[1]
                ),
            ));
        }
        Ok(v)
    };
    let beta_r = beta("beta_r")?;
    let n_r = p.positive("n_r", None, "dimensionless")?;
    let beta_e = beta("beta_e")?;
    let n_e = p.positive("n_e", None, "dimensionless")?;
    if n_e < n_r {
        return Err(at.err_at(
            "n_e",
            format!("expected n_e ≥ n_r = {n_r} so that C2 = C·edot_m/r2 ~ σ^(n_e − n_r) stays bounded as σ → 0, got {n_e}"),
        ));
    }
    let q = p.number("Q", None, Range::NON_NEGATIVE, "energy per mol, the unit of R·K")?;
    let r = p.positive("R", None, "gas constant, the unit of Q per mol K (1.987 cal or 8.314 J)")?;
    let sigma_crit = p.number("sigma_crit", Some(0.0), Range::NON_NEGATIVE, su)?;
    Ok(SinhSpec { a, b, c, d, g, h, beta_r, n_r, beta_e, n_e, q, r, sigma_crit, stress_unit, strain_unit })
}

fn table(p: &Params, temperature_c: f64) -> Result<TableSpec, ParamError> {
    let temps = p.numbers("temperatures", "a list of table temperatures (°C), increasing")?.to_vec();
    let tc = p.at().key("temperatures");
    if temps.is_empty() {
        return Err(tc.err("expected at least one temperature (°C)"));
    }
    for (i, t) in temps.iter().enumerate() {
        if !(t.is_finite() && *t > -273.15 && *t <= 2000.0) {
            return Err(tc.index(i).err(format!("expected a temperature in (-273.15, 2000] (°C), got {t}")));
        }
        if i > 0 && *t <= temps[i - 1] {
            return Err(tc.index(i).err(format!("expected strictly increasing temperatures (°C): {t} follows {}", temps[i - 1])));
        }
    }
    let lo = temps[0];
    let hi = temps[temps.len() - 1];
    if !(temperature_c >= lo && temperature_c <= hi) {
        return Err(tc.err(format!(
            "material.temperature = {temperature_c} °C is outside the table temperatures [{lo}, {hi}] °C; \
             the tables are not extrapolated in temperature"
        )));
    }
    let raws = p.maps("tables", "one table per temperature")?;
    let tb = p.at().key("tables");
    if raws.len() != temps.len() {
        return Err(tb.err(format!("expected one table per temperature ({} temperatures), got {} tables", temps.len(), raws.len())));
    }
    let mut tables = Vec::with_capacity(raws.len());
    for t in raws {
        tables.push(stress_table(t)?);
    }
    Ok(TableSpec { temperatures: temps, tables })
}

fn stress_table(p: &Params) -> Result<StressTable, ParamError> {
    let stress = p.numbers("stress", "a list of stresses (MPa), > 0, increasing")?.to_vec();
    let sc: At = p.at().key("stress");
    if stress.len() < 2 {
        return Err(sc.err(format!("expected at least 2 stresses (MPa), got {}", stress.len())));
    }
    for (j, s) in stress.iter().enumerate() {
        if !(s.is_finite() && *s > 0.0) {
            return Err(sc.index(j).err(format!("expected a stress > 0 (MPa), got {s}")));
        }
        if j > 0 && *s <= stress[j - 1] {
            return Err(sc.index(j).err(format!("expected strictly increasing stresses (MPa): {s} follows {}", stress[j - 1])));
        }
    }
    let column = |key: &str, positive: bool, unit: &str| -> Result<Vec<f64>, ParamError> {
        let what = if positive { format!("values > 0 ({unit})") } else { format!("values ≥ 0 ({unit})") };
        let col = p.numbers(key, &format!("a list of {what}, one per stress"))?.to_vec();
        let c = p.at().key(key);
        if col.len() != stress.len() {
            return Err(c.err(format!("expected {} {what}, one per stress, got {} values", stress.len(), col.len())));
        }
        for (j, x) in col.iter().enumerate() {
            let ok = x.is_finite() && if positive { *x > 0.0 } else { *x >= 0.0 };
            if !ok {
                return Err(c.index(j).err(format!("expected a value {} ({unit}), got {x}", if positive { "> 0" } else { "≥ 0" })));
            }
        }
        Ok(col)
    };
    let c1 = column("C1", false, "strain as a fraction")?;
    let r1 = column("r1", true, "1/h")?;
    let c2 = column("C2", false, "strain as a fraction")?;
    let r2 = column("r2", true, "1/h")?;
    let edot_m = column("edot_m", true, "1/h, strain as a fraction")?;
    Ok(StressTable { stress, c1, r1, c2, r2, edot_m })
}

/// $\ln\sinh(b s)$ for $b > 0$, $s > 0$, without overflow (large $bs$) or underflow (small $bs$).
pub(crate) fn ln_sinh(b: f64, s: f64) -> f64 {
    let x = b * s;
    if x > 20.0 {
        x - std::f64::consts::LN_2 + (-(-2.0 * x).exp()).ln_1p()
    } else if x < 1e-4 {
        // sinh x = x (1 + x²/6 + x⁴/120 + …)
        b.ln() + s.ln() + (x * x / 6.0).ln_1p()
    } else {
        x.sinh().ln()
    }
}

/// $x\coth x$ for $x \ge 0$ (1 at 0).
fn x_coth_x(x: f64) -> f64 {
    if x < 1e-4 {
        1.0 + x * x / 3.0
    } else if x > 20.0 {
        x
    } else {
        x / x.tanh()
    }
}

/// $\coth x - 1/x$ for $x \ge 0$ (0 at 0).
fn coth_minus_inv(x: f64) -> f64 {
    if x < 1e-3 {
        x / 3.0 - x * x * x / 45.0
    } else if x > 20.0 {
        1.0 - 1.0 / x
    } else {
        1.0 / x.tanh() - 1.0 / x
    }
}

/// The coefficients of the sinh form at one temperature, converted to MPa and fractions, the
/// Arrhenius factor folded into the rate constants ($\alpha$ not applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinhCoefficients {
    /// $\ln(A e^{-Q/(RT)})$, $A$ in fraction/h.
    pub ln_a: f64,
    /// $\ln(B e^{-Q/(RT)})$, $B$ in 1/h.
    pub ln_b: f64,
    /// $\ln(D e^{-Q/(RT)})$, $D$ in 1/h.
    pub ln_d: f64,
    /// $C$ (dimensionless), ≥ 0.
    pub c: f64,
    /// $G$ (fraction).
    pub g: f64,
    /// $H$ (fraction per MPa), ≥ 0.
    pub h: f64,
    /// $\beta_r$ (1/MPa), > 0.
    pub beta_r: f64,
    /// $n_r$, > 0.
    pub n_r: f64,
    /// $\beta_e$ (1/MPa), > 0.
    pub beta_e: f64,
    /// $n_e$, ≥ $n_r$.
    pub n_e: f64,
    /// $\sigma_{crit}$ (MPa), ≥ 0.
    pub sigma_crit: f64,
}

/// The coefficients of the sinh form in the units of their source (for example psi and
/// percent for ORNL) at one temperature; `β` already evaluated at that temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinhSource {
    /// $A$ (strain unit/h).
    pub a: f64,
    /// $B$ (1/h).
    pub b: f64,
    /// $C$.
    pub c: f64,
    /// $D$ (1/h).
    pub d: f64,
    /// $G$ (strain unit).
    pub g: f64,
    /// $H$ (strain unit per stress unit).
    pub h: f64,
    /// $\beta_r$ (1/stress unit).
    pub beta_r: f64,
    /// $n_r$.
    pub n_r: f64,
    /// $\beta_e$ (1/stress unit).
    pub beta_e: f64,
    /// $n_e$.
    pub n_e: f64,
    /// $Q/(RT)$ (dimensionless).
    pub q_over_rt: f64,
    /// $\sigma_{crit}$ (stress unit).
    pub sigma_crit: f64,
}

impl SinhCoefficients {
    /// Converts source coefficients: `stress_mpa` MPa per stress unit, `strain_fraction`
    /// fraction per strain unit. Checks every range (see [`SinhSpec`]).
    pub fn from_source(src: &SinhSource, stress_mpa: f64, strain_fraction: f64) -> Result<Self, String> {
        let pos = |name: &str, x: f64| -> Result<f64, String> {
            if x > 0.0 && x.is_finite() {
                Ok(x)
            } else {
                Err(format!("{name} must be a finite number > 0, got {x}"))
            }
        };
        let nonneg = |name: &str, x: f64| -> Result<f64, String> {
            if x >= 0.0 && x.is_finite() {
                Ok(x)
            } else {
                Err(format!("{name} must be a finite number ≥ 0, got {x}"))
            }
        };
        let a = pos("A", src.a)?;
        let b = pos("B", src.b)?;
        let d = pos("D", src.d)?;
        let c = nonneg("C", src.c)?;
        if !src.g.is_finite() {
            return Err(format!("G must be finite, got {}", src.g));
        }
        let h = nonneg("H", src.h)?;
        let beta_r = pos("beta_r at this temperature", src.beta_r)?;
        let beta_e = pos("beta_e at this temperature", src.beta_e)?;
        let n_r = pos("n_r", src.n_r)?;
        let n_e = pos("n_e", src.n_e)?;
        if n_e < n_r {
            return Err(format!("n_e = {n_e} must be ≥ n_r = {n_r}"));
        }
        let qrt = nonneg("Q/(R T)", src.q_over_rt)?;
        let sigma_crit = nonneg("sigma_crit", src.sigma_crit)?;
        let f = pos("the stress unit", stress_mpa)?;
        let e = pos("the strain unit", strain_fraction)?;
        Ok(SinhCoefficients {
            ln_a: (a * e).ln() - qrt,
            ln_b: b.ln() - qrt,
            ln_d: d.ln() - qrt,
            c,
            g: src.g * e,
            h: h * e / f,
            beta_r: beta_r / f,
            n_r,
            beta_e: beta_e / f,
            n_e,
            sigma_crit: sigma_crit * f,
        })
    }
}

/// $K[\sinh(b\sigma)]^n$ with $\ln K$ given, and its derivative in $\sigma$; the limits at
/// $\sigma = 0$ are exact (derivative 0 for $n > 1$, $Kb$ for $n = 1$, $\infty$ for $n < 1$).
fn sinh_power(ln_k: f64, b: f64, n: f64, s: f64) -> (f64, f64) {
    if s <= 0.0 {
        let d = if n > 1.0 {
            0.0
        } else if n == 1.0 {
            (ln_k + b.ln()).exp()
        } else {
            f64::INFINITY
        };
        return (0.0, d);
    }
    let v = (ln_k + n * ln_sinh(b, s)).exp();
    // d/dσ = v · n b coth(bσ) = v · n · (x coth x)/σ
    let dv = if v == 0.0 { 0.0 } else { v / s * n * x_coth_x(b * s) };
    (v, dv)
}

/// A Blackburn law of the sinh form: `ornl-304h` and `blackburn`/`form: sinh`.
#[derive(Debug, Clone, PartialEq)]
pub struct SinhLaw {
    name: &'static str,
    k: SinhCoefficients,
    alpha: f64,
    limit: f64,
}

impl SinhLaw {
    /// The law from converted coefficients and the rate factor $\alpha > 0$; `name` is the
    /// scene's `law` value.
    pub fn new(name: &'static str, k: SinhCoefficients, alpha: f64) -> Result<SinhLaw, String> {
        if !(alpha > 0.0 && alpha.is_finite()) {
            return Err(format!("alpha must be a finite number > 0, got {alpha}"));
        }
        let mut law = SinhLaw { name, k, alpha, limit: STRESS_CEILING };
        law.limit = first_stress_where(|s| {
            let u = law.units_raw(s);
            too_big(u.c1) || too_big(u.r1) || too_big(u.c2) || too_big(u.r2) || too_big(u.edot_m)
        });
        Ok(law)
    }

    /// The `blackburn`/`form: sinh` law of a spec at `temperature_c` (°C).
    pub fn from_spec(spec: &SinhSpec, temperature_c: f64, alpha: f64) -> Result<SinhLaw, String> {
        let tk = temperature_c + KELVIN;
        if !(tk > 0.0 && tk.is_finite()) {
            return Err(format!("temperature {temperature_c} °C is not above absolute zero"));
        }
        if !(spec.r > 0.0 && spec.r.is_finite()) {
            return Err(format!("R must be a finite number > 0, got {}", spec.r));
        }
        let src = SinhSource {
            a: spec.a,
            b: spec.b,
            c: spec.c,
            d: spec.d,
            g: spec.g,
            h: spec.h,
            beta_r: spec.beta_r[0] + spec.beta_r[1] * tk,
            n_r: spec.n_r,
            beta_e: spec.beta_e[0] + spec.beta_e[1] * tk,
            n_e: spec.n_e,
            q_over_rt: spec.q / (spec.r * tk),
            sigma_crit: spec.sigma_crit,
        };
        let k = SinhCoefficients::from_source(&src, spec.stress_unit.to_mpa(), spec.strain_unit.to_fraction())
            .map_err(|e| format!("blackburn (sinh) at {temperature_c} °C: {e}"))?;
        SinhLaw::new("blackburn", k, alpha)
    }

    /// The converted coefficients.
    pub fn coefficients(&self) -> &SinhCoefficients {
        &self.k
    }

    /// The rate factor $\alpha$.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Values and derivatives at a clean stress.
    fn eval(&self, s: f64) -> (UnitParams, UnitParams) {
        let k = &self.k;
        let la = self.alpha.ln();
        let br = k.beta_r / k.n_r;
        let be = k.beta_e / k.n_e;
        let (r1, dr1) = sinh_power(k.ln_d + la, br, k.n_r, s);
        let (r2, dr2) = sinh_power(k.ln_b + la, br, k.n_r, s);
        let (em, dem) = sinh_power(k.ln_a + la, be, k.n_e, s);
        // C2 = C A'/B' sinh(be σ)^ne / sinh(br σ)^nr, in logarithms.
        let ln_c2_0 = k.c.ln() + k.ln_a - k.ln_b;
        let dn = k.n_e - k.n_r;
        let (c2, dc2) = if k.c == 0.0 {
            (0.0, 0.0)
        } else if s <= 0.0 {
            // σ → 0: sinh(bσ) ≈ bσ, C2 ≈ C A'/B' be^ne/br^nr σ^(ne − nr)
            let lead = (ln_c2_0 + k.n_e * be.ln() - k.n_r * br.ln()).exp();
            let v = if dn == 0.0 { lead } else { 0.0 };
            let d = if dn == 0.0 || dn > 1.0 {
                0.0
            } else if dn == 1.0 {
                lead
            } else {
                f64::INFINITY
            };
            (v, d)
        } else {
            let v = (ln_c2_0 + k.n_e * ln_sinh(be, s) - k.n_r * ln_sinh(br, s)).exp();
            // d ln C2/dσ = ne be coth(be σ) − nr br coth(br σ)
            //            = (ne − nr)/σ + ne be (coth − 1/x)(be σ) − nr br (coth − 1/x)(br σ)
            let dv =
                if v == 0.0 { 0.0 } else { v * dn / s + v * (k.n_e * be * coth_minus_inv(be * s) - k.n_r * br * coth_minus_inv(br * s)) };
            (v, dv)
        };
        let (c1, dc1) = if s >= k.sigma_crit && k.g + k.h * s > 0.0 { (k.g + k.h * s, k.h) } else { (0.0, 0.0) };
        (UnitParams { c1, r1, c2, r2, edot_m: em }, UnitParams { c1: dc1, r1: dr1, c2: dc2, r2: dr2, edot_m: dem })
    }

    fn units_raw(&self, sigma: f64) -> UnitParams {
        self.eval(clean_stress(sigma)).0
    }
}

impl CreepLaw for SinhLaw {
    fn name(&self) -> &'static str {
        self.name
    }

    /// $(C_1, \alpha r_1, C_2, \alpha r_2, \alpha\dot\varepsilon_m)$ of the sinh form.
    fn units(&self, sigma: f64) -> Option<UnitParams> {
        Some(self.units_raw(sigma))
    }

    /// Analytic: $dr/d\sigma = r\,n b\coth(b\sigma)$,
    /// $dC_2/d\sigma = C_2 [n_e b_e\coth(b_e\sigma) - n_r b_r\coth(b_r\sigma)]$ ($b = \beta/n$),
    /// $dC_1/d\sigma = H$ where $C_1 > 0$. At $\sigma = \sigma_{crit}$ and at the kink of the
    /// clamp the right-hand derivative.
    fn units_derivative(&self, sigma: f64) -> Option<UnitParams> {
        Some(self.eval(clean_stress(sigma)).1)
    }

    fn strain(&self, sigma: f64, t: f64) -> f64 {
        self.units_raw(sigma).strain(t)
    }

    fn rate_terms(&self, sigma: f64, t: f64) -> [f64; 3] {
        self.units_raw(sigma).rate_terms(t)
    }

    fn time_at_strain(&self, sigma: f64, eps: f64) -> f64 {
        self.units_raw(sigma).time_at_strain(eps)
    }

    fn stress_limit(&self) -> f64 {
        self.limit
    }
}

/// One temperature's table, prepared for interpolation.
#[derive(Debug, Clone, PartialEq)]
struct Table {
    stress: Vec<f64>,
    /// `q[k][i]`: quantity `k` (C1, r1, C2, r2, edot_m) at stress `i`.
    q: [Vec<f64>; 5],
}

/// Which quantities are rates (scaled by α).
const IS_RATE: [bool; 5] = [false, true, false, true, true];

impl Table {
    fn new(t: &StressTable) -> Result<Table, String> {
        let n = t.stress.len();
        if n < 2 {
            return Err(format!("a table needs at least 2 stresses, got {n}"));
        }
        for (i, s) in t.stress.iter().enumerate() {
            if !(s.is_finite() && *s > 0.0) || (i > 0 && *s <= t.stress[i - 1]) {
                return Err(format!("table stresses must be > 0 and strictly increasing, got {:?}", t.stress));
            }
        }
        let cols = [&t.c1, &t.r1, &t.c2, &t.r2, &t.edot_m];
        let names = ["C1", "r1", "C2", "r2", "edot_m"];
        for (k, col) in cols.iter().enumerate() {
            if col.len() != n {
                return Err(format!("{} has {} values for {n} stresses", names[k], col.len()));
            }
            for x in col.iter() {
                let ok = x.is_finite() && if IS_RATE[k] { *x > 0.0 } else { *x >= 0.0 };
                if !ok {
                    return Err(format!("{} holds {x}, expected {}", names[k], if IS_RATE[k] { "> 0" } else { "≥ 0" }));
                }
            }
        }
        Ok(Table { stress: t.stress.clone(), q: [t.c1.clone(), t.r1.clone(), t.c2.clone(), t.r2.clone(), t.edot_m.clone()] })
    }

    fn top(&self) -> f64 {
        self.stress[self.stress.len() - 1]
    }

    /// Log–log slope of quantity `k` on segment `i` (None: linear segment, a zero node).
    fn slope(&self, k: usize, i: usize) -> Option<f64> {
        let (q0, q1) = (self.q[k][i], self.q[k][i + 1]);
        if q0 > 0.0 && q1 > 0.0 {
            Some((q1 / q0).ln() / (self.stress[i + 1] / self.stress[i]).ln())
        } else {
            None
        }
    }

    /// Quantity `k` and its derivative at stress `s ≥ 0`.
    fn eval(&self, k: usize, s: f64) -> (f64, f64) {
        let st = &self.stress;
        let q = &self.q[k];
        let n = st.len();
        // number of nodes ≤ s
        let j = st.partition_point(|x| *x <= s);
        if j == 0 {
            // below the first node: q0 (σ/σ0)^e through the origin, e = max(p0, 1)
            let e = self.slope(k, 0).map_or(1.0, |p| p.max(1.0));
            let q0 = q[0];
            if q0 == 0.0 {
                return (0.0, 0.0);
            }
            if s <= 0.0 {
                return (0.0, if e == 1.0 { q0 / st[0] } else { 0.0 });
            }
            let v = q0 * (s / st[0]).powf(e);
            return (v, e * v / s);
        }
        if s == st[j - 1] {
            // exactly on a node: the tabulated value; the derivative of the segment above
            // (of the last segment at the top node)
            let i = (j - 1).min(n - 2);
            let d = match self.slope(k, i) {
                Some(p) => p * q[j - 1] / s,
                None => (q[i + 1] - q[i]) / (st[i + 1] - st[i]),
            };
            return (q[j - 1], d);
        }
        // on segment i (s in (σ_i, σ_i+1)), or beyond the top (i = n − 2, from the top node)
        let (i, base) = if j >= n { (n - 2, n - 1) } else { (j - 1, j - 1) };
        match self.slope(k, i) {
            Some(p) => {
                let v = q[base] * (s / st[base]).powf(p);
                (v, p * v / s)
            }
            None => {
                let m = (q[i + 1] - q[i]) / (st[i + 1] - st[i]);
                let v = q[base] + m * (s - st[base]);
                if v > 0.0 {
                    (v, m)
                } else {
                    (0.0, 0.0)
                }
            }
        }
    }
}

/// A Blackburn law given as tables of the unit parameters (`blackburn`/`form: table`), at one
/// temperature (two tables mixed linearly when the temperature falls between two of them).
#[derive(Debug, Clone, PartialEq)]
pub struct TableLaw {
    /// (weight, table) pairs, weights summing to 1.
    parts: Vec<(f64, Table)>,
    alpha: f64,
    limit: f64,
}

impl TableLaw {
    /// The law of a spec at `temperature_c` (°C), which must lie within the table
    /// temperatures (no extrapolation in temperature).
    pub fn from_spec(spec: &TableSpec, temperature_c: f64, alpha: f64) -> Result<TableLaw, String> {
        if !(alpha > 0.0 && alpha.is_finite()) {
            return Err(format!("alpha must be a finite number > 0, got {alpha}"));
        }
        let temps = &spec.temperatures;
        if temps.is_empty() || temps.len() != spec.tables.len() {
            return Err(format!("expected one table per temperature, got {} temperatures and {} tables", temps.len(), spec.tables.len()));
        }
        for w in temps.windows(2) {
            if w[1].is_nan() || w[0].is_nan() || w[1] <= w[0] {
                return Err(format!("table temperatures must be strictly increasing, got {temps:?}"));
            }
        }
        let (lo, hi) = (temps[0], temps[temps.len() - 1]);
        if !(temperature_c >= lo && temperature_c <= hi) {
            return Err(format!("temperature {temperature_c} °C is outside the table temperatures [{lo}, {hi}] °C (no extrapolation)"));
        }
        let mut parts = Vec::new();
        if let Some(i) = temps.iter().position(|t| *t == temperature_c) {
            parts.push((1.0, Table::new(&spec.tables[i])?));
        } else {
            let b = temps.partition_point(|t| *t < temperature_c);
            let a = b - 1;
            let w = (temperature_c - temps[a]) / (temps[b] - temps[a]);
            parts.push((1.0 - w, Table::new(&spec.tables[a])?));
            parts.push((w, Table::new(&spec.tables[b])?));
        }
        let limit = parts.iter().map(|(_, t)| t.top()).fold(f64::INFINITY, f64::min);
        Ok(TableLaw { parts, alpha, limit })
    }

    /// Values and derivatives at a clean stress.
    fn eval(&self, s: f64) -> (UnitParams, UnitParams) {
        let mut v = [0.0; 5];
        let mut d = [0.0; 5];
        for (w, t) in &self.parts {
            for k in 0..5 {
                let (x, dx) = t.eval(k, s);
                v[k] += w * x;
                d[k] += w * dx;
            }
        }
        for k in 0..5 {
            if IS_RATE[k] {
                v[k] *= self.alpha;
                d[k] *= self.alpha;
            }
        }
        (
            UnitParams { c1: v[0], r1: v[1], c2: v[2], r2: v[3], edot_m: v[4] },
            UnitParams { c1: d[0], r1: d[1], c2: d[2], r2: d[3], edot_m: d[4] },
        )
    }

    fn units_raw(&self, sigma: f64) -> UnitParams {
        self.eval(clean_stress(sigma)).0
    }
}

impl CreepLaw for TableLaw {
    fn name(&self) -> &'static str {
        "blackburn"
    }

    /// The interpolated unit parameters, rates times $\alpha$; at a node (and a table
    /// temperature) exactly the tabulated values.
    fn units(&self, sigma: f64) -> Option<UnitParams> {
        Some(self.units_raw(sigma))
    }

    /// Analytic derivative of the interpolation ($p\,q/\sigma$ on a log–log segment); at a
    /// node the derivative of the segment above it.
    fn units_derivative(&self, sigma: f64) -> Option<UnitParams> {
        Some(self.eval(clean_stress(sigma)).1)
    }

    fn strain(&self, sigma: f64, t: f64) -> f64 {
        self.units_raw(sigma).strain(t)
    }

    fn rate_terms(&self, sigma: f64, t: f64) -> [f64; 3] {
        self.units_raw(sigma).rate_terms(t)
    }

    fn time_at_strain(&self, sigma: f64, eps: f64) -> f64 {
        self.units_raw(sigma).time_at_strain(eps)
    }

    /// The top stress of the table(s) used (MPa): the tables are not extrapolated upwards.
    fn stress_limit(&self) -> f64 {
        self.limit
    }
}
