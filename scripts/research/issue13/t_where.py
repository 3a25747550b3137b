"""Where the elastic error of an sbp model sits (tube 10 across): worst particles."""
import sys, numpy as np
from common import *
mdeg, ex = int(sys.argv[1]), int(sys.argv[2])
m, f, p = tube_model(10, 'sbp', alpha=0.03, moments=mdeg, exact=ex)
x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
X = m.xall; srr, stt = polar(s, X); r = np.hypot(*X.T); lr, lt = lame(r, 1, 2, p)
e = np.abs(stt - lt) / p
for i in np.argsort(e)[::-1][:8]:
    print(f'({X[i,0]:.3f},{X[i,1]:.3f}) r={r[i]:.3f} err {e[i]:.3f} roller {m.roller[i]} rcond {m.rcond[i]:.2e} nnb {len(m.nbrs[i])}')
print('median err', np.median(e), ' bore median', np.median(e[np.abs(r-1)<1e-9]))
# D error on a smooth non-polynomial field
g = np.sin(1.3 * X[:, 0] + 0.7 * X[:, 1] ** 2)
gx = 1.3 * np.cos(1.3 * X[:, 0] + 0.7 * X[:, 1] ** 2)
print('grad error (sin field): LS', np.abs(m.DLS[0] @ g - gx).max(), ' corrected', np.abs(m.Dx @ g - gx).max(), ' argmax', X[np.argmax(np.abs(m.Dx @ g - gx))])
