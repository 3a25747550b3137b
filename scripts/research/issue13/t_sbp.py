"""Elastic accuracy of the SBP-corrected Galerkin scheme (sbp.py) vs Lame / Kirsch, and its SBP
residual, for stabilisation factors alpha (argv) and variant sbp (corrected) / sbp0 (plain LS
gradient, no correction)."""
import sys, time, numpy as np
from common import *
var = sys.argv[1]
for alpha in [float(s) for s in sys.argv[2:]]:
    for nw in [10, 20]:
        t0 = time.time()
        m, f, p = tube_model(nw, var, alpha=alpha)
        x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
        srr, stt = polar(s, m.xall[:m.nb]); r = np.hypot(*m.xall[:m.nb].T)
        lr, lt = lame(r, 1, 2, p); ib = bore_idx(m)
        info = getattr(m, 'sbp_info', {})
        print(f'{var} alpha {alpha} tube nwall {nw}: bore stt/lame {(stt[ib]/lt[ib]).min():.4f}..{(stt[ib]/lt[ib]).max():.4f}  bore srr/p {(srr[ib]/p).min():.3f}..{(srr[ib]/p).max():.3f}  max|stt-lame|/p {np.abs(stt-lt).max()/p:.4f} max|srr-lame|/p {np.abs(srr-lr).max()/p:.4f}  sbp resid {m.sbp_residual()}  {info}  ({time.time()-t0:.0f}s)', flush=True)
    m, f, s0 = plate_model(10, var, alpha=alpha)
    x = m.solve(f); (s, szz) = m.stress(x, np.zeros((m.nb, 3)))
    X = m.xall[:m.nb]; i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1]))
    kx, ky, kxy = kirsch(X[:, 0], X[:, 1], 1.0, s0)
    print(f'{var} alpha {alpha} plate a/l0=10: syy(a,0)/s0 {s[i,1]/s0:.4f}  max|s-kirsch|/s0 {np.abs(s - np.c_[kx, ky, kxy]).max()/s0:.4f}', flush=True)
