"""Recovery variants of the `lifted` scheme on the dumped Norton n = 5 tube (20 across).

The march only uses the strain points' values; the particle values are a linear recovery of
them. So the point stresses of the march states at 2238.721 h and 22 387.21 h (dumped by the
observer of `diag_dump.rs.txt`, pasted into tests/verification/lifted_creep.rs and run once)
are enough to compare recoveries without marching again. The shipped 2.7 l0 recovery is
reproduced to 1e-11 (relative). Errors are against the 1-D reference of
tests/data/fe_reference/tube_norton_n5.csv (sigma_t_a, sigma_t_b at those times).

Run: python3 variants.py  (needs /tmp/diag_tube_*.csv)
"""
import sys, os
sys.path.insert(0, os.path.dirname(__file__))
from rec import *

h = 0.0005
REF = {"2238.721": (28.1733924909, 54.0245293698), "22387.21": (28.1631679510, 54.0831679510)}
Ds = {t: setup("tube", t, h) for t in REF}
D0 = Ds["22387.21"]
X = D0["X"]
ids_a, ids_b = bore(D0, A_), bore(D0, B_)
fr = D0["free"]
OFF = {}


def offset(i):
    if i not in OFF:
        d = X[fr] - X[i]
        OFF[i] = d[np.hypot(*d.T) <= 2.7 * h].mean(axis=0) / h
    return OFF[i]


def is_bnd(i):
    r = np.hypot(*X[i])
    return abs(r - A_) < 1e-6 * h or abs(r - B_) < 1e-6 * h


def fit(D, i, R=2.7, rho=0.0, vol=False, deg=2, aniso=None, ncubic=False):
    qs = patch_points(D, i, R)
    d = (D["Q"][qs] - D["X"][i]) / h
    A = basis(d * h, h, deg)
    o = offset(i)
    nn = o / max(np.hypot(*o), 1e-300)
    tt = np.array([-nn[1], nn[0]])
    if ncubic and np.hypot(*o) > 0.3:
        A = np.c_[A, (d @ nn) ** 3]
    w = np.ones(len(qs))
    if aniso and np.hypot(*o) > 0.3:
        w = np.exp(-((d @ tt) / aniso[0]) ** 2 - ((d @ nn) / aniso[1]) ** 2)
    elif rho > 0:
        w = np.exp(-(np.hypot(*d.T) / rho) ** 2)
    if vol:
        w = w * D["W"][qs]
    return qs, np.linalg.solve(A.T @ (A * w[:, None]), (A * w[:, None]).T)[0]


def cellmean(D, i, R):
    d = np.hypot(*(X[fr] - X[i]).T)
    cells = [i] + [j for j in fr[d <= R * h] if j != i]
    rows, qss = [], []
    for c in cells:
        qs = np.array(D["first"][c])
        rows.append(basis(D["Q"][qs] - D["X"][i], h).mean(axis=0))
        qss.append(qs)
    A = np.array(rows)
    c0 = np.linalg.solve(A.T @ A, A.T)[0]
    return np.concatenate(qss), np.repeat(c0 / 3, 3)


VARIANTS = [
    ("shipped: R 2.7, unweighted", lambda D, i: fit(D, i)),
    ("R 3.7 at boundary particles", lambda D, i: fit(D, i, R=3.7 if is_bnd(i) else 2.7)),
    ("R 4.7 at boundary particles", lambda D, i: fit(D, i, R=4.7 if is_bnd(i) else 2.7)),
    ("linear fit at boundary particles, R 2.7", lambda D, i: fit(D, i, deg=1) if is_bnd(i) else fit(D, i)),
    ("volume weights, R 2.7", lambda D, i: fit(D, i, vol=True)),
    ("volume weights, R 3.7", lambda D, i: fit(D, i, R=3.7, vol=True)),
    ("Gauss 2.0, R 4.7", lambda D, i: fit(D, i, R=4.7, rho=2.0)),
    ("Gauss 2.5, R 4.7", lambda D, i: fit(D, i, R=4.7, rho=2.5)),
    ("Gauss 2.0 + volume, R 3.7", lambda D, i: fit(D, i, R=3.7, rho=2.0, vol=True)),
    ("**Gauss 2.25 + volume, R 3.7 (kept)**", lambda D, i: fit(D, i, R=3.7, rho=2.25, vol=True)),
    ("Gauss 2.5 + volume, R 3.7", lambda D, i: fit(D, i, R=3.7, rho=2.5, vol=True)),
    ("Gauss 2.25 + volume, R 4.0", lambda D, i: fit(D, i, R=4.0, rho=2.25, vol=True)),
    ("Gauss 2.0 + volume, R 4.2", lambda D, i: fit(D, i, R=4.2, rho=2.0, vol=True)),
    ("Gauss 2.25 + volume, R 4.7", lambda D, i: fit(D, i, R=4.7, rho=2.25, vol=True)),
    ("Gauss 2.5 + volume, R 4.7", lambda D, i: fit(D, i, R=4.7, rho=2.5, vol=True)),
    ("Gauss 2.5 + volume, R 4.7, cubic", lambda D, i: fit(D, i, R=4.7, rho=2.5, vol=True, deg=3)),
    ("Gauss 2.5 + volume, R 4.7, + n³ at boundary", lambda D, i: fit(D, i, R=4.7, rho=2.5, vol=True, ncubic=True)),
    ("anisotropic t 3 / n 2 + volume, R 4.7", lambda D, i: fit(D, i, R=4.7, rho=2.0, vol=True, aniso=(3.0, 2.0))),
    ("cell means (3-point averages), R 2.7", lambda D, i: cellmean(D, i, 2.7)),
    ("cell means (3-point averages), R 3.7", lambda D, i: cellmean(D, i, 3.7)),
]

print("| variant | 2239 h bore mean / max | outer mean / max | 22 387 h bore mean / max | outer mean / max |")
print("|---|---|---|---|---|")
for name, fn in VARIANTS:
    cells = []
    for t, D in Ds.items():
        for ids, ref in ((ids_a, REF[t][0]), (ids_b, REF[t][1])):
            v = []
            for i in ids:
                qs, b = fn(D, i)
                v.append(hoop(*X[i], b @ D["S"][qs]))
            e = np.array(v) / ref - 1
            cells.append(f"{100 * (np.mean(v) / ref - 1):+.2f} / {100 * np.abs(e).max():.2f} %")
    print(f"| {name} | " + " | ".join(cells) + " |")
