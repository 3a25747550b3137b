"""Diagnostics of a sub-cell scheme on the tube: stress of the exact Lame displacement through
the trial gradient (interpolant), residual K u_ex - f, solution error and where it is largest.
Usage: python diag_sc.py TEST RULE NWALL [wk=1] [own=1]"""
import sys, numpy as np
from sc import tube
from common import polar
from mpsls import lame
test, rule, nw = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
opt = dict(wk='1', own='1', vdeg='1')
for a in sys.argv[4:]:
    k, v = a.split('='); opt[k] = v
m, f, p = tube(nw, rule=rule, test=test, wk=float(opt['wk']), own=bool(int(opt['own'])), vdeg=int(opt['vdeg']))
el = m.el; L, mu = el.lam, el.mu; a, b = 1.0, 2.0
X = m.xall; r = np.hypot(*X.T)
M = np.array([[2*(L+mu), -2*mu/a**2], [2*(L+mu), -2*mu/b**2]]); A_, B_ = np.linalg.solve(M, [-p, 0])
ur = A_*r + B_/r; U = np.c_[ur*X[:,0]/r, ur*X[:,1]/r]
xe = np.linalg.lstsq(m.P.toarray(), U.ravel(), rcond=None)[0]
s, _ = m.stress(xe, np.zeros((m.nq, 3))); srr, stt = polar(s, X); lr, lt = lame(r, 1, 2, p)
res = m.K @ xe - f
u = m.solve(f); s2, _ = m.stress(u, np.zeros((m.nq, 3))); srr2, stt2 = polar(s2, X)
Ud = (m.P @ u).reshape(-1, 2)
k = np.argmax(np.abs(stt2 - lt))
print(f'{m.variant} rule {rule} nw {nw} wk {opt["wk"]} own {opt["own"]}: interpolant max|stt-lame|/p {np.abs(stt-lt).max()/p:.3e}; residual |K u_ex - f|/|f| {np.abs(res).max()/np.abs(f).max():.3e}; '
      f'solution max|stt-lame|/p {np.abs(stt2-lt).max()/p:.3e} at r={r[k]:.3f} th={np.degrees(np.arctan2(X[k,1],X[k,0])):.1f}; |u-u_ex|/|u| {np.abs(Ud-U).max()/np.abs(U).max():.3e}; info {m.info.get("vci_max_rel_change")}')
# error of u vs smooth: energy of error split
e = (Ud - U).ravel()
print('   error field: rms/max', np.sqrt(np.mean(e**2))/np.abs(e).max(), ' residual at worst dof particle r', r[np.argmax(np.abs((m.P@res).reshape(-1,2)).max(1))])
