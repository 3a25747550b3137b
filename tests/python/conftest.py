"""Shared fixtures of the Python tests: the repository root and the release binary.

Run through `scripts/test` (which builds the binary and sets up `.venv`), or by hand with
`.venv/bin/python -m pytest tests/python` after `cargo build --release`.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

# Headless by default, also when pytest is started by hand (scripts/setup.sh sets the same).
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

REPO_ROOT = Path(__file__).resolve().parents[2]
RELEASE_BINARY = REPO_ROOT / "target" / "release" / "mpscreep"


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
