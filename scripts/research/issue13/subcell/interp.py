"""Strain of the exact Lame displacement through the scheme's gradient vs the exact strain; and
the Galerkin solution's error, split: interpolation vs discrete solution."""
import numpy as np, sys
from common import *
var = sys.argv[1]; wk=float(sys.argv[2])
for nw in [int(v) for v in sys.argv[3:]]:
    m, f, p = tube_model(nw, var, wk=wk)
    print(m.sbp_info)
    el = m.el; L, mu = el.lam, el.mu
    a, b = 1.0, 2.0
    X = m.xall[:m.nb]; r = np.hypot(*X.T)
    # Lame plane strain: u_r = A r + B/r
    # sigma_rr = 2(L+mu)A - 2 mu B / r^2 ; sigma_rr(a) = -p, sigma_rr(b) = 0
    M = np.array([[2*(L+mu), -2*mu/a**2],[2*(L+mu), -2*mu/b**2]]); A_, B_ = np.linalg.solve(M, [-p, 0])
    ur = A_*r + B_/r
    U = np.c_[ur*X[:,0]/r, ur*X[:,1]/r]
    xe = np.linalg.lstsq(m.P.toarray(), U.ravel(), rcond=None)[0]
    (s, szz) = m.stress(xe, np.zeros((m.nb, 3)))
    srr, stt = polar(s, X); lr, lt = lame(r, 1, 2, p); ib = bore_idx(m)
    x = m.solve(f); (s2, _) = m.stress(x, np.zeros((m.nb, 3))); srr2, stt2 = polar(s2, X)
    Ud = (m.P @ x).reshape(-1, 2)
    print(f'{var} nw {nw}: interpolant: max|stt-lame|/p {np.abs(stt-lt).max()/p:.4f} bore {np.abs(stt-lt)[ib].max()/p:.4f}   solution: max {np.abs(stt2-lt).max()/p:.4f} bore {np.abs(stt2-lt)[ib].max()/p:.4f}  |u-u_ex|/|u| {np.abs(Ud-U).max()/np.abs(U).max():.2e}  residual of interpolant |K u_ex - f|/|f| {np.abs(m.K@xe-f).max()/np.abs(f).max():.2e}')
    w = np.linalg.eigvalsh(m.K.toarray()) if m.K.shape[0] < 300 else None
    if w is not None: print('   K smallest eigenvalues / largest:', w[:6]/w[-1])
