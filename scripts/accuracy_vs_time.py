#!/usr/bin/env python3
"""Accuracy against run time (issue 6, item 2; validation.md "Accuracy against run time").

Runs three elastic problems with every mpscreep scheme (paper, consistent, variational,
lsmps; lsmps and variational also on boundary-conforming particles, ``-conforming``: one
``particles.boundary_layers``) over spacings through the release binary, and with scikit-fem P1 and P2 triangles on the same
problems, and records for every run the error, the wall time and the peak memory:

- ``tension``: the tension patch of ``configs/tension.yaml`` (quarter model, 0.05 m x 0.10 m,
  symmetry planes left and bottom, 100 MPa on the top edge, plane stress); exact linear field;
  error = max |U - U_exact| / max |U_exact| over the body (as docs/verification.md E2).
- ``cantilever``: ``configs/cantilever.yaml`` (L/D = 8, clamp with U = 0, parabolic end shear
  0.1 MN); reference Timoshenko & Goodier (the closed form of tests/common/mod.rs); error =
  ||U - U_exact|| / ||U_exact|| (discrete L2: over the body particles for mpscreep, over a
  uniform grid of 161 x 21 points for the finite elements), tip ratio as in E3. mpscreep's clamp
  is its ghost layers with U = 0 (a scene cannot put the closed form on them), which alone
  differs from the closed form by ~1e-3 (docs/verification.md E3); scikit-fem is run with
  the closed form's displacement on x = 0 (``skfem-P1``, ``skfem-P2``: converges to the
  closed form) and with U = 0 on x = 0 (``skfem-P1-U0``, ``skfem-P2-U0``).
- ``hole``: quarter of a square plate 0.1 m x 0.1 m with a central hole of radius 10 mm,
  symmetry planes on x = 0 and y = 0, uniform 100 MPa on the top edge, free right edge, plane
  stress. A scene can only carry uniform, normal or parabolic tractions and constant
  displacements, so the Kirsch field cannot be imposed on mpscreep's outer boundary; the
  reference is a converged scikit-fem P2 solution of the same finite plate on a graded mesh
  (its own accuracy is checked against the Kirsch solution, with the exact Kirsch tractions on
  the outer boundary: ``kirsch_check.txt``). Error = discrete relative L2 of U (particles /
  a uniform grid of points in the body), and the stress concentration sigma_yy at (a, 0) / 100.

Timing: every run is a separate process under ``/usr/bin/time`` (``wall_s``: wall time of that
process, ``peak_rss_mb``: its peak resident set size). ``compute_s`` is the solver's own work:
for mpscreep the preload's assemble + factor + solve seconds recorded in ``preload.h5``
(/solver; generation and neighbour search are in ``wall_s`` only, they are < 5 % of it
here); for scikit-fem mesh + basis + assembly + solve inside the worker (Python start-up and
imports, ~0.7 s, excluded); its ``peak_rss_mb`` is the worker's peak RSS right after the solve
(the Python interpreter's ~80 MB included; the error evaluation afterwards is not counted). The plots show error against ``compute_s``
(``error_vs_time.png``) and against ``wall_s`` (``error_vs_wall.png``). Both use the two cores:
mpscreep ``--threads 2`` (faer's factorisation itself is sequential), scipy's SuperLU is
sequential.

Usage::

    .venv/bin/python scripts/accuracy_vs_time.py [--quick] [--out docs/benchmarks/DATE]

``--quick`` runs the two coarsest levels only (a smoke test, ~1 minute). ``--methods`` runs
only the methods named (with ``--merge`` the other rows of the CSV are kept).
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "mpscreep"
E, NU, SIGMA = 200000.0, 0.3, 100.0
# cantilever
L, D, P = 0.8, 0.1, 0.1
# plate with a hole (quarter model)
W, A = 0.05, 0.01

# (method label, kernel.scheme, particles.boundary_layers): the label is "mps-<label>".
METHODS = [
    ("paper", "paper", 0),
    ("consistent", "consistent", 0),
    ("variational", "variational", 0),
    ("lsmps", "lsmps", 0),
    ("lsmps-conforming", "lsmps", 1),
    ("variational-conforming", "variational", 1),
]

# ---------------------------------------------------------------------------------------------
# Closed forms


def uniaxial(x):
    return np.stack([-NU * SIGMA * x[:, 0] / E, SIGMA * x[:, 1] / E], axis=1)


def tg(x):
    """Timoshenko & Goodier (tests/common/mod.rs::timoshenko_goodier with p = -P)."""
    p = -P
    i = D**3 / 12.0
    X, Y = x[:, 0], x[:, 1]
    ux = -p * Y / (6 * E * i) * ((6 * L - 3 * X) * X + (2 + NU) * (Y * Y - D * D / 4))
    uy = p / (6 * E * i) * (3 * NU * Y * Y * (L - X) + (4 + 5 * NU) * D * D * X / 4 + (3 * L - X) * X * X)
    return np.stack([ux, uy], axis=1)


def kirsch_stress(x, y):
    """Kirsch: infinite plate, hole radius A at the origin, remote sigma_yy = SIGMA."""
    r = np.hypot(x, y)
    th = np.arctan2(y, x) - np.pi / 2  # angle from the load axis (y)
    s, a2 = SIGMA, (A / r) ** 2
    srr = s / 2 * (1 - a2) + s / 2 * (1 - 4 * a2 + 3 * a2**2) * np.cos(2 * th)
    stt = s / 2 * (1 + a2) - s / 2 * (1 + 3 * a2**2) * np.cos(2 * th)
    srt = -s / 2 * (1 + 2 * a2 - 3 * a2**2) * np.sin(2 * th)
    # back to x, y (polar angle phi = th + pi/2)
    ph = th + np.pi / 2
    c, sn = np.cos(ph), np.sin(ph)
    sxx = srr * c * c + stt * sn * sn - 2 * srt * sn * c
    syy = srr * sn * sn + stt * c * c + 2 * srt * sn * c
    sxy = (srr - stt) * sn * c + srt * (c * c - sn * sn)
    return sxx, syy, sxy


def kirsch_disp(x, y):
    """Kirsch displacements, plane stress (kappa = (3 - nu)/(1 + nu)), rigid motion removed so
    that u_x = 0 on x = 0 and u_y = 0 on y = 0."""
    mu = E / (2 * (1 + NU))
    kap = (3 - NU) / (1 + NU)
    r = np.hypot(x, y)
    ph = np.arctan2(y, x)
    th = ph - np.pi / 2
    s = SIGMA
    q = (A / r) ** 2
    ur = s / (4 * mu) * r * ((kap - 1) / 2 + np.cos(2 * th) + q * (1 + (1 + kap) * np.cos(2 * th)) - q * q * np.cos(2 * th))
    ut = s / (4 * mu) * r * ((1 - kap) * q - 1 - q * q) * np.sin(2 * th)
    c, sn = np.cos(ph), np.sin(ph)
    return np.stack([ur * c - ut * sn, ur * sn + ut * c], axis=1)


# ---------------------------------------------------------------------------------------------
# Scenes


def scene_text(problem: str, scheme: str, spacing: float) -> tuple[str, str]:
    if problem == "tension":
        return str(ROOT / "configs" / "tension.yaml"), ""
    if problem == "cantilever":
        return str(ROOT / "configs" / "cantilever.yaml"), ""
    text = f"""version: 1
title: quarter plate with a central hole, remote tension 100 MPa
geometry:
  rectangle: {{min: [0, 0], max: [{W}, {W}]}}
  holes:
    - circle: {{center: [0, 0], radius: {A}}}
particles: {{spacing: {spacing}, lattice: square}}
kernel: {{radius: 2.1, scheme: {scheme}}}
material: {{plane: stress, E: {E}, nu: {NU}, thickness: 1.0}}
boundary:
  - {{name: left, edge: {{segment: [[0, {A}], [0, {W}]]}}, symmetry: true}}
  - {{name: bottom, edge: {{segment: [[{A}, 0], [{W}, 0]]}}, symmetry: true}}
  - {{name: top, edge: top, traction: [0.0, {SIGMA}]}}
output: {{dir: runs/hole, fields: [U, stress]}}
"""
    return "", text


MPS_LEVELS = {
    # spacing (m)
    "tension": [0.05 / n for n in (10, 20, 40, 80)],
    "cantilever": [0.1 / n for n in (10, 20, 40, 80)],
    "hole": [0.002, 0.001, 0.0005, 0.00025],
}
FE_LEVELS = {
    # tension: elements across the width; cantilever: across the depth; hole: (radial, angular)
    "tension": {"P1": [5, 10, 20, 40, 80], "P2": [2, 5, 10, 20]},
    "cantilever": {"P1": [2, 4, 8, 16, 32, 64], "P2": [2, 4, 8, 16, 32]},
    "hole": {"P1": [4, 8, 16, 32, 64, 128], "P2": [4, 8, 16, 32, 64]},
}
HOLE_REF_LEVEL = 96  # P2, graded: the reference of the hole problem


def timed(cmd: list[str], **kw) -> tuple[subprocess.CompletedProcess, float, int]:
    """Runs cmd under /usr/bin/time; returns (result, wall s, peak RSS kB)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        full = ["/usr/bin/time", "-f", "%e %M", "-o", tf.name] + cmd
        res = subprocess.run(full, capture_output=True, text=True, **kw)
        parts = Path(tf.name).read_text().strip().splitlines()[-1].split()
        return res, float(parts[0]), int(parts[1])


# ---------------------------------------------------------------------------------------------
# mpscreep runs


def run_mps(problem: str, label: str, scheme: str, layers: int, spacing: float, work: Path, ref) -> dict:
    import h5py

    path, text = scene_text(problem, scheme, spacing)
    out = work / f"{problem}-{label}-{spacing:.6g}"
    if text:
        scene = work / f"{problem}-{label}-{spacing:.6g}.yaml"
        scene.write_text(text)
        path = str(scene)
    radius = 3.1 if scheme == "lsmps" else 2.1
    cmd = [str(BIN), "run", path, "--set", f"particles.spacing={spacing}", "--set", f"kernel.scheme={scheme}",
           "--set", f"kernel.radius={radius}", "--set", f"particles.boundary_layers={layers}",
           "--until", "preload", "--out", str(out), "--quiet", "--force", "--threads", "2"]
    res, wall, rss = timed(cmd)
    row = dict(problem=problem, method=f"mps-{label}", level=f"{spacing:.6g}", size=0, dofs=0,
               error=np.nan, tip_ratio=np.nan, scf=np.nan, compute_s=np.nan, wall_s=wall, peak_rss_mb=rss / 1024,
               status="ok" if res.returncode == 0 else f"exit {res.returncode}: {res.stderr.strip()[:200]}")
    if res.returncode != 0:
        return row
    with h5py.File(out / "particles.h5") as f:
        kind = f["particles/kind"][:]
        pos = f["particles/position"][:]
    with h5py.File(out / "preload.h5") as f:
        u = f["fields/U"][:]
        st = f["fields/stress"][:] if "fields/stress" in f else None
        s = f["solver"].attrs
        row["dofs"] = int(s["dofs"])
        row["compute_s"] = float(s["assemble_seconds"] + s["factor_seconds"] + s["solve_seconds"])
        row["factor_s"] = float(s["factor_seconds"])
    body = kind == 0
    x, ub = pos[body], u[body]
    row["size"] = int(body.sum())
    if problem == "tension":
        ex = uniaxial(x)
        row["error"] = float(np.max(np.linalg.norm(ub - ex, axis=1)) / np.max(np.linalg.norm(ex, axis=1)))
    elif problem == "cantilever":
        ex = tg(x)
        row["error"] = float(np.linalg.norm(ub - ex) / np.linalg.norm(ex))
        end = np.abs(x[:, 0] - x[:, 0].max()) < 0.25 * spacing
        row["tip_ratio"] = float(ub[end, 1].mean() / ex[end, 1].mean())
    else:
        ex = ref(x)
        row["error"] = float(np.linalg.norm(ub - ex) / np.linalg.norm(ex))
        if st is not None:
            # sigma_yy at the particle nearest to (a, 0) on the ligament
            k = np.argmin(np.hypot(x[:, 0] - A, x[:, 1]))
            row["scf"] = float(st[body][k, 1] / SIGMA)
    return row


# ---------------------------------------------------------------------------------------------
# scikit-fem (worker mode: one solve per process, so that RSS and time are its own)


def hole_mesh(n: int):
    """Structured graded mesh of the quarter plate with a hole: n radial x 2n angular quads,
    split into triangles; radial sizes grow geometrically (ratio 8 from rim to corner)."""
    from skfem import MeshTri

    nr, nt = n, 2 * n
    th = np.linspace(0, np.pi / 2, nt + 1)
    g = 8.0 ** (1.0 / nr)
    s = (g ** np.arange(nr + 1) - 1) / (g**nr - 1)
    inner = np.stack([A * np.cos(th), A * np.sin(th)], axis=1)
    outer = np.where((th <= np.pi / 4)[:, None], np.stack([np.full_like(th, W), W * np.tan(np.minimum(th, np.pi / 4))], axis=1),
                     np.stack([W / np.tan(np.maximum(th, np.pi / 4)), np.full_like(th, W)], axis=1))
    pts = (inner[None, :, :] * (1 - s)[:, None, None] + outer[None, :, :] * s[:, None, None]).reshape(-1, 2)
    idx = np.arange((nr + 1) * (nt + 1)).reshape(nr + 1, nt + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    tri = np.concatenate([np.stack([a, b, c]), np.stack([a, c, d])], axis=1)
    return MeshTri(pts.T.copy(), tri)


def fe_solve(problem: str, elem: str, level: int, kirsch_bc: bool = False, clamp: str = "tg"):
    """Returns (basis, u, seconds, dofs). Cantilever clamp: ``tg`` = the closed form's
    displacement on x = 0, ``zero`` = U = 0 there."""
    from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, FacetBasis, LinearForm, MeshTri, asm, condense, solve
    from scipy.sparse.linalg import spsolve
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    t0 = time.perf_counter()
    if problem == "tension":
        mesh = MeshTri.init_tensor(np.linspace(0, 0.05, level + 1), np.linspace(0, 0.10, 2 * level + 1))
    elif problem == "cantilever":
        mesh = MeshTri.init_tensor(np.linspace(0, L, 8 * level + 1), np.linspace(-D / 2, D / 2, level + 1))
    else:
        mesh = hole_mesh(level)
    e = ElementVector(ElementTriP1() if elem == "P1" else ElementTriP2())
    basis = Basis(mesh, e, intorder=4)
    lam, mu = lame_parameters(E, NU)
    lam = 2 * lam * mu / (lam + 2 * mu)  # plane stress
    K = asm(linear_elasticity(lam, mu), basis)
    f = np.zeros(K.shape[0])
    if problem == "tension" or (problem == "hole" and not kirsch_bc):
        fb = FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], 0.10 if problem == "tension" else W)), intorder=4)

        @LinearForm
        def top(v, w):
            return SIGMA * v.value[1]

        f += asm(top, fb)
    elif problem == "cantilever":
        fb = FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], L)), intorder=6)
        i = D**3 / 12

        @LinearForm
        def tip(v, w):
            y = w.x[1]
            return -P / (2 * i) * (D * D / 4 - y * y) * v.value[1]

        f += asm(tip, fb)
    else:  # hole with the exact Kirsch tractions on the right and top edges
        for side in (0, 1):
            fb = FacetBasis(mesh, e, facets=mesh.facets_satisfying(lambda x, s=side: np.isclose(x[s], W)), intorder=8)

            @LinearForm
            def kt(v, w, s=side):
                sxx, syy, sxy = kirsch_stress(w.x[0], w.x[1])
                if s == 0:  # n = (1, 0)
                    return sxx * v.value[0] + sxy * v.value[1]
                return sxy * v.value[0] + syy * v.value[1]

            f += asm(kt, fb)
    x0 = None
    if problem == "cantilever":
        fixed = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
        if clamp == "tg":
            x0 = np.zeros(K.shape[0])
            dl = basis.doflocs[:, fixed].T
            ex = tg(dl)
            d1 = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")
            d2 = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^2")
            x0[d1] = tg(basis.doflocs[:, d1].T)[:, 0]
            x0[d2] = tg(basis.doflocs[:, d2].T)[:, 1]
            del dl, ex
    else:
        fx = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")
        fy = basis.get_dofs(lambda x: np.isclose(x[1], 0.0)).all("u^2")
        fixed = np.concatenate([fx, fy])
    # SuperLU with a minimum-degree ordering of A + A^T (K is symmetric): scipy's default
    # COLAMD needs about twice the time and far more memory on these meshes
    u = solve(*condense(K, f, x=x0, D=fixed), solver=lambda A, b, **kw: spsolve(A, b, permc_spec="MMD_AT_PLUS_A"))
    return basis, u, time.perf_counter() - t0, K.shape[0]


def hole_cells(n: int, mesh, pts):
    """The triangle of :func:`hole_mesh` (level n) containing every point, found from the
    mapping (skfem's element_finder takes minutes on the fine reference mesh)."""
    nr, nt = n, 2 * n
    g = 8.0 ** (1.0 / nr)
    r = np.hypot(pts[:, 0], pts[:, 1])
    th = np.arctan2(pts[:, 1], pts[:, 0])
    rout = np.where(th <= np.pi / 4, W / np.cos(th), W / np.sin(np.maximum(th, 1e-300)))
    sp = np.clip((r - A) / (rout - A), 0, 1)
    i0 = np.floor(np.log1p(sp * (g**nr - 1)) / np.log(g)).astype(int)
    j0 = np.floor(th / (np.pi / 2) * nt).astype(int)
    best = np.full(len(pts), -1)
    bestv = np.full(len(pts), -np.inf)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            i = np.clip(i0 + di, 0, nr - 1)
            j = np.clip(j0 + dj, 0, nt - 1)
            q = i * nt + j
            for t in (q, q + nr * nt):
                v = mesh.p[:, mesh.t[:, t]]
                lam = barycentric(v, pts)
                m = lam.min(axis=0)
                better = m > bestv
                best[better], bestv[better] = t[better], m[better]
    if (bestv < -1e-9).any():
        raise RuntimeError(f"{(bestv < -1e-9).sum()} points outside the hole mesh")
    return best


def barycentric(v, pts):
    x0, x1, x2 = v[:, 0], v[:, 1], v[:, 2]
    det = (x1[0] - x0[0]) * (x2[1] - x0[1]) - (x2[0] - x0[0]) * (x1[1] - x0[1])
    l1 = ((pts[:, 0] - x0[0]) * (x2[1] - x0[1]) - (x2[0] - x0[0]) * (pts[:, 1] - x0[1])) / det
    l2 = ((x1[0] - x0[0]) * (pts[:, 1] - x0[1]) - (pts[:, 0] - x0[0]) * (x1[1] - x0[1])) / det
    return np.stack([1 - l1 - l2, l1, l2])


def fe_eval(basis, u, pts, hole_level: int | None = None):
    """The FE displacement at points (P1 or P2 Lagrange on straight triangles), evaluated from
    barycentric coordinates (skfem's ``probes`` needs minutes and GBs at 10^4 points)."""
    mesh = basis.mesh
    if hole_level is not None:
        cells = hole_cells(hole_level, mesh, pts)
    else:
        cells = mesh.element_finder()(pts[:, 0], pts[:, 1])
    v = mesh.p[:, mesh.t[:, cells]]  # (2, 3, npts)
    x0, x1, x2 = v[:, 0], v[:, 1], v[:, 2]
    det = (x1[0] - x0[0]) * (x2[1] - x0[1]) - (x2[0] - x0[0]) * (x1[1] - x0[1])
    l1 = ((pts[:, 0] - x0[0]) * (x2[1] - x0[1]) - (x2[0] - x0[0]) * (pts[:, 1] - x0[1])) / det
    l2 = ((x1[0] - x0[0]) * (pts[:, 1] - x0[1]) - (pts[:, 0] - x0[0]) * (x1[1] - x0[1])) / det
    l0 = 1 - l1 - l2
    out = []
    for comp, b in basis.split(u):
        vals = comp[b.element_dofs[:, cells]]
        if vals.shape[0] == 3:
            phi = np.stack([l0, l1, l2])
        else:  # vertex functions, then the edges (0,1), (1,2), (0,2) of skfem's MeshTri
            phi = np.stack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1), 4 * l0 * l1, 4 * l1 * l2, 4 * l0 * l2])
        out.append((phi * vals).sum(axis=0))
    return np.stack(out, axis=1)


def sample_points(problem: str) -> np.ndarray:
    if problem == "tension":
        X, Y = np.meshgrid(np.linspace(0, 0.05, 51), np.linspace(0, 0.10, 101))
    elif problem == "cantilever":
        X, Y = np.meshgrid(np.linspace(0, L, 161), np.linspace(-D / 2, D / 2, 21))
    else:
        X, Y = np.meshgrid(np.linspace(0, W, 101), np.linspace(0, W, 101))
    pts = np.stack([X.ravel(), Y.ravel()], axis=1)
    if problem == "hole":
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) >= A * (1 + 1e-9)]
    # keep the points strictly inside the bounding box for probes
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return lo + (pts - lo) * (1 - 1e-9) + 1e-12


def hole_reference_path(work: Path) -> Path:
    return work / "hole_reference.npz"


def fe_worker(problem: str, elem: str, level: int, work: Path) -> dict:
    import resource

    clamp = "zero" if elem.endswith("-U0") else "tg"
    basis, u, secs, ndof = fe_solve(problem, elem[:2], level, clamp=clamp)
    # peak RSS of the solve (the error evaluation afterwards needs more; not counted)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    pts = sample_points(problem)
    uh = fe_eval(basis, u, pts, level if problem == "hole" else None)
    row = dict(problem=problem, method=f"skfem-{elem}", level=str(level), size=int(basis.mesh.p.shape[1]), dofs=int(ndof),
               compute_s=secs, tip_ratio=np.nan, scf=np.nan, peak_rss_mb=rss)
    if problem == "tension":
        ex = uniaxial(pts)
        row["error"] = float(np.max(np.linalg.norm(uh - ex, axis=1)) / np.max(np.linalg.norm(ex, axis=1)))
    elif problem == "cantilever":
        ex = tg(pts)
        row["error"] = float(np.linalg.norm(uh - ex) / np.linalg.norm(ex))
        end = np.stack([np.full(41, L * (1 - 1e-9)), np.linspace(-D / 2, D / 2, 41) * (1 - 1e-9)], axis=1)
        row["tip_ratio"] = float(fe_eval(basis, u, end)[:, 1].mean() / tg(end)[:, 1].mean())
    else:
        ref = np.load(hole_reference_path(work))
        ex = ref["u"]
        row["error"] = float(np.linalg.norm(uh - ex) / np.linalg.norm(ex))
        row["scf"] = float(fe_stress_yy(basis, u, np.array([[A * (1 + 1e-9), 1e-9]]))[0] / SIGMA)
    return row


def fe_stress_yy(basis, u, pts):
    """sigma_yy (plane stress) at points, from the gradient of the FE solution."""
    from skfem import Basis, ElementDG, ElementTriP0, ElementTriP1

    comps = basis.split(u)
    (ux, bx), (uy, by) = comps
    # project the gradient to a discontinuous field by evaluating at the containing cell
    dux = bx.interpolate(ux).grad
    duy = by.interpolate(uy).grad
    # exx, eyy at quadrature points, cell means
    exx = dux[0].mean(axis=1)
    eyy = duy[1].mean(axis=1)
    cells = basis.mesh.element_finder()(pts[:, 0], pts[:, 1])
    c = E / (1 - NU**2)
    return c * (eyy[cells] + NU * exx[cells])


def make_hole_reference(work: Path) -> dict:
    basis, u, secs, ndof = fe_solve("hole", "P2", HOLE_REF_LEVEL)
    pts = sample_points("hole")
    uh = fe_eval(basis, u, pts, HOLE_REF_LEVEL)
    np.savez(hole_reference_path(work), pts=pts, u=uh)
    ref_basis = basis
    # the particles of every mpscreep run are interpolated from this reference: pickle-free
    # storage of the solution on its mesh
    np.savez(work / "hole_reference_solution.npz", p=basis.mesh.p, t=basis.mesh.t, u=u)
    # Kirsch check of the FE model: exact tractions on the outer boundary
    lines = []
    for elem, lev in (("P2", 12), ("P2", 24), ("P2", 48)):
        b, uk, s, n = fe_solve("hole", elem, lev, kirsch_bc=True)
        ukh = fe_eval(b, uk, pts, lev)
        ex = kirsch_disp(pts[:, 0], pts[:, 1])
        # rigid-body freedom: u_x = 0 on x = 0, u_y = 0 on y = 0 hold for Kirsch too
        err = np.linalg.norm(ukh - ex) / np.linalg.norm(ex)
        scf = fe_stress_yy(b, uk, np.array([[A * (1 + 1e-9), 1e-9]]))[0] / SIGMA
        lines.append(f"P2 level {lev} ({n} DOFs), Kirsch tractions on x = W and y = W: rel. L2 error of U vs Kirsch {err:.3e}, "
                     f"sigma_yy(a, 0)/sigma {scf:.4f} (Kirsch 3; cell-mean stress of the first cell)")
    ex_fin = kirsch_disp(pts[:, 0], pts[:, 1])
    lines.append(f"reference (P2 level {HOLE_REF_LEVEL}, {ndof} DOFs, {secs:.1f} s): uniform traction on the finite plate; "
                 f"rel. L2 difference from Kirsch's infinite-plate field {np.linalg.norm(uh - ex_fin) / np.linalg.norm(ex_fin):.3e}, "
                 f"sigma_yy(a, 0)/sigma {fe_stress_yy(ref_basis, u, np.array([[A * (1 + 1e-9), 1e-9]]))[0] / SIGMA:.4f}")
    (work / "kirsch_check.txt").write_text("\n".join(lines) + "\n")
    return {"lines": lines}


def hole_reference_at(work: Path):
    from skfem import Basis, ElementTriP2, ElementVector, MeshTri

    d = np.load(work / "hole_reference_solution.npz")
    basis = Basis(MeshTri(d["p"], d["t"]), ElementVector(ElementTriP2()))
    u = d["u"]

    def ref(x):
        return fe_eval(basis, u, np.clip(x, 1e-12, None), HOLE_REF_LEVEL)

    return ref


# ---------------------------------------------------------------------------------------------
# Records


def sh(cmd: str) -> str:
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True, cwd=ROOT, timeout=60).stdout.strip()
    except Exception as e:  # noqa: BLE001
        return f"({cmd}: {e})"


def write_machine(out: Path):
    text = "\n".join([
        "# lscpu", sh("lscpu"), "", "# memory (free -m)", sh("free -m"), "", "# OS", sh("cat /etc/os-release"), sh("uname -a"), "",
        "# load average at the start (the machine is shared with other jobs)", sh("cat /proc/loadavg"),
    ])
    (out / "machine.txt").write_text(text + "\n")


def write_versions(out: Path):
    import h5py
    import matplotlib
    import scipy
    import skfem

    text = "\n".join([
        f"mpscreep: {sh(f'{BIN} --version')}",
        f"git commit: {sh('git rev-parse HEAD')} ({'dirty' if sh('git status --porcelain') else 'clean'})",
        f"rustc: {sh('rustc --version')}",
        f"cargo: {sh('cargo --version')}",
        f"python: {platform.python_version()}",
        f"numpy {np.__version__}, scipy {scipy.__version__}, scikit-fem {skfem.__version__}, h5py {h5py.__version__}, matplotlib {matplotlib.__version__}",
        "scipy sparse solver: SuperLU (scipy.sparse.linalg.spsolve, permc_spec=MMD_AT_PLUS_A, through skfem.solve)",
    ])
    (out / "versions.txt").write_text(text + "\n")


FIELDS = ["problem", "method", "level", "size", "dofs", "error", "tip_ratio", "scf", "compute_s", "factor_s", "wall_s", "peak_rss_mb", "status"]


def plot(rows: list[dict], out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    problems = ["tension", "cantilever", "hole"]
    titles = {"tension": "tension patch (max error of U)", "cantilever": "cantilever L/D = 8 (L2 error of U vs T&G)",
              "hole": "plate with hole (L2 error of U vs P2 reference)"}
    style = {"mps-paper": ("o-", "C0"), "mps-consistent": ("s-", "C1"), "mps-variational": ("^-", "C2"),
             "mps-lsmps": ("P-", "C7"), "mps-lsmps-conforming": ("X-", "C8"), "mps-variational-conforming": ("^-.", "C9"),
             "skfem-P1": ("v--", "C3"), "skfem-P2": ("D--", "C4"), "skfem-P1-U0": ("v:", "C5"), "skfem-P2-U0": ("D:", "C6")}
    for key, xlabel, name in (("compute_s", "solver time (s): mpscreep assemble+factor+solve, scikit-fem mesh+assemble+solve", "error_vs_time.png"),
                              ("wall_s", "process wall time (s)", "error_vs_wall.png")):
        fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
        for ax, pb in zip(axes, problems):
            for m, (ls, col) in style.items():
                r = [x for x in rows if x["problem"] == pb and x["method"] == m and x["status"] == "ok" and np.isfinite(x["error"])]
                if not r:
                    continue
                t = np.array([x[key] for x in r], float)
                e = np.maximum(np.array([x["error"] for x in r], float), 1e-16)
                ax.loglog(t, e, ls, color=col, label=m, ms=5)
            ax.set_title(titles[pb], fontsize=10)
            ax.set_xlabel(xlabel if pb == "cantilever" else key.replace("_", " "), fontsize=8)
            ax.set_ylabel("relative error")
            ax.grid(True, which="both", alpha=0.3)
        for ax in axes:
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--problems", default="tension,cantilever,hole")
    ap.add_argument("--plot-only", action="store_true", help="redraw the plots from the CSV of --out")
    ap.add_argument("--merge", action="store_true", help="keep the rows of other problems and methods in an existing CSV of --out")
    ap.add_argument("--methods", default=None,
                    help="comma-separated methods to run (mps-<label> of METHODS, skfem-P1, skfem-P2, ...; default all)")
    ap.add_argument("--fe-worker", nargs=4, metavar=("PROBLEM", "ELEM", "LEVEL", "WORK"), help=argparse.SUPPRESS)
    ap.add_argument("--hole-reference", metavar="WORK", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.fe_worker:
        pb, el, lev, work = args.fe_worker
        print(json.dumps(fe_worker(pb, el, int(lev), Path(work))))
        return
    if args.hole_reference:
        print(json.dumps(make_hole_reference(Path(args.hole_reference))))
        return

    out = args.out or ROOT / "docs" / "benchmarks" / dt.date.today().isoformat()
    if args.plot_only:
        with open(out / "accuracy_vs_time.csv") as f:
            rows = list(csv.DictReader(f))
        for r in rows:
            for k in ("error", "compute_s", "wall_s"):
                r[k] = float(r[k]) if r[k] else np.nan
        plot(rows, out)
        return
    if not BIN.exists():
        sys.exit(f"{BIN} not found: run `cargo build --release` first")
    out.mkdir(parents=True, exist_ok=True)
    write_machine(out)
    write_versions(out)
    problems = args.problems.split(",")
    methods = set(args.methods.split(",")) if args.methods else None

    def wanted(method: str) -> bool:
        return methods is None or method in methods

    cut = 2 if args.quick else None
    rows: list[dict] = []
    t_start = time.time()
    csv_path = out / "accuracy_vs_time.csv"
    if args.merge and csv_path.exists():
        with open(csv_path) as f:
            for r in csv.DictReader(f):
                if r["problem"] not in problems or not wanted(r["method"]):
                    for k in ("error", "tip_ratio", "scf", "compute_s", "factor_s", "wall_s", "peak_rss_mb"):
                        r[k] = float(r[k]) if r.get(k) not in (None, "") else np.nan
                    rows.append(r)
    with tempfile.TemporaryDirectory(prefix="mpscreep-avt-") as tmp:
        work = Path(tmp)
        ref = None
        if "hole" in problems:
            t = time.time()
            res, wall, rss = timed([sys.executable, __file__, "--hole-reference", str(work)])
            if res.returncode != 0:
                sys.exit(f"hole reference failed:\n{res.stderr}")
            print(f"hole reference: {wall:.1f} s, {rss / 1024:.0f} MB", flush=True)
            for line in json.loads(res.stdout)["lines"]:
                print("  " + line, flush=True)
            (out / "kirsch_check.txt").write_text((work / "kirsch_check.txt").read_text())
            ref = hole_reference_at(work)
        for pb in problems:
            for label, scheme, layers in METHODS:
                if not wanted(f"mps-{label}"):
                    continue
                for sp in MPS_LEVELS[pb][:cut]:
                    r = run_mps(pb, label, scheme, layers, sp, work, ref)
                    rows.append(r)
                    print(f"{pb:10s} mps-{label:22s} {r['level']:>9s} N={r['size']:7d} err={r['error']:.3e} "
                          f"compute={r['compute_s']:.3f}s wall={r['wall_s']:.2f}s rss={r['peak_rss_mb']:.0f}MB {r['status']}", flush=True)
            for el in ("P1", "P2") + (("P1-U0", "P2-U0") if pb == "cantilever" else ()):
                if not wanted(f"skfem-{el}"):
                    continue
                for lev in FE_LEVELS[pb][el[:2]][:cut]:
                    res, wall, rss = timed([sys.executable, __file__, "--fe-worker", pb, el, str(lev), str(work)])
                    if res.returncode == 0:
                        r = json.loads(res.stdout.strip().splitlines()[-1])
                        r.update(wall_s=wall, status="ok")
                    else:
                        r = dict(problem=pb, method=f"skfem-{el}", level=str(lev), status=f"exit {res.returncode}: {res.stderr.strip()[-200:]}",
                                 wall_s=wall, peak_rss_mb=rss / 1024, error=np.nan)
                    rows.append(r)
                    print(f"{pb:10s} skfem-{el:11s} {r['level']:>9s} dofs={r.get('dofs', 0):7d} err={r.get('error', np.nan):.3e} "
                          f"compute={r.get('compute_s', np.nan):.3f}s wall={wall:.2f}s rss={rss / 1024:.0f}MB {r['status']}", flush=True)
            with open(csv_path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
                w.writeheader()
                for r in rows:
                    w.writerow({k: r.get(k, "") for k in FIELDS})
    plot(rows, out)
    print(f"done in {time.time() - t_start:.0f} s: {csv_path}, {out / 'error_vs_time.png'}", flush=True)


if __name__ == "__main__":
    main()
