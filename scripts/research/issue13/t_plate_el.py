"""Elastic sigma_yy at the hole edge (a,0) of the quarter plate (Kirsch tractions; exact 3 s0)
for a variant; argv: variant a_l0 [k=v options]."""
import sys, numpy as np
from common import *
var, al = sys.argv[1], int(sys.argv[2])
kw = {k: float(v) for k, v in (a.split('=') for a in sys.argv[3:])}
m, f, s0 = plate_model(al, var, **kw)
x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
X = m.xall[:m.nb]; i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1]))
kx, ky, kxy = kirsch(X[:, 0], X[:, 1], 1.0, s0)
print(f'{var} {kw} plate a/l0={al}: syy(a,0)/s0 {s[i,1]/s0:.4f} (exact 3)  max|s-kirsch|/s0 {np.abs(s - np.c_[kx, ky, kxy]).max()/s0:.4f}')
