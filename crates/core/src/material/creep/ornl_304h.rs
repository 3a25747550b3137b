//! `ornl-304h`: the ORNL Blackburn creep equation for type 304(H) stainless steel, as
//! transcribed in the public ASME Sec. III Div. 5 data module `hbbdata/isochronous.py`
//! (class `Model304H`, method `creep`), coefficients verbatim.
//!
//! In the module's units — $\sigma$ in psi ($\sigma_{MPa}/0.00689476$), $T$ in K, $t$ in h,
//! strains in percent:
//!
//! $\dot\varepsilon_m = A[\sinh(\beta_e\sigma/n_e)]^{n_e} e^{-Q/(RT)}$ (%/h),
//! $r_2 = B[\sinh(\beta_r\sigma/n_r)]^{n_r} e^{-Q/(RT)}$ (1/h),
//! $r_1 = D[\sinh(\beta_r\sigma/n_r)]^{n_r} e^{-Q/(RT)}$ (1/h, called `s` in the module),
//! $C_2 = C\dot\varepsilon_m/r_2$ (%), $C_1 = G + H\sigma$ for $\sigma \ge \sigma_{crit} = 6000$ psi,
//! else 0 (%; clamped at ≥ 0 here), and
//! $\varepsilon_c = [C_1(1 - e^{-r_1 t}) + C_2(1 - e^{-r_2 t}) + \dot\varepsilon_m t]/100$.
//!
//! Four temperature bands ($T_F$ in °F), with $Q = 67000$ cal/mol, $R = 1.987$ cal/(mol K),
//! $A = 1.38\times10^{13}$, $B = 2.518\times10^{13}$, $n_r = 3.5$, $n_e = 6$,
//! $\beta_e = -3.652\times10^{-4} + 7.518\times10^{-7}T$ in all of them:
//!
//! | band | $G$ | $H$ | $D$ | $\beta_r$ | $C$ |
//! |---|---|---|---|---|---|
//! | $799 \le T_F < 850$ | 0 | 0 | $2.266\times10^{15}$ | $-2.252\times10^{-4} + 5.401\times10^{-7}T$ | $2.469\times10^{-3}e^{6580.986/T}$ |
//! | $850 \le T_F \le 1000$ | $2.24449 - 3.08547\times10^{-3}T$ | $-3.74081\times10^{-4} + 5.14244\times10^{-7}T$ | $2.266\times10^{15}$ | as above | as above |
//! | $1000 < T_F < 1100$ | $-0.257143$ | $4.28571\times10^{-5}$ | $3.19663\times10^{16}e^{-3.66218\times10^{-3}T}$ | as above | $56.2405 - 5.91691\times10^{-2}T$ |
//! | $1100 \le T_F \le 1500$ | $-0.257143$ | $4.28571\times10^{-5}$ | $2.518\times10^{14}$ | $-2.252\times10^{-4} + 5.407\times10^{-7}T$ | 5 |
//!
//! Outside 799–1500 °F (426.1–815.6 °C) the law is not defined: an input error, never an
//! extrapolation. The bands do not join continuously: `docs/creep-laws.md` lists the jumps.

use std::sync::Arc;

use super::blackburn::{SinhCoefficients, SinhLaw, SinhSource};
use super::params::{wrong_law, Law, ParamError, Params};
use super::{CreepLaw, Hardening, LawSpec, KELVIN, PSI_MPA};

/// The registry entry of `ornl-304h`: no keys of its own.
pub const LAW: Law = Law {
    name: "ornl-304h",
    summary: "the ORNL Blackburn equation for type 304(H), 799–1500 °F",
    params: &[],
    default_hardening: Hardening::Units,
    has_units: true,
    validate,
    build,
};

/// No keys of its own; the scene temperature must lie in the ORNL bands.
fn validate(p: &Params, temperature_c: f64) -> Result<LawSpec, ParamError> {
    p.only_keys(&[], "law `ornl-304h`")?;
    if band(temperature_c).is_none() {
        let tf = temperature_c * 1.8 + 32.0;
        return Err(p.at().err(format!(
            "law `ornl-304h` needs material.temperature in the ORNL bands {TF_MIN}–{TF_MAX} °F ({T_MIN_C:.1}–{T_MAX_C:.1} °C), \
             got {temperature_c} °C ({tf:.1} °F); the law is not extrapolated: give a `blackburn` law \
             with coefficients valid at this temperature"
        )));
    }
    Ok(LawSpec::Ornl304h)
}

fn build(spec: &LawSpec, temperature_c: f64, alpha: f64) -> Result<Arc<dyn CreepLaw>, String> {
    match spec {
        LawSpec::Ornl304h => Ok(Arc::new(law(temperature_c, alpha)?)),
        other => Err(wrong_law("ornl-304h", other)),
    }
}

/// Lowest temperature of the ORNL bands (°F).
pub const TF_MIN: f64 = 799.0;
/// Highest temperature of the ORNL bands (°F).
pub const TF_MAX: f64 = 1500.0;
/// Lowest temperature of the ORNL bands (°C): $(799 - 32)\cdot 5/9 = 426.11$.
pub const T_MIN_C: f64 = (TF_MIN - 32.0) * 5.0 / 9.0;
/// Highest temperature of the ORNL bands (°C): $(1500 - 32)\cdot 5/9 = 815.56$.
pub const T_MAX_C: f64 = (TF_MAX - 32.0) * 5.0 / 9.0;
/// $\sigma_{crit}$ of $C_1$ (psi).
pub const SIGMA_CRIT_PSI: f64 = 6000.0;

/// The ORNL temperature bands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OrnlBand {
    /// $799 \le T_F < 850$ °F.
    F799To850,
    /// $850 \le T_F \le 1000$ °F.
    F850To1000,
    /// $1000 < T_F < 1100$ °F.
    F1000To1100,
    /// $1100 \le T_F \le 1500$ °F.
    F1100To1500,
}

/// The band of a temperature (°C), with $T_F = 1.8\,T_C + 32$ and the module's comparisons;
/// `None` outside 799–1500 °F (and for NaN).
pub fn band(temperature_c: f64) -> Option<OrnlBand> {
    let tf = temperature_c * 9.0 / 5.0 + 32.0;
    if (TF_MIN..850.0).contains(&tf) {
        Some(OrnlBand::F799To850)
    } else if (850.0..=1000.0).contains(&tf) {
        Some(OrnlBand::F850To1000)
    } else if tf > 1000.0 && tf < 1100.0 {
        Some(OrnlBand::F1000To1100)
    } else if (1100.0..=TF_MAX).contains(&tf) {
        Some(OrnlBand::F1100To1500)
    } else {
        None
    }
}

/// The module's coefficients of `band` at `temperature_c` (°C), in psi, percent, 1/h, with
/// $\beta$ evaluated and $Q/(RT)$ formed.
pub fn source_coefficients(band: OrnlBand, temperature_c: f64) -> SinhSource {
    let t = temperature_c + KELVIN;
    let (q, r) = (67000.0, 1.987);
    let (a, b, n_r, n_e) = (1.38e13, 2.518e13, 3.5, 6.0);
    let beta_e = -3.652e-4 + 7.518e-7 * t;
    let beta_r_low = -2.252e-4 + 5.401e-7 * t;
    let c_low = 2.469e-3 * (6580.986 / t).exp();
    let (g, h, d, beta_r, c) = match band {
        OrnlBand::F799To850 => (0.0, 0.0, 2.266e15, beta_r_low, c_low),
        OrnlBand::F850To1000 => (2.24449 - 3.08547e-3 * t, -3.74081e-4 + 5.14244e-7 * t, 2.266e15, beta_r_low, c_low),
        OrnlBand::F1000To1100 => (-0.257143, 4.28571e-5, 3.19663e16 * (-3.66218e-3 * t).exp(), beta_r_low, 56.2405 - 5.91691e-2 * t),
        OrnlBand::F1100To1500 => (-0.257143, 4.28571e-5, 2.518e14, -2.252e-4 + 5.407e-7 * t, 5.0),
    };
    SinhSource {
        a,
        b,
        c,
        d,
        g,
        // H < 0 only in the 850–1000 °F band below 727.4 K (< 850 °F, so never used): C1 is
        // clamped at ≥ 0 anyway.
        h: h.max(0.0),
        beta_r,
        n_r,
        beta_e,
        n_e,
        q_over_rt: q / (r * t),
        sigma_crit: SIGMA_CRIT_PSI,
    }
}

/// The `ornl-304h` law at `temperature_c` (°C) with the rate factor $\alpha$; an error
/// outside the bands.
pub fn law(temperature_c: f64, alpha: f64) -> Result<SinhLaw, String> {
    let b = band(temperature_c).ok_or_else(|| {
        format!(
            "ornl-304h is defined for 799–1500 °F ({T_MIN_C:.1}–{T_MAX_C:.1} °C), got {temperature_c} °C \
             (not extrapolated)"
        )
    })?;
    let src = source_coefficients(b, temperature_c);
    let k = SinhCoefficients::from_source(&src, PSI_MPA, 0.01).map_err(|e| format!("ornl-304h at {temperature_c} °C: {e}"))?;
    SinhLaw::new("ornl-304h", k, alpha)
}

/// Blackburn's Young's modulus of 304 (MPa): $E = (3.3675\times10^{7} - 13823\,T)$ psi with
/// $T$ in K, times 0.00689476 MPa/psi (148 964 MPa at 600 °C, 144 199 MPa at 650 °C).
pub fn blackburn_modulus_mpa(t_c: f64) -> f64 {
    (3.3675e7 - 13823.0 * (t_c + KELVIN)) * PSI_MPA
}
