#!/usr/bin/env python3
"""Run time against time-integration error on the paper's creep plate (issue 6, item 3).

`configs/creep_plate_650C.yaml` (1 mm, 1000 h) is run with each integrator and tolerance of
CASES, for the `consistent` and the `variational` scheme. The error of a run is the largest
relative difference, over the output times 1, 10, 100 and 1000 h, of five history columns
(mean axial total, creep and elastic strain, largest von Mises stress, largest equivalent
creep strain) against a reference run of the same scheme with `heun` at tolerance 1e-7 and
`max_step` 2 h (the time-integration error only: the spatial discretisation is the same).

Writes `<out>/plate_time.csv` and `<out>/plate_time.md` (default out:
`docs/benchmarks/<today>/plate_time/`), with the machine's load average next to every run.

    .venv/bin/python scripts/plate_time_study.py [--out DIR] [--binary PATH] [--schemes a,b]
"""
import argparse
import csv
import datetime
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENE = ROOT / "configs" / "creep_plate_650C.yaml"
COLUMNS = [
    "strain_total_axial_mean",
    "strain_creep_axial_mean",
    "strain_elastic_axial_mean",
    "stress_von_mises_max",
    "strain_creep_eq_max",
]
TIMES = [1.0, 10.0, 100.0, 1000.0]
# (label, overrides)
CASES = [
    ("exponential 1e-4 (default)", []),
    ("exponential 1e-3", ["time.tolerance=1e-3"]),
    ("exponential 1e-2", ["time.tolerance=1e-2"]),
    ("heun 1e-4", ["time.integrator=heun"]),
    ("heun 1e-3", ["time.integrator=heun", "time.tolerance=1e-3"]),
    ("heun 1e-2", ["time.integrator=heun", "time.tolerance=1e-2"]),
]
REFERENCE = ["time.integrator=heun", "time.tolerance=1e-7", "time.max_step=2"]


def run(binary, scheme, overrides, workdir):
    out = pathlib.Path(tempfile.mkdtemp(dir=workdir))
    args = [str(binary), "run", str(SCENE), "--out", str(out), "--set", f"kernel.scheme={scheme}", "--set", "output.fields=[]"]
    for o in overrides:
        args += ["--set", o]
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    p = subprocess.run(args, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}):\n{p.stderr}")
    creep = next((l for l in p.stderr.splitlines() + p.stdout.splitlines() if l.startswith("creep:")), "")
    with open(out / "history.csv") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {"wall": wall, "load": load, "creep": creep, "head": head, "data": data, "steps": len(data) - 1}


def at(res, column, t):
    i = res["head"].index(column)
    return np.interp(t, res["data"][:, 0], res["data"][:, i])


def solves(creep_line):
    for part in creep_line.split(","):
        part = part.strip()
        if part.endswith("solves"):
            return int(part.split()[0])
    return -1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "docs" / "benchmarks" / datetime.date.today().isoformat() / "plate_time")
    ap.add_argument("--binary", type=pathlib.Path, default=ROOT / "target" / "release" / "mpscreep")
    ap.add_argument("--schemes", default="consistent,variational")
    a = ap.parse_args()
    if not a.binary.exists():
        sys.exit(f"{a.binary}: not found (cargo build --release)")
    a.out.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for scheme in a.schemes.split(","):
            ref = run(a.binary, scheme, REFERENCE, work)
            print(f"{scheme} reference: {ref['steps']} steps, {ref['wall']:.1f} s", flush=True)
            for label, overrides in CASES:
                r = run(a.binary, scheme, overrides, work)
                errs = {c: max(abs(at(r, c, t) / at(ref, c, t) - 1.0) for t in TIMES) for c in COLUMNS}
                row = {"scheme": scheme, "case": label, "wall_s": round(r["wall"], 3), "steps": r["steps"], "solves": solves(r["creep"]), "load1": round(r["load"], 2)}
                row.update({f"err_{c}": f"{errs[c]:.3e}" for c in COLUMNS})
                row["err_max"] = f"{max(errs.values()):.3e}"
                rows.append(row)
                print(f"{scheme:12s} {label:28s} {r['wall']:6.2f} s {r['steps']:5d} steps  max error {max(errs.values()):.2e}  (load {r['load']:.2f})", flush=True)
    with open(a.out / "plate_time.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(a.out / "plate_time.md", "w") as f:
        f.write(f"Paper's plate, 1 mm, 1000 h; {datetime.datetime.now().isoformat(timespec='seconds')}; `uname -a`: {' '.join(os.uname())}\n\n")
        f.write("| scheme | integrator, tolerance | wall (s) | steps | solves | max error | elongation error | load |\n|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['scheme']} | {r['case']} | {r['wall_s']:.2f} | {r['steps']} | {r['solves']} | {r['err_max']} | {r['err_strain_total_axial_mean']} | {r['load1']} |\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
