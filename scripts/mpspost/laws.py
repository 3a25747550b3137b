"""A Python implementation of mpscreep's uniaxial creep laws (docs/creep-laws.md).

It is separate code from the Rust laws (src/material/creep/), written from the equations of
docs/creep-laws.md, so that the reference curves of the post-processing scripts and of the
Python tests check the Rust laws instead of repeating them.

Units: stress in MPa, time in h, temperature in °C (K inside every Arrhenius term and every
β(T)), strains as fractions (m/m), rates in 1/h.

Laws (the scene's `material.creep.law`):

- ``ornl-304h``: the ORNL Blackburn equation for type 304(H), all four temperature bands
  (799–1500 °F); evaluated in the module's own units (psi, percent) and converted at the end.
- ``blackburn`` with ``form: sinh`` (the same equations with the user's constants, in the
  user's ``stress_unit`` and ``strain_unit``) and with ``form: table`` (log–log in stress,
  linear in temperature).
- ``norton``: ε̇ = α A σⁿ exp(−Q/(R T)).
- ``norton-bailey``: ε = A σⁿ (α t)^m.

Every law gives ``strain(σ, t)`` (the curve at constant stress), ``rate(σ, t)`` (its time
derivative), ``time_at_strain(σ, ε)`` (the inverse, for strain hardening) and, where the law
has one, ``units(σ)``: the parameters (C1, r1, C2, r2, ε̇_m) of the unit model, with the rate
factor α applied to the rates (docs/creep-laws.md §4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PSI_MPA = 0.00689476
"""MPa per psi (the factor of the ORNL transcription)."""
KELVIN = 273.15
R_NORTON = 8.314462618
"""Gas constant of the `norton` law, J/(mol K)."""

ORNL_TF_MIN = 799.0
ORNL_TF_MAX = 1500.0
ORNL_BANDS = ("799-850F", "850-1000F", "1000-1100F", "1100-1500F")


class LawError(ValueError):
    """A creep law that cannot be built: unknown law, missing key, temperature out of range."""


@dataclass(frozen=True)
class Units:
    """Unit-model parameters at one stress (rates already multiplied by α)."""

    C1: float
    r1: float
    C2: float
    r2: float
    edot_m: float

    def strain(self, t):
        """C1 (1 − e^(−r1 t)) + C2 (1 − e^(−r2 t)) + ε̇_m t at times t (h)."""
        t = np.asarray(t, dtype=float)
        return (self.C1 * -np.expm1(-self.r1 * t) + self.C2 * -np.expm1(-self.r2 * t)
                + self.edot_m * t)

    def rate(self, t):
        """The time derivative of ``strain`` (1/h)."""
        t = np.asarray(t, dtype=float)
        return (self.C1 * self.r1 * np.exp(-self.r1 * t) + self.C2 * self.r2 * np.exp(-self.r2 * t)
                + self.edot_m)


def _logsinh(x: float) -> float:
    """ln sinh(x) for x > 0, without overflow for large x or cancellation for small x."""
    if x > 20.0:
        return x - math.log(2.0) + math.log1p(-math.exp(-2.0 * x))
    return math.log(math.sinh(x))


# --------------------------------------------------------------------------------------
# The law classes
# --------------------------------------------------------------------------------------


class Law:
    """A uniaxial creep law. Subclasses define ``_units1`` (unit model at α = 1) or override
    ``strain``/``rate``/``time_at_strain``."""

    name = "law"
    has_units = True
    default_hardening = "units"

    def __init__(self, alpha: float = 1.0, hardening: str | None = None):
        if not (alpha > 0.0 and math.isfinite(alpha)):
            raise LawError(f"alpha must be a finite number > 0, got {alpha!r}")
        self.alpha = float(alpha)
        hardening = hardening or self.default_hardening
        if hardening not in ("units", "time", "strain"):
            raise LawError(f"hardening must be units, time or strain, got {hardening!r}")
        if hardening == "units" and not self.has_units:
            raise LawError(f"hardening units is not available for {self.name} (no unit model)")
        self.hardening = hardening

    # -- the unit model ---------------------------------------------------------------
    def _units1(self, sigma: float) -> Units:
        """The unit model at σ > 0 with α = 1 (each subclass with a unit model defines it)."""
        raise NotImplementedError(f"{type(self).__name__} has no unit model")

    def units(self, sigma: float) -> Units:
        """(C1, r1, C2, r2, ε̇_m) at stress σ (MPa), rates × α. σ ≤ 0 gives all zeros."""
        sigma = float(sigma)
        if not sigma > 0.0:
            return Units(0.0, 0.0, 0.0, 0.0, 0.0)
        u = self._units1(sigma)
        a = self.alpha
        return Units(u.C1, a * u.r1, u.C2, a * u.r2, a * u.edot_m)

    # -- the curve at constant stress -------------------------------------------------
    def strain(self, sigma: float, t):
        """Creep strain ε(σ, t) at constant stress σ (MPa) after t (h); a fraction."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        return self.units(sigma).strain(t)

    def rate(self, sigma: float, t):
        """∂ε/∂t (σ, t) of the constant-stress curve (1/h)."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        return self.units(sigma).rate(t)

    def time_at_strain(self, sigma: float, eps: float) -> float:
        """t* with ε(σ, t*) = ε: 0 for ε ≤ 0, inf if the curve never gets there."""
        eps = float(eps)
        if eps <= 0.0:
            return 0.0
        u = self.units(sigma)
        if u.edot_m <= 0.0:
            sat = u.C1 + u.C2
            if eps >= sat:
                return math.inf
        # Bracket: ε(t) ≥ ε̇_m t, so t* ≤ ε / ε̇_m; without a steady rate, double until above.
        hi = eps / u.edot_m if u.edot_m > 0.0 else 1.0
        while float(u.strain(hi)) < eps:
            hi *= 2.0
            if hi > 1e300:
                return math.inf
        lo = 0.0
        # Newton safeguarded by bisection.
        t = 0.5 * hi
        for _ in range(200):
            f = float(u.strain(t)) - eps
            if f > 0.0:
                hi = t
            else:
                lo = t
            d = float(u.rate(t))
            tn = t - f / d if d > 0.0 else 0.5 * (lo + hi)
            if not (lo < tn < hi):
                tn = 0.5 * (lo + hi)
            if abs(tn - t) <= 1e-15 * max(tn, 1e-300) or hi - lo <= 1e-15 * hi:
                return tn
            t = tn
        return t

    def describe(self) -> str:
        """One line naming the law, α and the hardening rule."""
        return f"{self.name} (alpha {self.alpha:g}, hardening {self.hardening})"


class SinhLaw(Law):
    """The Blackburn sinh form, evaluated in its source units.

    ε̇_m = A sinh(β_e σ/n_e)^n_e e^(−Q/RT), r2 = B sinh(β_r σ/n_r)^n_r e^(−Q/RT),
    r1 = D sinh(β_r σ/n_r)^n_r e^(−Q/RT), C2 = C ε̇_m / r2, C1 = max(G + H σ, 0) for σ ≥ σ_crit.
    """

    name = "blackburn"

    def __init__(self, *, A, B, C, D, G, H, beta_r, n_r, beta_e, n_e, Q, R, sigma_crit=0.0,
                 stress_unit, strain_unit, temperature, alpha=1.0,
                 hardening=None, name="blackburn"):
        self.name = name
        super().__init__(alpha, hardening)
        if stress_unit == "psi":
            self.stress_factor = PSI_MPA
        elif stress_unit == "MPa":
            self.stress_factor = 1.0
        else:
            raise LawError(f"stress_unit must be psi or MPa, got {stress_unit!r}")
        if strain_unit == "percent":
            self.strain_factor = 0.01
        elif strain_unit == "fraction":
            self.strain_factor = 1.0
        else:
            raise LawError(f"strain_unit must be percent or fraction, got {strain_unit!r}")
        tk = float(temperature) + KELVIN
        self.temperature = float(temperature)
        self.A, self.B, self.C, self.D = float(A), float(B), float(C), float(D)
        self.G, self.H = float(G), float(H)
        self.beta_r = _linear_in_t(beta_r, tk, "beta_r")
        self.beta_e = _linear_in_t(beta_e, tk, "beta_e")
        if self.beta_r <= 0.0 or self.beta_e <= 0.0:
            raise LawError(f"beta_r and beta_e must be > 0 at {temperature} °C "
                           f"(got {self.beta_r:g}, {self.beta_e:g})")
        self.n_r, self.n_e = float(n_r), float(n_e)
        self.q_over_rt = float(Q) / (float(R) * tk)
        self.sigma_crit = float(sigma_crit)

    def source_terms(self, sigma_mpa: float) -> dict:
        """C1, r1, C2, r2, ε̇_m in the source units (strain unit, 1/h) at α = 1."""
        s = sigma_mpa / self.stress_factor
        if not s > 0.0:
            return dict(C1=0.0, r1=0.0, C2=0.0, r2=0.0, edot_m=0.0)
        ln_arr = -self.q_over_rt
        ln_sr = self.n_r * _logsinh(self.beta_r * s / self.n_r) + ln_arr
        ln_se = self.n_e * _logsinh(self.beta_e * s / self.n_e) + ln_arr
        r1 = self.D * math.exp(ln_sr)
        r2 = self.B * math.exp(ln_sr)
        edm = self.A * math.exp(ln_se)
        # C2 = C edm / r2, formed in logarithms (0/0 as σ → 0).
        c2 = self.C * math.exp(math.log(self.A) + ln_se - math.log(self.B) - ln_sr) if self.C > 0 else 0.0
        c1 = max(self.G + self.H * s, 0.0) if s >= self.sigma_crit else 0.0
        return dict(C1=c1, r1=r1, C2=c2, r2=r2, edot_m=edm)

    def _units1(self, sigma):
        d = self.source_terms(sigma)
        f = self.strain_factor
        return Units(d["C1"] * f, d["r1"], d["C2"] * f, d["r2"], d["edot_m"] * f)


def _linear_in_t(value, tk, key):
    """β(T) = a + b·T[K] of a `[a, b]` scene value."""
    if isinstance(value, (list, tuple, np.ndarray)) and len(value) == 2:
        return float(value[0]) + float(value[1]) * tk
    raise LawError(f"{key} must be [a, b] (a + b·T[K]), got {value!r}")


def ornl_band(temperature_c: float) -> str:
    """The ORNL band of a temperature (°C), with the module's comparisons in °F."""
    tf = float(temperature_c) * 9.0 / 5.0 + 32.0
    if ORNL_TF_MIN <= tf < 850.0:
        return ORNL_BANDS[0]
    if 850.0 <= tf <= 1000.0:
        return ORNL_BANDS[1]
    if 1000.0 < tf < 1100.0:
        return ORNL_BANDS[2]
    if 1100.0 <= tf <= ORNL_TF_MAX:
        return ORNL_BANDS[3]
    lo = (ORNL_TF_MIN - 32.0) * 5.0 / 9.0
    hi = (ORNL_TF_MAX - 32.0) * 5.0 / 9.0
    raise LawError(f"ornl-304h is defined for 799-1500 °F ({lo:.1f}-{hi:.1f} °C), got "
                   f"{temperature_c} °C (not extrapolated)")


def ornl_304h_coefficients(temperature_c: float) -> dict:
    """The module's constants (psi, percent, 1/h) of the band of `temperature_c` (°C)."""
    band = ornl_band(temperature_c)
    tk = float(temperature_c) + KELVIN
    k = dict(A=1.38e13, B=2.518e13, n_r=3.5, n_e=6.0, beta_e=[-3.652e-4, 7.518e-7],
             Q=67000.0, R=1.987, sigma_crit=6000.0, stress_unit="psi", strain_unit="percent")
    beta_r_low = [-2.252e-4, 5.401e-7]
    c_low = 2.469e-3 * math.exp(6580.986 / tk)
    if band == "799-850F":
        k.update(G=0.0, H=0.0, D=2.266e15, beta_r=beta_r_low, C=c_low)
    elif band == "850-1000F":
        k.update(G=2.24449 - 3.08547e-3 * tk, H=-3.74081e-4 + 5.14244e-7 * tk, D=2.266e15,
                 beta_r=beta_r_low, C=c_low)
    elif band == "1000-1100F":
        k.update(G=-0.257143, H=4.28571e-5, D=3.19663e16 * math.exp(-3.66218e-3 * tk),
                 beta_r=beta_r_low, C=56.2405 - 5.91691e-2 * tk)
    else:
        k.update(G=-0.257143, H=4.28571e-5, D=2.518e14, beta_r=[-2.252e-4, 5.407e-7], C=5.0)
    k["band"] = band
    return k


class Ornl304H(SinhLaw):
    """`ornl-304h`: the ORNL Blackburn equation for type 304(H), four bands."""

    def __init__(self, temperature, alpha=1.0, hardening=None):
        k = ornl_304h_coefficients(temperature)
        self.band = k.pop("band")
        super().__init__(temperature=temperature, alpha=alpha, hardening=hardening,
                         name="ornl-304h", **k)

    def describe(self):
        """One line naming the law, its band, α and the hardening rule."""
        return f"ornl-304h band {self.band} (alpha {self.alpha:g}, hardening {self.hardening})"


def blackburn_modulus_mpa(temperature_c: float) -> float:
    """Blackburn's E(T) of 304: (3.3675e7 − 13823 T[K]) psi, in MPa."""
    return (3.3675e7 - 13823.0 * (float(temperature_c) + KELVIN)) * PSI_MPA


class TableLaw(Law):
    """`blackburn` with `form: table`: log–log in stress between nodes, a power law through
    the origin (exponent ≥ 1) below the first stress, linear in temperature."""

    name = "blackburn"
    QUANTITIES = ("C1", "r1", "C2", "r2", "edot_m")

    def __init__(self, temperatures, tables, temperature, alpha=1.0, hardening=None):
        super().__init__(alpha, hardening)
        temps = [float(x) for x in temperatures]
        if len(temps) != len(tables) or not temps:
            raise LawError("blackburn table: one table per temperature is needed")
        T = float(temperature)
        if len(temps) == 1:
            if T != temps[0]:
                raise LawError(f"blackburn table: temperature {T} °C is not the table's {temps[0]} °C")
            self.parts = [(1.0, self._table(tables[0]))]
        else:
            if not temps[0] <= T <= temps[-1]:
                raise LawError(f"blackburn table: temperature {T} °C outside [{temps[0]}, {temps[-1]}] °C")
            i = max(j for j in range(len(temps) - 1) if temps[j] <= T)
            w = (T - temps[i]) / (temps[i + 1] - temps[i])
            self.parts = [(1.0 - w, self._table(tables[i])), (w, self._table(tables[i + 1]))]
        self.stress_limit = min(tab["stress"][-1] for _, tab in self.parts)

    @classmethod
    def _table(cls, t):
        out = {"stress": np.asarray(t["stress"], dtype=float)}
        for q in cls.QUANTITIES:
            out[q] = np.asarray(t[q], dtype=float)
        return out

    @staticmethod
    def _interp(s_nodes, q_nodes, s):
        if s <= 0.0:
            return 0.0
        n = len(s_nodes)
        if s < s_nodes[0]:
            q0, q1 = q_nodes[0], q_nodes[1]
            if q0 > 0.0 and q1 > 0.0:
                p = math.log(q1 / q0) / math.log(s_nodes[1] / s_nodes[0])
            else:
                p = 1.0
            return q0 * (s / s_nodes[0]) ** max(p, 1.0)
        i = int(np.searchsorted(s_nodes, s, side="right")) - 1
        i = min(max(i, 0), n - 2)
        if s == s_nodes[i]:
            return float(q_nodes[i])
        qa, qb, sa, sb = q_nodes[i], q_nodes[i + 1], s_nodes[i], s_nodes[i + 1]
        if qa > 0.0 and qb > 0.0:
            p = math.log(qb / qa) / math.log(sb / sa)
            return qa * (s / sa) ** p
        return qa + (qb - qa) * (s - sa) / (sb - sa)

    def _units1(self, sigma):
        vals = {q: 0.0 for q in self.QUANTITIES}
        for w, tab in self.parts:
            for q in self.QUANTITIES:
                vals[q] += w * self._interp(tab["stress"], tab[q], sigma)
        return Units(vals["C1"], vals["r1"], vals["C2"], vals["r2"], vals["edot_m"])


class Norton(Law):
    """`norton`: ε̇ = α A σⁿ exp(−Q/(R T)); as a unit model only the steady unit."""

    name = "norton"

    def __init__(self, A, n, temperature, Q=0.0, alpha=1.0, hardening=None):
        super().__init__(alpha, hardening)
        self.A, self.n, self.Q = float(A), float(n), float(Q)
        self.arrhenius = math.exp(-self.Q / (R_NORTON * (float(temperature) + KELVIN)))

    def _units1(self, sigma):
        return Units(0.0, 0.0, 0.0, 0.0, self.A * sigma ** self.n * self.arrhenius)


class NortonBailey(Law):
    """`norton-bailey`: ε = A σⁿ (α t)^m (no unit model; strain hardening by default)."""

    name = "norton-bailey"
    has_units = False
    default_hardening = "strain"

    def __init__(self, A, n, m, alpha=1.0, hardening=None):
        super().__init__(alpha, hardening)
        self.A, self.n, self.m = float(A), float(n), float(m)
        if not 0.0 < self.m <= 1.0:
            raise LawError(f"norton-bailey: m must be in (0, 1], got {m}")

    def units(self, sigma):
        """Norton–Bailey has no unit model (docs/creep-laws.md §3.5)."""
        raise LawError("norton-bailey has no unit model")

    def amplitude(self, sigma: float) -> float:
        """A σⁿ (σ ≤ 0 gives 0)."""
        return self.A * sigma ** self.n if sigma > 0.0 else 0.0

    def strain(self, sigma, t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        return self.amplitude(float(sigma)) * (self.alpha * t) ** self.m

    def rate(self, sigma, t):
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        with np.errstate(divide="ignore"):
            return self.m * self.amplitude(float(sigma)) * self.alpha ** self.m * t ** (self.m - 1.0)

    def time_at_strain(self, sigma, eps):
        """t* = (ε / (A σⁿ))^(1/m) / α."""
        if eps <= 0.0:
            return 0.0
        a = self.amplitude(float(sigma))
        if a <= 0.0:
            return math.inf
        return (eps / a) ** (1.0 / self.m) / self.alpha


# --------------------------------------------------------------------------------------
# From a scene
# --------------------------------------------------------------------------------------

_SINH_KEYS = {"A", "B", "C", "D", "G", "H", "beta_r", "n_r", "beta_e", "n_e", "Q", "R",
              "sigma_crit", "stress_unit", "strain_unit"}


def from_spec(creep: dict, temperature) -> Law:
    """Builds the law of a scene's `material.creep` map at `material.temperature` (°C).

    Raises LawError for an unknown law, a missing key or a temperature out of range."""
    if not isinstance(creep, dict) or "law" not in creep:
        raise LawError("material.creep: no `law` key")
    if temperature is None:
        raise LawError("material.temperature is missing (needed by every creep law)")
    law = creep["law"]
    alpha = float(creep.get("alpha", 1.0))
    hardening = creep.get("hardening")
    c = {k: v for k, v in creep.items() if k not in ("law", "alpha", "hardening")}

    def need(*keys):
        missing = [k for k in keys if k not in c]
        if missing:
            raise LawError(f"material.creep ({law}): missing {', '.join(missing)}")

    if law == "ornl-304h":
        return Ornl304H(temperature, alpha=alpha, hardening=hardening)
    if law == "norton":
        need("A", "n")
        return Norton(c["A"], c["n"], temperature, Q=c.get("Q", 0.0), alpha=alpha, hardening=hardening)
    if law == "norton-bailey":
        need("A", "n", "m")
        return NortonBailey(c["A"], c["n"], c["m"], alpha=alpha, hardening=hardening)
    if law == "blackburn":
        form = c.pop("form", None)
        if form == "sinh":
            need("A", "B", "C", "D", "G", "H", "beta_r", "n_r", "beta_e", "n_e", "Q", "R",
                 "stress_unit", "strain_unit")
            kw = {k: c[k] for k in _SINH_KEYS if k in c}
            return SinhLaw(temperature=temperature, alpha=alpha, hardening=hardening, **kw)
        if form == "table":
            need("temperatures", "tables")
            return TableLaw(c["temperatures"], c["tables"], temperature, alpha=alpha, hardening=hardening)
        raise LawError(f"material.creep (blackburn): form must be sinh or table, got {form!r}")
    raise LawError(f"material.creep: unknown law {law!r} (expected ornl-304h, blackburn, norton, "
                   "norton-bailey)")
