"""Elastic check of the prototype (tube vs Lame, plate vs Kirsch) for each variant."""
import sys, time, numpy as np
from common import *
from mpsls import exact_area
for var in sys.argv[1:] or ['rust']:
    t0 = time.time()
    m, f, p = tube_model(10, var)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    print(var, 'tube nb', m.nb, 'ndof', m.ndof, 'vol err', m.V.sum() / exact_area(m.geo) - 1, 'min rcond', m.rcond.min(), '%.1fs' % (time.time() - t0))
    srr, stt = polar(s, m.xall[:m.nb]); r = np.hypot(*m.xall[:m.nb].T)
    lr, lt = lame(r, 1, 2, p)
    ib = bore_idx(m)
    print('  bore stt/lame', (stt[ib] / lt[ib]).min(), (stt[ib] / lt[ib]).max(), ' max |s-lame|/p', np.abs(stt - lt).max() / p, np.abs(srr - lr).max() / p)
    m, f, s0 = plate_model(10, var)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    X = m.xall[:m.nb]
    i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1]))
    kx, ky, kxy = kirsch(X[:, 0], X[:, 1], 1.0, s0)
    print(' plate nb', m.nb, 'vol err', m.V.sum() / exact_area(m.geo) - 1, 'syy(a,0)/s0', s[i, 1] / s0, 'max|s-kirsch|/s0', np.abs(s - np.c_[kx, ky, kxy]).max() / s0)
