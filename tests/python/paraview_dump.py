"""Opens an XDMF file with ParaView's own reader and saves every time step as .npz:

    pvpython tests/python/paraview_dump.py /abs/path/OUT.xdmf READER out.npz

READER is `open` (paraview.simple.OpenDataFile: the reader ParaView picks for the file, as
File > Open does) or a reader proxy name (Xdmf3ReaderS, Xdmf3ReaderT). Run by
test_paraview.py with pvpython (ParaView's Python and numpy). The .npz holds
`paraview_version`, `reader` (the proxy's XML name), `times` (the reader's time steps) and per
step k `k/_points` and `k/<array>` for every point array. The path should have a directory
part: ParaView 5.11's Xdmf3 readers open the data file of a bare `OUT.xdmf` as
`OUT.xdmfOUT.xdmf.h5` and fail.
"""

import sys

import numpy as np
import paraview
from paraview import servermanager
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy


def main(path, reader_name, out):
    if reader_name == "open":
        reader = simple.OpenDataFile(path)
    else:
        reader = getattr(simple, reader_name)(FileName=path)
    if reader is None:
        print(f"ParaView has no reader for {path}", file=sys.stderr)
        return 1
    reader.UpdatePipelineInformation()
    times = [float(t) for t in reader.TimestepValues]
    data = {
        "paraview_version": np.array(f"{paraview.servermanager.vtkSMProxyManager.GetVersionMajor()}."
                                     f"{paraview.servermanager.vtkSMProxyManager.GetVersionMinor()}."
                                     f"{paraview.servermanager.vtkSMProxyManager.GetVersionPatch()}"),
        "reader": np.array(reader.GetXMLName()),
        "times": np.array(times, dtype=float),
    }
    for k, t in enumerate(times or [0.0]):
        reader.UpdatePipeline(t)
        grid = servermanager.Fetch(reader)
        if grid is None or not hasattr(grid, "GetPoints") or grid.GetPoints() is None:
            print(f"{path}: step {k} (t = {t}): {reader.GetXMLName()} gave no points", file=sys.stderr)
            return 1
        pd = grid.GetPointData()
        for i in range(pd.GetNumberOfArrays()):
            data[f"{k}/{pd.GetArrayName(i)}"] = vtk_to_numpy(pd.GetArray(i)).copy()
        data[f"{k}/_points"] = vtk_to_numpy(grid.GetPoints().GetData()).copy()
    np.savez(out, **data)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
