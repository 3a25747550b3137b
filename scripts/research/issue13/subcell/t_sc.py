"""Elastic tables of the sub-cell schemes (sc.py): quadratic patch test on the tube, Lame bore
stress errors, plate hole stress, smallest eigenvalues of K (small cases).
Usage: python t_sc.py TEST RULE [wk=1] [own=1] [what=patch,tube,plate,eig] [res=10,20,40] [pl=5,10,20]"""
import sys, time, numpy as np
from sc import tube, plate
from common import polar
from mpsls import lame

test, rule = sys.argv[1], int(sys.argv[2])
opt = dict(wk='1', own='1', what='patch,tube,plate', res='10,20,40', pl='5,10,20', vdeg='1', vol='none')
for a in sys.argv[3:]:
    k, v = a.split('='); opt[k] = v
kw = dict(rule=rule, test=test, wk=float(opt['wk']), own=bool(int(opt['own'])), vdeg=int(opt['vdeg']))
if test == 'lift':
    kw['vol'] = opt['vol']
what = opt['what'].split(',')
tag = f"sc test={test} rule={rule} wk={opt['wk']} own={opt['own']} vdeg={opt['vdeg']} vol={opt['vol']}"

def bore(m):
    r = np.hypot(*m.xall.T); return np.nonzero(np.abs(r - 1.0) < 1e-7 * m.l0)[0]

if 'eig' in what:
    import scipy.sparse.linalg as spla
    for nw in [5, 10]:
        m, f, p = tube(nw, **kw)
        K = m.K.toarray(); Ks = 0.5 * (K + K.T)
        w = np.linalg.eigvalsh(Ks); ev = np.linalg.eigvals(K)
        sv = np.linalg.svd(K, compute_uv=False)
        print(f'{tag} tube {nw}: ndof {K.shape[0]}  sym-part eig min/max {w[0]/w[-1]:.3e} next {w[1]/w[-1]:.3e} {w[2]/w[-1]:.3e} #neg {np.sum(w<0)} | K eig min Re/max {ev.real.min()/np.abs(ev).max():.3e} | sigma_min/sigma_max {sv[-1]/sv[0]:.3e} {sv[-2]/sv[0]:.3e} {sv[-3]/sv[0]:.3e}', flush=True)
if 'patch' in what:
    for nw in [5, 10]:
        m, f, p = tube(nw, **kw)
        el = m.el; L, mu = el.lam, el.mu
        al, be, al2, be2 = 1e-3, 3e-4, -5e-4, 2e-4
        X = m.xall
        U = np.c_[X[:, 0] * (al + be * X[:, 0]), X[:, 1] * (al2 + be2 * X[:, 1])]
        def sig(P):
            exx = al + 2 * be * P[0]; eyy = al2 + 2 * be2 * P[1]
            return np.array([[(L + 2 * mu) * exx + L * eyy, 0.0], [0.0, L * exx + (L + 2 * mu) * eyy]])
        bf = -np.array([2 * be * (L + 2 * mu), 2 * be2 * (L + 2 * mu)])
        f = m.load(lambda P, n, t: sig(P) @ n, body=lambda P: bf)
        u = m.solve(f); Ud = (m.P @ u).reshape(-1, 2)
        xe = np.linalg.lstsq(m.P.toarray(), U.ravel(), rcond=None)[0]
        print(f'{tag} patch nw {nw}: max|u-u_ex|/max|u| {np.abs(Ud-U).max()/np.abs(U).max():.2e}  |K u_ex - f|/|f| {np.abs(m.K@xe-f).max()/np.abs(f).max():.2e} info {m.info}', flush=True)
if 'tube' in what:
    prev = None
    for nw in [int(v) for v in opt['res'].split(',')]:
        t0 = time.time()
        m, f, p = tube(nw, **kw)
        u = m.solve(f); s, _ = m.stress(u, np.zeros((m.nq, 3)))
        srr, stt = polar(s, m.xall); r = np.hypot(*m.xall.T); lr, lt = lame(r, 1, 2, p); ib = bore(m)
        e_t = np.abs(stt[ib] - lt[ib]).max() / p; e_r = np.abs(srr[ib] - lr[ib]).max() / p
        e_all = np.abs(stt - lt).max() / p
        o = '' if prev is None else f'  order(bore hoop) {np.log(prev[0]/e_t)/np.log(nw/prev[2]):.2f} order(bore sr) {np.log(prev[1]/e_r)/np.log(nw/prev[2]):.2f}'
        print(f'{tag} tube {nw}: nb {m.nb} nq {m.nq}  bore stt/lame {(stt[ib]/lt[ib]).min():.4f}..{(stt[ib]/lt[ib]).max():.4f}  max bore|stt-lame|/p {e_t:.2e}  max bore|srr+p|/p {e_r:.2e}  max all|stt-lame|/p {e_all:.2e}{o} ({time.time()-t0:.0f}s)', flush=True)
        prev = (e_t, e_r, nw)
if 'plate' in what:
    prev = None
    for al in [int(v) for v in opt['pl'].split(',')]:
        t0 = time.time()
        m, f, s0 = plate(al, **kw)
        u = m.solve(f); s, _ = m.stress(u, np.zeros((m.nq, 3)))
        X = m.xall; i = np.argmin(np.hypot(X[:, 0] - 1, X[:, 1]))
        e = abs(s[i, 1] / s0 - 3)
        from mpsls import kirsch
        ih = np.nonzero(np.abs(np.hypot(*X.T) - 1.0) < 1e-7 * m.l0)[0]
        kx, ky, kxy = kirsch(X[ih, 0], X[ih, 1], 1.0, s0)
        _, stt_k = polar(np.c_[kx, ky, kxy], X[ih]); _, stt_h = polar(s[ih], X[ih])
        eh = np.abs(stt_h - stt_k).max() / s0
        o = '' if prev is None else f'  order {np.log(prev[0]/e)/np.log(al/prev[1]):.2f}  order(hole max) {np.log(prev[2]/eh)/np.log(al/prev[1]):.2f}'
        print(f'{tag} plate a/l0={al}: nb {m.nb} nq {m.nq}  syy(a,0)/s0 {s[i,1]/s0:.4f}  err {e:.2e}  max over hole |stt-kirsch|/s0 {eh:.2e}{o} ({time.time()-t0:.0f}s)', flush=True)
        prev = (e, al, eh)
