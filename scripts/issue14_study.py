#!/usr/bin/env python3
"""Issue 14, item 3: the integrators on a scene against a tight reference.

Each case of CASES runs `SCENE` (default: the paper's plate, configs/creep_plate_650C.yaml)
with `--set` overrides; the error of a run is the largest relative difference, over the
output times, of five history columns (mean axial total, creep and elastic strain, largest
von Mises stress, largest equivalent creep strain) against the reference run (`heun` at
tolerance 1e-7 with steps of at most 2 h: the time-integration error only). Prints one
Markdown row a case and appends it to OUT (a CSV), with wall time, steps, solves, rejections
and the load average.

    python3 scripts/issue14_study.py SCENE OUT.csv [--set k=v ...] [--cases a,b,...]
"""
import argparse
import csv
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
COLUMNS = ["strain_total_axial_mean", "strain_creep_axial_mean", "strain_elastic_axial_mean", "stress_von_mises_max", "strain_creep_eq_max"]
CASES = {
    "reference": ["time.integrator=heun", "time.tolerance=1e-7", "time.max_step=2"],
    "exponential": ["time.integrator=exponential"],
    "heun": ["time.integrator=heun"],
    "heun-1e-3": ["time.integrator=heun", "time.tolerance=1e-3"],
    "implicit": ["time.integrator=implicit"],
    "trbdf2": ["time.integrator=trbdf2"],
    "trbdf2-1e-3": ["time.integrator=trbdf2", "time.tolerance=1e-3"],
    "trbdf2-it1e-8": ["time.integrator=trbdf2", "time.iteration_tolerance=1e-8"],
    "sdirk2": ["time.integrator=sdirk2"],
}


def run(binary, scene, overrides, work):
    out = pathlib.Path(tempfile.mkdtemp(dir=work))
    args = [str(binary), "run", str(scene), "--out", str(out), "--set", "output.fields=[]"]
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
    head, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
    return {"wall": wall, "load": load, "creep": creep, "head": head, "data": data}


def at(res, column, t):
    i = res["head"].index(column)
    rows = [r for r in res["data"] if r[0] == t]
    return rows[-1][i]


def field(creep, word):
    import re

    m = re.search(r"(\d+) " + word, creep)
    return m.group(1) if m else "?"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", type=pathlib.Path)
    ap.add_argument("out", type=pathlib.Path)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--binary", type=pathlib.Path, default=ROOT / "target" / "release" / "mpscreep")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as work:
        ref = run(a.binary, a.scene, a.set + CASES["reference"], work)
        times = sorted({r[0] for r in ref["data"] if r[0] > 0} & {1.0, 10.0, 100.0, 1000.0})
        new = not a.out.exists()
        with open(a.out, "a", newline="") as f:
            w = csv.writer(f)
            if new:
                w.writerow(["scene", "sets", "case", "wall_s", "load1", "steps", "rejected", "solves", "max_rel_error", "creep_line"])
            for case in a.cases.split(","):
                r = ref if case == "reference" else run(a.binary, a.scene, a.set + CASES[case], work)
                err = max(abs(at(r, c, t) / at(ref, c, t) - 1.0) for c in COLUMNS for t in times)
                row = [a.scene.name, " ".join(a.set), case, f"{r['wall']:.2f}", f"{r['load']:.1f}", field(r["creep"], "accepted steps"),
                       field(r["creep"], "rejected"), field(r["creep"], "solves"), f"{err:.2e}", r["creep"]]
                w.writerow(row)
                f.flush()
                print("| " + " | ".join(row[:9]) + " |", flush=True)


if __name__ == "__main__":
    main()
