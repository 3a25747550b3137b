"""No post-processing script replaces a file of a run directory.

Every script is given output paths that would replace a file of the run directory (by name,
through a symbolic link, through a hard link, or an mpscreep HDF5 file elsewhere): each exits
with 2 and a one-line message, and afterwards every file of the run directory is byte-identical
and no file was added. export_xdmf.py named its data file OUT.h5, so `-o RUN/creep.xdmf` wrote
RUN/creep.h5 over the run's creep.h5 (exit 0); the data file is now OUT.xdmf.h5, which is never
a run file's name, and those exports succeed without touching the run. compare_runs.py
`--csv RUN/history.csv` replaced the run's history.csv.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mpspost.run import RUN_FILES, replaces_run_file

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


def snapshot(d: Path) -> dict[str, str]:
    """sha256 of every file under `d`, by relative path."""
    return {str(p.relative_to(d)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(d.rglob("*")) if p.is_file() and not p.is_symlink()}


@pytest.fixture
def run(run_case, tmp_path) -> Path:
    """A private copy of a finished creep run (every file of `mpscreep run`)."""
    d = tmp_path / "run"
    shutil.copytree(run_case("creep_plate_650C_symmetric"), d)
    assert {p.name for p in d.iterdir()} >= set(RUN_FILES) | {"restart"}
    return d


def assert_refused(p: subprocess.CompletedProcess, prog: str, before: dict, *dirs: Path):
    assert p.returncode == 2, f"exit {p.returncode}\nstdout: {p.stdout}\nstderr: {p.stderr}"
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith(f"{prog}: error: ") or lines[0].startswith("error: "), lines[0]
    assert "refusing to overwrite" in lines[0] or "must end in" in lines[0], lines[0]
    for d in dirs:
        assert snapshot(d) == before[d], f"{d} changed"


def link(target: Path, name: Path, hard: bool = False) -> Path:
    (os.link if hard else os.symlink)(target, name)
    return name


# -- export_xdmf.py ------------------------------------------------------------------------

@pytest.mark.parametrize("stem", ["creep", "preload", "particles", "neighbors", "results", "history", "scene"])
def test_export_named_after_a_run_file_leaves_the_run_alone(stem, run, script):
    before = snapshot(run)
    p = script("export_xdmf.py", run, "-o", run / f"{stem}.xdmf")
    assert p.returncode == 0, p.stderr
    after = snapshot(run)
    assert set(after) == set(before) | {f"{stem}.xdmf", f"{stem}.xdmf.h5"}
    assert {k: after[k] for k in before} == before
    assert f"{stem}.xdmf.h5:/mesh/points" in (run / f"{stem}.xdmf").read_text()
    # Exporting again replaces the script's own two files.
    p = script("export_xdmf.py", run, "-o", run / f"{stem}.xdmf")
    assert p.returncode == 0, p.stderr
    assert {k: v for k, v in snapshot(run).items() if k in before} == before


def test_export_refuses_outputs_that_replace_run_files(run, script, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    before = {run: snapshot(run)}
    cases = [
        run / "creep.h5",                                                   # not .xdmf
        link(run / "creep.h5", out / "sym.xdmf"),                           # OUT.xdmf -> creep.h5
        link(run / "scene.yaml", out / "hard.xdmf", hard=True),             # hard link to scene.yaml
    ]
    link(run / "creep.h5", out / "a.xdmf.h5")                               # OUT.xdmf.h5 -> creep.h5
    cases.append(out / "a.xdmf")
    link(run / "restart" / next(p.name for p in (run / "restart").iterdir() if p.suffix == ".h5"),
         out / "b.xdmf.h5", hard=True)                                      # a checkpoint, hard link
    cases.append(out / "b.xdmf")
    shutil.copy(run / "preload.h5", out / "c.xdmf.h5")                      # an mpscreep file elsewhere
    cases.append(out / "c.xdmf")
    before[out] = snapshot(out)
    for target in cases:
        p = script("export_xdmf.py", run, "-o", target)
        assert_refused(p, "export_xdmf.py", before, run, out)
    assert sorted(os.listdir(out)) == ["a.xdmf.h5", "b.xdmf.h5", "c.xdmf.h5", "hard.xdmf", "sym.xdmf"]


# -- plot_history.py, render_fields.py -----------------------------------------------------

PNG_ARGS = {
    "plot_history.py": [],
    "render_fields.py": ["--field", "von_mises"],
}


@pytest.mark.parametrize("name", PNG_ARGS)
def test_png_scripts_refuse_outputs_that_replace_run_files(name, run, script, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    before = {run: snapshot(run)}
    cases = [run / "creep.h5", run / "history.csv", run / "scene.yaml",
             link(run / "creep.h5", out / "sym.png"),
             link(run / "history.csv", out / "hard.png", hard=True),
             link(run / "results.vtkhdf", run / "results.png")]
    before[out] = snapshot(out)
    before[run] = snapshot(run)
    for target in cases:
        p = script(name, run, *PNG_ARGS[name], "-o", target)
        assert_refused(p, name, before, run, out)
    # Its own picture in the run directory, twice: allowed.
    for _ in range(2):
        p = script(name, run, *PNG_ARGS[name], "-o", run / "picture.png")
        assert p.returncode == 0, p.stderr
    assert snapshot(run).keys() - before[run].keys() == {"picture.png"}
    assert {k: v for k, v in snapshot(run).items() if k in before[run]} == before[run]


# -- compare_runs.py -----------------------------------------------------------------------

def test_compare_runs_refuses_a_csv_that_replaces_run_files(run, run_case, script, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(run, other)
    out = tmp_path / "out"
    out.mkdir()
    cases = [run / "history.csv", other / "history.csv", run / "creep.h5",
             link(run / "creep.h5", out / "sym.csv"),
             link(other / "history.csv", out / "hard.csv", hard=True),
             link(sorted((run / "restart").iterdir())[0], out / "restart.csv")]
    before = {run: snapshot(run), other: snapshot(other), out: snapshot(out)}
    for target in cases:
        p = script("compare_runs.py", run, other, "--csv", target)
        assert_refused(p, "compare_runs.py", before, run, other, out)
    p = script("compare_runs.py", run, other, "--csv", run / "diff.csv")
    assert p.returncode == 0, p.stderr
    assert snapshot(run).keys() - before[run].keys() == {"diff.csv"}


# -- sweep_gather.py -----------------------------------------------------------------------

def gather_workflow(root: Path, run: Path) -> Path:
    """A sweep workflow directory as `mpscreep sweep --emit` leaves it after its points ran:
    config.yaml and points/<id>/run (a copy of `run`), without Snakemake."""
    import yaml

    (root / "points" / "p0").mkdir(parents=True)
    shutil.copytree(run, root / "points" / "p0" / "run")
    config = {
        "axes": ["material.creep.alpha"],
        "points": [{"id": "p0", "label": "material.creep.alpha=1", "values": {"material.creep.alpha": 1.0}}],
        "gather": [{"name": "creep", "kind": "history", "series": "strain_creep_axial_mean", "times": [1.0, 10.0]},
                   {"name": "final_stress", "kind": "final", "series": "stress_axial_mean"}],
    }
    (root / "config.yaml").write_text(yaml.safe_dump(config))
    return root / "points" / "p0" / "run"


def gather(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPTS / "sweep_gather.py"), str(root / "config.yaml")],
                          capture_output=True, text=True, timeout=300)


def test_sweep_gather_refuses_outputs_that_replace_run_files(run, tmp_path):
    root = tmp_path / "study"
    point = gather_workflow(root, run)
    p = gather(root)
    assert p.returncode == 0, p.stderr
    plots = sorted(os.listdir(root / "plots"))
    assert plots == ["creep_band.png", "creep_vs_material_creep_alpha.png", "final_stress_vs_material_creep_alpha.png"]
    for name in ["summary.csv", "summary.h5", *(f"plots/{x}" for x in plots)]:
        (root / name).unlink()
    for out, target, hard in [("summary.h5", point / "creep.h5", False),
                              ("summary.csv", point / "history.csv", True),
                              ("plots/creep_band.png", point / "preload.h5", False),
                              ("plots/final_stress_vs_material_creep_alpha.png", point / "scene.yaml", True)]:
        link(target, root / out, hard=hard)
        before = {point: snapshot(point), root: snapshot(root)}
        p = gather(root)
        assert_refused(p, "sweep_gather.py", before, point, root)
        (root / out).unlink()
    p = gather(root)  # its own outputs again: replaced
    assert p.returncode == 0, p.stderr
    assert gather(root).returncode == 0


# -- the rule itself -----------------------------------------------------------------------

def test_replaces_run_file_names_every_run_file(run, tmp_path):
    for p in sorted(run.rglob("*")):
        if p.is_file():
            assert replaces_run_file(p), p
    (tmp_path / "x.png").write_bytes(b"")
    assert replaces_run_file(tmp_path / "x.png") is None
    assert replaces_run_file(tmp_path / "missing.png") is None
    shutil.copy(run / "history.csv", tmp_path / "history.csv")  # not in a run directory
    assert replaces_run_file(tmp_path / "history.csv") is None
    assert replaces_run_file(tmp_path / "history.csv", [run]) is None  # a copy, not a link
    os.link(run / "history.csv", tmp_path / "h.csv")
    assert "hard link to" in replaces_run_file(tmp_path / "h.csv", [run])
    os.symlink(run / "creep.h5", tmp_path / "s.png")
    assert replaces_run_file(tmp_path / "s.png").startswith(f"is a symbolic link to {run / 'creep.h5'}: creep.h5 of")
    shutil.copy(run / "creep.h5", tmp_path / "elsewhere.h5")
    assert "schema mpscreep/1" in replaces_run_file(tmp_path / "elsewhere.h5")
