#!/usr/bin/env python3
"""The gather job of an mpscreep parameter study (`mpscreep sweep SWEEP.yaml --emit DIR`).

    python sweep_gather.py DIR/config.yaml

Reads every point's run directory (DIR/points/<id>/run) and writes, into DIR:

- summary.csv: one row per point: id, the axis values, then one column per gathered value
  (`name` or, for a quantity with times, `name@<t>h` per time); numbers in full precision
  (Python's repr, which reads back to the same double);
- summary.h5: /id (strings), /axes/<key> (numbers, or strings when an axis is not numeric),
  /quantities/<name> ([P] or [P, T] with attribute `times` in h), attributes `kind`, `series`;
- plots/<name>_vs_<axis>.png: each gathered quantity against each axis (one line per value of
  the other axes and per time);
- plots/<name>_band.png: for each `history` quantity, the full history series of every point
  and the band between their smallest and largest values (the uncertainty band of a study
  over the creep law's factor alpha, for example), the gathered times marked.

The value of a history series at a time t is that of the last history row whose time is t
(to 1e-9 relative); the sweep file's times are output times of every point, at which the
march ends a step exactly. A field maximum is over the body particles (kind 0).

Nothing is written when one of these outputs would replace a file of a run directory (one
of the files `mpscreep run` writes, or anything in restart/ or frames/), an HDF5 file with
the root attribute schema mpscreep/N, or a link to either: the script exits with 2.

Installed into every workflow directory by `mpscreep sweep` (the copy is embedded in the
binary at build time); the original lives in the repository's scripts/.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

TIME_TOL = 1e-9
COMPONENTS = {"x": 0, "y": 1, "xx": 0, "yy": 1, "xy": 2}


# The files `mpscreep run` writes into a run directory and its checkpoint directories (the
# list of scripts/mpspost/run.py, which this self-contained script does not import).
RUN_FILES = ("scene.yaml", "particles.h5", "neighbors.h5", "preload.h5", "creep.h5",
             "history.csv", "results.vtkhdf")
RUN_SUBDIRS = ("restart", "frames")


class GatherError(Exception):
    """A point's run directory cannot give a gathered value."""


def is_run_dir(path: Path) -> bool:
    return (path / "scene.yaml").is_file() or (path / "particles.h5").is_file()


def replaces_run_file(path: Path, runs: list[Path]) -> str | None:
    """Why writing `path` would replace a file of a run directory or an mpscreep file (None
    when it would not): a file of RUN_FILES in a run directory, a file in a run directory's
    restart/ or frames/, an HDF5 file whose root attribute schema is mpscreep/N (a symbolic
    link is judged by the file it points to), or a hard link to one of those files of `runs`."""
    if not path.exists():
        return None
    real = path.resolve()
    if real.is_dir():
        return None
    is_ = f"is a symbolic link to {real}:" if path.is_symlink() else "is"
    if real.name in RUN_FILES and is_run_dir(real.parent):
        return f"{is_} {real.name} of the run directory {real.parent}"
    if real.parent.name in RUN_SUBDIRS and is_run_dir(real.parent.parent):
        return f"{is_} {real.name} in {real.parent.name}/ of the run directory {real.parent.parent}"
    try:
        with open(real, "rb") as fh:
            hdf5 = fh.read(8) == b"\x89HDF\r\n\x1a\n"
        if hdf5:
            with h5py.File(real, "r") as f:
                schema = f.attrs.get("schema")
            schema = schema.decode() if isinstance(schema, bytes) else schema
            if isinstance(schema, str) and schema.startswith("mpscreep/"):
                return f"{is_} an mpscreep file (root attribute schema {schema})"
    except (OSError, ValueError):
        pass
    st = real.stat()
    for run in runs:
        files = [run / n for n in RUN_FILES]
        for d in (run / s for s in RUN_SUBDIRS):
            files += sorted(d.iterdir()) if d.is_dir() else []
        for f in files:
            fs = f.stat() if f.is_file() else None
            if fs is not None and (fs.st_dev, fs.st_ino) == (st.st_dev, st.st_ino):
                return f"is a hard link to {f} of the run directory {run}"
    return None


def axis_plot_path(out: Path, q: dict, axis: str) -> Path:
    return out / f"{q['name']}_vs_{slug(axis)}.png"


def band_plot_path(out: Path, q: dict) -> Path:
    return out / f"{q['name']}_band.png"


def time_label(t: float) -> str:
    """`1h`, `0.5h`, `1000h`."""
    return f"{t:g}h"


def column_names(q: dict) -> list[str]:
    """The summary columns of a quantity."""
    times = q.get("times") or []
    if q["kind"] in ("history", "field_max") and times:
        return [f"{q['name']}@{time_label(t)}" for t in times]
    return [q["name"]]


def row_at(times: np.ndarray, t: float) -> int:
    """Index of the last row at time t (h)."""
    hits = np.nonzero(np.abs(times - t) <= TIME_TOL * max(1.0, abs(t)))[0]
    if hits.size == 0:
        raise GatherError(f"no row at t = {t:g} h")
    return int(hits[-1])


def read_history(run: Path, series: str) -> tuple[np.ndarray, np.ndarray]:
    """(time in h, values) of a history series of creep.h5."""
    with h5py.File(run / "creep.h5", "r") as f:
        return f["history/time"][...], f[f"history/{series}"][...]


def field_values(data: np.ndarray, component: str | None) -> np.ndarray:
    """The scalar per particle of a field frame [N] or [N, c]."""
    if data.ndim == 1:
        return data
    if component == "norm":
        return np.hypot(data[:, 0], data[:, 1])
    return data[:, COMPONENTS[component]]


def field_max(run: Path, q: dict) -> list[float]:
    """Largest value over the body particles of a field at the quantity's times (default: the
    last output time of creep.h5, or preload.h5 for an elastic scene)."""
    with h5py.File(run / "particles.h5", "r") as f:
        body = f["particles/kind"][...] == 0
    name, comp, times = q["field"], q.get("component"), q.get("times") or []
    creep = run / "creep.h5"
    if creep.exists():
        with h5py.File(creep, "r") as f:
            out_times = f["time"][...]
            ks = [row_at(out_times, t) for t in times] or [len(out_times) - 1]
            return [float(field_values(f[f"fields/{name}"][k], comp)[body].max()) for k in ks]
    if times:
        raise GatherError(f"{creep} does not exist")
    with h5py.File(run / "preload.h5", "r") as f:
        return [float(field_values(f[f"fields/{name}"][...], comp)[body].max())]


def gather_point(run: Path, quantities: list[dict]) -> dict[str, float]:
    """Every gathered value of one point's run directory, by column name."""
    values: dict[str, float] = {}
    for q in quantities:
        kind = q["kind"]
        if kind == "field_max":
            got = field_max(run, q)
        else:
            t, v = read_history(run, q["series"])
            if v.size == 0:
                raise GatherError(f"{run / 'creep.h5'}: the history is empty")
            if kind == "history":
                got = [float(v[row_at(t, tq)]) for tq in q["times"]]
            elif kind == "final":
                got = [float(v[-1])]
            else:
                got = [float(np.max(v))]
        values.update(zip(column_names(q), got))
    return values


def show_value(v) -> str:
    """An axis value as CSV text: numbers in full precision, strings as they are, the rest
    as one-line YAML."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()
    return repr(v) if isinstance(v, float) else str(v)


def is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def write_csv(path: Path, axes: list[str], points: list[dict], columns: list[str], rows: list[dict]) -> None:
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", *axes, *columns])
        for p, r in zip(points, rows):
            w.writerow([p["id"], *(show_value(p["values"][a]) for a in axes), *(repr(r[c]) for c in columns)])
    tmp.replace(path)


def write_h5(path: Path, axes: list[str], points: list[dict], quantities: list[dict], rows: list[dict]) -> None:
    tmp = path.with_suffix(".h5.tmp")
    with h5py.File(tmp, "w") as f:
        f.attrs["schema"] = "mpscreep-sweep/1"
        f.create_dataset("id", data=np.array([p["id"] for p in points], dtype=object), dtype=h5py.string_dtype())
        g = f.create_group("axes")
        for a in axes:
            vals = [p["values"][a] for p in points]
            if all(is_number(v) for v in vals):
                g.create_dataset(a, data=np.array(vals, dtype=float))
            else:
                g.create_dataset(a, data=np.array([show_value(v) for v in vals], dtype=object), dtype=h5py.string_dtype())
        g = f.create_group("quantities")
        for q in quantities:
            cols = column_names(q)
            data = np.array([[r[c] for c in cols] for r in rows], dtype=float)
            d = g.create_dataset(q["name"], data=data if len(cols) > 1 or q.get("times") else data[:, 0])
            d.attrs["kind"] = q["kind"]
            d.attrs["series"] = q.get("series") or q.get("field")
            if q.get("times"):
                d.attrs["times"] = np.array(q["times"], dtype=float)
    tmp.replace(path)


def log_scale_fits(values) -> bool:
    v = np.asarray(values, dtype=float)
    return v.size > 1 and bool(np.all(v > 0)) and v.max() / v.min() >= 100


def slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text)


def plot_against_axes(out: Path, axes: list[str], points: list[dict], q: dict, rows: list[dict]) -> list[Path]:
    """One PNG per axis: the quantity's columns against the axis values, one line per
    combination of the other axes' values."""
    written = []
    cols = column_names(q)
    for a in axes:
        others = [b for b in axes if b != a]
        groups: dict[str, list[int]] = {}
        for i, p in enumerate(points):
            label = ", ".join(f"{b}={show_value(p['values'][b])}" for b in others)
            groups.setdefault(label, []).append(i)
        xs_all = [p["values"][a] for p in points]
        numeric = all(is_number(v) for v in xs_all)
        categories = list(dict.fromkeys(show_value(v) for v in xs_all))
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        ys_all = []
        for label, idx in groups.items():
            idx = sorted(idx, key=lambda i: xs_all[i] if numeric else categories.index(show_value(xs_all[i])))
            xs = [xs_all[i] if numeric else categories.index(show_value(xs_all[i])) for i in idx]
            for c in cols:
                ys = [rows[i][c] for i in idx]
                ys_all += ys
                parts = [s for s in (label, c if len(cols) > 1 else "") if s]
                ax.plot(xs, ys, "o-", label="; ".join(parts) or None)
        if numeric and log_scale_fits(xs_all):
            ax.set_xscale("log")
        if not numeric:
            ax.set_xticks(range(len(categories)), categories)
        if log_scale_fits(ys_all):
            ax.set_yscale("log")
        ax.set_xlabel(a)
        ax.set_ylabel(q["name"])
        ax.set_title(f"{q['name']} ({q['kind']} of {q.get('series') or q.get('field')})")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        fig.tight_layout()
        path = axis_plot_path(out, q, a)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written


def plot_band(out: Path, root: Path, axes: list[str], points: list[dict], q: dict, rows: list[dict]) -> Path:
    """The full history series of every point and the band between their extremes."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    curves = []
    for p in points:
        t, v = read_history(root / "points" / p["id"] / "run", q["series"])
        keep = t > 0
        curves.append((t[keep], v[keep]))
        ax.plot(t[keep], v[keep], lw=1.2, label=p["label"])
    # The band over the times every point has (no extrapolation).
    t_min = max(c[0].min() for c in curves)
    t_max = min(c[0].max() for c in curves)
    grid = np.geomspace(t_min, t_max, 400)
    on_grid = np.array([np.interp(grid, t, v) for t, v in curves])
    ax.fill_between(grid, on_grid.min(axis=0), on_grid.max(axis=0), color="tab:gray", alpha=0.25, label="band (min to max)")
    times = q["times"]
    for r in rows:
        ax.plot(times, [r[c] for c in column_names(q)], "k.", ms=5)
    ax.set_xscale("log")
    if np.all(on_grid > 0):
        ax.set_yscale("log")
    ax.set_xlabel("time (h)")
    ax.set_ylabel(q["series"])
    ax.set_title(f"{q['name']}: {len(points)} points over {', '.join(axes) or 'the base'} (dots: gathered times)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = band_plot_path(out, q)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: sweep_gather.py DIR/config.yaml", file=sys.stderr)
        return 2
    config_path = Path(argv[1]).resolve()
    root = config_path.parent
    config = yaml.safe_load(config_path.read_text())
    axes, points, quantities = config["axes"], config["points"], config["gather"]
    rows = []
    for p in points:
        run = root / "points" / p["id"] / "run"
        try:
            rows.append(gather_point(run, quantities))
        except (GatherError, OSError, KeyError) as e:
            print(f"error: point {p['id']} ({p['label']}): {run}: {e}", file=sys.stderr)
            return 1
    columns = [c for q in quantities for c in column_names(q)]
    plots = root / "plots"
    outputs = [root / "summary.csv", root / "summary.h5"]
    for q in quantities:
        outputs += [axis_plot_path(plots, q, a) for a in axes]
        if q["kind"] == "history":
            outputs.append(band_plot_path(plots, q))
    runs = [root / "points" / p["id"] / "run" for p in points]
    for path in outputs:
        why = replaces_run_file(path, runs)
        if why:
            print(f"error: {path}: refusing to overwrite it: it {why}; nothing written", file=sys.stderr)
            return 2
    write_csv(root / "summary.csv", axes, points, columns, rows)
    write_h5(root / "summary.h5", axes, points, quantities, rows)
    plots.mkdir(exist_ok=True)
    written = []
    for q in quantities:
        written += plot_against_axes(plots, axes, points, q, rows)
        if q["kind"] == "history":
            written.append(plot_band(plots, root, axes, points, q, rows))
    print(f"summary.csv, summary.h5: {len(points)} points x {len(columns)} values; {len(written)} plots in {plots}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
