"""Spectrum of the linear (Norton n=1, A=1, E=1) discrete creep-rate operator
M: eps_c -> sigma(eps_c) -> (3/2) dev sigma, for a scheme variant on the quarter tube and the
quarter plate with a hole.  Continuum: M is self-adjoint negative semi-definite in the
<a,b> = int a:b dV inner product, so every eigenvalue must be real and <= 0.
Prints max Re (in units of E*A), how many eigenvalues have Re > 1e-9, the spread of Im, and
where the most unstable eigenvector lives (surface rows / next row / interior, near which point).
Usage: python spectrum.py VARIANT [tube_nwall] [plate_a_l0] [key=value model options]"""
import sys, time, numpy as np
from common import *

def analyse(m, name):
    t0 = time.time()
    M = m.rate_operator()
    ev, vec = np.linalg.eig(M)
    k = np.argmax(ev.real)
    v = vec[:, k]
    w = np.abs(v.reshape(-1, 3)) ** 2
    w = w.sum(1); w /= w.sum()
    X = m.xall[:m.nb]
    r = np.hypot(X[:, 0], X[:, 1])
    # depth from the free/loaded boundary
    if m.geo.kind == 'tube':
        depth = np.minimum(r - m.geo.a, m.geo.b - r)
    else:
        depth = np.minimum.reduce([r - m.geo.a, m.geo.W - X[:, 0], m.geo.W - X[:, 1]])
    row0 = depth < 1e-7 * m.l0
    row1 = (~row0) & (depth < 1.6 * m.l0)
    ip = np.argmax(w)
    npos = int(np.sum(ev.real > 1e-9))
    # energy-weighted Rayleigh check of symmetry: ||V M - (V M)^T|| / ||V M||
    Vw = np.repeat(m.V, 3)
    VM = Vw[:, None] * M
    print(f"{name}: states {M.shape[0]}  maxRe {ev.real.max():+.4e}  #Re>1e-9 {npos}  minRe {ev.real.min():+.3e}  max|Im| {np.abs(ev.imag).max():.3e}  "
          f"| mode: row0 {w[row0].sum():.2f} row1 {w[row1].sum():.2f} deeper {w[~row0 & ~row1].sum():.2f}  peak at ({X[ip,0]:.3f},{X[ip,1]:.3f}) depth/l0 {depth[ip]/m.l0:.2f} "
          f" Im {ev[k].imag:+.2e}  ({time.time()-t0:.0f}s)", flush=True)
    top = np.sort(ev.real)[::-1][:6]
    print('   largest Re:', ' '.join(f'{t:+.3e}' for t in top))
    return ev

if __name__ == '__main__':
    var = sys.argv[1]
    nw = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    al = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    kw = {}
    for a in sys.argv[4:]:
        k_, v_ = a.split('='); kw[k_] = float(v_)
    m, f, p = tube_model(nw, var, **kw)
    ev = analyse(m, f'{var} tube nwall={nw}')
    np.save(f'ev_{var}_tube{nw}.npy', ev)
    if al > 0:
        m, f, s0 = plate_model(al, var, **kw)
        ev = analyse(m, f'{var} plate a/l0={al}')
        np.save(f'ev_{var}_plate{al}.npy', ev)
