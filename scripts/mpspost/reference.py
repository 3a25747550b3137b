"""Uniaxial reference solutions of the creep laws in `laws.py`.

- ``creep_curve``: the closed form at constant stress (the Blackburn curve
  ε_c = C1 (1 − e^(−r1 t)) + C2 (1 − e^(−r2 t)) + ε̇_m t for the Blackburn-type laws and
  Norton, ε = A σⁿ (α t)^m for Norton–Bailey). At constant stress every hardening rule gives
  this curve.
- ``relaxation``: uniaxial stress relaxation at a held total strain ε0 = σ0/E,
  σ(t) = σ0 − E ε_c(t), for the unit model and for time and strain hardening
  (docs/creep-laws.md §2), solved with ``scipy.integrate.solve_ivp`` (Radau, rtol 1e-10).
  The requested times are the ends of successive integration spans, so every reported value
  is a step end of the integrator, not an interpolant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .laws import Law, NortonBailey

RTOL = 1e-10


def creep_curve(law: Law, sigma: float, t):
    """Creep strain (fraction) at constant stress σ (MPa) at times t (h). A negative σ gives
    the curve of |σ| with a negative sign (creep is odd in the stress)."""
    sign = -1.0 if sigma < 0 else 1.0
    return sign * np.asarray(law.strain(abs(float(sigma)), t), dtype=float)


@dataclass
class Relaxation:
    """The result of ``relaxation``: stress and creep strain at the requested times."""

    time: np.ndarray
    stress: np.ndarray
    creep_strain: np.ndarray
    sigma0: float
    E: float
    hardening: str
    nfev: int

    @property
    def elastic_strain(self):
        """σ/E at the requested times."""
        return self.stress / self.E

    @property
    def total_strain(self):
        """The held total strain σ0/E."""
        return np.full_like(self.stress, self.sigma0 / self.E)


def relaxation(law: Law, sigma0: float, E: float, times, hardening: str | None = None,
               rtol: float = RTOL) -> Relaxation:
    """Uniaxial relaxation from σ0 (MPa, > 0) with Young's modulus E (MPa) at the (sorted,
    ≥ 0) `times` (h). `hardening` (units, time, strain) defaults to the law's own."""
    hardening = hardening or law.hardening
    if hardening == "units" and not law.has_units:
        raise ValueError(f"{law.name} has no unit model: use time or strain hardening")
    sigma0 = float(sigma0)
    if not sigma0 > 0.0:
        raise ValueError(f"relaxation needs a positive initial stress, got {sigma0}")
    E = float(E)
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or np.any(np.diff(times) < 0) or np.any(times < 0):
        raise ValueError("times must be a sorted 1-D array of times ≥ 0")
    eps0 = sigma0 / E
    # Absolute tolerance far below the relative one at every scale of the strains.
    atol = 1e-6 * rtol * eps0

    def stress(ec):
        return max(sigma0 - E * ec, 0.0)

    nb = isinstance(law, NortonBailey)
    m = law.m if nb else 1.0

    # State vector y and the creep strain it represents, per hardening rule.
    if hardening == "units":
        def rhs(t, y):
            u = law.units(stress(y.sum()))
            return [u.r1 * (u.C1 - y[0]), u.r2 * (u.C2 - y[1]), u.edot_m]
        y0 = [0.0, 0.0, 0.0]
        creep = lambda y: float(np.sum(y))  # noqa: E731
        clock = lambda t: t  # noqa: E731
    elif hardening == "time" and nb:
        # dε/dt = m A σⁿ α^m t^(m−1) is singular at t = 0: integrate in s = t^m instead,
        # dε/ds = A σⁿ α^m.
        def rhs(s, y):
            return [law.amplitude(stress(y[0])) * law.alpha ** m]
        y0 = [0.0]
        creep = lambda y: float(y[0])  # noqa: E731
        clock = lambda t: t ** m  # noqa: E731
    elif hardening == "time":
        def rhs(t, y):
            return [float(law.rate(stress(y[0]), t))]
        y0 = [0.0]
        creep = lambda y: float(y[0])  # noqa: E731
        clock = lambda t: t  # noqa: E731
    elif hardening == "strain" and nb:
        # dε/dt = m (A σⁿ)^(1/m) α ε^((m−1)/m) is singular at ε = 0: integrate z = ε^(1/m),
        # dz/dt = α (A σⁿ)^(1/m).
        def rhs(t, y):
            z = max(y[0], 0.0)
            return [law.alpha * law.amplitude(stress(z ** m)) ** (1.0 / m)]
        y0 = [0.0]
        creep = lambda y: max(float(y[0]), 0.0) ** m  # noqa: E731
        clock = lambda t: t  # noqa: E731
        atol = 1e-6 * rtol * eps0 ** (1.0 / m)
    elif hardening == "strain":
        def rhs(t, y):
            s = stress(y[0])
            if s <= 0.0:
                return [0.0]
            ts = law.time_at_strain(s, y[0])
            return [float(law.rate(s, ts)) if math.isfinite(ts) else 0.0]
        y0 = [0.0]
        creep = lambda y: float(y[0])  # noqa: E731
        clock = lambda t: t  # noqa: E731
    else:
        raise ValueError(f"unknown hardening {hardening!r}")

    y = np.asarray(y0, dtype=float)
    c_prev = clock(0.0)
    out_ec = np.empty(len(times))
    nfev = 0
    for i, t in enumerate(times):
        c = clock(float(t))
        if c > c_prev:
            sol = solve_ivp(rhs, (c_prev, c), y, method="Radau", rtol=rtol, atol=atol)
            if not sol.success:
                raise RuntimeError(f"relaxation ODE failed at t = {t} h: {sol.message}")
            nfev += sol.nfev
            y = sol.y[:, -1]
            c_prev = c
        out_ec[i] = creep(y)
    stress_out = np.maximum(sigma0 - E * out_ec, 0.0)
    return Relaxation(times, stress_out, out_ec, sigma0, E, hardening, nfev)


# --------------------------------------------------------------------------------------
# The reference of a scene
# --------------------------------------------------------------------------------------

_SIDES = {"left": (-1.0, 0.0), "right": (1.0, 0.0), "bottom": (0.0, -1.0), "top": (0.0, 1.0)}
_OPPOSITE = {"left": "right", "right": "left", "bottom": "top", "top": "bottom"}
_AXIS = {"left": "x", "right": "x", "bottom": "y", "top": "y"}


@dataclass
class SceneReference:
    """What reference curve a scene has.

    kind: "creep" (the closed form at constant stress), "relaxation" (the uniaxial ODE) or
    None (then `reason` says why). `sigma` is the constant stress of a creep reference and
    the initial stress of a relaxation reference (MPa, signed: tension > 0)."""

    kind: str | None
    reason: str
    law: Law | None = None
    sigma: float = math.nan
    E: float = math.nan
    axis: str = "y"
    nominal: bool = False

    @property
    def label(self) -> str:
        """What the reference is, for legends and printouts."""
        if self.kind == "creep":
            what = f"closed form at {self.sigma:g} MPa"
        elif self.kind == "relaxation":
            what = f"relaxation ODE ({self.law.hardening}) from {self.sigma:g} MPa, E = {self.E:g} MPa"
        else:
            return "no reference"
        return ("nominal " if self.nominal else "") + what

    def evaluate(self, times) -> dict:
        """Axial stress (MPa) and total, elastic, creep strains at `times` (h)."""
        times = np.asarray(times, dtype=float)
        if self.kind == "creep":
            ec = creep_curve(self.law, self.sigma, times)
            stress = np.full_like(times, self.sigma)
            el = stress / self.E
            return {"time": times, "stress": stress, "creep": ec, "elastic": el, "total": el + ec}
        if self.kind == "relaxation":
            sign = -1.0 if self.sigma < 0 else 1.0
            order = np.argsort(times, kind="stable")
            r = relaxation(self.law, abs(self.sigma), self.E, times[order])
            out = {}
            for key, val in (("stress", r.stress), ("creep", r.creep_strain),
                             ("elastic", r.elastic_strain), ("total", r.total_strain)):
                a = np.empty_like(times)
                a[order] = sign * val
                out[key] = a
            out["time"] = times
            return out
        raise ValueError("no reference")


def _uniaxial_traction(scene: dict):
    """(side, normal stress at load factor 1, reason) of the scene's single traction on a
    side of its rectangle; side None with the reason when there is none."""
    bcs = scene.get("boundary") or []
    tractions = [b for b in bcs if "traction" in b]
    if len(tractions) != 1:
        return None, math.nan, f"{len(tractions)} traction conditions (a uniaxial reference needs one)"
    b = tractions[0]
    side = b.get("edge")
    if not isinstance(side, str) or side not in _SIDES:
        return None, math.nan, f"traction {b.get('name')!r} is not on a side of the bounding box"
    t = b["traction"]
    n = _SIDES[side]
    if isinstance(t, dict) and "normal" in t:
        return side, float(t["normal"]), ""
    if isinstance(t, dict) and "uniform" in t:
        t = t["uniform"]
    if isinstance(t, (list, tuple)) and len(t) == 2:
        tx, ty = float(t[0]), float(t[1])
        normal = tx * n[0] + ty * n[1]
        shear = -tx * n[1] + ty * n[0]
        if shear != 0.0:
            return None, math.nan, f"traction {b.get('name')!r} has a shear component"
        return side, normal, ""
    return None, math.nan, f"traction {b.get('name')!r} is not uniform (parabolic)"


def uniform_stress_reason(scene: dict) -> str:
    """'' when the scene is a uniform uniaxial-stress case: plane stress, a rectangle without
    holes, one uniform normal traction on a side, symmetry planes on the opposite side and on
    exactly one adjacent side, nothing else. Else the reason why not."""
    mat = scene.get("material") or {}
    if mat.get("plane", "stress") != "stress":
        return "plane strain (the uniaxial reference is for plane stress)"
    geom = scene.get("geometry") or {}
    if set(geom) - {"holes"} != {"rectangle"} or geom.get("holes"):
        return "the geometry is not a plain rectangle"
    side, _, why = _uniaxial_traction(scene)
    if side is None:
        return why
    bcs = scene.get("boundary") or []

    def on_side(b):
        return isinstance(b.get("edge"), str) and b["edge"] in _SIDES

    sym = {b["edge"] for b in bcs if b.get("symmetry") and on_side(b)}
    others = [b for b in bcs if "traction" not in b and not (b.get("symmetry") and on_side(b))]
    if others:
        return f"condition {others[0].get('name')!r} (clamp, displacement or region) makes the stress non-uniform"
    if _OPPOSITE[side] not in sym:
        return f"no symmetry plane opposite the loaded {side} edge"
    adjacent = [s for s in _SIDES if s not in (side, _OPPOSITE[side]) and s in sym]
    if len(adjacent) != 1:
        return f"{len(adjacent)} symmetry planes beside the loaded edge (one keeps the stress uniaxial)"
    return ""


def scene_reference(scene: dict, nominal: bool = False) -> SceneReference:
    """The reference of a resolved scene (the dict of scene.yaml), computed from the scene
    alone (never from the simulated results):

    - a step load followed by holds at constant load, on a uniform-stress scene: the closed
      form at the stress σ = load factor × the scene's normal traction;
    - a step load followed by a single displacement-controlled hold, on a uniform-stress
      scene: the relaxation ODE from that σ, with material.E and the law's hardening rule;
    - anything else: kind None and the reason.

    With `nominal`, a scene that is not uniform but has one uniform normal traction on a side
    of its rectangle gets the same references at the nominal stress (labelled "nominal")."""
    mat = scene.get("material") or {}
    creep = mat.get("creep")
    if not creep:
        return SceneReference(None, "an elastic scene (no creep law)")
    from .laws import LawError, from_spec

    try:
        law = from_spec(dict(creep), mat.get("temperature"))
    except LawError as e:
        return SceneReference(None, f"the creep law cannot be evaluated here: {e}")
    side, normal, why = _uniaxial_traction(scene)
    if side is None:
        return SceneReference(None, why)
    why = uniform_stress_reason(scene)
    if why and not nominal:
        return SceneReference(None, f"not a uniform-stress scene: {why}")
    axis = ((scene.get("output") or {}).get("history") or {}).get("axis", "y")
    if axis != _AXIS[side]:
        return SceneReference(None, f"the history axis {axis} is not the load axis {_AXIS[side]}")
    loading = scene.get("loading") or []
    if not loading or "load" not in loading[0] or float(loading[0]["load"].get("ramp", 0.0)) != 0.0:
        return SceneReference(None, "the schedule does not start with a step load")
    factor = float(loading[0]["load"].get("factor", 1.0))
    if factor == 0.0:
        return SceneReference(None, "the schedule starts unloaded (load factor 0)")
    sigma = factor * normal
    rest = loading[1:]
    E = float(mat.get("E", math.nan))
    is_nominal = bool(why)
    if rest and all("hold" in s and s["hold"].get("control", "load") == "load" for s in rest):
        return SceneReference("creep", "constant load", law, sigma, E, axis, is_nominal)
    if len(rest) == 1 and "hold" in rest[0] and rest[0]["hold"].get("control") == "displacement":
        return SceneReference("relaxation", "displacement hold", law, sigma, E, axis, is_nominal)
    return SceneReference(None, "the schedule is neither a step load with constant-load holds "
                                "nor a step load with one displacement hold")
