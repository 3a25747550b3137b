import numpy as np, sys
sys.path.insert(0, __import__("os").path.dirname(__file__))
from common import *

def setup(tag, t, h):
    par, pts, ps = load(tag, t)
    X = np.c_[par["x"], par["y"]]; kind = par["kind"].astype(int)
    Q = np.c_[pts["x"], pts["y"]]; own = pts["owner"].astype(int)
    S = np.c_[pts["sxx"], pts["syy"], pts["sxy"]]
    PS = np.c_[ps["sxx"], ps["syy"], ps["sxy"]]
    first = {}
    for q, o in enumerate(own):
        first.setdefault(o, []).append(q)
    free = np.where(kind == 0)[0]
    return dict(X=X, kind=kind, Q=Q, own=own, S=S, PS=PS, first=first, free=free, h=h, W=pts["w"])

def basis(d, h, deg=2):
    a, b = d[:, 0] / h, d[:, 1] / h
    if deg == 1:
        return np.c_[np.ones_like(a), a, b]
    if deg == 3:
        return np.c_[np.ones_like(a), a, b, a * a, a * b, b * b, a**3, a*a*b, a*b*b, b**3]
    return np.c_[np.ones_like(a), a, b, a * a, a * b, b * b]

def patch_points(D, i, R):
    X, h = D["X"], D["h"]
    fr = D["free"]
    d = np.hypot(*(X[fr] - X[i]).T)
    js = fr[(d <= R * h)]
    js = [i] + [j for j in js if j != i]
    return np.array([q for j in js for q in D["first"][j]])

def recover(D, i, R=2.7, wfun=None, deg=2, at=None):
    qs = patch_points(D, i, R)
    x0 = D["X"][i] if at is None else at
    d = D["Q"][qs] - x0
    A = basis(d, D["h"], deg)
    w = np.ones(len(qs)) if wfun is None else wfun(np.hypot(*d.T) / D["h"])
    AtA = A.T @ (A * w[:, None])
    beta = np.linalg.solve(AtA, (A * w[:, None]).T)[0]
    return qs, beta

def bore(D, r0):
    X = D["X"]
    return [i for i in D["free"] if abs(np.hypot(*X[i]) - r0) < 1e-6 * D["h"]]
