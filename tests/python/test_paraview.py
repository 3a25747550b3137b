"""ParaView itself (pvpython; Debian 12's `paraview` and `python3-paraview` packages, ParaView
5.11) opens the XDMF export of export_xdmf.py: every time step of creep.h5 and every array,
values equal to creep.h5's. ParaView 5.11 has no temporal VTKHDF reader, so the XDMF export is
the route to it (README, docs/postprocessing.md).

Skipped, with the reason in pytest's summary (-ra), when pvpython is not installed.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from mpspost import Run
from test_export import check_steps

DUMP = Path(__file__).with_name("paraview_dump.py")


@pytest.fixture(scope="module")
def pvpython() -> str:
    exe = shutil.which("pvpython")
    if exe is None:
        pytest.skip("pvpython not found: ParaView is not installed (Debian: apt-get install paraview "
                    "python3-paraview); the XDMF export was not opened in ParaView")
    return exe


def paraview_steps(pvpython: str, xdmf: Path, reader: str, out: Path):
    """(ParaView version, the reader's XML name, times, [(t, point data)], points of step 0)
    of the XDMF file read by ParaView's `reader` ('open' = the one File > Open picks)."""
    p = subprocess.run([pvpython, str(DUMP), str(xdmf.resolve()), reader, str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"pvpython {DUMP.name} {xdmf} {reader}: exit {p.returncode}\n{p.stderr[-3000:]}"
    with np.load(out) as z:
        times = list(z["times"])
        steps = []
        for k, t in enumerate(times):
            pd = {key.split("/", 1)[1]: z[key] for key in z.files if key.startswith(f"{k}/")}
            steps.append((t, pd))
        return str(z["paraview_version"]), str(z["reader"]), times, steps


@pytest.mark.parametrize("reader", ["open", "Xdmf3ReaderS", "Xdmf3ReaderT"])
def test_paraview_reads_every_step_and_array_of_the_xdmf_export(reader, pvpython, run_case, script, tmp_path):
    d = run_case("creep_plate_650C_symmetric")
    out = tmp_path / "sym.xdmf"
    p = script("export_xdmf.py", d, "-o", out)
    assert p.returncode == 0, p.stderr
    version, xml_name, times, steps = paraview_steps(pvpython, out, reader, tmp_path / "pv.npz")
    print(f"ParaView {version}, reader {xml_name}")
    if reader != "open":
        assert xml_name == reader
    run = Run(d)
    idx = np.nonzero(run.particles().body)[0]
    assert times == list(run.times()) == [0.0, 1.0, 10.0, 100.0, 1000.0]
    points = {k: pd.pop("_points") for k, (_, pd) in enumerate(steps)}
    for pts in points.values():
        np.testing.assert_array_equal(pts[:, :2], run.particles().position[idx])
        assert not pts[:, 2].any()
    check_steps(steps, run, [run.frame(k) for k in range(len(times))], run.times(), idx)
