"""Creep march of a particle model under constant load (Norton, eps_dot = A sigma_eq^n
(3/2) s / sigma_eq, A = 1/(E p^(n-1)) so time is in units of 1/(E A p^(n-1))).
Tube: bore hoop stress (mean / min / max over the bore particles) vs the 1-D reference
(ref1d.py: n=1 stays at Lame, n=5 reaches Bailey by t = 2).  Plate: sigma_yy at the hole edge
(a,0) vs its elastic value (n=1 must keep it: Kirsch tractions, stress independent of creep).
Usage: python march.py VARIANT CASE(tube|plate) N RES [opts k=v]"""
import sys, time, numpy as np
from scipy.integrate import solve_ivp
from common import *
from mpsls import von_mises, bailey, lame

def run(m, f, p, n, times, rtol=1e-6):
    A = 1.0 / (m.el.E * p ** (n - 1))
    nb = m.nb
    def rate(t, y):
        ec = y.reshape(nb, 3)
        (s, szz), _ = m.sigma_of(ec, f)
        seq = von_mises(s, szz)
        pm = (s[:, 0] + s[:, 1] + szz) / 3
        fac = 1.5 * A * seq ** (n - 1)
        return np.c_[fac * (s[:, 0] - pm), fac * (s[:, 1] - pm), fac * s[:, 2]].ravel()
    sol = solve_ivp(rate, (0, max(times)), np.zeros(3 * nb), t_eval=[0.0] + list(times), rtol=rtol, atol=1e-9 * p / m.el.E, method='RK45')
    out = []
    for k, t in enumerate(sol.t):
        ec = sol.y[:, k].reshape(nb, 3)
        (s, szz), _ = m.sigma_of(ec, f)
        out.append((t, s, szz, ec))
    return out, sol

if __name__ == '__main__':
    var, case, n, res = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    kw = {}
    for a in sys.argv[5:]:
        k_, v_ = a.split('='); kw[k_] = float(v_)
    times = [0.5, 1, 2, 5, 10, 20, 50, 100, 200]
    t0 = time.time()
    if case == 'tube':
        m, f, p = tube_model(res, var, **kw)
        ib = bore_idx(m); X = m.xall[:m.nb]
        ref = lame(1.0, 1, 2, p)[1] if n == 1 else bailey(1.0, 1, 2, p, n)[1]
        out, sol = run(m, f, p, n, times)
        print(f'{var} tube nwall={res} n={n}: nfev {sol.nfev}  ({time.time()-t0:.0f}s)  reference bore hoop {ref/p:.4f} p (n=1: Lame; n=5: Bailey)')
        for t, s, szz, ec in out:
            srr, stt = polar(s, X)
            e = stt[ib] / ref - 1
            print(f'  t={t:6.1f}  bore hoop/ref - 1: mean {e.mean():+.4f}  min {e.min():+.4f}  max {e.max():+.4f}   bore sigma_r/p mean {srr[ib].mean()/p:+.4f}', flush=True)
    else:
        m, f, s0 = plate_model(res, var, **kw)
        X = m.xall[:m.nb]; i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1])); j = np.argmin(np.hypot(X[:, 0], X[:, 1] - 1))
        out, sol = run(m, f, s0, n, times)
        print(f'{var} plate a/l0={res} n={n}: nfev {sol.nfev} ({time.time()-t0:.0f}s)  Kirsch syy(a,0) = 3 s0')
        s_el = out[0][1]
        for t, s, szz, ec in out:
            print(f'  t={t:6.1f}  syy(a,0)/s0 {s[i,1]/s0:.4f}   sxx(0,a)/s0 {s[j,0]/s0:+.4f}   max vm/s0 {von_mises(s, szz).max()/s0:.4f}  max|s - s(t=0)|/s0 {np.abs(s - s_el).max()/s0:.4f}', flush=True)
