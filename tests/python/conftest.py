"""Shared fixtures of the Python tests: the repository root, the release binary, runs of
the configs made with it, and the post-processing scripts.

Run through `scripts/test` (which builds the binary and sets up `.venv`), or by hand with
`.venv/bin/python -m pytest tests/python` after `cargo build --release`.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

# Headless by default, also when pytest is started by hand (scripts/setup.sh sets the same).
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

REPO_ROOT = Path(__file__).resolve().parents[2]
RELEASE_BINARY = REPO_ROOT / "target" / "release" / "mpscreep"
SCRIPTS = REPO_ROOT / "scripts"

# The scripts' package (scripts/mpspost), for the tests that call it directly.
if str(SCRIPTS) not in sys.path:
    sys.path.insert(0, str(SCRIPTS))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root (the directory holding Cargo.toml)."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def release_binary() -> Path:
    """Path of `target/release/mpscreep`; the test fails if it has not been built."""
    if not RELEASE_BINARY.is_file():
        pytest.fail(
            f"{RELEASE_BINARY} does not exist: build it with `cargo build --release` "
            "(scripts/test does this before running pytest)"
        )
    return RELEASE_BINARY


@pytest.fixture(scope="session")
def mpscreep(release_binary: Path):
    """Runs the release binary: `mpscreep("check", scene, cwd=...)` returns the
    CompletedProcess (text output captured; the exit code is not checked)."""

    def run(*args: str | os.PathLike, cwd: str | os.PathLike | None = None, timeout: float = 600):
        return subprocess.run(
            [str(release_binary), *map(str, args)],
            cwd=cwd if cwd is not None else REPO_ROOT,
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    return run


@pytest.fixture(scope="session")
def run_case(mpscreep, tmp_path_factory):
    """Runs a config of configs/ with the release binary into a fresh temporary directory
    and returns that directory: `run_case("relaxation_600C", "time.tolerance=1e-5")`
    (each extra argument a `--set KEY=VALUE`; `spacing` sets particles.spacing, default
    0.005 m). Each distinct call runs once per test session; a test that changes the
    directory must copy it first."""
    cache = {}

    def run(config: str, *sets: str, spacing: float = 0.005) -> Path:
        key = (config, sets, spacing)
        if key not in cache:
            out = tmp_path_factory.mktemp(config)
            args = ["run", REPO_ROOT / "configs" / f"{config}.yaml", "--out", out, "--quiet",
                    "--set", f"particles.spacing={spacing}"]
            for s in sets:
                args += ["--set", s]
            proc = mpscreep(*args)
            assert proc.returncode == 0, f"mpscreep {' '.join(map(str, args))}: {proc.stderr}"
            cache[key] = out
        return cache[key]

    return run


@pytest.fixture(scope="session")
def script():
    """Runs a script of scripts/ with this interpreter: `script("plot_history.py", run_dir)`
    returns the CompletedProcess (text output captured; the exit code is not checked)."""

    def run(name: str, *args, cwd=None, timeout: float = 300):
        return subprocess.run([sys.executable, str(SCRIPTS / name), *map(str, args)],
                              cwd=cwd if cwd is not None else REPO_ROOT,
                              capture_output=True, text=True, timeout=timeout)

    return run
