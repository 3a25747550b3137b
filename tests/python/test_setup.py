"""The environment that scripts/setup.sh provides: Python packages, headless plotting and
rendering, and the release binary."""

from __future__ import annotations

import importlib
import importlib.metadata
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# (distribution name in requirements.txt, module to import)
PACKAGES = [
    ("numpy", "numpy"),
    ("scipy", "scipy"),
    ("h5py", "h5py"),
    ("matplotlib", "matplotlib"),
    ("meshio", "meshio"),
    ("pyvista", "pyvista"),
    ("vtk", "vtkmodules"),
    ("scikit-fem", "skfem"),
    ("pytest", "pytest"),
    ("jsonschema", "jsonschema"),
]


def pinned_versions(repo_root):
    pins = {}
    for line in (repo_root / "scripts" / "requirements.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.fullmatch(r"([A-Za-z0-9_.\-]+)==([^\s;]+)", line)
        if m:
            pins[m.group(1).lower()] = m.group(2)
    return pins


@pytest.mark.parametrize("dist,module", PACKAGES, ids=[p[0] for p in PACKAGES])
def test_package_imports_at_pinned_version(dist, module, repo_root):
    importlib.import_module(module)
    pins = pinned_versions(repo_root)
    assert dist in pins, f"{dist} is not pinned in scripts/requirements.txt"
    assert importlib.metadata.version(dist) == pins[dist], (
        f"{dist} {importlib.metadata.version(dist)} is installed but requirements.txt pins "
        f"{pins[dist]}: rerun scripts/test or scripts/run to reinstall"
    )


def test_h5py_round_trip(tmp_path):
    import h5py
    import numpy as np

    a = np.arange(6.0).reshape(3, 2)
    with h5py.File(tmp_path / "t.h5", "w") as f:
        f["/particles/position"] = a
        f.attrs["schema"] = "mpscreep/1"
    with h5py.File(tmp_path / "t.h5", "r") as f:
        assert f.attrs["schema"] == "mpscreep/1"
        np.testing.assert_array_equal(f["/particles/position"][()], a)


def test_matplotlib_is_headless(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    assert matplotlib.get_backend().lower() == "agg"
    fig, ax = plt.subplots(figsize=(2, 2), dpi=50)
    ax.plot([0, 1], [0, 1])
    fig.savefig(tmp_path / "plot.png")
    plt.close(fig)
    assert (tmp_path / "plot.png").stat().st_size > 0


def test_pyvista_renders_off_screen(tmp_path):
    import numpy as np
    import pyvista as pv

    rng = np.random.default_rng(0)
    points = np.zeros((100, 3))
    points[:, :2] = rng.random((100, 2))
    cloud = pv.PolyData(points)
    cloud["value"] = points[:, 0]
    plotter = pv.Plotter(off_screen=True, window_size=(120, 90))
    plotter.add_mesh(cloud, scalars="value", point_size=5, show_scalar_bar=False)
    image = plotter.screenshot(str(tmp_path / "shot.png"), return_img=True)
    plotter.close()
    assert image.shape[:2] == (90, 120)
    # Something was drawn: the picture is not one flat colour.
    assert len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 2
    assert (tmp_path / "shot.png").stat().st_size > 0


def test_release_binary_answers_version(release_binary, mpscreep, repo_root):
    assert release_binary.is_file()
    out = mpscreep("--version")
    assert out.returncode == 0, out.stderr
    cargo = (repo_root / "Cargo.toml").read_text()
    version = re.search(r'^version\s*=\s*"([^"]+)"', cargo, re.M).group(1)
    # The version and the git commit of the build, as the result files record it (issue 16).
    assert re.fullmatch(
        rf"mpscreep {re.escape(version)} \(git commit ([0-9a-f]{{40}}(-dirty)?|unknown)\)", out.stdout.strip()
    ), out.stdout


def _python_without_packages():
    """A python3 on PATH (outside .venv) that lacks h5py or numpy, or None."""
    import os
    import shutil
    import subprocess

    venv_bin = str(REPO / ".venv" / "bin")
    path = os.pathsep.join(p for p in os.environ.get("PATH", "").split(os.pathsep) if p and p != venv_bin)
    exe = shutil.which("python3", path=path)
    if exe is None:
        return None
    probe = subprocess.run([exe, "-c", "import h5py, numpy"], capture_output=True)
    return exe if probe.returncode != 0 else None



@pytest.mark.parametrize("script", ["plot_history.py", "render_fields.py", "export_xdmf.py", "compare_runs.py"])
def test_issue16_scripts_say_how_to_run_them_with_the_wrong_python(script, tmp_path):
    """Issue 16 item 3: with an interpreter that lacks the packages (the system python3), a
    script ends with exit 2 and one line naming scripts/py, not a ModuleNotFoundError traceback."""
    import subprocess

    exe = _python_without_packages()
    if exe is None:
        pytest.skip("every python3 on PATH has h5py and numpy: no interpreter to show the message with")
    out = subprocess.run([exe, str(REPO / "scripts" / script), "x"], cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "scripts/py" in lines[0] and "Traceback" not in out.stderr, out.stderr


def test_issue16_scripts_py_runs_a_script_from_another_directory(tmp_path):
    """Issue 16 item 8: scripts/py runs a script with .venv's interpreter from any directory
    (relative arguments from the calling directory); an unknown script is exit 2."""
    import subprocess

    py = str(REPO / "scripts" / "py")
    ok = subprocess.run([py, "plot_history", "missing-run"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    # The script itself ran (its own bad-input message for the relative path), exit 2.
    assert ok.returncode == 2 and "missing-run" in ok.stderr and "no script" not in ok.stderr, ok.stderr
    help_ = subprocess.run([py, "plot_history.py", "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert help_.returncode == 0 and "usage" in help_.stdout.lower(), help_.stderr
    bad = subprocess.run([py, "no_such_script"], cwd=tmp_path, capture_output=True, text=True)
    assert bad.returncode == 2 and "no script 'no_such_script.py'" in bad.stderr, bad.stderr
    listed = subprocess.run([py, "--list"], capture_output=True, text=True)
    assert listed.returncode == 0 and "plot_history.py" in listed.stdout.split()
    setup = subprocess.run([py, "--setup"], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert setup.returncode == 0 and (REPO / ".venv" / "bin" / "python").exists(), setup.stderr


def test_issue16_scripts_run_installs_no_python():
    """Issue 16 item 8: scripts/run sets up only the build (mps_setup_build: HDF5, SuiteSparse,
    cargo); the Python environment is made by scripts/py and scripts/test."""
    import subprocess

    run = (REPO / "scripts" / "run").read_text()
    assert "mps_setup_build" in run and "mps_setup\n" not in run and "mps_ensure_venv" not in run
    body = subprocess.run(
        ["bash", "-c", "source scripts/setup.sh && declare -f mps_setup_build"], cwd=REPO, capture_output=True, text=True
    )
    assert body.returncode == 0, body.stderr
    assert "venv" not in body.stdout and "egl" not in body.stdout.lower(), body.stdout
