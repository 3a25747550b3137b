//! `material.creep`: the creep law and its parameters.
//!
//! Two layers, like every section of the scene: [`CreepRaw`] is exactly what the YAML holds
//! (one flat map, every key optional, unknown keys rejected), [`CreepSpec`] is the validated
//! law with every default filled in. [`CreepSpec`] serialises back to the same flat key layout,
//! so that the resolved scene re-parses to the same spec.
//!
//! The laws (units: stress MPa, time h, temperature °C, strains as fractions unless a key says
//! otherwise; the equations are in `docs/creep-laws.md` and [`mpscreep_core::material::creep`]):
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
use mpscreep_core::material::creep::ornl_304h;
use mpscreep_core::material::creep::spec::{
    BlackburnSpec, CreepSpec, Hardening, LawSpec, NortonBaileySpec, NortonSpec, SinhSpec, StrainUnit, StressTable, StressUnit, TableSpec,
};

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

const SINH_KEYS: [&str; 16] =
    ["form", "A", "B", "C", "D", "G", "H", "beta_r", "n_r", "beta_e", "n_e", "Q", "R", "sigma_crit", "stress_unit", "strain_unit"];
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
    temperature_c + mpscreep_core::material::creep::KELVIN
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
    let alpha = ctx.number("alpha", raw.alpha, Some(1.0), 0.0, 1000.0, true, false, "rate factor, 1 = best estimate")?;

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
            format!("expected n_e ≥ n_r = {n_r} so that C2 = C·edot_m/r2 ~ σ^(n_e − n_r) stays bounded as σ → 0, got {n_e}"),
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
    let raws = ctx.required("tables", &raw.tables, "one table per temperature")?;
    let tb = ctx.key("tables");
    if raws.len() != temps.len() {
        return Err(tb.err(format!("expected one table per temperature ({} temperatures), got {} tables", temps.len(), raws.len())));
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
            return Err(sc.index(j).err(format!("expected strictly increasing stresses (MPa): {s} follows {}", stress[j - 1])));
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
                return Err(c.index(j).err(format!("expected a value {} ({unit}), got {x}", if positive { "> 0" } else { "≥ 0" })));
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
