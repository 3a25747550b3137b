//! `material.creep`: the creep law and its parameters.
//!
//! Two layers, like every section of the scene: [`CreepRaw`] is exactly what the YAML holds
//! (one flat map, every key optional, unknown keys rejected), [`CreepSpec`] is the validated
//! law with every default filled in. [`CreepSpec`] serialises back to the same flat key layout,
//! so that the resolved scene re-parses to the same spec.
//!
//! The laws (units: stress MPa, time h, temperature °C, strains as fractions unless a key says
//! otherwise; the equations are in `docs/creep-laws.md` and [`crate::material::creep`]):
//!
//! | `law` | keys besides `law`, `alpha`, `hardening` |
//! |---|---|
//! | `ornl-304h` | none: the ORNL Blackburn equation for type 304(H), 799–1500 °F |
//! | `blackburn` | `form: sinh` with `A B C D G H beta_r n_r beta_e n_e Q R sigma_crit stress_unit strain_unit`, or `form: table` with `temperatures` and `tables` |
//! | `norton` | `A`, `n`, `Q` |
//! | `norton-bailey` | `A`, `n`, `m` |
//!
//! `alpha` ($\alpha$, default 1, in $(0, 1000]$) multiplies every creep rate; it is our reading
//! of the paper's uncertainty factor (0.1 … 10, 1 = best estimate) as a factor on the time
//! scale: $\varepsilon_\alpha(\sigma, t) = \varepsilon_1(\sigma, \alpha t)$.

use serde::{Deserialize, Serialize};

use super::Ctx;
use crate::error::SceneError;
use crate::material::creep::ornl_304h;

/// The accepted values of `material.creep.law`.
pub const LAW_NAMES: [&str; 4] = ["ornl-304h", "blackburn", "norton", "norton-bailey"];

/// Raw `material.creep`: one flat map; which keys are allowed depends on `law` (and `form`).
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CreepRaw {
    /// `law`: `ornl-304h`, `blackburn`, `norton` or `norton-bailey` (required).
    pub law: Option<String>,
    /// `alpha`: rate factor $\alpha$ in $(0, 1000]$, default 1.
    pub alpha: Option<f64>,
    /// `hardening`: `units`, `time` or `strain`.
    pub hardening: Option<String>,
    /// `blackburn` only: `sinh` or `table`.
    pub form: Option<String>,
    /// `A`: $A$ of the sinh form (strain_unit/h), of Norton (1/h per MPa$^n$), of Norton–Bailey (1/(MPa$^n$ h$^m$)).
    #[serde(rename = "A")]
    pub a: Option<f64>,
    /// `B`: $B$ of the sinh form (1/h).
    #[serde(rename = "B")]
    pub b: Option<f64>,
    /// `C`: $C$ of the sinh form (dimensionless).
    #[serde(rename = "C")]
    pub c: Option<f64>,
    /// `D`: $D$ of the sinh form (1/h).
    #[serde(rename = "D")]
    pub d: Option<f64>,
    /// `G`: $G$ of the sinh form (strain_unit).
    #[serde(rename = "G")]
    pub g: Option<f64>,
    /// `H`: $H$ of the sinh form (strain_unit per stress_unit).
    #[serde(rename = "H")]
    pub h: Option<f64>,
    /// `beta_r`: $[a_r, b_r]$, $\beta_r = a_r + b_r T$ (1/stress_unit, $T$ in K).
    pub beta_r: Option<[f64; 2]>,
    /// `n_r`: $n_r$ of the sinh form.
    pub n_r: Option<f64>,
    /// `beta_e`: $[a_e, b_e]$, $\beta_e = a_e + b_e T$ (1/stress_unit, $T$ in K).
    pub beta_e: Option<[f64; 2]>,
    /// `n_e`: $n_e$ of the sinh form.
    pub n_e: Option<f64>,
    /// `Q`: activation energy of the sinh form (unit of `R`·K) or of Norton (J/mol).
    #[serde(rename = "Q")]
    pub q: Option<f64>,
    /// `R`: gas constant of the sinh form (unit of `Q` per mol K).
    #[serde(rename = "R")]
    pub r: Option<f64>,
    /// `sigma_crit`: $\sigma_{crit}$ of the sinh form (stress_unit).
    pub sigma_crit: Option<f64>,
    /// `stress_unit`: `psi` or `MPa` (sinh form).
    pub stress_unit: Option<String>,
    /// `strain_unit`: `percent` or `fraction` (sinh form).
    pub strain_unit: Option<String>,
    /// `temperatures`: table temperatures (°C).
    pub temperatures: Option<Vec<f64>>,
    /// `tables`: one [`TableRaw`] per temperature.
    pub tables: Option<Vec<TableRaw>>,
    /// `n`: stress exponent $n$ (Norton, Norton–Bailey).
    pub n: Option<f64>,
    /// `m`: time exponent $m$ (Norton–Bailey).
    pub m: Option<f64>,
}

/// Raw table of `blackburn`/`form: table` at one temperature.
#[derive(Debug, Default, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TableRaw {
    /// `stress`: stresses (MPa).
    pub stress: Option<Vec<f64>>,
    /// `C1`: $C_1$ (fraction), one per stress.
    #[serde(rename = "C1")]
    pub c1: Option<Vec<f64>>,
    /// `r1`: $r_1$ (1/h), one per stress.
    pub r1: Option<Vec<f64>>,
    /// `C2`: $C_2$ (fraction), one per stress.
    #[serde(rename = "C2")]
    pub c2: Option<Vec<f64>>,
    /// `r2`: $r_2$ (1/h), one per stress.
    pub r2: Option<Vec<f64>>,
    /// `edot_m`: $\dot\varepsilon_m$ (1/h), one per stress.
    pub edot_m: Option<Vec<f64>>,
}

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

/// The law-specific keys of the raw map that hold a value, in the documented order.
fn present_keys(raw: &CreepRaw) -> Vec<&'static str> {
    let flags: [(&'static str, bool); 20] = [
        ("form", raw.form.is_some()),
        ("A", raw.a.is_some()),
        ("B", raw.b.is_some()),
        ("C", raw.c.is_some()),
        ("D", raw.d.is_some()),
        ("G", raw.g.is_some()),
        ("H", raw.h.is_some()),
        ("beta_r", raw.beta_r.is_some()),
        ("n_r", raw.n_r.is_some()),
        ("beta_e", raw.beta_e.is_some()),
        ("n_e", raw.n_e.is_some()),
        ("Q", raw.q.is_some()),
        ("R", raw.r.is_some()),
        ("sigma_crit", raw.sigma_crit.is_some()),
        ("stress_unit", raw.stress_unit.is_some()),
        ("strain_unit", raw.strain_unit.is_some()),
        ("temperatures", raw.temperatures.is_some()),
        ("tables", raw.tables.is_some()),
        ("n", raw.n.is_some()),
        ("m", raw.m.is_some()),
    ];
    flags.iter().filter(|(_, p)| *p).map(|(k, _)| *k).collect()
}

const SINH_KEYS: [&str; 16] = [
    "form",
    "A",
    "B",
    "C",
    "D",
    "G",
    "H",
    "beta_r",
    "n_r",
    "beta_e",
    "n_e",
    "Q",
    "R",
    "sigma_crit",
    "stress_unit",
    "strain_unit",
];
const TABLE_KEYS: [&str; 3] = ["form", "temperatures", "tables"];
const NORTON_KEYS: [&str; 3] = ["A", "n", "Q"];
const NORTON_BAILEY_KEYS: [&str; 3] = ["A", "n", "m"];

/// Rejects every law-specific key that `what` does not use.
fn only_keys(ctx: &Ctx, raw: &CreepRaw, allowed: &[&str], what: &str) -> Result<(), SceneError> {
    for k in present_keys(raw) {
        if !allowed.contains(&k) {
            let list = if allowed.is_empty() {
                "it takes only `law`, `alpha` and `hardening`".to_string()
            } else {
                format!(
                    "its keys are `law`, `alpha`, `hardening`, {}",
                    allowed.iter().map(|a| format!("`{a}`")).collect::<Vec<_>>().join(", ")
                )
            };
            return Err(ctx.err_at(k, format!("not a key of {what}: {list}")));
        }
    }
    Ok(())
}

fn kelvin(temperature_c: f64) -> f64 {
    temperature_c + crate::material::creep::KELVIN
}

/// Validates `material.creep` at the scene temperature `temperature_c` (°C, the already
/// validated `material.temperature`). Every error names its key (`material.creep.A`,
/// `material.creep.tables[1].r2[3]`) and the expected range and unit.
pub fn validate(ctx: &Ctx, raw: &CreepRaw, temperature_c: f64) -> Result<CreepSpec, SceneError> {
    let accepted = LAW_NAMES.iter().map(|l| format!("`{l}`")).collect::<Vec<_>>().join(", ");
    let law_name = ctx.required("law", &raw.law, &format!("a creep law, one of {accepted}"))?;
    if !LAW_NAMES.contains(&law_name.as_str()) {
        return Err(ctx.err_at("law", format!("expected one of {accepted}, got {law_name:?}")));
    }
    let is_nb = law_name == "norton-bailey";
    let hardening = match raw.hardening.as_deref() {
        None if is_nb => Hardening::Strain,
        None => Hardening::Units,
        Some("units") if is_nb => {
            return Err(ctx.err_at(
                "hardening",
                "`units` is not available with law `norton-bailey` (it has no unit decomposition): \
                 expected `time` or `strain` (the default)",
            ))
        }
        Some("units") => Hardening::Units,
        Some("time") => Hardening::Time,
        Some("strain") => Hardening::Strain,
        Some(o) => return Err(ctx.err_at("hardening", format!("expected `units`, `time` or `strain`, got {o:?}"))),
    };
    let alpha =
        ctx.number("alpha", raw.alpha, Some(1.0), 0.0, 1000.0, true, false, "rate factor, 1 = best estimate")?;

    let law = match law_name.as_str() {
        "ornl-304h" => {
            only_keys(ctx, raw, &[], "law `ornl-304h`")?;
            if ornl_304h::band(temperature_c).is_none() {
                let tf = temperature_c * 1.8 + 32.0;
                return Err(ctx.err(format!(
                    "law `ornl-304h` needs material.temperature in the ORNL bands {}–{} °F ({:.1}–{:.1} °C), \
                     got {temperature_c} °C ({tf:.1} °F); the law is not extrapolated: give a `blackburn` law \
                     with coefficients valid at this temperature",
                    ornl_304h::TF_MIN,
                    ornl_304h::TF_MAX,
                    ornl_304h::T_MIN_C,
                    ornl_304h::T_MAX_C
                )));
            }
            LawSpec::Ornl304h
        }
        "blackburn" => {
            let form = ctx.required("form", &raw.form, "`sinh` or `table`")?;
            match form.as_str() {
                "sinh" => {
                    only_keys(ctx, raw, &SINH_KEYS, "law `blackburn` with `form: sinh`")?;
                    LawSpec::Blackburn(BlackburnSpec::Sinh(sinh(ctx, raw, temperature_c)?))
                }
                "table" => {
                    only_keys(ctx, raw, &TABLE_KEYS, "law `blackburn` with `form: table`")?;
                    LawSpec::Blackburn(BlackburnSpec::Table(table(ctx, raw, temperature_c)?))
                }
                o => return Err(ctx.err_at("form", format!("expected `sinh` or `table`, got {o:?}"))),
            }
        }
        "norton" => {
            only_keys(ctx, raw, &NORTON_KEYS, "law `norton`")?;
            let a = ctx.positive("A", raw.a, None, "1/h per MPa^n, strain as a fraction")?;
            let n = ctx.positive("n", raw.n, None, "stress exponent")?;
            let q = ctx.number("Q", raw.q, Some(0.0), 0.0, f64::INFINITY, false, true, "J/mol")?;
            LawSpec::Norton(NortonSpec { a, n, q })
        }
        _ => {
            only_keys(ctx, raw, &NORTON_BAILEY_KEYS, "law `norton-bailey`")?;
            let a = ctx.positive("A", raw.a, None, "1/(MPa^n h^m), strain as a fraction")?;
            let n = ctx.positive("n", raw.n, None, "stress exponent")?;
            let m = ctx.number("m", raw.m, None, 0.0, 1.0, true, false, "time exponent")?;
            LawSpec::NortonBailey(NortonBaileySpec { a, n, m })
        }
    };
    Ok(CreepSpec { law, alpha, hardening })
}

fn sinh(ctx: &Ctx, raw: &CreepRaw, temperature_c: f64) -> Result<SinhSpec, SceneError> {
    let stress_unit = match ctx.required("stress_unit", &raw.stress_unit, "`psi` or `MPa`")?.as_str() {
        "psi" => StressUnit::Psi,
        "MPa" => StressUnit::Mpa,
        o => return Err(ctx.err_at("stress_unit", format!("expected `psi` or `MPa`, got {o:?}"))),
    };
    let strain_unit = match ctx.required("strain_unit", &raw.strain_unit, "`percent` or `fraction`")?.as_str() {
        "percent" => StrainUnit::Percent,
        "fraction" => StrainUnit::Fraction,
        o => return Err(ctx.err_at("strain_unit", format!("expected `percent` or `fraction`, got {o:?}"))),
    };
    let su = if stress_unit == StressUnit::Psi { "psi" } else { "MPa" };
    let eu = if strain_unit == StrainUnit::Percent { "%" } else { "fraction" };
    let a = ctx.positive("A", raw.a, None, &format!("{eu}/h"))?;
    let b = ctx.positive("B", raw.b, None, "1/h")?;
    let c = ctx.number("C", raw.c, None, 0.0, f64::INFINITY, false, true, "dimensionless")?;
    let d = ctx.positive("D", raw.d, None, "1/h")?;
    let g = ctx.finite("G", raw.g, None, eu)?;
    let h = ctx.number("H", raw.h, None, 0.0, f64::INFINITY, false, true, &format!("{eu} per {su}"))?;
    let tk = kelvin(temperature_c);
    let beta = |key: &str, v: Option<[f64; 2]>| -> Result<[f64; 2], SceneError> {
        let p = ctx.vec2(key, v, &format!("[a, b]: beta = a + b·T[K] in 1/{su}"))?;
        let value = p[0] + p[1] * tk;
        if !(value > 0.0 && value.is_finite()) {
            return Err(ctx.err_at(
                key,
                format!(
                    "beta = a + b·T[K] must be > 0 (1/{su}) at material.temperature = {temperature_c} °C \
                     ({tk} K), got {} + {}·{tk} = {value}",
                    p[0], p[1]
                ),
            ));
        }
        Ok(p)
    };
    let beta_r = beta("beta_r", raw.beta_r)?;
    let n_r = ctx.positive("n_r", raw.n_r, None, "dimensionless")?;
    let beta_e = beta("beta_e", raw.beta_e)?;
    let n_e = ctx.positive("n_e", raw.n_e, None, "dimensionless")?;
    if n_e < n_r {
        return Err(ctx.err_at(
            "n_e",
            format!(
                "expected n_e ≥ n_r = {n_r} so that C2 = C·edot_m/r2 ~ σ^(n_e − n_r) stays bounded as σ → 0, got {n_e}"
            ),
        ));
    }
    let q = ctx.number("Q", raw.q, None, 0.0, f64::INFINITY, false, true, "energy per mol, the unit of R·K")?;
    let r = ctx.positive("R", raw.r, None, "gas constant, the unit of Q per mol K (1.987 cal or 8.314 J)")?;
    let sigma_crit = ctx.number("sigma_crit", raw.sigma_crit, Some(0.0), 0.0, f64::INFINITY, false, true, su)?;
    Ok(SinhSpec { a, b, c, d, g, h, beta_r, n_r, beta_e, n_e, q, r, sigma_crit, stress_unit, strain_unit })
}

fn table(ctx: &Ctx, raw: &CreepRaw, temperature_c: f64) -> Result<TableSpec, SceneError> {
    let temps = ctx.required("temperatures", &raw.temperatures, "a list of table temperatures (°C), increasing")?;
    let tc = ctx.key("temperatures");
    if temps.is_empty() {
        return Err(tc.err("expected at least one temperature (°C)"));
    }
    for (i, t) in temps.iter().enumerate() {
        if !(t.is_finite() && *t > -273.15 && *t <= 2000.0) {
            return Err(tc.index(i).err(format!("expected a temperature in (-273.15, 2000] (°C), got {t}")));
        }
        if i > 0 && *t <= temps[i - 1] {
            return Err(tc
                .index(i)
                .err(format!("expected strictly increasing temperatures (°C): {t} follows {}", temps[i - 1])));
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
    let raws = ctx.required("tables", &raw.tables, "one table per temperature")?;
    let tb = ctx.key("tables");
    if raws.len() != temps.len() {
        return Err(tb.err(format!(
            "expected one table per temperature ({} temperatures), got {} tables",
            temps.len(),
            raws.len()
        )));
    }
    let mut tables = Vec::with_capacity(raws.len());
    for (i, t) in raws.iter().enumerate() {
        tables.push(stress_table(&tb.index(i), t)?);
    }
    Ok(TableSpec { temperatures: temps, tables })
}

fn stress_table(ctx: &Ctx, raw: &TableRaw) -> Result<StressTable, SceneError> {
    let stress = ctx.required("stress", &raw.stress, "a list of stresses (MPa), > 0, increasing")?;
    let sc = ctx.key("stress");
    if stress.len() < 2 {
        return Err(sc.err(format!("expected at least 2 stresses (MPa), got {}", stress.len())));
    }
    for (j, s) in stress.iter().enumerate() {
        if !(s.is_finite() && *s > 0.0) {
            return Err(sc.index(j).err(format!("expected a stress > 0 (MPa), got {s}")));
        }
        if j > 0 && *s <= stress[j - 1] {
            return Err(sc
                .index(j)
                .err(format!("expected strictly increasing stresses (MPa): {s} follows {}", stress[j - 1])));
        }
    }
    let column = |key: &str, v: &Option<Vec<f64>>, positive: bool, unit: &str| -> Result<Vec<f64>, SceneError> {
        let what = if positive { format!("values > 0 ({unit})") } else { format!("values ≥ 0 ({unit})") };
        let col = ctx.required(key, v, &format!("a list of {what}, one per stress"))?;
        let c = ctx.key(key);
        if col.len() != stress.len() {
            return Err(c.err(format!("expected {} {what}, one per stress, got {} values", stress.len(), col.len())));
        }
        for (j, x) in col.iter().enumerate() {
            let ok = x.is_finite() && if positive { *x > 0.0 } else { *x >= 0.0 };
            if !ok {
                return Err(c
                    .index(j)
                    .err(format!("expected a value {} ({unit}), got {x}", if positive { "> 0" } else { "≥ 0" })));
            }
        }
        Ok(col)
    };
    let c1 = column("C1", &raw.c1, false, "strain as a fraction")?;
    let r1 = column("r1", &raw.r1, true, "1/h")?;
    let c2 = column("C2", &raw.c2, false, "strain as a fraction")?;
    let r2 = column("r2", &raw.r2, true, "1/h")?;
    let edot_m = column("edot_m", &raw.edot_m, true, "1/h, strain as a fraction")?;
    Ok(StressTable { stress, c1, r1, c2, r2, edot_m })
}
