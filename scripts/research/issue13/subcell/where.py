import numpy as np, sys
from common import *
var = sys.argv[1]; wk=float(sys.argv[2]); nw=int(sys.argv[3])
m, f, p = tube_model(nw, var, wk=wk) if var=='vci' else tube_model(nw, var)
el = m.el; L, mu = el.lam, el.mu
a, b = 1.0, 2.0
X = m.xall[:m.nb]; r = np.hypot(*X.T)
M = np.array([[2*(L+mu), -2*mu/a**2],[2*(L+mu), -2*mu/b**2]]); A_, B_ = np.linalg.solve(M, [-p, 0])
ur = A_*r + B_/r
U = np.c_[ur*X[:,0]/r, ur*X[:,1]/r]
xe = np.linalg.lstsq(m.P.toarray(), U.ravel(), rcond=None)[0]
(s, szz) = m.stress(xe, np.zeros((m.nb, 3)))
srr, stt = polar(s, X); lr, lt = lame(r, 1, 2, p)
e = np.abs(stt-lt)/p
for i in np.argsort(-e)[:8]:
    print(f'  ({X[i,0]:.3f},{X[i,1]:.3f}) r={r[i]:.3f} err {e[i]:.4f}')
# mean error away from the planes
away = (X[:,0] > 3.2*m.l0) & (X[:,1] > 3.2*m.l0)
print('max err away from sym planes', e[away].max(), ' near planes', e[~away].max())
