#!/usr/bin/env python3
"""PNG picture of a field of an mpscreep run, drawn off-screen with pyvista (VTK).

Draws the body particles (kind 0; no ghosts or mirror images) as points at their deformed
positions x + M U (M: --magnify), coloured by a field at one output time. The fields (from
the datasets of docs/file-format.md):

  von_mises                       von Mises stress, MPa (recomputed from stress and
                                  stress_zz when von_mises was not written)
  U, U_x, U_y                     displacement magnitude, u, v (m)
  stress_xx, stress_yy, stress_xy, stress_zz      stress components (MPa)
  strain_xx, strain_yy, strain_xy                 total strain components (1)
  eps_c                           equivalent creep strain sqrt(2/3 e:e) of
                                  e = eps_c1 + eps_c2 + eps_c3 (e_zz = -(e_xx + e_yy))
  eps_c_xx, eps_c_yy, eps_c_xy    components of e (1)
  R, D                            rotation, divergence (1)

A creep run is drawn from creep.h5 at an output time (--time, default the last one); an
elastic run (no creep.h5) from preload.h5 (t = 0). Rendering needs no display: VTK's EGL
window with Mesa's software renderer (VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow, set here
when unset and there is no DISPLAY).
"""

from __future__ import annotations

import argparse
import os
import sys

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

from mpspost.cli import ArgumentParser, main_wrapper
from mpspost.errors import Failure, InputError
from mpspost.fields import SCALARS, scalar
from mpspost.run import Run, output_path

EXAMPLE = """\
examples:
  python scripts/render_fields.py runs/creep_plate_650C --field von_mises --time 100 -o vm.png
  python scripts/render_fields.py runs/creep_plate_650C --field eps_c --magnify 20 -o ec.png
  python scripts/render_fields.py runs/cantilever --field U -o u.png

exit codes: 0 done; 1 unreadable data or the rendering failed; 2 bad input (no such
directory, not a run directory, a field that was not written, not an output time, a foreign
file, a bad option)
"""


def parse_size(text):
    """`WIDTHxHEIGHT` in pixels, 16 to 8192 each."""
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        w = h = 0
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels (16-8192), got {text!r}")
    return w, h


def parse_magnify(text):
    """A magnification >= 0, or `auto` (None)."""
    if text == "auto":
        return None
    try:
        m = float(text)
    except ValueError:
        m = -1.0
    if not (np.isfinite(m) and m >= 0):
        raise argparse.ArgumentTypeError(f"expected a number >= 0 or auto, got {text!r}")
    return m


def parse_args(argv):
    """The command line."""
    p = ArgumentParser(prog="render_fields.py", description=__doc__, epilog=EXAMPLE)
    p.add_argument("run_dir", metavar="RUN_DIR", help="the run directory")
    p.add_argument("--field", required=True, choices=list(SCALARS), metavar="FIELD",
                   help="the field to draw: " + ", ".join(SCALARS))
    p.add_argument("--time", type=float, metavar="T",
                   help="the output time (h) to draw; default: the last one")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png", help="the PNG to write")
    p.add_argument("--magnify", type=parse_magnify, default=None, metavar="M",
                   help="displacement magnification: positions + M U (default auto: the largest "
                        "displacement drawn as 5%% of the body's size; 0: undeformed)")
    p.add_argument("--size", type=parse_size, default=(1200, 900), metavar="WxH",
                   help="picture size in pixels (default 1200x900)")
    p.add_argument("--cmap", default="viridis", help="matplotlib colour map name (default viridis)")
    p.add_argument("--clim", type=float, nargs=2, metavar=("MIN", "MAX"),
                   help="colour range (default: the range of the values)")
    return p.parse_args(argv)


def load_frame(run: Run, field: str, time: float | None = None, magnify: float | None = None) -> dict:
    """What is drawn: the body particles' deformed positions ("points" [n, 2]), the field's
    values there ("values" [n]), the output time ("time"), where it came from ("source"),
    the magnification ("magnify"), the body's largest |U| ("umax") and the particle spacing
    as drawn ("spacing", m: l0 times the largest stretch of the magnified body, at least l0)."""
    parts = run.particles()
    if run.has("creep"):
        times = run.times()
        k = len(times) - 1 if time is None else run.time_index(time)
        fields, t = run.frame(k), float(times[k])
        source = f"creep.h5, output {k} of {len(times)}"
    else:
        if run.is_creep_scene:
            run.require_creep("render_fields.py")  # says why: an unfinished or stopped march
        if time is not None and time != 0.0:
            raise InputError(f"{run.path}: an elastic run has only the preload (t = 0), not "
                             f"t = {time:g} h")
        fields, t = run.preload(), 0.0
        source = "preload.h5 (an elastic run)"
    try:
        values = scalar(fields, field)
    except InputError as e:
        raise InputError(f"{run.path}: {field}: {e}") from None
    body = parts.body
    pos = parts.position[body]
    size = float(np.ptp(pos, axis=0).max()) if len(pos) else 0.0
    umax, mag = 0.0, 0.0
    if "U" in fields:
        U = fields["U"][body]
        umax = float(np.max(np.linalg.norm(U, axis=1))) if len(U) else 0.0
        mag = (0.05 * size / umax if umax > 0 else 0.0) if magnify is None else float(magnify)
        pos = pos + mag * U
    # The spacing as drawn: the reference spacing times the largest stretch of the drawn body.
    ref_ext = np.ptp(parts.position[body], axis=0) if len(pos) else np.ones(2)
    stretch = float(np.max(np.ptp(pos, axis=0) / np.where(ref_ext > 0, ref_ext, np.inf), initial=1.0))
    return {"points": pos, "values": np.asarray(values, dtype=float)[body], "time": t,
            "source": source, "magnify": mag, "umax": umax,
            "spacing": parts.spacing * max(stretch, 1.0)}


def colour_range(values, clim=None):
    """The colour range: `clim` when given; else the values' range, widened to ±1 % of the
    value when the field is uniform to round-off (so that noise of 1e-12 is not drawn as the
    full colour scale)."""
    if clim:
        return float(clim[0]), float(clim[1])
    lo, hi = float(np.min(values)), float(np.max(values))
    scale = max(abs(lo), abs(hi))
    if hi - lo <= 1e-9 * scale or scale == 0.0:
        mid = 0.5 * (lo + hi)
        half = 0.01 * abs(mid) if mid != 0.0 else 1.0
        return mid - half, mid + half
    return lo, hi


def render(frame: dict, out_png: str, title: str, bar: str, size=(1200, 900), cmap="viridis",
           clim=None) -> np.ndarray:
    """Draws the points of `frame` off-screen into `out_png` with the colour range
    `colour_range(values, clim)`; returns the image [h, w, 3]."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
    try:
        import pyvista as pv
    except Exception as e:  # ImportError, or a shared library of VTK missing
        raise Failure(f"pyvista cannot be imported ({type(e).__name__}: {e}); "
                      "install it with scripts/setup.sh") from None
    w, h = size
    pts = np.zeros((len(frame["points"]), 3))
    pts[:, :2] = frame["points"]
    cloud = pv.PolyData(pts)
    cloud[bar] = frame["values"]
    # Parallel projection framed by hand: the body in the left 78 % of the picture (the
    # scalar bar is on the right) and below the title.
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ext = np.maximum(hi - lo, 1e-12 * max(float(np.max(np.abs(pts))), 1.0))
    aspect = w / h
    scale = max(ext[1] / (2 * 0.80), ext[0] / (2 * 0.74 * aspect))  # half the view height
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    fx = cx + 0.08 * 2 * scale * aspect
    fy = cy + 0.05 * 2 * scale
    # Point size: one spacing on screen; below 12 pixels rounded up so that neighbours touch
    # (sub-pixel gaps would draw moiré lines), above it 5 % smaller to show the particles.
    spacing_px = frame["spacing"] * h / (2 * scale) if np.isfinite(frame["spacing"]) else 5.0
    psize = float(np.clip(np.ceil(spacing_px) if spacing_px < 12 else 0.95 * spacing_px, 2.0, 60.0))
    try:
        pl = pv.Plotter(off_screen=True, window_size=(w, h))
        pl.set_background("white")
        pl.add_mesh(cloud, scalars=bar, style="points", point_size=psize, cmap=cmap,
                    clim=list(colour_range(frame["values"], clim)), show_scalar_bar=True,
                    scalar_bar_args=dict(title=bar, color="black", vertical=True, position_x=0.86,
                                         position_y=0.1, height=0.8, width=0.06, fmt="%.4g"))
        pl.add_text(title, position="upper_left", font_size=10, color="black")
        pl.enable_parallel_projection()
        pl.camera.focal_point = (fx, fy, 0.0)
        pl.camera.position = (fx, fy, 1.0 + 10 * scale)
        pl.camera.up = (0.0, 1.0, 0.0)
        pl.camera.parallel_scale = scale
        pl.camera.clipping_range = (1e-3 * scale, 1.0 + 20 * scale)
        img = pl.screenshot(out_png, return_img=True)
        pl.close()
    except Exception as e:
        raise Failure(f"off-screen rendering with pyvista failed ({type(e).__name__}: {e})") from None
    if img is None or len(np.unique(img.reshape(-1, img.shape[-1]), axis=0)) < 3:
        raise Failure("pyvista produced a blank picture (is off-screen OpenGL working?)")
    return img


def main(argv=None):
    """Reads the frame, prints what is drawn, writes the PNG."""
    args = parse_args(argv)
    run = Run(args.run_dir)
    out_png = output_path(args.output, ".png", [run])
    frame = load_frame(run, args.field, args.time, args.magnify)
    if len(frame["values"]) == 0:
        raise InputError(f"{run.path}: no body particle to draw")
    name, unit = SCALARS[args.field]
    bar = f"{name} ({unit})"
    scene_title = run.scene.get("title") or run.path.name
    title = f"{scene_title}\n{name}, t = {frame['time']:g} h, displacements x {frame['magnify']:.3g}"
    v = frame["values"]
    print(f"run: {run.path}")
    print(f"frame: t = {frame['time']:g} h from {frame['source']}")
    print(f"field: {args.field}: min {v.min():.6g}, max {v.max():.6g} {unit} over {len(v)} body particles")
    print(f"max |U| = {frame['umax']:.4g} m, magnification {frame['magnify']:.4g}")
    render(frame, out_png, title, bar, args.size, args.cmap, args.clim)
    print(f"wrote {out_png}")
    return 0


if __name__ == "__main__":
    sys.exit(main_wrapper(main, "render_fields.py"))
