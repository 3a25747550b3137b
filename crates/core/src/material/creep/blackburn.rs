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

use super::spec::{SinhSpec, StressTable, TableSpec};
use super::{clean_stress, first_stress_where, too_big, CreepLaw, UnitParams, KELVIN, STRESS_CEILING};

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
