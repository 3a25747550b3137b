"""Creep references for the quarter plate with a hole (cases 1-3 of
tests/data/fe_reference/README.md) and the elastic Kirsch check, with scikit-fem P2
triangles (femcreep.py).

    python plate.py --case elastic          # Kirsch check and elastic convergence (~1 min)
    python plate.py --case n1               # Norton n = 1
    python plate.py --case n5               # Norton n = 5
    python plate.py --case ornl             # ornl-304h, hardening units, 650 C

Each creep case runs the mesh levels 0..3 (8, 16, 32, 64 cells on the hole quarter) on the
log-spaced step grid with M steps per decade from 1e-6 h to 1000 h, and level 2 again with
2M steps per decade (time convergence). Written to --out (default tests/data/fe_reference):
plate_<case>.csv (history of the point values, 20 rows per decade from 1e-3 h),
plate_<case>_ligament.csv (sigma_yy on y = 0 at t = 0 and 1000 h), plate_<case>_convergence.txt.
Raw runs are cached in --cache (npz) so a rerun only redoes what is missing.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import femcreep as fc  # noqa: E402

A, W, H = fc.A_HOLE, fc.W_PLATE, fc.H_PLATE
NLIG = 20
LIG_X = A + (W - A) * np.arange(NLIG) / (NLIG - 1)
PROBES = [("hole_x", A, 0.0), ("hole_y", 0.0, A)] + [(f"lig{i}", float(x), 0.0) for i, x in enumerate(LIG_X[1:], 1)]
# point index of each ligament point (0 = hole_x)
LIG_IDX = [0] + list(range(2, 2 + NLIG - 1))

CASES = {
    "n1": dict(law=lambda: fc.NortonV(1e-5 / fc.T_NOM, 1.0), title="Norton n = 1, A = 1e-5/88.263 /MPa/h"),
    "n5": dict(law=lambda: fc.NortonV(1e-5 / fc.T_NOM ** 5, 5.0), title="Norton n = 5, A = 1e-5/88.263^5 /MPa^5/h"),
    "ornl": dict(law=lambda: fc.Ornl304HV(650.0), title="ornl-304h at 650 C, hardening units"),
}

OUT_T = np.concatenate([[0.0], 1e-3 * 10.0 ** (np.arange(121) / 20.0)])  # 0, 1e-3 ... 1e3 h
KEY_T = [0.0, 1.0, 10.0, 100.0, 1000.0]


def run(case, level, M, cache):
    fn = os.path.join(cache, f"plate_{case}_L{level}_M{M}.npz")
    if os.path.exists(fn):
        d = np.load(fn)
        return {k: d[k] for k in d.files}
    law = CASES[case]["law"]()
    mesh, nt, nr = fc.level_mesh(level)
    P = fc.Plate(mesh, law, probes=PROBES)
    t0 = time.time()
    steps = fc.log_steps(1000.0, M, 1e-6)
    res = P.march_grid(steps)
    wall = time.time() - t0
    mean, spread = P.point_values(res["probes"])
    T = res["t"]
    sel = [int(np.argmin(np.abs(T - t))) for t in OUT_T]
    assert np.allclose(T[sel], OUT_T, rtol=1e-9, atol=0)
    out = dict(t=T[sel], pts=mean[sel], spread=spread[sel], uy=res["uy"][sel], wall=wall,
               ndof=P.ndof, nel=mesh.t.shape[1], nt=nt, nr=nr, nstep=res["nstep"], nsplit=res["nsplit"],
               nfact=res["nfact"], nsolve=res["nsolve"], errmax=res["errmax"])
    np.savez(fn, **out)
    return out


def richardson(v):
    """Values on levels L-2, L-1, L (h halving): observed order and error of the finest.
    Order outside [1, 6] (or differences at round-off) -> the last difference is the error."""
    v = np.asarray(v, dtype=float)
    d1 = v[1] - v[0]
    d2 = v[2] - v[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log2(np.abs(d1) / np.abs(d2))
    ok = np.isfinite(p) & (p >= 1.0) & (p <= 6.0)
    err = np.where(ok, np.abs(d2) / (2.0 ** np.where(ok, p, 1.0) - 1.0), np.abs(d2))
    return p, err


def elastic_study(out, say):
    say("== Elastic check (t = 0) ==")
    say("Kirsch check: the same quarter plate loaded on x = W and y = H by the exact traction of Kirsch's "
        "infinite-plate field (remote sigma_yy = 88.263 MPa), so the exact solution is Kirsch's: "
        "sigma_yy(a,0) = 3 * 88.263 = 264.789, sigma_xx(0,a) = -88.263 MPa.")
    law = fc.NortonV(1e-5 / fc.T_NOM, 1.0)
    rows = []
    for L in range(0, 5):
        mesh, nt, nr = fc.level_mesh(L)
        for load in ("kirsch", "uniform"):
            P = fc.Plate(mesh, law, probes=PROBES[:2], load=load)
            u, sig = P.elastic()
            mean, spread = P.point_values(sig[P.nqp:][None])
            rows.append((L, load, P.ndof, mean[0, 0, 1], mean[0, 1, 0], float(P.g_uy @ u), spread[0, 0, 1],
                         spread[0, 1, 0]))
    ex = fc.kirsch(A, 0.0, fc.T_NOM)[1], fc.kirsch(0.0, A, fc.T_NOM)[0]
    say(f"{'level':>5} {'ndof':>7} {'syy(a,0)':>14} {'err':>9} {'sxx(0,a)':>14} {'err':>9} {'spread syy':>10}")
    for r in rows:
        if r[1] == "kirsch":
            say(f"{r[0]:5d} {r[2]:7d} {r[3]:14.8f} {r[3] - ex[0]:9.2e} {r[4]:14.8f} {r[4] - ex[1]:9.2e} {r[6]:10.2e}")
    ek = [abs(r[3] - ex[0]) for r in rows if r[1] == "kirsch"]
    say("observed order of the sigma_yy(a,0) error: " + " ".join(f"{math.log2(ek[i] / ek[i + 1]):.2f}" for i in range(len(ek) - 1)))
    say("Uniform traction t_y = 88.263 MPa on y = H (the reference problem):")
    say(f"{'level':>5} {'ndof':>7} {'syy(a,0)':>14} {'sxx(0,a)':>14} {'mean u_y':>18} {'spread syy':>10}")
    uni = [r for r in rows if r[1] == "uniform"]
    for r in uni:
        say(f"{r[0]:5d} {r[2]:7d} {r[3]:14.8f} {r[4]:14.8f} {r[5]:18.12e} {r[6]:10.2e}")
    for name, j in (("syy(a,0)", 3), ("sxx(0,a)", 4), ("mean u_y", 5)):
        v = [r[j] for r in uni]
        p, e = richardson(v[-3:])
        say(f"  {name}: finest {v[-1]:.10g}, observed order {float(p):.2f}, Richardson error estimate {float(e):.2e} "
            f"(relative {float(e) / abs(v[-1]):.1e})")
    say(f"  stress concentration (gross) sigma_yy(a,0)/88.263 = {uni[-1][3] / fc.T_NOM:.5f}; for comparison Heywood's "
        "finite-width formula for a long strip, Kt_gross = (2 + (1 - d/W)^3)/(1 - d/W) = 3.229 at d/W = 0.25 "
        "(this plate is short, H = 4a, so the value is higher).")
    return uni


def creep_study(case, levels, M, Lcheck, out, cache, say):
    title = CASES[case]["title"]
    say(f"== {title} ==")
    runs = {}
    for L in levels:
        runs[(L, M)] = run(case, L, M, cache)
        r = runs[(L, M)]
        say(f"level {L}: nt {int(r['nt'])} nr {int(r['nr'])} elements {int(r['nel'])} dofs {int(r['ndof'])}, M {M}: "
            f"{float(r['wall']):.0f} s, steps {int(r['nstep'])} (splits {int(r['nsplit'])}), factorisations "
            f"{int(r['nfact'])}, solves {int(r['nsolve'])}, max embedded error estimate {float(r['errmax']):.1e}")
    runs[(Lcheck, 2 * M)] = run(case, Lcheck, 2 * M, cache)
    r = runs[(Lcheck, 2 * M)]
    say(f"level {Lcheck}, M {2 * M}: {float(r['wall']):.0f} s, steps {int(r['nstep'])} (splits {int(r['nsplit'])})")
    Lf = levels[-1]
    fin = runs[(Lf, M)]
    # quantities: (name, array over rows)
    def q(rn):
        return dict(syy_a0=rn["pts"][:, 0, 1], sxx_0a=rn["pts"][:, 1, 0], uy_mean=rn["uy"])
    names = ["syy_a0", "sxx_0a", "uy_mean"]
    qs = {L: q(runs[(L, M)]) for L in levels}
    qt = q(runs[(Lcheck, 2 * M)])
    err = {}
    pord = {}
    for nm in names:
        v = np.array([qs[L][nm] for L in levels[-3:]])
        p, e_mesh = richardson(v)
        e_time = np.abs(qs[Lcheck][nm] - qt[nm]) * 8.0 / 7.0
        err[nm] = e_mesh + e_time
        pord[nm] = (p, e_mesh, e_time)
    # table at the key times
    say(f"mesh convergence (M = {M}) and time convergence (level {Lcheck}, M = {M} vs {2 * M}) at the key times:")
    for tk in KEY_T:
        i = int(np.argmin(np.abs(OUT_T - tk)))
        for nm in names:
            vals = " ".join(f"{qs[L][nm][i]:.10g}" for L in levels)
            p, em, et = pord[nm][0][i], pord[nm][1][i], pord[nm][2][i]
            say(f"  t = {tk:6g} h {nm:8s}: levels {vals}; order {p:.2f}, mesh err {em:.1e}, "
                f"time err {et:.1e}, total {err[nm][i]:.1e} (relative {err[nm][i] / abs(qs[Lf][nm][i]):.1e})")
    say("spread of the element-wise values at (a,0) between its two elements, finest level, t = 0/1000 h: "
        f"{fin['spread'][0, 0, 1]:.2e} / {fin['spread'][-1, 0, 1]:.2e} MPa (the mean is tabulated)")
    law = CASES[case]["law"]()
    fn = os.path.join(out, f"plate_{case}.csv")
    with open(fn, "w") as fh:
        fh.write(header(case, law, levels, M, Lcheck, fin))
        fh.write("# columns: t (h); sigma_yy at (a,0), sigma_xx at (0,a) (MPa); mean u_y on y = H (m); err_* = estimated\n"
                 f"# absolute error of the value on that row = Richardson error of the finest mesh (levels {levels[-3]}-{levels[-1]}) "
                 f"+ 8/7 |M - 2M| on level {Lcheck}.\n")
        fh.write("t_h,syy_a0,sxx_0a,uy_mean,err_syy_a0,err_sxx_0a,err_uy_mean\n")
        for i, t in enumerate(OUT_T):
            fh.write(f"{t:.6e},{qs[Lf]['syy_a0'][i]:.8f},{qs[Lf]['sxx_0a'][i]:.8f},{qs[Lf]['uy_mean'][i]:.10e},"
                     f"{err['syy_a0'][i]:.2e},{err['sxx_0a'][i]:.2e},{err['uy_mean'][i]:.2e}\n")
    say(f"wrote {fn}")
    # ligament
    fn = os.path.join(out, f"plate_{case}_ligament.csv")
    lig = {L: runs[(L, M)]["pts"][:, LIG_IDX, 1] for L in levels}
    ligt = runs[(Lcheck, 2 * M)]["pts"][:, LIG_IDX, 1]
    with open(fn, "w") as fh:
        fh.write(header(case, law, levels, M, Lcheck, fin))
        fh.write("# sigma_yy (MPa) on the ligament y = 0 at x = a + (W - a) i/19, i = 0..19, at t = 0 and t = 1000 h;\n"
                 "# element-wise P2 value at the point (the mean of the two elements at a vertex); err as in plate_<case>.csv.\n")
        fh.write("x_m,syy_t0,syy_t1000,err_syy_t0,err_syy_t1000\n")
        vals = {}
        for j, it in (("t0", 0), ("t1000", len(OUT_T) - 1)):
            v = np.array([lig[L][it] for L in levels[-3:]])
            _, em = richardson(v)
            et = np.abs(lig[Lcheck][it] - ligt[it]) * 8.0 / 7.0
            vals[j] = (lig[Lf][it], em + et)
        for k, x in enumerate(LIG_X):
            fh.write(f"{x:.6f},{vals['t0'][0][k]:.8f},{vals['t1000'][0][k]:.8f},{vals['t0'][1][k]:.2e},{vals['t1000'][1][k]:.2e}\n")
    say(f"wrote {fn}")
    say("ligament sigma_yy at t = 1000 h, finest level, and estimated error: " +
        " ".join(f"{v:.3f}({e:.0e})" for v, e in zip(vals["t1000"][0], vals["t1000"][1])))
    return qs, err


def header(case, law, levels, M, Lcheck, fin):
    return ("# Quarter plate with a hole, plane stress: 0 <= x <= W = 0.04, 0 <= y <= H = 0.04 m, hole radius a = 0.01 m at the origin,\n"
            "# u_x = 0 on x = 0, u_y = 0 on y = 0, traction t_y = 88.263 MPa on y = H, x = W and the hole free; E = 144199 MPa, nu = 0.3.\n"
            f"# Creep law: {law.describe()}; J2 flow, units hardening (scripts/fe_reference/README.md).\n"
            f"# Made by scripts/fe_reference/plate.py --case {case}: scikit-fem 12 P2 isoparametric triangles, graded structured mesh,\n"
            f"# finest level {levels[-1]} ({int(fin['nel'])} elements, {int(fin['ndof'])} dofs), 6-point Gauss rule, creep state at the Gauss points,\n"
            f"# SDIRK3 (Alexander, L-stable) on a log grid of {M} steps per decade from 1e-6 h, global Newton with the consistent tangent.\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", required=True, choices=["elastic"] + list(CASES))
    ap.add_argument("--levels", type=int, nargs="+", default=[0, 1, 2, 3])
    ap.add_argument("--M", type=int, default=20)
    ap.add_argument("--Lcheck", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "tests", "data", "fe_reference"))
    ap.add_argument("--cache", default=os.path.join("/tmp", "fe_reference_cache"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    os.makedirs(args.cache, exist_ok=True)
    log = []

    def say(s=""):
        print(s, flush=True)
        log.append(s)
    t0 = time.time()
    if args.case == "elastic":
        elastic_study(args.out, say)
    else:
        creep_study(args.case, args.levels, args.M, args.Lcheck, args.out, args.cache, say)
    say(f"total wall time {time.time() - t0:.0f} s (cached runs are not redone)")
    with open(os.path.join(args.out, f"plate_{args.case}_convergence.txt"), "w") as fh:
        fh.write(f"# Output of scripts/fe_reference/plate.py --case {args.case}\n")
        fh.write("\n".join(log) + "\n")


if __name__ == "__main__":
    main()
