"""Quadratic patch test of a Galerkin model (tube): u_x = x(al + be x), u_y = y(al2 + be2 y)."""
import numpy as np, sys
from common import *
var = sys.argv[1]
for nw in [int(v) for v in sys.argv[2:]]:
    m, f, p = tube_model(nw, var)
    el = m.el; L, mu = el.lam, el.mu
    al, be, al2, be2 = 1e-3, 3e-4, -5e-4, 2e-4
    X = m.xall[:m.nb]
    U = np.c_[X[:,0]*(al+be*X[:,0]), X[:,1]*(al2+be2*X[:,1])]
    def sig(P):
        exx = al + 2*be*P[0]; eyy = al2 + 2*be2*P[1]
        return np.array([[(L+2*mu)*exx + L*eyy, 0.0],[0.0, L*exx + (L+2*mu)*eyy]])
    b = -np.array([2*be*(L+2*mu), 2*be2*(L+2*mu)])
    f = m.load(lambda P, n, tag: sig(P) @ n)
    f = f + m.P.T @ (np.tile(b, m.nb) * np.repeat(m.V, 2))
    x = m.solve(f)
    Ud = (m.P @ x).reshape(-1, 2)
    # reduced exact
    xe = np.linalg.lstsq(m.P.toarray(), U.ravel(), rcond=None)[0]
    print(getattr(m,'pg_info',None))
    print(f'{var} nw {nw}: max|u - u_exact|/max|u| {np.abs(Ud-U).max()/np.abs(U).max():.2e}   residual |K u_ex - f|/|f| {np.abs(m.K@xe - f).max()/np.abs(f).max():.2e}')
