#!/usr/bin/env python3
"""Creep and relaxation curves of an mpscreep run, with the reference curve overlaid.

Plots the history series of a creep run (creep.h5 /history, one row per accepted step): the
mean axial stress (top), and the mean axial total, elastic and creep strains (bottom) against
time, and overlays the uniaxial reference computed from the scene (never from the results):

  constant load   a step load then holds at constant load on a uniform-stress scene: the
                  closed-form creep curve of the scene's law at the scene's traction
                  (Blackburn: C1 (1 - exp(-r1 t)) + C2 (1 - exp(-r2 t)) + edot_m t)
  relaxation      a step load then one displacement-controlled hold on a uniform-stress
                  scene: the uniaxial relaxation ODE of the scene's law and hardening rule
                  from the traction, with material.E (scipy Radau, rtol 1e-10)
  otherwise       no reference; the reason is printed and shown in the legend

A uniform-stress scene: plane stress, a rectangle, one uniform normal traction on a side,
symmetry planes on the opposite side and on one adjacent side, no other condition.
--reference nominal also draws the uniaxial curve at the nominal traction for a scene that is
not uniform (a clamped plate), to show the difference.

It prints, at every output time, the simulated and reference values (the mean axial creep
strain for a creep reference, the mean axial stress for a relaxation reference) and their
relative difference (simulated - reference) / |reference|.
"""

from __future__ import annotations

import sys

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

from mpspost.cli import ArgumentParser, main_wrapper
from mpspost.errors import Failure, InputError
from mpspost.run import Run, output_path

EXAMPLE = """\
examples:
  mpscreep run configs/creep_plate_650C_symmetric.yaml --out runs/sym
  python scripts/plot_history.py runs/sym -o sym.png --logx
  python scripts/plot_history.py runs/relaxation_600C --max-rel-diff 5e-3
  python scripts/plot_history.py runs/creep_plate_650C --reference nominal

exit codes: 0 done; 1 unreadable data, the PNG cannot be written, or a relative difference
above --max-rel-diff; 2 bad input (no such directory, not a run directory, an elastic run, a
foreign or unfinished file, a bad option)
"""

SERIES = {
    "stress": "stress_axial_mean",
    "total": "strain_total_axial_mean",
    "elastic": "strain_elastic_axial_mean",
    "creep": "strain_creep_axial_mean",
}


def parse_args(argv):
    """The command line."""
    p = ArgumentParser(prog="plot_history.py", description=__doc__, epilog=EXAMPLE)
    p.add_argument("run_dir", metavar="RUN_DIR", help="a creep run directory (mpscreep run --out DIR)")
    p.add_argument("-o", "--output", metavar="OUT.png",
                   help="the PNG to write (default: RUN_DIR/history.png)")
    p.add_argument("--reference", choices=("auto", "nominal", "none"), default="auto",
                   help="the reference to overlay (default auto: only for a uniform-stress scene)")
    p.add_argument("--source", choices=("h5", "csv"), default="h5",
                   help="read the history from creep.h5 (default) or history.csv")
    p.add_argument("--logx", action="store_true", help="logarithmic time axis (t = 0 left out)")
    p.add_argument("--dpi", type=int, default=120, help="resolution of the PNG (default 120)")
    p.add_argument("--max-rel-diff", type=float, metavar="TOL",
                   help="exit 1 when |relative difference| exceeds TOL at an output time")
    return p.parse_args(argv)


def values_at(series_time, values, at):
    """Series values at the times `at`: the history row at that time when there is one (the
    march lands exactly on every output time), else linear interpolation.
    Returns (values, interpolated mask)."""
    out = np.empty(len(at))
    interp = np.zeros(len(at), dtype=bool)
    for i, t in enumerate(at):
        hit = np.nonzero(np.isclose(series_time, t, rtol=1e-12, atol=1e-12))[0]
        if len(hit):
            out[i] = values[hit[-1]]
        else:
            out[i] = np.interp(t, series_time, values)
            interp[i] = True
    return out, interp


def compare(ref, hist, out_times):
    """The table at the output times: (series name, rows of (t, simulated, reference or
    nan, relative difference or nan, interpolated?), max |relative difference|)."""
    key = "stress" if ref is not None and ref.kind == "relaxation" else "creep"
    t = hist["time"]
    sim, interp = values_at(t, hist[SERIES[key]], out_times)
    refv = ref.evaluate(out_times)[key] if ref is not None else np.full(len(out_times), np.nan)
    rows, worst = [], 0.0
    for i, tt in enumerate(out_times):
        r = refv[i]
        rel = (sim[i] - r) / abs(r) if np.isfinite(r) and r != 0.0 else np.nan
        if np.isfinite(rel):
            worst = max(worst, abs(rel))
        rows.append((tt, sim[i], r, rel, interp[i]))
    return SERIES[key], rows, (worst if ref is not None else np.nan)


def main(argv=None):
    """Reads the run, prints the comparison, writes the PNG."""
    args = parse_args(argv)
    run = Run(args.run_dir)
    run.require_creep("plot_history.py")
    out_png = output_path(args.output or str(run.path / "history.png"), ".png", [run])
    hist = run.history(args.source)
    missing = [s for s in SERIES.values() if s not in hist]
    if missing:
        raise InputError(f"{run.path}: the history has no series {', '.join(missing)}")
    if len(hist["time"]) == 0:
        raise InputError(f"{run.path}: the history is empty")
    out_times = run.times()
    out_times = out_times[out_times <= hist["time"][-1] * (1 + 1e-12)]
    scene = run.scene

    from mpspost.reference import scene_reference

    ref, why = None, "--reference none"
    if args.reference != "none":
        sref = scene_reference(scene, nominal=args.reference == "nominal")
        ref, why = (sref, "") if sref.kind is not None else (None, sref.reason)
    note = f"reference: {ref.label}; law {ref.law.describe()}" if ref else f"reference: none ({why})"
    if args.max_rel_diff is not None and ref is None:
        raise InputError(f"{run.path}: --max-rel-diff needs a reference, and there is none ({why})")

    title = scene.get("title") or str(run.path)
    mat = scene.get("material") or {}
    creep = mat.get("creep") or {}
    print(f"run: {run.path}")
    print(f"scene: {title}")
    print(f"material: E = {mat.get('E')} MPa, T = {mat.get('temperature')} °C, creep law "
          f"{creep.get('law')}, hardening {creep.get('hardening')}, alpha {creep.get('alpha')}")
    print(note)
    series, rows, worst = compare(ref, hist, out_times)
    print(f"compared: {series} at the output times")
    print(f"{'time_h':>12} {'simulated':>18} {'reference':>18} {'rel_diff':>12}")
    for tt, s, r, rel, interp in rows:
        rs = f"{r:18.10g}" if np.isfinite(r) else f"{'-':>18}"
        ds = f"{rel:12.4e}" if np.isfinite(rel) else f"{'-':>12}"
        print(f"{tt:12.6g} {s:18.10g} {rs} {ds}" + ("  (interpolated)" if interp else ""))
    if ref is not None:
        print(f"max |rel_diff| at the output times: {worst:.4e}")

    plot(args, hist, out_times, ref, note, title, out_png)
    print(f"wrote {out_png}")
    if args.max_rel_diff is not None and worst > args.max_rel_diff:
        raise Failure(f"max |rel_diff| {worst:.4e} exceeds --max-rel-diff {args.max_rel_diff:g}")
    return 0


def plot(args, hist, out_times, ref, note, title, out_png):
    """Draws the two panels and writes the PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = hist["time"]
    keep = t > 0 if args.logx else np.ones(len(t), dtype=bool)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 7.5), constrained_layout=True)
    colors = {"total": "tab:blue", "elastic": "tab:green", "creep": "tab:red"}
    ax1.plot(t[keep], hist[SERIES["stress"]][keep], color="tab:purple", lw=1.8, label="simulated")
    for k in ("total", "elastic", "creep"):
        ax2.plot(t[keep], hist[SERIES[k]][keep], color=colors[k], lw=1.8, label=f"{k} (simulated)")
    if ref is not None:
        tmax = float(t[-1])
        if args.logx:
            tpos = t[t > 0]
            grid = np.geomspace(float(tpos[0]) if len(tpos) else tmax * 1e-6, tmax, 120)
        else:
            grid = np.linspace(0.0, tmax, 120)
        ev = ref.evaluate(grid)
        ax1.plot(grid, ev["stress"], "k--", lw=1.2, label=f"reference: {ref.label}")
        for k in ("total", "elastic", "creep"):
            ax2.plot(grid, ev[k], "k--", lw=1.0, alpha=0.8, label="reference" if k == "total" else None)
    else:
        ax1.plot([], [], " ", label=note)
    ot = out_times[out_times > 0] if args.logx else out_times
    if len(ot):
        ax1.plot(ot, values_at(t, hist[SERIES["stress"]], ot)[0], "o", color="tab:purple", ms=4,
                 label="output times")
        for k in ("total", "elastic", "creep"):
            ax2.plot(ot, values_at(t, hist[SERIES[k]], ot)[0], "o", color=colors[k], ms=4)
    if args.logx:
        ax2.set_xscale("log")
    # A stress constant to round-off would be drawn as noise around an offset: show ±2 %.
    sv = hist[SERIES["stress"]][keep]
    if len(sv) and np.max(np.abs(sv)) > 0 and np.ptp(sv) <= 1e-3 * np.max(np.abs(sv)):
        mid = float(np.mean(sv))
        ax1.set_ylim(mid - 0.02 * abs(mid), mid + 0.02 * abs(mid))
        ax1.ticklabel_format(axis="y", useOffset=False)
    ax1.set_ylabel("mean axial stress (MPa)")
    ax2.set_ylabel("mean axial strain (m/m)")
    ax2.set_xlabel("time (h)")
    ax1.set_title(title, fontsize=10)
    for ax in (ax1, ax2):
        ax.legend(fontsize=8, loc="best")
        ax.grid(True, which="both", alpha=0.3)
    ax2.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    try:
        fig.savefig(out_png, dpi=args.dpi)
    except OSError as e:
        raise Failure(f"{out_png}: cannot write: {e.strerror or e}") from None
    finally:
        plt.close(fig)


if __name__ == "__main__":
    sys.exit(main_wrapper(main, "plot_history.py"))
