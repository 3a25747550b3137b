//! Uniaxial creep laws behind one trait, [`CreepLaw`], and [`build`] from a validated
//! [`CreepSpec`].
//!
//! ## How to add a creep law
//! A law is **one new file plus one registration line**; no other code names the laws (the
//! scene's key list, the `law` check, [`LAW_NAMES`], [`try_build`] and the
//! serialisation of the resolved scene all read the registry). With `norton` as the example:
//!
//! 1. **The file** `crates/core/src/material/creep/norton.rs` holds, in this order:
//!    - the spec `pub struct NortonSpec { a, n, q }` with `#[derive(Debug, Clone, PartialEq,
//!      Serialize)]` and `#[serde(rename = "A")]` … : its serialisation is the law's keys of the
//!      flat `material.creep` map of the resolved scene (after `law:`, before `alpha:` and
//!      `hardening:`);
//!    - the documented keys `pub const PARAMS: [Param; 3]`: key, [`params::Kind`] (number,
//!      pair, list, word, list of maps), unit, range, default and what the key means; the
//!      application accepts exactly the keys of the registered laws' `PARAMS` (and `law`,
//!      `alpha`, `hardening`) and reads each value as its kind;
//!    - the registry entry `pub const LAW: Law = Law { name: "norton", summary, params: &PARAMS,
//!      default_hardening: Hardening::Units, has_units: true, validate, build }`;
//!    - `fn validate(p: &Params, temperature_c: f64) -> Result<LawSpec, ParamError>`: first
//!      `p.only_keys(&keys(&PARAMS), "law `norton`")?` (rejects the keys of other laws), then
//!      every value through [`Params`] (`p.param(&PARAMS[i])`, `p.positive`, `p.number`,
//!      `p.word`, …) or an error of [`params::At`] that names its key; the application turns
//!      a [`ParamError`] into its scene error at `material.creep.KEY` with the file;
//!    - `fn build(spec: &LawSpec, temperature_c: f64, alpha: f64) -> Result<Arc<dyn
//!      CreepLaw>, String>`: `LawSpec::Norton(s) => Ok(Arc::new(Norton::from_spec(s, …)?))`,
//!      any other variant `Err(params::wrong_law("norton", other))`;
//!    - the law itself, `pub struct Norton` and `impl CreepLaw for Norton`, with its
//!      equations in the module docs.
//! 2. **The line** in the `creep_laws!` invocation below, which declares `pub mod norton;`, the
//!    variant `LawSpec::Norton(NortonSpec)` (serialised as `law: norton`), the entry in
//!    [`LAWS`] and the name in [`LAW_NAMES`] (and checks at compile time that `LAW.name` is
//!    the registered name):
//!    ```text
//!    "norton" => norton::Norton(norton::NortonSpec);
//!    ```
//!    The position of the line is the documented order of the laws (the order of [`LAW_NAMES`]
//!    in messages and of the keys in "unknown field" messages: the keys of the laws above
//!    first). A law without coefficients registers a unit variant:
//!    `"ornl-304h" => ornl_304h::Ornl304h;`.
//!
//! Then document it (a row in the table of laws below, its keys and equations in
//! `docs/creep-laws.md`) and give it tests in `tests/unit/creep_laws.rs`.
//!
//! Units everywhere: stress $\sigma$ in MPa (the von Mises equivalent stress in a multiaxial
//! state), time $t$ in h, strains as fractions (never percent), rates in 1/h, temperature in
//! °C at the interface and $T$ in K inside the Arrhenius terms.
//!
//! ## The unit model
//! The Blackburn-type laws split the creep strain into two hardening (Kelvin) units and one
//! steady (Maxwell) unit, $\varepsilon_c = \varepsilon_1 + \varepsilon_2 + \varepsilon_3$:
//!
//! $\dot\varepsilon_k = r_k(\sigma)\,(C_k(\sigma) - \varepsilon_k)$ for $k = 1, 2$, and
//! $\dot\varepsilon_3 = \dot\varepsilon_m(\sigma)$,
//!
//! which at constant stress integrate to the Blackburn curve
//!
//! $\varepsilon_c(t) = C_1(1 - e^{-r_1 t}) + C_2(1 - e^{-r_2 t}) + \dot\varepsilon_m t$.
//!
//! [`UnitParams`] holds $(C_1, r_1, C_2, r_2, \dot\varepsilon_m)$ at one stress.
//!
//! ## The rate factor α
//! Every law applies the scene's $\alpha$ to its rates: $r_1, r_2, \dot\varepsilon_m$ are
//! multiplied by $\alpha$ ($C_1, C_2$ are not: $C_2 = C\dot\varepsilon_m/r_2$ is a ratio of
//! rates), so that $\varepsilon_\alpha(\sigma, t) = \varepsilon_1(\sigma, \alpha t)$. For
//! Norton–Bailey $\varepsilon = A\sigma^n(\alpha t)^m$. This is our reading of the paper's
//! uncertainty factor.
//!
//! ## Laws
//! | `law` | type | file |
//! |---|---|---|
//! | `ornl-304h` | [`SinhLaw`] with the ORNL coefficients | [`ornl_304h`] |
//! | `blackburn`, `form: sinh` | [`SinhLaw`] | [`blackburn`] |
//! | `blackburn`, `form: table` | [`TableLaw`] | [`blackburn`] |
//! | `norton` | [`Norton`] | [`norton`] |
//! | `norton-bailey` | [`NortonBailey`] | [`norton_bailey`] |

use std::sync::Arc;

use serde::Serialize;

pub mod params;
pub mod spec;
pub use blackburn::{SinhCoefficients, SinhLaw, TableLaw};
pub use norton::Norton;
pub use norton_bailey::NortonBailey;
pub use ornl_304h::{blackburn_modulus_mpa, OrnlBand};
pub use params::{Law, ParamError, Params};
pub use spec::{CreepSpec, Hardening};

/// The registry of the creep laws: one line per law, `"name" => module::Variant(SpecType);`
/// (`"name" => module::Variant;` for a law without coefficients). For each line it declares
/// `pub mod module;` (the law's file), the variant of [`LawSpec`] (serialised with
/// `law: name`), the entry `module::LAW` in [`LAWS`] and the name in [`LAW_NAMES`], and checks
/// at compile time that `module::LAW.name` is `name`.
macro_rules! creep_laws {
    ($( $name:literal => $module:ident :: $variant:ident $( ( $spec:ty ) )? ; )*) => {
        $( pub mod $module; )*

        /// A validated creep law with its coefficients (one variant per registered law);
        /// serialised with the tag `law`, then the law's own keys.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[serde(tag = "law")]
        pub enum LawSpec {
            $(
                #[doc = concat!("`", $name, "`: see [`", stringify!($module), "`].")]
                #[serde(rename = $name)]
                $variant $( ($spec) )?,
            )*
        }

        impl LawSpec {
            /// The value of the key `law`.
            pub fn name(&self) -> &'static str {
                match self {
                    $( LawSpec::$variant { .. } => $name, )*
                }
            }
        }

        /// Every registered law, in the documented order.
        pub static LAWS: &[Law] = &[ $( $module::LAW, )* ];

        /// The accepted values of `material.creep.law`, in the documented order.
        pub const LAW_NAMES: &[&str] = &[ $( $name, )* ];

        $( const _: () = assert!(params::str_eq($module::LAW.name, $name), "a law's LAW.name differs from its registered name"); )*
    };
}

creep_laws! {
    "ornl-304h" => ornl_304h::Ornl304h;
    "blackburn" => blackburn::Blackburn(blackburn::BlackburnSpec);
    "norton" => norton::Norton(norton::NortonSpec);
    "norton-bailey" => norton_bailey::NortonBailey(norton_bailey::NortonBaileySpec);
}

/// The registry entry of a law name.
pub fn law(name: &str) -> Option<&'static Law> {
    LAWS.iter().find(|l| l.name == name)
}

/// MPa per psi, the factor of the ORNL transcription (`0.00689476`).
pub const PSI_MPA: f64 = 0.00689476;

/// Gas constant $R$ (J/(mol K)) of the `norton` law.
pub const R_GAS: f64 = 8.314462618;

/// 0 °C in K.
pub const KELVIN: f64 = 273.15;

/// The largest value a rate (1/h), a saturation strain or a prefactor may take below
/// [`CreepLaw::stress_limit`]: $10^{100}$. Far above anything physical, far below overflow,
/// so that products such as $C r t$ stay finite.
pub const VALUE_CAP: f64 = 1e100;

/// The largest stress limit any law reports (MPa): $10^6$ MPa.
pub const STRESS_CEILING: f64 = 1e6;

/// Parameters of the unit model at one equivalent stress ($\alpha$ already applied to the
/// rates): $\varepsilon_c(t) = c_1 (1 - e^{-r_1 t}) + c_2 (1 - e^{-r_2 t}) + \dot\varepsilon_m t$
/// at constant stress.
///
/// As a derivative ([`CreepLaw::units_derivative`]) the same layout holds
/// $(dC_1/d\sigma, dr_1/d\sigma, dC_2/d\sigma, dr_2/d\sigma, d\dot\varepsilon_m/d\sigma)$ in
/// 1/MPa, 1/(h MPa), ….
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnitParams {
    /// $C_1$: saturation strain of the first (fast) hardening unit (fraction).
    pub c1: f64,
    /// $r_1$: rate of the first hardening unit (1/h).
    pub r1: f64,
    /// $C_2$: saturation strain of the second (slow) hardening unit (fraction).
    pub c2: f64,
    /// $r_2$: rate of the second hardening unit (1/h).
    pub r2: f64,
    /// $\dot\varepsilon_m$: steady (minimum) creep rate (1/h).
    pub edot_m: f64,
}

/// $c(1 - e^{-rt})$ without cancellation at small $rt$, and 0 when $c$ or $r$ is 0 (also at
/// $t = \infty$).
fn saturating(c: f64, r: f64, t: f64) -> f64 {
    if c == 0.0 || r == 0.0 || t <= 0.0 {
        0.0
    } else {
        -c * (-r * t).exp_m1()
    }
}

/// $c\,r\,e^{-rt}$, 0 when $c$ or $r$ is 0 (also at $t = \infty$).
fn saturating_rate(c: f64, r: f64, t: f64) -> f64 {
    if c == 0.0 || r == 0.0 {
        0.0
    } else {
        c * r * (-r * t.max(0.0)).exp()
    }
}

impl UnitParams {
    /// Creep strain after $t$ hours at constant stress (fraction):
    /// $c_1(1 - e^{-r_1 t}) + c_2(1 - e^{-r_2 t}) + \dot\varepsilon_m t$; $t \le 0$ gives 0,
    /// $t = \infty$ gives $c_1 + c_2$ (or $\infty$ when $\dot\varepsilon_m > 0$).
    pub fn strain(&self, t: f64) -> f64 {
        let t = t.max(0.0);
        let steady = if self.edot_m == 0.0 || t == 0.0 { 0.0 } else { self.edot_m * t };
        saturating(self.c1, self.r1, t) + saturating(self.c2, self.r2, t) + steady
    }

    /// The three contributions to $\partial\varepsilon/\partial t$ at time $t$ (1/h):
    /// $[c_1 r_1 e^{-r_1 t},\ c_2 r_2 e^{-r_2 t},\ \dot\varepsilon_m]$.
    pub fn rate_terms(&self, t: f64) -> [f64; 3] {
        [saturating_rate(self.c1, self.r1, t), saturating_rate(self.c2, self.r2, t), self.edot_m]
    }

    /// The three unit rates at unit strains `eps = [ε1, ε2, ε3]` (1/h):
    /// $[r_1(c_1 - \varepsilon_1),\ r_2(c_2 - \varepsilon_2),\ \dot\varepsilon_m]$.
    pub fn unit_rates(&self, eps: [f64; 3]) -> [f64; 3] {
        [self.r1 * (self.c1 - eps[0]), self.r2 * (self.c2 - eps[1]), self.edot_m]
    }

    /// The time $t^* \ge 0$ (h) at which [`UnitParams::strain`] reaches `eps`: 0 for
    /// `eps ≤ 0`, [`f64::INFINITY`] when `eps` is not reached at all (no steady rate and
    /// `eps ≥ c1 + c2`). The strain is increasing and concave in $t$; the root is bracketed
    /// ($t^* \le \varepsilon/\dot\varepsilon_m$) and found by Newton steps safeguarded by
    /// bisection, to a relative accuracy of about $10^{-14}$.
    pub fn time_at_strain(&self, eps: f64) -> f64 {
        if eps.is_nan() || eps <= 0.0 {
            return 0.0;
        }
        if self.edot_m <= 0.0 && eps >= self.c1 + self.c2 {
            return f64::INFINITY;
        }
        let f = |t: f64| self.strain(t) - eps;
        let df = |t: f64| {
            let r = self.rate_terms(t);
            r[0] + r[1] + r[2]
        };
        // Upper bracket: strain(t) ≥ edot_m t, so t* ≤ eps/edot_m; otherwise grow a guess.
        let mut hi = if self.edot_m > 0.0 { eps / self.edot_m } else { f64::INFINITY };
        if !hi.is_finite() || f(hi) < 0.0 {
            let rmax = self.r1.max(self.r2);
            hi = if rmax > 0.0 { 1.0 / rmax } else { 1.0 };
            let mut k = 0;
            while f(hi) < 0.0 {
                hi *= 2.0;
                k += 1;
                if k > 2100 || !hi.is_finite() {
                    return f64::INFINITY;
                }
            }
        }
        // Safeguarded Newton ("rtsafe"): a Newton step when it stays inside the bracket and
        // at least halves the previous step, otherwise a bisection (geometric when the bracket
        // spans more than a factor 4).
        let mut lo = 0.0_f64;
        let mut t = 0.0_f64;
        let mut g = -eps;
        let mut dx_old = hi - lo;
        for _ in 0..400 {
            let d = df(t);
            let newton = t - g / d;
            let use_newton = d > 0.0 && d.is_finite() && newton > lo && newton < hi && (2.0 * g).abs() <= (dx_old * d).abs();
            let next = if use_newton {
                newton
            } else if lo > 0.0 && hi / lo > 4.0 {
                (lo * hi).sqrt()
            } else {
                0.5 * (lo + hi)
            };
            dx_old = (next - t).abs();
            t = next;
            g = f(t);
            if g == 0.0 {
                return t;
            }
            if g < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            if dx_old <= 1e-15 * t || (hi - lo) <= 4.0 * f64::EPSILON * hi || g.abs() <= 1e-15 * eps {
                return t;
            }
        }
        t
    }

    /// Every field multiplied by `k`.
    pub fn scaled(&self, k: f64) -> UnitParams {
        UnitParams { c1: self.c1 * k, r1: self.r1 * k, c2: self.c2 * k, r2: self.r2 * k, edot_m: self.edot_m * k }
    }

    /// `(b − a)/h` field by field: the finite-difference quotient of two parameter sets.
    pub fn difference_quotient(a: &UnitParams, b: &UnitParams, h: f64) -> UnitParams {
        UnitParams {
            c1: (b.c1 - a.c1) / h,
            r1: (b.r1 - a.r1) / h,
            c2: (b.c2 - a.c2) / h,
            r2: (b.r2 - a.r2) / h,
            edot_m: (b.edot_m - a.edot_m) / h,
        }
    }

    /// True if every field is finite.
    pub fn is_finite(&self) -> bool {
        self.c1.is_finite() && self.r1.is_finite() && self.c2.is_finite() && self.r2.is_finite() && self.edot_m.is_finite()
    }
}

/// A stress argument made safe: negative values and NaN become 0.
pub(crate) fn clean_stress(sigma: f64) -> f64 {
    sigma.max(0.0)
}

/// A uniaxial creep law, evaluated at the von Mises equivalent stress $\sigma \ge 0$ (MPa).
///
/// Every law is finite and continuous as $\sigma \to 0$ (all rates $\to 0$), returns no NaN
/// for $\sigma \in [0, $ [`stress_limit`](CreepLaw::stress_limit)$]$ and treats a negative or
/// NaN stress as 0 and a negative time as 0. The rate factor $\alpha$ of the scene is already
/// applied.
pub trait CreepLaw: Send + Sync + std::fmt::Debug {
    /// The value of the scene key `law` (`ornl-304h`, `blackburn`, `norton`, `norton-bailey`).
    fn name(&self) -> &'static str;

    /// Unit decomposition at equivalent stress $\sigma \ge 0$ (MPa); `None` if the law has
    /// none (`norton-bailey`).
    fn units(&self, sigma: f64) -> Option<UnitParams>;

    /// $d(\text{units})/d\sigma$ (per MPa), same layout; `None` when [`CreepLaw::units`] is.
    ///
    /// Default: central difference with the step $h = 10^{-6}\max(\sigma, 1\text{ MPa})$, a
    /// forward difference when $\sigma < h$. The built-in laws override it with the analytic
    /// derivative.
    fn units_derivative(&self, sigma: f64) -> Option<UnitParams> {
        let s = clean_stress(sigma);
        let h = 1e-6 * s.max(1.0);
        let (lo, hi) = if s >= h { (s - h, s + h) } else { (s, s + h) };
        let a = self.units(lo)?;
        let b = self.units(hi)?;
        Some(UnitParams::difference_quotient(&a, &b, hi - lo))
    }

    /// Uniaxial creep strain (fraction) at constant $\sigma$ (MPa) after $t$ hours.
    fn strain(&self, sigma: f64, t: f64) -> f64;

    /// The three contributions [primary 1, primary 2, steady] of $\partial\varepsilon/\partial t$
    /// (1/h) at constant $\sigma$ at time $t$ (time hardening). Their sum is the creep rate.
    fn rate_terms(&self, sigma: f64, t: f64) -> [f64; 3];

    /// The time $t^* \ge 0$ (h) with `strain(σ, t*) = eps` (strain hardening): monotone
    /// bracketing and safeguarded Newton; `eps ≤ 0` gives 0, a strain the curve never
    /// reaches (for example at $\sigma = 0$) gives [`f64::INFINITY`], at which
    /// [`CreepLaw::rate_terms`] is finite.
    fn time_at_strain(&self, sigma: f64, eps: f64) -> f64;

    /// The largest equivalent stress (MPa) at which the law may be evaluated: where a rate or
    /// a saturation strain reaches [`VALUE_CAP`], a table's top stress, at most
    /// [`STRESS_CEILING`]. The creep march stops with a diagnosis above it.
    fn stress_limit(&self) -> f64;
}

/// A law that could not be built from its spec (see [`build`]): zero creep and a stress
/// limit of 0 MPa, so that a march stops at the first stressed particle. Its `reason`
/// says why.
#[derive(Debug, Clone, PartialEq)]
pub struct Unusable {
    /// Why the law could not be built.
    pub reason: String,
}

impl CreepLaw for Unusable {
    fn name(&self) -> &'static str {
        "unusable"
    }
    fn units(&self, _sigma: f64) -> Option<UnitParams> {
        Some(UnitParams::default())
    }
    fn units_derivative(&self, _sigma: f64) -> Option<UnitParams> {
        Some(UnitParams::default())
    }
    fn strain(&self, _sigma: f64, _t: f64) -> f64 {
        0.0
    }
    fn rate_terms(&self, _sigma: f64, _t: f64) -> [f64; 3] {
        [0.0; 3]
    }
    fn time_at_strain(&self, _sigma: f64, eps: f64) -> f64 {
        if eps > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
    fn stress_limit(&self) -> f64 {
        0.0
    }
}

/// Builds the law of a spec at the temperature `temperature_c` (°C), or says why it cannot:
/// a temperature outside the ORNL bands or outside a table's temperatures, a $\beta \le 0$ at
/// this temperature, a coefficient out of range (only possible for a spec that did not come
/// from the law's validation at the same temperature).
pub fn try_build(spec: &CreepSpec, temperature_c: f64) -> Result<Arc<dyn CreepLaw>, String> {
    let alpha = spec.alpha;
    if !(alpha > 0.0 && alpha.is_finite()) {
        return Err(format!("alpha must be a finite number > 0, got {alpha}"));
    }
    let name = spec.law.name();
    let entry = law(name).ok_or_else(|| format!("creep law `{name}` is not registered"))?;
    (entry.build)(&spec.law, temperature_c, alpha)
}

/// Builds the law of a validated spec at the scene temperature `temperature_c` (°C).
///
/// Never panics. A spec that [`try_build`] rejects (one that was not validated at this
/// temperature) gives an [`Unusable`] law whose stress limit is 0 MPa and whose `reason`
/// (in its `Debug` text) says what is wrong: never a silent extrapolation.
pub fn build(spec: &CreepSpec, temperature_c: f64) -> Arc<dyn CreepLaw> {
    match try_build(spec, temperature_c) {
        Ok(law) => law,
        Err(reason) => Arc::new(Unusable { reason }),
    }
}

/// The smallest stress in $(0, $ [`STRESS_CEILING`]$]$ at which `exceeds(σ)` becomes true,
/// found on a geometric grid from $10^{-3}$ MPa (ratio 1.05) and refined by bisection;
/// [`STRESS_CEILING`] if it never does.
pub(crate) fn first_stress_where(exceeds: impl Fn(f64) -> bool) -> f64 {
    let mut good = 0.0_f64;
    let mut s = 1e-3_f64;
    while s <= STRESS_CEILING {
        if exceeds(s) {
            let mut lo = good;
            let mut hi = s;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if exceeds(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        good = s;
        s *= 1.05;
    }
    if exceeds(STRESS_CEILING) {
        good
    } else {
        STRESS_CEILING
    }
}

/// True if a value is not finite or above [`VALUE_CAP`].
pub(crate) fn too_big(x: f64) -> bool {
    !(x.is_finite() && x <= VALUE_CAP)
}
