"""STATUS: INCOMPLETE - ccx 2.20 (Debian) stops on this deck with "*ERROR in e_c3d: nonpositive
jacobian" in the first iteration of the elastic step, although every element has a positive
Jacobian at all its integration points (checked in Python). Found so far: with metres every
element is rejected; in mm (used here) some are; a single element of the mesh passes when
it is alone, renumbered 1-8, and fails in the full node list; shifting x by 100 mm or making
the interior edges straight moves the failure to other elements. Not resolved, so there is
no CalculiX comparison yet.

Cross-check of case 2 (plate with a hole, Norton n = 5) with CalculiX (Debian calculix-ccx).

Writes a deck with a structured mesh of 8-node plane-stress quadrilaterals (CPS8; CalculiX
expands them to 3-D 20-node bricks internally) on the same mapped grid as femcreep.py
(corner nodes and the midside nodes on the hole are images of their parameter points, the
other midside nodes are edge midpoints: with curved interior edges ccx 2.20 rejects some
elements with "nonpositive jacobian"), *CREEP, LAW=NORTON
(eps_dot = A sigma^n t^m, m = 0), an elastic *STATIC step and a *VISCO step to 1000 h; runs
ccx single-threaded and reads the nodal results of the .frd file (stresses extrapolated from
the integration points and averaged over the elements at a node; (a, 0) and (0, a) are
corners of one element each). The deck is in mm (N/mm^2 = MPa): with metres, ccx 2.20 reports
"nonpositive jacobian" for every element, and in mm still for the elements with a node on x = 0
(found by bisection; a single element passes once shifted), so the model is shifted by
100 mm in x (the symmetry plane is x = 100 mm; stresses and u_y are unaffected). Compares sigma_yy(a,0), sigma_xx(0,a) and the mean u_y of
y = H (Simpson rule on each quadratic edge) with tests/data/fe_reference/plate_n5.csv.

    python ccx_n5.py [--nt 32 --nr 24 --cetol 1e-5 --work /tmp/ccx_n5]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import femcreep as fc  # noqa: E402

A_N5 = 1e-5 / fc.T_NOM ** 5
X_SHIFT_MM = 100.0  # ccx 2.20 reports "nonpositive jacobian" for CPS8 elements with nodes on x = 0
TIMES = [1.0, 10.0, 100.0, 1000.0]


def deck(nt, nr, beta, cetol, dtmax):
    NI, NJ = 2 * nr + 1, 2 * nt + 1
    nid = -np.ones((NI, NJ), dtype=int)
    coords = []
    for I in range(NI):
        for J in range(NJ):
            if I % 2 == 1 and J % 2 == 1:
                continue
            nid[I, J] = len(coords) + 1
            if (I % 2 == 1 or J % 2 == 1) and I > 0:
                # midside node off the hole: the midpoint of its corners (straight edges)
                if I % 2 == 1:
                    c = [(I - 1, J), (I + 1, J)]
                else:
                    c = [(I, J - 1), (I, J + 1)]
                pts = [fc.plate_map(np.array(a / (2 * nr)), np.array(b / (2 * nt)), beta) for a, b in c]
                coords.append(0.5 * (pts[0] + pts[1]))
            else:
                coords.append(fc.plate_map(np.array(I / (2 * nr)), np.array(J / (2 * nt)), beta))
    coords = np.array(coords)[:, :, ] if False else np.array([[float(c[0]), float(c[1])] for c in coords])
    lines = ["*HEADING", "plate with a hole, Norton n = 5 (mpscreep fe_reference cross-check)", "*NODE"]
    for k, (x, y) in enumerate(coords, 1):
        lines.append(f"{k}, {1e3 * x + X_SHIFT_MM:.15e}, {1e3 * y:.15e}, 0.0")  # mm, shifted
    lines.append("*ELEMENT, TYPE=CPS8, ELSET=EALL")
    eid = 0
    top_faces = []
    for i in range(nr):
        for j in range(nt):
            I, J = 2 * i, 2 * j
            n = [nid[I, J], nid[I + 2, J], nid[I + 2, J + 2], nid[I, J + 2],
                 nid[I + 1, J], nid[I + 2, J + 1], nid[I + 1, J + 2], nid[I, J + 1]]
            eid += 1
            lines.append(f"{eid}, " + ", ".join(str(v) for v in n))
            if i == nr - 1 and j >= nt // 2:
                top_faces.append(eid)  # face 2 (nodes 2-3) lies on y = H
    xsym = [nid[I, NJ - 1] for I in range(NI)]
    ysym = [nid[I, 0] for I in range(NI)]

    def nset(name, ids):
        out = [f"*NSET, NSET={name}"]
        for k in range(0, len(ids), 12):
            out.append(", ".join(str(v) for v in ids[k:k + 12]))
        return out
    lines += nset("XSYM", xsym) + nset("YSYM", ysym)
    lines += ["*MATERIAL, NAME=SS", "*ELASTIC", f"{fc.E_MOD}, {fc.NU}", "*CREEP, LAW=NORTON",
              f"{A_N5:.12e}, 5.0, 0.0", "*SOLID SECTION, ELSET=EALL, MATERIAL=SS", "1.0",
              "*TIME POINTS, NAME=TP"] + [", ".join(f"{t:g}" for t in TIMES)]
    lines += ["*STEP", "*STATIC", "*BOUNDARY", "XSYM, 1, 1", "YSYM, 2, 2", "*DLOAD"]
    lines += [f"{e}, P2, {-fc.T_NOM}" for e in top_faces]
    lines += ["*NODE FILE", "U", "*EL FILE", "S", "*END STEP"]
    lines += ["*STEP, INC=1000000", f"*VISCO, CETOL={cetol:g}", f"1e-4, 1000., 1e-9, {dtmax:g}",
              "*NODE FILE, TIME POINTS=TP", "U", "*EL FILE, TIME POINTS=TP", "S", "*END STEP"]
    # top-edge nodes in order of x, for the Simpson rule
    top = [nid[NI - 1, J] for J in range(NJ - 1, nt - 1, -1)]  # phi from 1 down to 1/2: x from 0 to W
    return "\n".join(lines) + "\n", coords, nid, top


def read_frd(fn):
    """{(step_time_index): {'DISP': {node: vals}, 'STRESS': {...}, 'time': t}} in file order."""
    blocks = []
    cur = None
    with open(fn) as fh:
        for line in fh:
            if line.startswith("  100CL"):
                t = float(line[12:24])
                cur = {"time": t}
                blocks.append(cur)
                name = None
            elif line.startswith(" -4") and cur is not None:
                name = line.split()[1]
                cur[name] = {}
            elif line.startswith(" -1") and cur is not None and name is not None:
                node = int(line[3:13])
                vals = [float(line[13 + 12 * k:25 + 12 * k]) for k in range((len(line.rstrip()) - 13) // 12)]
                cur[name][node] = vals
            elif line.startswith(" -3"):
                name = None
    # merge blocks with the same time (DISP and STRESS come as separate blocks)
    out = []
    for b in blocks:
        if out and abs(out[-1]["time"] - b["time"]) < 1e-12 and not any(k in out[-1] for k in b if k != "time"):
            out[-1].update(b)
        else:
            out.append(b)
    return out


def rows_preview(blocks, n_a0, n_0a):
    return [(b["time"], b["STRESS"][n_a0][1], b["STRESS"][n_0a][0]) for b in blocks if "STRESS" in b]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nt", type=int, default=32)
    ap.add_argument("--nr", type=int, default=24)
    ap.add_argument("--beta", type=float, default=2.2)
    ap.add_argument("--cetol", type=float, default=1e-5)
    ap.add_argument("--dtmax", type=float, default=20.0)
    ap.add_argument("--work", default="/tmp/ccx_n5")
    ap.add_argument("--ref", default=os.path.join(HERE, "..", "..", "tests", "data", "fe_reference", "plate_n5.csv"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "tests", "data", "fe_reference", "ccx_n5_comparison.txt"))
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    text, coords, nid, top = deck(args.nt, args.nr, args.beta, args.cetol, args.dtmax)
    job = os.path.join(args.work, "plate")
    with open(job + ".inp", "w") as fh:
        fh.write(text)
    env = dict(os.environ, OMP_NUM_THREADS="1", CCX_NPROC_EQUATION_SOLVER="1", CCX_NPROC_RESULTS="1",
               CCX_NPROC_STIFFNESS="1")
    t0 = time.time()
    ccx = shutil.which("ccx")
    r = subprocess.run([ccx, "-i", "plate"], cwd=args.work, env=env, capture_output=True, text=True)
    wall = time.time() - t0
    with open(job + ".log", "w") as fh:
        fh.write(r.stdout + r.stderr)
    if r.returncode != 0 or not os.path.exists(job + ".frd"):
        print(r.stdout[-3000:], r.stderr[-3000:])
        raise SystemExit("ccx failed")
    blocks = read_frd(job + ".frd")
    n_a0 = nid[0, 0]
    n_0a = nid[0, -1]
    xt = coords[np.array(top) - 1, 0]
    if not os.path.exists(args.ref):
        for b in blocks:
            print(b["time"], sorted(k for k in b if k != "time"))
        print(rows_preview(blocks, n_a0, n_0a))
        return
    ref = np.genfromtxt(args.ref, delimiter=",", comments="#", names=True)
    rows = []
    # first block: end of the static step (time 1 of step 1); then the VISCO time points
    for k, b in enumerate(blocks):
        if "STRESS" not in b or "DISP" not in b:
            continue
        syy = b["STRESS"][n_a0][1]
        sxx = b["STRESS"][n_0a][0]
        uy = 1e-3 * np.array([b["DISP"][n][1] for n in top])  # mm -> m
        # Simpson on each quadratic edge (nodes 0,1,2 / 2,3,4 / ...)
        s = 0.0
        for e in range(0, len(top) - 1, 2):
            L = xt[e + 2] - xt[e]
            s += L / 6.0 * (uy[e] + 4 * uy[e + 1] + uy[e + 2])
        rows.append((b["time"], syy, sxx, s / fc.W_PLATE))
    # the static step is reported at its step time 1.0 too: the first row is t = 0 (elastic)
    lines = [f"# CalculiX {subprocess.run([ccx, '-v'], capture_output=True, text=True).stdout.strip()} cross-check of "
             "plate_n5.csv (scripts/fe_reference/ccx_n5.py)",
             f"# mesh: {args.nt} x {args.nr} CPS8 (same mapped grid as femcreep level with nt = {args.nt}), "
             f"*VISCO CETOL = {args.cetol:g}, max increment {args.dtmax:g} h; ccx wall time {wall:.0f} s, 1 thread",
             "# nodal stresses of the .frd (extrapolated from the integration points); u_y mean by Simpson on the top edge",
             "t_h, syy_a0_ccx, syy_a0_ref, rel_diff, sxx_0a_ccx, sxx_0a_ref, rel_diff, uy_mean_ccx, uy_mean_ref, rel_diff"]
    tlist = [0.0] + TIMES
    for (tb, syy, sxx, uy), t in zip(rows, tlist):
        i = int(np.argmin(np.abs(ref["t_h"] - t)))
        rs, rx, ru = ref["syy_a0"][i], ref["sxx_0a"][i], ref["uy_mean"][i]
        lines.append(f"{t:g}, {syy:.5f}, {rs:.5f}, {syy / rs - 1:.2e}, {sxx:.5f}, {rx:.5f}, {sxx / rx - 1:.2e}, "
                     f"{uy:.8e}, {ru:.8e}, {uy / ru - 1:.2e}")
    print("\n".join(lines))
    with open(args.out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
