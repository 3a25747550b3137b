"""Independent 1-D reference for the thick tube (plane strain, internal pressure p, Norton
creep eps_dot = A sigma_eq^n (3/2) s/sigma_eq): axisymmetric P1 finite elements in r (fine),
creep strains at element midpoints, the same ODE integrator.  Bore hoop stress vs time; as
t -> infinity it must reach Bailey's stationary closed form (checked)."""
import numpy as np
from scipy.integrate import solve_ivp
from mpsls import Elastic, bailey, lame

def tube1d(n, a=1.0, b=2.0, p=1e-3, E=1.0, nu=0.3, A=None, times=(1,), ne=800):
    el = Elastic(E, nu, 'strain'); lam, mu = el.lam, el.mu
    if A is None:
        A = 1.0 / (E * p ** (n - 1))
    rn = np.linspace(a, b, ne + 1); h = np.diff(rn); rm = 0.5 * (rn[1:] + rn[:-1])
    # B rows: eps_r = (u2-u1)/h, eps_t = (u1+u2)/(2 rm)
    K = np.zeros((ne + 1, ne + 1)); Br = np.zeros((ne, ne + 1)); Bt = np.zeros((ne, ne + 1))
    for e in range(ne):
        Br[e, e], Br[e, e + 1] = -1 / h[e], 1 / h[e]
        Bt[e, e] = Bt[e, e + 1] = 0.5 / rm[e]
    w = rm * h
    Cm = np.array([[lam + 2 * mu, lam], [lam, lam + 2 * mu]])
    K = (Br.T * w) @ (Cm[0, 0] * Br + Cm[0, 1] * Bt) + (Bt.T * w) @ (Cm[1, 0] * Br + Cm[1, 1] * Bt)
    f = np.zeros(ne + 1); f[0] = p * a
    Kinv = np.linalg.inv(K)
    def stress(ec):
        er, et = ec[:ne], ec[ne:]
        g = (Br.T * w) @ (2 * mu * er) + (Bt.T * w) @ (2 * mu * et)
        u = Kinv @ (f + g)
        Er, Et = Br @ u, Bt @ u
        sr = lam * (Er + Et) + 2 * mu * (Er - er)
        st = lam * (Er + Et) + 2 * mu * (Et - et)
        sz = lam * (Er + Et) + 2 * mu * (er + et)
        return sr, st, sz
    def rate(t, ec):
        sr, st, sz = stress(ec)
        pm = (sr + st + sz) / 3
        seq = np.sqrt(0.5 * ((sr - st) ** 2 + (st - sz) ** 2 + (sz - sr) ** 2))
        fac = 1.5 * A * seq ** (n - 1)
        return np.r_[fac * (sr - pm), fac * (st - pm)]
    sol = solve_ivp(rate, (0, max(times)), np.zeros(2 * ne), t_eval=sorted(set([0.0] + list(times))), rtol=1e-8, atol=1e-12, method='LSODA')
    out = []
    for k, t in enumerate(sol.t):
        sr, st, sz = stress(sol.y[:, k])
        stb = st[0] + (st[0] - st[1]) * (rm[0] - a) / (rm[1] - rm[0])
        out.append((t, stb))
    return out

if __name__ == '__main__':
    p = 1e-3
    for n in (1, 5):
        res = tube1d(n, times=[1, 2, 5, 10, 20, 50, 100, 200, 500])
        sb = bailey(1.0, 1.0, 2.0, p, n)[1]
        print(f'n={n}: Lame bore {lame(1.0,1,2,p)[1]/p:.5f} p, Bailey bore {sb/p:.5f} p')
        for t, s in res:
            print(f'   t*E*A*p^(n-1) = {t:7.1f}: bore hoop {s/p:.5f} p   (vs Bailey {s/sb-1:+.4%})')
