import sys, time, numpy as np
from common import *
var = sys.argv[1]
kw = {}
for a in sys.argv[2:]:
    k_, v_ = a.split('='); kw[k_] = float(v_) if '.' in v_ else int(v_)
for nw in [5, 10, 20]:
    t0 = time.time()
    m, f, p = tube_model(nw, var, **kw)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    srr, stt = polar(s, m.xall[:m.nb]); r = np.hypot(*m.xall[:m.nb].T)
    lr, lt = lame(r, 1, 2, p); ib = bore_idx(m)
    print(f'{var} tube {nw}: bore stt/lame {(stt[ib]/lt[ib]).min():.4f}..{(stt[ib]/lt[ib]).max():.4f} bore srr/p {(srr[ib]/p).min():.3f}..{(srr[ib]/p).max():.3f} max|stt-lame|/p {np.abs(stt-lt).max()/p:.4f} rms {np.sqrt(np.mean((stt-lt)**2))/p:.5f} max|srr-lr|/p {np.abs(srr-lr).max()/p:.4f} {getattr(m,"sbp_info",{})} ({time.time()-t0:.0f}s)', flush=True)
for al in [5, 10, 20]:
    t0 = time.time()
    m, f, s0 = plate_model(al, var, **kw)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    X = m.xall[:m.nb]; i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1]))
    kx, ky, kxy = kirsch(X[:, 0], X[:, 1], 1.0, s0)
    e = s - np.c_[kx, ky, kxy]
    print(f'{var} plate a/l0={al}: syy(a,0)/s0 {s[i,1]/s0:.4f}  max|s-kirsch|/s0 {np.abs(e).max()/s0:.4f} rms {np.sqrt(np.mean(e**2))/s0:.5f} ({time.time()-t0:.0f}s)', flush=True)
