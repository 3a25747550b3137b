#!/usr/bin/env python3
"""Export the particles of an mpscreep run as an XDMF3 time series for ParaView.

Writes OUT.xdmf (XML) and its heavy data OUT.xdmf.h5 beside it: the body particles (with
--all-particles also the ghosts and mirror images) as Polyvertex cells at their reference
positions (z = 0), and at every output time of creep.h5 the point data

  U                                 displacement (u, v, 0), m (ParaView: Warp By Vector)
  R, D                              rotation and divergence, 1
  stress_xx, stress_yy, stress_xy   in-plane stress, MPa
  stress_zz, von_mises              MPa
  strain_xx, strain_yy, strain_xy   total strain, 1
  eps_c1_xx ... eps_c3_xy           the creep strains of the three units, 1
  eps_c_xx, eps_c_yy, eps_c_xy      their sum, 1
  eps_c                             equivalent creep strain of the sum, 1

(those the run wrote: output.fields), and the constants kind (0 body, 1 fixed ghost,
2 mirror image), volume (m^3) and index (the particle's row in particles.h5). Values are
copied exactly (float64). An elastic run (no creep.h5) is exported as one time step, the
preload at t = 0.

Every time step is a Uniform grid that refers to the same geometry and topology in OUT.xdmf.h5,
so ParaView's XDMF readers show one block with a time series (meshio's TimeSeriesWriter
adds a second, static copy of the mesh: meshio issue #1399). meshio reads the file with
meshio.xdmf.TimeSeriesReader (below); meshio.read does not (meshio 5.3.5 reads a single grid
only: it prints "Unknown section 'Grid'." and ends the process with SystemExit).

The data file is named OUT.xdmf.h5 so that it cannot be a file of the run directory: an
output (OUT.xdmf or OUT.xdmf.h5) that would replace a file of a run directory (scene.yaml,
particles.h5, ..., results.vtkhdf, restart/, frames/), any HDF5 file with the root
attribute schema mpscreep/N, or a link to one of them, is refused (exit 2) before anything
is written.
"""

from __future__ import annotations

import os
import sys
import xml.etree.ElementTree as ET

import mpspost  # noqa: F401  (first: with the wrong interpreter it says how to run this script)
import numpy as np

from mpspost.cli import ArgumentParser, main_wrapper
from mpspost.errors import Failure, InputError
from mpspost.fields import COMPONENTS, CREEP_UNITS, creep_eq, creep_strain
from mpspost.run import Run, output_path, refuse_overwrite

EXAMPLE = """\
examples:
  python scripts/export_xdmf.py runs/creep_plate_650C -o creep_plate.xdmf   # + creep_plate.xdmf.h5
  python scripts/export_xdmf.py runs/relaxation_600C -o out/relax.xdmf --all-particles

  # reading it back in Python
  import meshio
  with meshio.xdmf.TimeSeriesReader("creep_plate.xdmf") as r:
      points, cells = r.read_points_cells()
      for k in range(r.num_steps):
          t, point_data, cell_data = r.read_data(k)

exit codes: 0 done; 1 unreadable data or the files cannot be written; 2 bad input (no
such directory, not a run directory, an unfinished march, a foreign file, a bad option, an
output that would replace a file of a run directory or an mpscreep file)
"""


def parse_args(argv):
    """The command line."""
    p = ArgumentParser(prog="export_xdmf.py", description=__doc__, epilog=EXAMPLE)
    p.add_argument("run_dir", metavar="RUN_DIR", help="the run directory")
    p.add_argument("-o", "--output", required=True, metavar="OUT.xdmf",
                   help="the XDMF file to write (its data go to OUT.xdmf.h5 beside it)")
    p.add_argument("--all-particles", action="store_true",
                   help="also the ghost (fixed) and mirror particles (default: body particles only)")
    return p.parse_args(argv)


def point_data(fields: dict, idx: np.ndarray) -> dict:
    """The point data of one frame at the particles `idx`: U with 3 components, tensors
    split into _xx, _yy, _xy scalars, the summed creep strain and its equivalent."""
    out = {}
    for name, a in fields.items():
        a = np.asarray(a)[idx]
        if name == "U":
            out["U"] = np.column_stack([a, np.zeros(len(a))])
        elif a.ndim == 2:
            for comp, j in COMPONENTS.items():
                out[f"{name}_{comp}"] = a[:, j]
        else:
            out[name] = a
    if all(n in fields for n in CREEP_UNITS):
        sub = {n: np.asarray(fields[n])[idx] for n in CREEP_UNITS}
        total = creep_strain(sub)
        for comp, j in COMPONENTS.items():
            out[f"eps_c_{comp}"] = total[:, j]
        out["eps_c"] = creep_eq(sub)
    return {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in out.items()}


def _data_item(parent, h5name, path, array):
    """A DataItem referring to dataset `path` of the HDF5 file `h5name`."""
    kind, prec = ("Int", "8") if np.issubdtype(array.dtype, np.integer) else ("Float", "8")
    item = ET.SubElement(parent, "DataItem", DataType=kind, Precision=prec, Format="HDF",
                         Dimensions=" ".join(map(str, array.shape)))
    item.text = f"{h5name}:{path}"
    return item


def data_path(xdmf_path: str) -> str:
    """The heavy-data file of OUT.xdmf: OUT.xdmf.h5 (never a name of a run directory's file)."""
    return xdmf_path + ".h5"


def write_xdmf(xdmf_path: str, points: np.ndarray, steps: list, constants: dict) -> str:
    """Writes the XDMF file and OUT.xdmf.h5: `points` [n, 3], `steps` a list of (time, point
    data dict), `constants` point data shared by every step. Both files are written to
    temporary names and renamed. Returns the path of OUT.xdmf.h5."""
    import h5py

    h5_path = data_path(xdmf_path)
    h5name = os.path.basename(h5_path)
    n = len(points)
    topology = np.arange(n, dtype=np.int64).reshape(n, 1)
    root = ET.Element("Xdmf", Version="3.0")
    collection = ET.SubElement(ET.SubElement(root, "Domain"), "Grid", Name="particles",
                               GridType="Collection", CollectionType="Temporal")
    tmp_h5, tmp_xml = f"{h5_path}.tmp-{os.getpid()}", f"{xdmf_path}.tmp-{os.getpid()}"
    try:
        with h5py.File(tmp_h5, "w") as f:
            f["mesh/points"] = points
            f["mesh/topology"] = topology
            for name, a in constants.items():
                f[f"constant/{name}"] = a
            for k, (t, data) in enumerate(steps):
                grid = ET.SubElement(collection, "Grid", Name=f"step {k}", GridType="Uniform")
                ET.SubElement(grid, "Time", Value=repr(float(t)))
                topo = ET.SubElement(grid, "Topology", TopologyType="Polyvertex",
                                     NumberOfElements=str(n), NodesPerElement="1")
                _data_item(topo, h5name, "/mesh/topology", topology)
                _data_item(ET.SubElement(grid, "Geometry", GeometryType="XYZ"), h5name,
                           "/mesh/points", points)
                for name, a in data.items():
                    f[f"step{k:06d}/{name}"] = a
                for name, a, path in [*((nm, a, f"/step{k:06d}/{nm}") for nm, a in data.items()),
                                      *((nm, a, f"/constant/{nm}") for nm, a in constants.items())]:
                    attr = ET.SubElement(grid, "Attribute", Name=name, Center="Node",
                                         AttributeType="Vector" if a.ndim == 2 else "Scalar")
                    _data_item(attr, h5name, path, a)
        ET.indent(root)
        ET.ElementTree(root).write(tmp_xml, encoding="utf-8", xml_declaration=True)
        os.replace(tmp_h5, h5_path)
        os.replace(tmp_xml, xdmf_path)
    except OSError as e:
        for p in (tmp_h5, tmp_xml):
            if os.path.exists(p):
                os.unlink(p)
        raise Failure(f"{xdmf_path}: cannot write: {e.strerror or e}") from None
    return h5_path


def main(argv=None):
    """Reads every output time of the run and writes OUT.xdmf and OUT.xdmf.h5."""
    args = parse_args(argv)
    run = Run(args.run_dir)
    out = output_path(args.output, ".xdmf", [run])
    refuse_overwrite(data_path(out), [run])
    parts = run.particles()
    idx = np.arange(parts.n) if args.all_particles else np.nonzero(parts.body)[0]
    if run.has("creep"):
        times = run.times()
        steps = [(t, point_data(run.frame(k), idx)) for k, t in enumerate(times)]
        source = "creep.h5"
    else:
        if run.is_creep_scene:
            run.require_creep("export_xdmf.py")  # says why: an unfinished or stopped march
        steps = [(0.0, point_data(run.preload(), idx))]
        source = "preload.h5 (an elastic run)"
    if not steps:
        raise InputError(f"{run.file('creep.h5')}: no output time")
    points = np.zeros((len(idx), 3))
    points[:, :2] = parts.position[idx]
    constants = {"kind": parts.kind[idx].astype(np.int64), "volume": parts.volume[idx],
                 "index": idx.astype(np.int64)}
    h5_path = write_xdmf(out, points, steps, constants)
    names = sorted({*steps[0][1], *constants})
    print(f"run: {run.path}")
    print(f"wrote {out} and {h5_path}: {len(idx)} particles"
          f"{'' if args.all_particles else ' (body only)'}, {len(steps)} time steps from {source} "
          f"({', '.join(f'{t:g}' for t, _ in steps)} h); point data {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main_wrapper(main, "export_xdmf.py"))
