"""Norton creep march of a sub-cell scheme (sc.py / lift.py) under constant load; creep strain
is a state at every quadrature point, eps_dot_q = A sigma_eq,q^(n-1) (3/2) s_q, A = 1/(E p^(n-1))
(time in units tau = 1/(E A p^(n-1))), RK45 rtol 1e-6 (as march.py).
Tube: bore hoop stress at the bore particles (particle output, see sc.py) vs Lame (n=1) /
Bailey (n=5; 1-D reference ref1d.py: reached by t = 2).  Plate: sigma_yy at (a,0) (n=1: must stay
at its elastic value).
Usage: python march_sc.py TEST RULE CASE(tube|plate) N RES [tmax] [vol: none|p0|node (lift only)]"""
import sys, time, numpy as np
from scipy.integrate import solve_ivp
from sc import tube, plate
from common import polar
from mpsls import von_mises, bailey, lame

test, rule, case, n, res = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
tmax = float(sys.argv[6]) if len(sys.argv) > 6 else 200.0
vol = sys.argv[7] if len(sys.argv) > 7 else 'none'
times = [t for t in [0.5, 1, 2, 5, 10, 20, 50, 100, 200] if t <= tmax]
t0 = time.time()
kwm = dict(rule=rule, test=test)
if test == 'lift':
    kwm['vol'] = vol
m, f, p = (tube if case == 'tube' else plate)(res, **kwm)
A = 1.0 / (m.el.E * p ** (n - 1))
nq = m.nq
def rate(t, y):
    ec = y.reshape(nq, 3)
    (s, szz), _ = m.sigma_q_of(ec, f)
    seq = von_mises(s, szz); pm = (s[:, 0] + s[:, 1] + szz) / 3
    fac = 1.5 * A * seq ** (n - 1)
    return np.c_[fac * (s[:, 0] - pm), fac * (s[:, 1] - pm), fac * s[:, 2]].ravel()
sol = solve_ivp(rate, (0, max(times)), np.zeros(3 * nq), t_eval=[0.0] + times, rtol=1e-6, atol=1e-9 * p / m.el.E, method='RK45')
X = m.xall; r = np.hypot(*X.T)
print(f'{m.variant} vol={vol} rule {rule} {case} res={res} n={n}: nq {nq} states {3*nq} nfev {sol.nfev} status {sol.status} ({time.time()-t0:.0f}s)', flush=True)
if case == 'tube':
    ib = np.nonzero(np.abs(r - 1.0) < 1e-7 * m.l0)[0]
    ref = lame(1.0, 1, 2, p)[1] if n == 1 else bailey(1.0, 1, 2, p, n)[1]
    print(f'   reference bore hoop {ref/p:.5f} p ({"Lame" if n == 1 else "Bailey"})')
    for k, t in enumerate(sol.t):
        ec = sol.y[:, k].reshape(nq, 3)
        u = m.solve(f + m.G @ ec.ravel())
        s, szz = m.stress(u, ec); srr, stt = polar(s, X)
        sq, _ = m.stress_q(u, ec)
        e = stt[ib] / ref - 1
        print(f'  t={t:6.1f}  bore hoop/ref-1: mean {e.mean():+.4f} min {e.min():+.4f} max {e.max():+.4f}   bore sigma_r/p mean {srr[ib].mean()/p:+.4f} (min {srr[ib].min()/p:+.4f} max {srr[ib].max()/p:+.4f})', flush=True)
else:
    i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1])); j = np.argmin(np.hypot(X[:, 0], X[:, 1] - 1))
    s_el = None
    for k, t in enumerate(sol.t):
        ec = sol.y[:, k].reshape(nq, 3)
        u = m.solve(f + m.G @ ec.ravel()); s, szz = m.stress(u, ec)
        if s_el is None:
            s_el = s
        print(f'  t={t:6.1f}  syy(a,0)/s0 {s[i,1]/p:.4f}  sxx(0,a)/s0 {s[j,0]/p:+.4f}  max vm/s0 {von_mises(s, szz).max()/p:.4f}  max|s - s(t=0)|/s0 {np.abs(s - s_el).max()/p:.4f}', flush=True)
