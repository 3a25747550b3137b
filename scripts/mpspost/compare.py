"""Differences between two runs: which particles they share, which output times, the history
series on common times, and the size of a difference.

    from mpspost import Run
    from mpspost.compare import match_particles, difference, common_times, history_pairs

    a, b = Run("runs/a"), Run("runs/b")
    m = match_particles(a.particles(), b.particles())
    pairs, only_a, only_b = common_times(a.times(), b.times())
    for ka, kb in pairs:
        fa, fb = a.frame(ka), b.frame(kb)
        d = difference(fa["U"][m.ia], fb["U"][m.ib])   # d.max_abs, d.max_rel, d.scale
    h = history_pairs(a.history(), b.history(), ["stress_axial_mean"])

**The measure.** For two arrays a, b of the same shape (one field at one output time over the
shared particles, all components; or one history series over the common times):
max_abs = max |a - b|, scale = max(max |a|, max |b|) and max_rel = max_abs / scale (0 when both
are zero). The difference is relative to the quantity's largest magnitude, not element by
element, which would be unbounded where a value crosses zero (the displacement at a clamp, a
shear stress). ``within(d, rtol, atol)`` is max_abs <= atol + rtol * scale, numpy's
``allclose`` rule with the field's magnitude in place of each element's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Two output times are the same when they agree to this relative tolerance (the march lands
#: on every output time exactly).
TIME_RTOL = 1e-9


@dataclass
class Difference:
    """The difference of two arrays (see the module docstring)."""

    max_abs: float
    max_rel: float
    scale: float
    n: int              # number of rows compared (particles or times)
    at: int | None      # row of the largest |a - b| (None when there is no difference)


def difference(a, b) -> Difference:
    """max |a - b|, its row, the scale max(|a|, |b|) and their ratio for arrays of one shape
    [n, ...]. A NaN in either array gives max_abs = max_rel = NaN (never within a tolerance)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    n = a.shape[0] if a.ndim else 1
    if a.size == 0:
        return Difference(0.0, 0.0, 0.0, n, None)
    d = np.abs(a - b).reshape(n, -1)
    bad = np.isnan(d)
    if bad.any():
        row = int(np.nonzero(bad.any(axis=1))[0][0])
        return Difference(math.nan, math.nan, math.nan, n, row)
    max_abs = float(d.max())
    scale = float(max(np.abs(a).max(), np.abs(b).max()))
    at = int(np.unravel_index(int(np.argmax(d)), d.shape)[0]) if max_abs > 0 else None
    max_rel = max_abs / scale if scale > 0 else 0.0
    return Difference(max_abs, max_rel, scale, n, at)


def within(d: Difference, rtol: float, atol: float = 0.0) -> bool:
    """max_abs <= atol + rtol * scale (False for NaN)."""
    return bool(d.max_abs <= atol + rtol * d.scale)


@dataclass
class ParticleMatch:
    """The particles two runs share: particle ``ia[k]`` of A is particle ``ib[k]`` of B (same
    position, same kind)."""

    ia: np.ndarray
    ib: np.ndarray
    identical: bool     # the same particles in the same order (ia = ib = 0..N-1)
    same_body: bool     # every body particle of either run has its partner in the other
    n_a: int
    n_b: int
    body_a: int
    body_b: int
    body_shared: int

    @property
    def n(self) -> int:
        """Number of shared particles."""
        return len(self.ia)


def match_particles(pa, pb, tol: float = 1e-6) -> ParticleMatch:
    """Pairs the particles of two runs (mpspost.run.Particles) that sit at the same reference
    position, to ``tol`` times the smaller spacing, and are of the same kind (0 body, 1 ghost,
    2 mirror: a clamp's ghost and a symmetry plane's mirror image can share a position but are
    not the same particle). Each particle is paired at most once."""
    n_a, n_b = len(pa.kind), len(pb.kind)
    body_a, body_b = int(np.sum(pa.kind == 0)), int(np.sum(pb.kind == 0))
    if (n_a == n_b and np.array_equal(pa.position, pb.position)
            and np.array_equal(pa.kind, pb.kind)):
        idx = np.arange(n_a)
        return ParticleMatch(idx, idx.copy(), True, True, n_a, n_b, body_a, body_b, body_a)
    spacings = [s for s in (pa.spacing, pb.spacing) if np.isfinite(s) and s > 0]
    if spacings:
        eps = tol * min(spacings)
    else:
        ext = max(float(np.ptp(pa.position, axis=0).max(initial=0.0)) if n_a else 0.0,
                  float(np.ptp(pb.position, axis=0).max(initial=0.0)) if n_b else 0.0, 1.0)
        eps = tol * ext
    empty = np.zeros(0, dtype=np.int64)
    if n_a == 0 or n_b == 0:
        return ParticleMatch(empty, empty, False, body_a == body_b == 0, n_a, n_b, body_a, body_b, 0)
    from scipy.spatial import cKDTree

    dist, ia = cKDTree(pa.position).query(pb.position, k=1, distance_upper_bound=eps)
    ib = np.nonzero(np.isfinite(dist))[0]
    ia = ia[ib]
    keep = pa.kind[ia] == pb.kind[ib]
    ia, ib = ia[keep], ib[keep]
    # One partner each: drop every A particle claimed twice (two B particles within eps).
    uniq, counts = np.unique(ia, return_counts=True)
    if np.any(counts > 1):
        ok = ~np.isin(ia, uniq[counts > 1])
        ia, ib = ia[ok], ib[ok]
    order = np.argsort(ia, kind="stable")
    ia, ib = ia[order].astype(np.int64), ib[order].astype(np.int64)
    shared = int(np.sum(pa.kind[ia] == 0))
    return ParticleMatch(ia, ib, False, shared == body_a == body_b, n_a, n_b, body_a, body_b, shared)


def common_times(ta, tb, rtol: float = TIME_RTOL):
    """The output times of both runs: ([(index in A, index in B), ...], times only in A,
    times only in B)."""
    ta, tb = np.asarray(ta, dtype=float), np.asarray(tb, dtype=float)
    pairs, used = [], set()
    for i, t in enumerate(ta):
        hit = [j for j in np.nonzero(np.isclose(tb, t, rtol=rtol, atol=1e-12))[0] if j not in used]
        if hit:
            pairs.append((i, int(hit[0])))
            used.add(int(hit[0]))
    only_a = [float(ta[i]) for i in range(len(ta)) if i not in {p[0] for p in pairs}]
    only_b = [float(tb[j]) for j in range(len(tb)) if j not in used]
    return pairs, only_a, only_b


def same_times(ta, tb, rtol: float = 1e-12) -> bool:
    """Whether two history time columns are the same steps (same length, equal to rtol)."""
    ta, tb = np.asarray(ta, dtype=float), np.asarray(tb, dtype=float)
    scale = max(float(np.abs(ta).max(initial=0.0)), float(np.abs(tb).max(initial=0.0)))
    return ta.shape == tb.shape and bool(np.all(np.abs(ta - tb) <= rtol * scale))


@dataclass
class HistoryPairs:
    """History series of two runs on common times: ``series[name] = (values of A, of B)``."""

    time: np.ndarray
    series: dict
    interpolated: bool  # False: the runs took the same steps and the rows are compared as they are
    start: float
    end: float


def history_pairs(ha: dict, hb: dict, names) -> HistoryPairs:
    """The series `names` of two histories ({"time": [M], name: [M], ...}, as Run.history
    gives) on common times. When both runs took the same steps (same_times), the rows as they
    are; otherwise every time step of either run inside the span both cover,
    [max(first times), min(last times)], with each series linearly interpolated there
    (numpy.interp)."""
    ta, tb = np.asarray(ha["time"], dtype=float), np.asarray(hb["time"], dtype=float)
    if same_times(ta, tb):
        t = ta
        series = {n: (np.asarray(ha[n], dtype=float), np.asarray(hb[n], dtype=float)) for n in names}
        start, end = (float(t[0]), float(t[-1])) if len(t) else (math.nan, math.nan)
        return HistoryPairs(t, series, False, start, end)
    if len(ta) == 0 or len(tb) == 0:
        return HistoryPairs(np.zeros(0), {n: (np.zeros(0), np.zeros(0)) for n in names}, True,
                            math.nan, math.nan)
    start, end = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    t = np.union1d(ta[(ta >= start) & (ta <= end)], tb[(tb >= start) & (tb <= end)])
    series = {n: (np.interp(t, ta, np.asarray(ha[n], dtype=float)),
                  np.interp(t, tb, np.asarray(hb[n], dtype=float))) for n in names}
    return HistoryPairs(t, series, True, float(start), float(end))


def flatten(tree, prefix: str = "") -> dict:
    """A nested scene (maps and lists) as {"material.creep.alpha": 1.0, "loading.1.hold.duration":
    1000.0, ...}; list items are numbered from 0, as in ``mpscreep --set``."""
    out = {}
    if isinstance(tree, dict):
        items = tree.items()
    elif isinstance(tree, list):
        items = enumerate(tree)
    else:
        return {prefix: tree}
    for k, v in items:
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, (dict, list)) and len(v):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out


def scene_differences(sa: dict, sb: dict, ignore=("output.dir",)) -> list:
    """The keys in which two resolved scenes differ, [(key, value in A, value in B)], a key
    missing from one side given as None; `ignore` lists keys (and their sub-keys) left out."""
    fa, fb = flatten(sa), flatten(sb)

    def ignored(k):
        return any(k == p or k.startswith(p + ".") for p in ignore)

    return [(k, fa.get(k), fb.get(k)) for k in sorted(set(fa) | set(fb), key=_natural)
            if not ignored(k) and fa.get(k) != fb.get(k)]


def _natural(key: str):
    """Sort key: numbered list items in numeric order (loading.2 before loading.10)."""
    return [(0, int(p), "") if p.isdigit() else (1, 0, p) for p in key.split(".")]
