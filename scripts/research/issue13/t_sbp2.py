"""SBP gradient with moment-corrected quadratures: SBP residual and elastic accuracy (tube 10
across by default).  argv: alpha, moments-degree, exactness-degree, wpow [nwall ...]
e.g. python t_sbp2.py 0 2 1 0 10 20"""
import sys, time, numpy as np
from common import *
alpha, mdeg, ex, wp = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
nws = [int(v) for v in sys.argv[5:]] or [10]
for nw in nws:
    t0 = time.time()
    m, f, p = tube_model(nw, 'sbp', alpha=alpha, moments=mdeg, exact=ex, wpow=wp)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    srr, stt = polar(s, m.xall[:m.nb]); r = np.hypot(*m.xall[:m.nb].T)
    lr, lt = lame(r, 1, 2, p); ib = bore_idx(m)
    print(f'sbp alpha {alpha} mom {mdeg} exact {ex} tube {nw}: bore stt/lame {(stt[ib]/lt[ib]).min():.4f}..{(stt[ib]/lt[ib]).max():.4f} bore srr/p {(srr[ib]/p).min():.3f}..{(srr[ib]/p).max():.3f} max|stt-lame|/p {np.abs(stt-lt).max()/p:.4f} max|srr-lr|/p {np.abs(srr-lr).max()/p:.4f}', flush=True)
    print('   moments', {k: float('%.3g' % v) for k, v in m.moment_info.items()}, ' sbp', {c: {k: float('%.3g' % v) for k, v in d.items()} for c, d in m.sbp_info.items()}, f'({time.time()-t0:.0f}s)', flush=True)
