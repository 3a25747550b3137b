"""Reads every step of a VTKHDF file with VTK's vtkHDFReader and saves what it gave as .npz:

    PYTHON tests/python/vtkhdf_dump.py results.vtkhdf out.npz

Run by test_results_vtkhdf.py with the interpreter of .venv (the pinned VTK) and of
.venv-vtk93 (VTK 9.3.1), so it imports nothing but vtkmodules and numpy. The .npz holds
`vtk_version`, `times` (the reader's TIME_STEPS), `n_steps`, and per step k `k/_points`,
`k/_cells` (number of cells) and `k/<array>` for every point array. Exit 1 with VTK's
messages on stderr when the reader fails.
"""

import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkVersion
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkIOHDF import vtkHDFReader


def main(path: str, out: str) -> int:
    reader = vtkHDFReader()
    reader.SetFileName(path)
    if not reader.CanReadFile(path):
        print(f"vtkHDFReader cannot read {path}", file=sys.stderr)
        return 1
    reader.UpdateInformation()
    n = reader.GetNumberOfSteps()
    if n < 1:  # also what a reader that rejected the file reports (its messages are on stderr)
        print(f"{path}: vtkHDFReader found no step", file=sys.stderr)
        return 1
    times = reader.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS()) or []
    data = {"vtk_version": np.array(vtkVersion.GetVTKVersion()), "times": np.array(times, dtype=float),
            "n_steps": np.array(n)}
    for k in range(n):
        reader.SetStep(k)
        reader.Update()
        output = reader.GetOutput()
        if output is None or output.GetPoints() is None:
            print(f"{path}: step {k}: vtkHDFReader gave no points", file=sys.stderr)
            return 1
        pd = output.GetPointData()
        for i in range(pd.GetNumberOfArrays()):
            data[f"{k}/{pd.GetArrayName(i)}"] = vtk_to_numpy(pd.GetArray(i)).copy()
        data[f"{k}/_points"] = vtk_to_numpy(output.GetPoints().GetData()).copy()
        data[f"{k}/_cells"] = np.array(output.GetNumberOfCells())
    np.savez(out, **data)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
