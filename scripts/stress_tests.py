#!/usr/bin/env python3
"""Numerical stress tests (issue 6, item 4) through the release binary.

Every case runs ``target/release/mpscreep run`` on a scene with ``--set`` overrides and records
whether the program gave a correct answer (checked against a closed form or an independent
reference, with the bound given in the table) or stopped with a diagnosis (exit code and the
first line of the message). A case that exits 0 with a result outside its bound is flagged
``WRONG`` (silently wrong output): the thing these tests look for.

Cases:
- ``nu``: tension patch and cantilever in plane strain, nu = 0.3 ... 0.499, every scheme
  (exact plane-strain constants E' = E/(1-nu^2), nu' = nu/(1-nu));
- ``jitter``: tension patch and cantilever, particles.jitter 0 ... 0.3;
- ``radius``: kernel.radius 2.1 ... 3.1;
- ``spacing``: tension patch with 2 ... 200 particles across the width (two decades);
- ``steps``: the relaxation of configs/relaxation_600C.yaml (uniform stress, 5 mm) with fixed
  steps of 1 ... 1000 h per integrator, and automatic steps with max_step 1e4 h; reference: the
  Dormand-Prince solution of docs/verification.md C2 (79.6992 MPa at 10 h, 46.3088 at 1000 h);
- ``hold``: configs/creep_plate_650C_symmetric.yaml (uniform stress) held 1e5 h at 5 mm with
  each integrator; reference at 1e4 h: the closed form of the law, 4.250672e-2 (C1); at 1e5 h
  the integrators are compared with each other;
- ``cycles``: configs/creep_fatigue_hold.yaml at 5 mm with 1000 cycles (101 200 h); checked:
  exit 0, finite history, the first hold's end equal to that of the 20-cycle run.

Usage: ``.venv/bin/python scripts/stress_tests.py [--out DIR] [--only nu,jitter,...]``
(default DIR docs/benchmarks/<today>; writes stress_tests.csv).
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "mpscreep"
E, SIGMA = 200000.0, 100.0
L, D, P = 0.8, 0.1, 0.1


def run(scene: str, sets: list[str], out: Path, until: str | None = None, timeout: float = 900):
    cmd = [str(BIN), "run", scene, "--out", str(out), "--quiet", "--force", "--threads", "1"]
    if until:
        cmd += ["--until", until]
    for s in sets:
        cmd += ["--set", s]
    t = time.time()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return r.returncode, (r.stderr.strip().splitlines() or [""])[0][:300], time.time() - t
    except subprocess.TimeoutExpired:
        return -1, f"timeout after {timeout} s", time.time() - t


def body_u(out: Path):
    import h5py

    with h5py.File(out / "particles.h5") as f:
        kind, pos = f["particles/kind"][:], f["particles/position"][:]
    with h5py.File(out / "preload.h5") as f:
        u = f["fields/U"][:]
    b = kind == 0
    return pos[b], u[b]


def history(out: Path):
    import csv as _csv

    with open(out / "history.csv") as f:
        rows = list(_csv.reader(f))
    head = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return head, data


def plane_strain(nu):
    return E / (1 - nu * nu), nu / (1 - nu)


def tension_err(out, nu, plane):
    x, u = body_u(out)
    e, n = plane_strain(nu) if plane == "strain" else (E, nu)
    ex = np.stack([-n * SIGMA * x[:, 0] / e, SIGMA * x[:, 1] / e], axis=1)
    return float(np.max(np.linalg.norm(u - ex, axis=1)) / np.max(np.linalg.norm(ex, axis=1)))


def cantilever_err(out, nu, plane):
    x, u = body_u(out)
    e, n = plane_strain(nu) if plane == "strain" else (E, nu)
    p, i = -P, D**3 / 12
    X, Y = x[:, 0], x[:, 1]
    ux = -p * Y / (6 * e * i) * ((6 * L - 3 * X) * X + (2 + n) * (Y * Y - D * D / 4))
    uy = p / (6 * e * i) * (3 * n * Y * Y * (L - X) + (4 + 5 * n) * D * D * X / 4 + (3 * L - X) * X * X)
    ex = np.stack([ux, uy], axis=1)
    return float(np.linalg.norm(u - ex) / np.linalg.norm(ex))


ROWS: list[dict] = []


def record(group, case, rc, msg, secs, value=None, bound=None, note=""):
    if rc != 0:
        verdict = "stopped (diagnosis)" if rc in (1, 2) and msg else f"FAILED (exit {rc})"
    elif value is None or not np.isfinite(value):
        verdict = "WRONG (no finite result)"
    elif bound is None:
        verdict = "ran (see note)"
    else:
        verdict = "correct" if value <= bound else "WRONG"
    row = dict(group=group, case=case, exit=rc, verdict=verdict, value="" if value is None else f"{value:.4g}",
               bound="" if bound is None else f"{bound:.3g}", seconds=f"{secs:.2f}", message=msg if rc else "", note=note)
    ROWS.append(row)
    print(f"{group:8s} {case:55s} exit={rc} {verdict:22s} value={row['value']:>10s} bound={row['bound']:>8s} {secs:6.1f}s {msg if rc else ''} {note}", flush=True)


def elastic_cases(work: Path, only):
    tens, cant = str(ROOT / "configs/tension.yaml"), str(ROOT / "configs/cantilever.yaml")
    # regression bounds: consistent is exact on the patch; the others are first order
    patch_bound = {"consistent": 1e-8, "paper": 0.1, "variational": 0.1}
    cant_bound = {"consistent": 0.1, "paper": 1.0, "variational": 0.1}
    k = 0
    for scheme in ("paper", "consistent", "variational"):
        if "nu" in only:
            for nu in (0.3, 0.45, 0.49, 0.499):
                for pb, scene, err, bound, sp in (("tension", tens, tension_err, patch_bound, 0.0025), ("cantilever", cant, cantilever_err, cant_bound, 0.005)):
                    k += 1
                    out = work / f"e{k}"
                    rc, msg, s = run(scene, [f"kernel.scheme={scheme}", "material.plane=strain", f"material.nu={nu}", f"particles.spacing={sp}"], out, "preload")
                    v = err(out, nu, "strain") if rc == 0 else None
                    record("nu", f"{pb} {scheme} plane strain nu={nu}", rc, msg, s, v, bound[scheme])
        if "jitter" in only:
            for j in (0.0, 0.05, 0.1, 0.2, 0.3):
                for pb, scene, err, bound, sp in (("tension", tens, tension_err, patch_bound, 0.0025), ("cantilever", cant, cantilever_err, cant_bound, 0.005)):
                    k += 1
                    out = work / f"e{k}"
                    rc, msg, s = run(scene, [f"kernel.scheme={scheme}", f"particles.jitter={j}", f"particles.spacing={sp}"], out, "preload")
                    v = err(out, 0.3, "stress") if rc == 0 else None
                    b = bound[scheme] if not (scheme == "consistent" and pb == "tension") else 1e-8
                    record("jitter", f"{pb} {scheme} jitter={j}", rc, msg, s, v, b)
        if "radius" in only:
            for re in (2.1, 2.5, 3.1):
                for pb, scene, err, bound, sp in (("tension", tens, tension_err, patch_bound, 0.0025), ("cantilever", cant, cantilever_err, cant_bound, 0.005)):
                    k += 1
                    out = work / f"e{k}"
                    rc, msg, s = run(scene, [f"kernel.scheme={scheme}", f"kernel.radius={re}", f"particles.spacing={sp}"], out, "preload")
                    v = err(out, 0.3, "stress") if rc == 0 else None
                    record("radius", f"{pb} {scheme} radius={re}", rc, msg, s, v, bound[scheme])
        if "spacing" in only:
            for n in (2, 3, 5, 10, 20, 50, 100, 200):
                if scheme != "variational" and n > 100:
                    continue
                k += 1
                out = work / f"e{k}"
                rc, msg, s = run(tens, [f"kernel.scheme={scheme}", f"particles.spacing={0.05 / n}"], out, "preload")
                v = tension_err(out, 0.3, "stress") if rc == 0 else None
                record("spacing", f"tension {scheme} {n} across (spacing {0.05 / n:.3g} m)", rc, msg, s, v, patch_bound[scheme])


def creep_cases(work: Path, only):
    relax = str(ROOT / "configs/relaxation_600C.yaml")
    k = 0
    if "steps" in only:
        ref = {10.0: 79.6992, 1000.0: 46.3088}
        for integ in ("euler", "exponential", "implicit"):
            for step in (1.0, 10.0, 40.0, 100.0, 250.0, 1000.0):
                k += 1
                out = work / f"c{k}"
                rc, msg, s = run(relax, ["particles.spacing=0.005", f"time.integrator={integ}", "time.fixed_step=true", f"time.max_step={step}",
                                         f"time.first_step={step}", "output.times=[1000]"], out)
                v = None
                if rc == 0:
                    head, h = history(out)
                    sig = h[:, head.index("stress_axial_mean")]
                    t = h[:, 0]
                    v = abs(abs(sig[np.argmin(np.abs(t - 1000))]) - ref[1000.0]) / ref[1000.0]
                record("steps", f"relaxation {integ} fixed step {step:g} h", rc, msg, s, v, 0.05, "value: rel. error of the stress at 1000 h")
            k += 1
            out = work / f"c{k}"
            rc, msg, s = run(relax, ["particles.spacing=0.005", f"time.integrator={integ}", "time.max_step=10000"], out)
            v = None
            if rc == 0:
                head, h = history(out)
                sig, t = h[:, head.index("stress_axial_mean")], h[:, 0]
                v = max(abs(abs(sig[np.argmin(np.abs(t - tt))]) - r) / r for tt, r in ref.items())
            record("steps", f"relaxation {integ} automatic, max_step 1e4 h", rc, msg, s, v, 0.005, "value: max rel. error at 10 h and 1000 h")
    if "hold" in only:
        sym = str(ROOT / "configs/creep_plate_650C_symmetric.yaml")
        finals = {}
        for integ in ("euler", "exponential", "implicit"):
            k += 1
            out = work / f"c{k}"
            rc, msg, s = run(sym, ["particles.spacing=0.005", f"time.integrator={integ}", "loading.1.hold.duration=100000", "time.max_step=10000",
                                   "output.times=[10000, 100000]"], out, timeout=1800)
            v = None
            note = ""
            if rc == 0:
                head, h = history(out)
                ec, t = h[:, head.index("strain_creep_axial_mean")], h[:, 0]
                e4 = abs(ec[np.argmin(np.abs(t - 1e4))])
                finals[integ] = abs(ec[-1])
                v = abs(e4 - 4.250672e-2) / 4.250672e-2
                note = f"creep strain at 1e4 h {e4:.6e}, at 1e5 h {abs(ec[-1]):.6e}, {len(t) - 1} rows"
            record("hold", f"1e5 h hold, symmetric plate, {integ}", rc, msg, s, v, 5e-3, note)
        if len(finals) > 1:
            vals = np.array(list(finals.values()))
            spread = (vals.max() - vals.min()) / vals.mean()
            record("hold", "1e5 h: spread of the creep strain between integrators", 0, "", 0.0, spread, 5e-3, ", ".join(f"{k} {v:.6e}" for k, v in finals.items()))
    if "cycles" in only:
        fat = str(ROOT / "configs/creep_fatigue_hold.yaml")
        k += 1
        out20 = work / f"c{k}"
        rc20, msg20, s20 = run(fat, ["particles.spacing=0.005"], out20)
        k += 1
        out = work / f"c{k}"
        # The default checkpoints (every 100 steps and at every segment end: ~2 000 of them);
        # with history chunks each stays small (restart/history-A-B.h5, pipeline::creep::CHUNK_ROWS).
        rc, msg, s = run(fat, ["particles.spacing=0.005", "loading.1.cycles.count=1000", "output.times=[100.1, 1012.1]"], out, timeout=1800)
        v, note = None, ""
        if rc == 0 and rc20 == 0:
            head, h = history(out)
            head20, h20 = history(out20)
            i = head.index("stress_axial_mean")
            first = h[np.argmin(np.abs(h[:, 0] - 100.1)), i]
            first20 = h20[np.argmin(np.abs(h20[:, 0] - 100.1)), i]
            finite = np.isfinite(h).all()
            v = abs(first - first20) / abs(first20) + (0 if finite else np.inf)
            # stress at the end of each relaxation hold: times 101.2 k + 100.1
            ends = [h[np.argmin(np.abs(h[:, 0] - (101.2 * c + 100.1))), i] for c in (0, 9, 99, 999)]
            note = (f"{len(h) - 1} history rows, end {h[-1, 0]:.1f} h; stress at the end of holds 1/10/100/1000: "
                    + ", ".join(f"{abs(e):.3f}" for e in ends) + " MPa")
        record("cycles", "1000 creep-fatigue cycles (101 200 h), 5 mm", rc, msg or msg20, s, v, 1e-12, note)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks" / dt.date.today().isoformat())
    ap.add_argument("--only", default="nu,jitter,radius,spacing,steps,hold,cycles")
    args = ap.parse_args()
    only = set(args.only.split(","))
    if not BIN.exists():
        sys.exit(f"{BIN} not found: cargo build --release")
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="mpscreep-stress-") as tmp:
        work = Path(tmp)
        elastic_cases(work, only)
        creep_cases(work, only)
    path = args.out / ("stress_tests.csv" if args.only == ap.get_default("only") else f"stress_tests_{args.only.replace(',', '_')}.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(ROWS[0].keys()))
        w.writeheader()
        w.writerows(ROWS)
    wrong = [r for r in ROWS if r["verdict"].startswith("WRONG")]
    print(f"done in {time.time() - t0:.0f} s: {len(ROWS)} cases, {len(wrong)} WRONG; {path}")


if __name__ == "__main__":
    main()
