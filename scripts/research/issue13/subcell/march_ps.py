"""Creep state per PARTICLE for the lifted sub-cell scheme (lift.py).
eps_c,q = P eps_c,i  with P0: constant in the cell, P1: linear (own value + LS gradient of the
particle states, D1).  The creep rate of the particle state is the L2 (sum_q w_q) projection
of the quadrature-point rates onto range(P) ('adj') or the rate at the cell-mean stress ('mean').
Usage: python march_ps.py CASE N RES P(p0|p1) DRIVE(mean|adj) [tmax] [vol]"""
import sys, time, numpy as np, scipy.sparse as sp, scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp
from sc import tube, plate
from common import polar
from mpsls import von_mises, bailey, lame

case, n, res, pk, drive = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
tmax = float(sys.argv[6]) if len(sys.argv) > 6 else 200.0
vol = sys.argv[7] if len(sys.argv) > 7 else ('p0' if case == 'tube' else 'none')
times = [t for t in [0.5, 1, 2, 5, 10, 20, 50, 100, 200] if t <= tmax]
t0 = time.time()
m, f, p = (tube if case == 'tube' else plate)(res, rule=3, test='lift', vol=vol)
nb, nq = m.nb, m.nq
A = 1.0 / (m.el.E * p ** (n - 1))
Sel = sp.csr_matrix((np.ones(nq), (np.arange(nq), m.Q['i'])), shape=(nq, nb))
if pk == 'p0':
    P = Sel
else:
    d = m.Q['x'] - m.xall[m.Q['i']]
    P = (Sel + sp.diags(d[:, 0]) @ Sel @ m.D1x + sp.diags(d[:, 1]) @ Sel @ m.D1y).tocsr()
Wq = sp.diags(m.Q['w'])
if drive == 'adj':
    Mm = (P.T @ Wq @ P).tocsc(); Mlu = spla.splu(Mm)
    R = lambda v: Mlu.solve(P.T @ (m.Q['w'][:, None] * v))
else:
    Avg = sp.csr_matrix((m.Q['w'] / m.V[m.Q['i']], (m.Q['i'], np.arange(nq))), shape=(nb, nq))
def qstate(ec):
    return P @ ec
def rate(t, y):
    ec = y.reshape(nb, 3); ecq = qstate(ec)
    (s, szz), _ = m.sigma_q_of(ecq, f)
    if drive == 'mean':
        s, szz = Avg @ s, Avg @ szz
    seq = von_mises(s, szz); pm = (s[:, 0] + s[:, 1] + szz) / 3
    fac = 1.5 * A * seq ** (n - 1)
    r = np.c_[fac * (s[:, 0] - pm), fac * (s[:, 1] - pm), fac * s[:, 2]]
    if drive == 'adj':
        r = np.c_[R(r[:, 0:1]), R(r[:, 1:2]), R(r[:, 2:3])]
    return r.ravel()
sol = solve_ivp(rate, (0, max(times)), np.zeros(3 * nb), t_eval=[0.0] + times, rtol=1e-6, atol=1e-9 * p / m.el.E, method='RK45')
X = m.xall; r = np.hypot(*X.T)
print(f'particle-state {pk}/{drive} vol={vol} {case} res={res} n={n}: nb {nb} nq {nq} nfev {sol.nfev} status {sol.status} ({time.time()-t0:.0f}s)', flush=True)
if case == 'tube':
    ib = np.nonzero(np.abs(r - 1.0) < 1e-7 * m.l0)[0]; io = np.nonzero(np.abs(r - 2.0) < 1e-7 * m.l0)[0]
    ref = lame(1.0, 1, 2, p)[1] if n == 1 else bailey(1.0, 1, 2, p, n)[1]
    refo = lame(2.0, 1, 2, p)[1] if n == 1 else bailey(2.0, 1, 2, p, n)[1]
    for k, t in enumerate(sol.t):
        ecq = qstate(sol.y[:, k].reshape(nb, 3))
        u = m.solve(f + m.G @ ecq.ravel())
        s, szz = m.stress(u, ecq); srr, stt = polar(s, X)
        e = stt[ib] / ref - 1; eo = stt[io] / refo - 1
        print(f'  t={t:6.1f}  bore hoop/ref-1: mean {e.mean():+.4f} min {e.min():+.4f} max {e.max():+.4f}  outer mean {eo.mean():+.4f} [{eo.min():+.4f},{eo.max():+.4f}]  bore sr/p {srr[ib].mean()/p:+.4f}', flush=True)
else:
    i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1])); j = np.argmin(np.hypot(X[:, 0], X[:, 1] - 1))
    s_el = None
    for k, t in enumerate(sol.t):
        ecq = qstate(sol.y[:, k].reshape(nb, 3))
        u = m.solve(f + m.G @ ecq.ravel()); s, szz = m.stress(u, ecq)
        if s_el is None:
            s_el = s
        print(f'  t={t:6.1f}  syy(a,0)/s0 {s[i,1]/p:.4f}  sxx(0,a)/s0 {s[j,0]/p:+.4f}  max|s - s(t=0)|/s0 {np.abs(s - s_el).max()/p:.4f}', flush=True)
