"""results.vtkhdf (validation.md P4): every run writes it, and VTK's own reader
(vtkHDFReader) and pyvista open it with every output time and field, values equal to
creep.h5 (or preload.h5 for an elastic scene). A resumed, extended run extends it.

The comparison maps VTK's points to the particles of creep.h5 through the `particle_id`
array; tensors are compared component by component (VTK's symmetric tensor order
xx, yy, zz, xy, yz, xz against creep.h5's [xx, yy, xy] and stress_zz).

The file is also read with VTK 9.3.1, the oldest VTK whose vtkHDFReader reads temporal VTKHDF
(ParaView 5.12's), from the second environment .venv-vtk93 that scripts/setup.sh makes for
this test on its first run (mps_ensure_venv_vtk93; set MPS_SKIP_VTK93=1 to skip those tests
on a machine without network access and without that environment).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import pyvista as pv
import vtk
from vtk.util.numpy_support import vtk_to_numpy

SMALL = [
    "--set", "particles.spacing=0.005",
    "--set", "loading.1.hold.duration=100",
    "--set", "output.times=[1,10,100]",
]


def read_steps(path: Path) -> tuple[list[float], list[dict[str, np.ndarray]]]:
    """Every step of a VTKHDF file through vtkHDFReader: the times and the point arrays."""
    reader = vtk.vtkHDFReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    n = reader.GetNumberOfSteps()
    times = list(reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS()) or [])
    steps = []
    for k in range(n):
        reader.SetStep(k)
        reader.Update()
        out = reader.GetOutput()
        pd = out.GetPointData()
        arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)).copy() for i in range(pd.GetNumberOfArrays())}
        arrays["_points"] = vtk_to_numpy(out.GetPoints().GetData()).copy()
        assert out.GetNumberOfCells() == out.GetNumberOfPoints()
        steps.append(arrays)
    return times, steps


def expected(fields: dict[str, np.ndarray], ids: np.ndarray) -> dict[str, np.ndarray]:
    """The VTK arrays one step of creep.h5 / preload.h5 must give, for the particles `ids`."""
    out = {}
    u = fields["U"][ids]
    out["U"] = np.column_stack([u, np.zeros(len(ids))])
    for name in ["R", "D", "von_mises"]:
        out[name] = fields[name][ids]
    out["strain"] = fields["strain"][ids]
    s = fields["stress"][ids]
    z = np.zeros(len(ids))
    out["stress"] = np.column_stack([s[:, 0], s[:, 1], fields["stress_zz"][ids], s[:, 2], z, z])
    if "eps_c1" in fields:
        total = np.zeros((len(ids), 3))
        for name in ["eps_c1", "eps_c2", "eps_c3"]:
            e = fields[name][ids]
            total += e
            out[name] = np.column_stack([e[:, 0], e[:, 1], -(e[:, 0] + e[:, 1]), e[:, 2], z, z])
        zz = -(total[:, 0] + total[:, 1])
        out["eps_c_eq"] = np.sqrt(2.0 / 3.0 * (total[:, 0] ** 2 + total[:, 1] ** 2 + zz**2 + 2 * total[:, 2] ** 2))
    return out


def expected_surface(surface: dict[str, np.ndarray], ids: np.ndarray) -> dict[str, np.ndarray]:
    """The surface point arrays of one step (issue 13): at each particle of the boundary the
    stress of its foot with the largest von Mises stress (the 6 VTK tensor components), NaN at
    every other particle. `surface`: particle, stress [S, 3], stress_zz [S], von_mises [S]."""
    slot = {int(p): k for k, p in enumerate(ids)}
    vm = np.full(len(ids), np.nan)
    stress = np.full((len(ids), 6), np.nan)
    for j, p in enumerate(surface["particle"]):
        b = slot.get(int(p))
        if b is None or vm[b] >= surface["von_mises"][j]:
            continue
        vm[b] = surface["von_mises"][j]
        sx = surface["stress"][j]
        stress[b] = [sx[0], sx[1], surface["stress_zz"][j], sx[2], 0.0, 0.0]
    return {"surface_stress": stress, "surface_von_mises": vm}


def dump_steps(python: str, path: Path, out: Path) -> tuple[str, list[float], list[dict[str, np.ndarray]]]:
    """Every step of a VTKHDF file through vtkHDFReader of the interpreter `python`'s VTK (the
    script vtkhdf_dump.py run there): the VTK version, the times and the point arrays (with
    `_points`), as read_steps gives them."""
    p = subprocess.run([python, str(Path(__file__).with_name("vtkhdf_dump.py")), str(path), str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{python}: vtkHDFReader failed on {path}:\n{p.stderr[-3000:]}"
    with np.load(out) as z:
        n = int(z["n_steps"])
        steps = []
        for k in range(n):
            arrays = {key.split("/", 1)[1]: z[key] for key in z.files if key.startswith(f"{k}/")}
            assert int(arrays.pop("_cells")) == len(arrays["_points"])
            steps.append(arrays)
        return str(z["vtk_version"]), list(z["times"]), steps


def check_against_creep(run: Path, read=None) -> int:
    """Compares results.vtkhdf with creep.h5 at every step; returns the number of steps.
    `read`: (times, steps) as read_steps gives them; default: read_steps of the file."""
    times, steps = read if read is not None else read_steps(run / "results.vtkhdf")
    with h5py.File(run / "creep.h5", "r") as f:
        t = f["time"][:]
        np.testing.assert_array_equal(times, t)
        assert len(steps) == len(t) and t[0] == 0.0
        with h5py.File(run / "particles.h5", "r") as p:
            kind = p["particles/kind"][:]
            position = p["particles/position"][:]
        body = np.flatnonzero(kind == 0)
        for k, arrays in enumerate(steps):
            ids = arrays["particle_id"]
            np.testing.assert_array_equal(np.sort(ids), body)
            np.testing.assert_array_equal(arrays["_points"][:, :2], position[ids])
            fields = {name: f["fields"][name][k] for name in f["fields"]}
            want = expected(fields, ids)
            if "surface" in f:
                g = f["surface"]
                want.update(expected_surface({"particle": g["particle"][:], "stress": g["stress"][k], "stress_zz": g["stress_zz"][k],
                                              "von_mises": g["von_mises"][k]}, ids))
            assert set(want) | {"particle_id", "_points"} == set(arrays), f"step {k}: arrays {sorted(arrays)}"
            for name, value in want.items():
                np.testing.assert_array_equal(arrays[name].reshape(value.shape), value, err_msg=f"step {k} ({t[k]} h): {name}")
    return len(steps)


def test_creep_run_results_equal_creep_h5(mpscreep, tmp_path):
    run = tmp_path / "sym"
    r = mpscreep("run", "configs/creep_plate_650C_symmetric.yaml", "--out", run, *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    assert check_against_creep(run) == 4  # t = 0 (preload), 1, 10, 100 h
    # pyvista reads the same file (the first step) with every array.
    mesh = pv.read(run / "results.vtkhdf")
    assert mesh.n_points == 200
    assert {"U", "stress", "von_mises", "eps_c1", "eps_c2", "eps_c3", "eps_c_eq", "particle_id"} <= set(mesh.point_data.keys())


def test_extended_run_extends_results(mpscreep, tmp_path):
    run = tmp_path / "ext"
    r = mpscreep("run", "configs/creep_plate_650C_symmetric.yaml", "--out", run, *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    r = mpscreep("resume", run, "--set", "loading.1.hold.duration=300", "--set", "output.times=[1,10,100,200,300]", "--quiet")
    assert r.returncode == 0, r.stderr
    assert check_against_creep(run) == 6


def test_elastic_run_has_one_step_equal_to_preload_h5(mpscreep, tmp_path):
    run = tmp_path / "tension"
    r = mpscreep("run", "configs/tension.yaml", "--out", run, "--set", "particles.spacing=0.002", "--quiet")
    assert r.returncode == 0, r.stderr
    times, steps = read_steps(run / "results.vtkhdf")
    assert len(steps) == 1
    with h5py.File(run / "preload.h5", "r") as f:
        fields = {name: f["fields"][name][:] for name in f["fields"]}
        surface = {name: f["surface"][name][:] for name in f["surface"]} if "surface" in f else None
    ids = steps[0]["particle_id"]
    want = expected(fields, ids)
    assert surface is not None, "the tension patch has a free edge"
    want.update(expected_surface(surface, ids))
    assert set(want) | {"particle_id", "_points"} == set(steps[0]), sorted(steps[0])
    assert np.isfinite(steps[0]["surface_von_mises"]).sum() > 0
    for name, value in want.items():
        np.testing.assert_array_equal(steps[0][name].reshape(value.shape), value, err_msg=name)


@pytest.mark.parametrize("field", ["von_mises"])
def test_stress_tensor_is_a_vtk_symmetric_tensor(mpscreep, tmp_path, field):
    """ParaView's tensor filters read 6 components as xx, yy, zz, xy, yz, xz: the von Mises
    stress computed from the VTK tensor equals the stored von Mises stress."""
    run = tmp_path / "sym"
    r = mpscreep("run", "configs/creep_plate_650C_symmetric.yaml", "--out", run, *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    _, steps = read_steps(run / "results.vtkhdf")
    s = steps[-1]["stress"]
    xx, yy, zz, xy = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    vm = np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * xy**2)
    np.testing.assert_allclose(vm, steps[-1][field], rtol=1e-12)


@pytest.fixture(scope="session")
def vtk93_python(repo_root) -> str:
    """The interpreter of .venv-vtk93 (VTK 9.3.1), made by scripts/setup.sh when missing."""
    if os.environ.get("MPS_SKIP_VTK93"):
        pytest.skip("MPS_SKIP_VTK93 is set: not reading results.vtkhdf with VTK 9.3.1")
    p = subprocess.run(["bash", "-c", 'source scripts/setup.sh && mps_ensure_venv_vtk93 && printf %s "$MPS_VTK93_PYTHON"'],
                       cwd=repo_root, capture_output=True, text=True, timeout=1200)
    assert p.returncode == 0, f"scripts/setup.sh could not make .venv-vtk93 (set MPS_SKIP_VTK93=1 to skip):\n{p.stderr}"
    return p.stdout


def pinned_vtk(repo_root) -> str:
    for line in (repo_root / "scripts" / "requirements.txt").read_text().splitlines():
        if line.startswith("vtk=="):
            return line.split("==", 1)[1].strip()
    raise AssertionError("vtk is not pinned in scripts/requirements.txt")


def test_vtkhdf_attributes_are_written_as_vtk_writes_them(mpscreep, tmp_path):
    """/VTKHDF `Type` is a scalar fixed-length ASCII string of exactly 16 bytes ("UnstructuredGrid",
    no padding, no terminator: what VTK 9.3 and 9.4 need), `Version` two 64-bit integers [2, 0]."""
    run = tmp_path / "sym"
    r = mpscreep("run", "configs/creep_plate_650C_symmetric.yaml", "--out", run, *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    with h5py.File(run / "results.vtkhdf", "r") as f:
        g = f["VTKHDF"]
        t = h5py.h5a.open(g.id, b"Type")
        tid = t.get_type()
        assert isinstance(tid, h5py.h5t.TypeStringID) and not tid.is_variable_str()
        assert tid.get_size() == len("UnstructuredGrid") == 16
        assert tid.get_cset() == h5py.h5t.CSET_ASCII
        assert tid.get_strpad() == h5py.h5t.STR_NULLPAD
        assert t.shape == ()
        raw = np.empty((), dtype="S16")
        t.read(raw)
        assert raw.tobytes() == b"UnstructuredGrid"
        v = h5py.h5a.open(g.id, b"Version")
        vt = v.get_type()
        assert isinstance(vt, h5py.h5t.TypeIntegerID)
        assert (vt.get_size(), vt.get_order(), vt.get_sign()) == (8, h5py.h5t.ORDER_LE, h5py.h5t.SGN_2)
        assert v.shape == (2,)
        np.testing.assert_array_equal(g.attrs["Version"], [2, 0])
        # Every other string attribute of the file is outside /VTKHDF (the root's provenance).
        def strings(name, obj):
            assert not any(isinstance(x, (str, bytes)) for x in obj.attrs.values()), name
        g.visititems(strings)


@pytest.mark.parametrize("which", ["pinned", "9.3.1"])
def test_every_step_and_array_reads_with_vtk(which, mpscreep, tmp_path, repo_root, request):
    """results.vtkhdf of a small creep run read with vtkHDFReader of the pinned VTK (.venv) and
    of VTK 9.3.1 (.venv-vtk93): every step and every array equals creep.h5."""
    python = sys.executable if which == "pinned" else request.getfixturevalue("vtk93_python")
    run = tmp_path / "sym"
    r = mpscreep("run", "configs/creep_plate_650C_symmetric.yaml", "--out", run, *SMALL, "--quiet")
    assert r.returncode == 0, r.stderr
    version, times, steps = dump_steps(python, run / "results.vtkhdf", tmp_path / "steps.npz")
    assert version == (pinned_vtk(repo_root) if which == "pinned" else "9.3.1")
    assert check_against_creep(run, (times, steps)) == 4  # t = 0 (preload), 1, 10, 100 h
