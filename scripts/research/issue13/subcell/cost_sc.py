"""Cost figures of the lifted sub-cell scheme (points per particle, stencil sizes, nnz of K) and
where the hole-edge hoop-stress error of the plate is largest.  Usage: python cost_sc.py"""
import numpy as np
from sc import tube, plate
from common import polar
from mpsls import kirsch
for vol in ('none', 'p0'):
    m, f, p = tube(20, rule=3, test='lift', vol=vol)
    nnzB = np.diff(m.Bn.indptr)
    print(f'tube 20 vol={vol}: nb {m.nb} ndof {m.ndof} nq {m.nq} (q/particle {m.nq/m.nb:.1f}); LS stencil mean {np.mean([len(c) for c in m.q and m.cols]):.1f}; '
          f'nnz per strain row of B~ mean {nnzB.mean():.0f} max {nnzB.max()}; K nnz/row mean {np.diff(m.K.indptr).mean():.0f} max {np.diff(m.K.indptr).max()}; '
          f'max cond(M_i) {m.Mcond.max():.1f}; edge pts {len(m.Eq["w"])}', flush=True)
m, f, s0 = plate(10, rule=3, test='lift', vol='none')
u = m.solve(f); s, _ = m.stress(u, np.zeros((m.nq, 3)))
X = m.xall; ih = np.nonzero(np.abs(np.hypot(*X.T) - 1.0) < 1e-7 * m.l0)[0]
kx, ky, kxy = kirsch(X[ih, 0], X[ih, 1], 1.0, s0)
_, stk = polar(np.c_[kx, ky, kxy], X[ih]); _, sth = polar(s[ih], X[ih])
th = np.degrees(np.arctan2(X[ih, 1], X[ih, 0])); o = np.argsort(th)
print('plate a/l0=10 hole edge: theta, stt/s0, kirsch/s0, err/s0')
for k in o:
    print(f'   {th[k]:6.2f} {sth[k]/s0:+.4f} {stk[k]/s0:+.4f} {(sth[k]-stk[k])/s0:+.4f}')
