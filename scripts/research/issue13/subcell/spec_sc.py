"""Spectrum of the n = 1 creep-rate operator M (eps_c,q -> (3/2) dev sigma_q; E = A = 1) of a
sub-cell scheme (sc.py / lift.py).  Dense eig if the state count <= 6000, else ARPACK on a
LinearOperator (largest real part, 20 eigenvalues; and largest magnitude for the spread).
Also the symmetry check ||W V M - (W V M)^T|| / ||W V M|| is implicit: we print max|Im|.
Usage: python spec_sc.py TEST RULE CASE(tube|plate) RES [wk=..] [own=..] [vol=none|p0|node]"""
import sys, time, numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from sc import tube, plate
test, rule, case, res = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
kw = dict(rule=rule, test=test)
for a in sys.argv[5:]:
    k, v = a.split('='); kw[k] = float(v) if k == 'wk' else bool(int(v)) if k == 'own' else v if k == 'vol' else int(v)
t0 = time.time()
m, f, p = (tube if case == 'tube' else plate)(res, **kw)
n = 3 * m.nq
el = m.el
a_, b_ = el.szz_rows()
Cm = el.Cmat(); Cc = el.Ccreep()
def apply(e):
    e = np.asarray(e).ravel()
    u = m.lu.solve(m.G @ e)
    eps = (m.Bn @ u).reshape(-1, 3); ec = e.reshape(-1, 3)
    s = eps @ Cm.T - ec @ Cc.T; szz = eps @ a_ + ec @ b_
    pm = (s[:, 0] + s[:, 1] + szz) / 3
    return (1.5 * np.c_[s[:, 0] - pm, s[:, 1] - pm, s[:, 2]]).ravel()
if n <= 6000:
    M = m.rate_operator()
    ev = np.linalg.eigvals(M)
    how = 'dense'
else:
    L = spla.LinearOperator((n, n), matvec=apply, dtype=float)
    evr = spla.eigs(L, k=20, which='LR', return_eigenvectors=False, tol=1e-10, maxiter=20000)
    evm = spla.eigs(L, k=6, which='LM', return_eigenvectors=False, tol=1e-8)
    ev = np.r_[evr, evm]
    how = 'arpack (20 LR + 6 LM)'
print(f'{m.variant} {kw} rule {rule} {case} {res}: states {n} [{how}]  max Re {ev.real.max():+.3e}  #Re>1e-9 {np.sum(ev.real>1e-9)}  min Re {ev.real.min():+.3e}  max|Im| {np.abs(ev.imag).max():.3e}  ({time.time()-t0:.0f}s)', flush=True)
