"""export_xdmf.py: meshio and VTK's XDMF reader (the one ParaView ships) read the export
back, and every value equals creep.h5's (or preload.h5's for an elastic run)."""

from __future__ import annotations

import os

import meshio
import numpy as np
import pytest

from mpspost import Run

TENSORS = ("strain", "stress", "eps_c1", "eps_c2", "eps_c3")


def read_back(xdmf):
    """(points, cells, [(t, point_data)]) through meshio.xdmf.TimeSeriesReader."""
    with meshio.xdmf.TimeSeriesReader(str(xdmf)) as r:
        points, cells = r.read_points_cells()
        steps = [r.read_data(k)[:2] for k in range(r.num_steps)]
    return points, cells, steps


def expected(fields, idx):
    """The point data export_xdmf.py promises, computed here from the file's fields."""
    out = {}
    for name, a in fields.items():
        a = a[idx]
        if name == "U":
            out["U"] = np.column_stack([a, np.zeros(len(a))])
        elif name in TENSORS:
            for j, c in enumerate(("xx", "yy", "xy")):
                out[f"{name}_{c}"] = a[:, j]
        else:
            out[name] = a
    if "eps_c1" in fields:
        e = (fields["eps_c1"] + fields["eps_c2"] + fields["eps_c3"])[idx]
        for j, c in enumerate(("xx", "yy", "xy")):
            out[f"eps_c_{c}"] = e[:, j]
        out["eps_c"] = np.sqrt(2 / 3 * (e[:, 0] ** 2 + e[:, 1] ** 2 + (e[:, 0] + e[:, 1]) ** 2 + 2 * e[:, 2] ** 2))
    return out


def check_steps(steps, run, frames, times, idx):
    parts = run.particles()
    assert [t for t, _ in steps] == list(times)
    for (t, pd), fields in zip(steps, frames):
        want = expected(fields, idx)
        assert set(pd) == set(want) | {"kind", "volume", "index"}
        for name, a in want.items():
            np.testing.assert_array_equal(pd[name], a, err_msg=f"{name} at t = {t}")
        np.testing.assert_array_equal(pd["kind"], parts.kind[idx])
        np.testing.assert_array_equal(pd["volume"], parts.volume[idx])
        np.testing.assert_array_equal(pd["index"], idx)


def test_creep_run_round_trips_through_meshio(run_case, script, tmp_path):
    d = run_case("creep_plate_650C_symmetric")
    out = tmp_path / "sub" / "sym.xdmf"
    out.parent.mkdir()
    p = script("export_xdmf.py", d, "-o", out, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "200 particles (body only), 5 time steps from creep.h5 (0, 1, 10, 100, 1000 h)" in p.stdout
    assert (tmp_path / "sub" / "sym.xdmf.h5").is_file()
    run = Run(d)
    parts = run.particles()
    idx = np.nonzero(parts.body)[0]
    points, cells, steps = read_back(out)
    np.testing.assert_array_equal(points[:, :2], parts.position[idx])
    assert not points[:, 2].any()
    assert [(c.type, len(c.data)) for c in cells] == [("vertex", 200)]
    check_steps(steps, run, [run.frame(k) for k in range(5)], run.times(), idx)
    # Uniform stress: eps_c at 1000 h is the closed form's 9.556e-3 (docs/creep-laws.md).
    assert steps[-1][1]["eps_c"] == pytest.approx(9.556e-3, rel=1e-3)


def test_all_particles_keeps_ghosts_in_file_order(run_case, script, tmp_path):
    d = run_case("creep_plate_650C")
    out = tmp_path / "all.xdmf"
    p = script("export_xdmf.py", d, "-o", out, "--all-particles")
    assert p.returncode == 0, p.stderr
    run = Run(d)
    parts = run.particles()
    assert sorted(set(parts.kind.tolist())) == [0, 1]  # body and clamp ghosts
    points, cells, steps = read_back(out)
    assert len(points) == parts.n == 230
    check_steps(steps, run, [run.frame(k) for k in range(5)], run.times(), np.arange(parts.n))


def test_elastic_run_exports_the_preload(run_case, script, tmp_path):
    d = run_case("tension")
    out = tmp_path / "t.xdmf"
    p = script("export_xdmf.py", d, "-o", out)
    assert p.returncode == 0, p.stderr
    assert "1 time steps from preload.h5 (an elastic run)" in p.stdout
    run = Run(d)
    idx = np.nonzero(run.particles().body)[0]
    _, _, steps = read_back(out)
    check_steps(steps, run, [run.preload()], [0.0], idx)


def test_vtk_xdmf_reader_sees_one_grid_with_every_time_step(run_case, script, tmp_path):
    """VTK's vtkXdmfReader (ParaView's "Xdmf Reader"): one unstructured grid, not a
    multiblock with a second static copy of the mesh, with the time steps of creep.h5."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader

    d = run_case("relaxation_600C")
    out = tmp_path / "r.xdmf"
    assert script("export_xdmf.py", d, "-o", out).returncode == 0
    run = Run(d)
    reader = vtkXdmfReader()
    reader.SetFileName(str(out))
    reader.UpdateInformation()
    info = reader.GetOutputInformation(0)
    assert list(info.Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS())) == list(run.times())
    reader.UpdateTimeStep(100.0)
    grid = reader.GetOutputDataObject(0)
    assert grid.GetClassName() == "vtkUnstructuredGrid"
    body = run.particles().body
    assert grid.GetNumberOfPoints() == grid.GetNumberOfCells() == int(body.sum())
    pd = grid.GetPointData()
    frame = run.frame(run.time_index(100.0))
    np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("U"))[:, :2], frame["U"][body])
    np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("stress_yy")), frame["stress"][body, 1])
    assert vtk_to_numpy(pd.GetArray("kind")).tolist() == [0] * int(body.sum())


def test_meshio_read_cannot_and_the_documented_time_series_reader_can(run_case, script, repo_root, tmp_path):
    """meshio.read reads one grid only: on the export's temporal collection it prints
    "Unknown section 'Grid'." and ends the process (SystemExit, meshio 5.3.5). The snippet of
    docs/postprocessing.md (meshio.xdmf.TimeSeriesReader) reads every step; it is run here as
    the page prints it, on an export named as in the page."""
    d = run_case("creep_plate_650C_symmetric")
    out = tmp_path / "creep_plate.xdmf"
    assert script("export_xdmf.py", d, "-o", out).returncode == 0
    with pytest.raises(meshio.ReadError, match="Unknown section 'Grid'"):
        meshio.xdmf.read(str(out))
    with pytest.raises(SystemExit):
        meshio.read(str(out))
    page = (repo_root / "docs" / "postprocessing.md").read_text()
    start = page.index("```python\nimport meshio\n") + len("```python\n")
    snippet = page[start:page.index("```", start)]
    assert "meshio.xdmf.TimeSeriesReader(\"creep_plate.xdmf\")" in snippet
    names = {}
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(snippet, "docs/postprocessing.md", "exec"), names)
    finally:
        os.chdir(cwd)
    run = Run(d)
    idx = np.nonzero(run.particles().body)[0]
    steps = names["steps"]
    assert [t for t, _ in steps] == list(run.times())
    check_steps(steps, run, [run.frame(k) for k in range(len(steps))], run.times(), idx)
    np.testing.assert_array_equal(names["points"][:, :2], run.particles().position[idx])
