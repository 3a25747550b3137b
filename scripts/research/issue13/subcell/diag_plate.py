"""Plate (a/l0 = RES, lifted scheme, vol=none): hole-edge hoop-stress error of three particle
outputs (lifted gradient at the particle = the scheme's output; plain LS gradient D1 at the
particle; cell mean of the quadrature-point stresses), and where the n = 1 creep march (to 10 tau)
changes the particle stress most.  Usage: python diag_plate.py [RES]"""
import sys, numpy as np
from scipy.integrate import solve_ivp
import scipy.sparse as sp
from sc import plate
from common import polar
from mpsls import kirsch, von_mises
res = int(sys.argv[1]) if len(sys.argv) > 1 else 10
m, f, s0 = plate(res, rule=3, test='lift', vol='none')
u = m.solve(f); Z = np.zeros((m.nq, 3))
X = m.xall; ih = np.nonzero(np.abs(np.hypot(*X.T) - 1.0) < 1e-7 * m.l0)[0]
kx, ky, kxy = kirsch(X[ih, 0], X[ih, 1], 1.0, s0); _, stk = polar(np.c_[kx, ky, kxy], X[ih])
s_lift, _ = m.stress(u, Z)
B1 = m._strain(m.D1x, m.D1y); s_ls = (B1 @ u).reshape(-1, 3) @ m.el.Cmat().T
sq, _ = m.stress_q(u, Z)
Avg = sp.csr_matrix((m.Q['w'] / m.V[m.Q['i']], (m.Q['i'], np.arange(m.nq))), shape=(m.nb, m.nq))
s_avg = Avg @ sq
for name, s in (('lifted gradient at particle (output)', s_lift), ('plain LS gradient D1 at particle', s_ls), ('cell mean of sigma_q', s_avg)):
    _, st = polar(s[ih], X[ih]); e = (st - stk) / s0
    print(f'a/l0={res} {name}: hole max|stt-kirsch|/s0 {np.abs(e).max():.4f}  rms {np.sqrt(np.mean(e**2)):.4f}  at (a,0) syy/s0 {s[ih][np.argmin(X[ih,1]),1]/s0:.4f}', flush=True)
nq = m.nq
def rate(t, y):
    ec = y.reshape(nq, 3); (s, szz), _ = m.sigma_q_of(ec, f)
    pm = (s[:, 0] + s[:, 1] + szz) / 3
    return (1.5 * np.c_[s[:, 0] - pm, s[:, 1] - pm, s[:, 2]]).ravel()   # Norton n = 1, A = 1/E = 1
sol = solve_ivp(rate, (0, 10), np.zeros(3 * nq), t_eval=[10.0], rtol=1e-6, atol=1e-9 * s0, method='RK45')
ec = sol.y[:, -1].reshape(nq, 3); uu = m.solve(f + m.G @ ec.ravel()); s10, _ = m.stress(uu, ec)
d = np.abs(s10 - s_lift).max(1) / s0; k = np.argsort(d)[::-1][:5]
r = np.hypot(*X.T)
for kk in k:
    print(f'   n=1 change at t=10: {d[kk]:.4f} s0 at ({X[kk,0]:.3f},{X[kk,1]:.3f}) r={r[kk]:.3f}  dist to x=W {4-X[kk,0]:.3f} y=W {4-X[kk,1]:.3f}')
