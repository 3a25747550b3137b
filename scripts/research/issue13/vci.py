"""Galerkin particle scheme with a *variationally consistent* (VCI) correction of the quadratic
least-squares gradient: D~_c = D_LS,c + Delta_c, Delta_c of least norm such that
  (i)  D~_c stays exact for x, y, x^2, xy, y^2 at every particle (rows, 5 per particle), and
  (ii) the discrete divergence theorem holds for every column I against linear p (3 per particle):
       sum_i V_i D~_c,iI p(x_i) = E_c,I p(x_I) - V_I d_c p(x_I),   p in {1, x, y}.
Then the Galerkin system K = B~^T W V C B~, f = ell t, is exact for quadratic displacements
(quadratic patch test) and symmetric, so the n = 1 creep-rate operator is self-adjoint and <= 0."""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from sbp import SbpModel


class VciModel(SbpModel):
    def __init__(self, *a, vdeg=1, wk=0.0, **kw):
        self.vdeg = vdeg
        self.wk = wk
        kw.setdefault('moments', 3)
        super().__init__(*a, **kw)
        self.variant = 'vci'

    def _sbp_correct(self, wq):
        nb, x, V, h = self.nb, self.xall, self.V, self.l0
        I = np.concatenate([np.full(len(self.nbrs[i]), i) for i in range(nb)])
        J = np.concatenate(self.nbrs)
        npair = len(I)
        start = np.r_[0, np.cumsum([len(n) for n in self.nbrs])]
        out, info = [], {}
        # polynomials tested in the column condition, local to the column particle, scaled by h
        pw = [(0, 0), (1, 0), (0, 1)]
        if self.vdeg >= 2:
            pw += [(2, 0), (1, 1), (0, 2)]
        for c, (D0, Ec) in enumerate(zip(self.DLS[:2], self.E)):
            d0 = np.asarray(D0[I, J]).ravel()
            rows, cols, vals, rhs = [], [], [], []
            r = 0
            # (i) row exactness
            for i in range(nb):
                ks = np.arange(start[i], start[i + 1])
                d = (x[J[ks]] - x[i]) / h
                for m in (d[:, 0], d[:, 1], d[:, 0] ** 2, d[:, 0] * d[:, 1], d[:, 1] ** 2):
                    rows += [r] * len(ks); cols += list(ks); vals += list(m)
                    rhs.append(0.0); r += 1
            nrow = r
            # (ii) column conditions. D~_iI = D0_iI + delta_(i,I) (i != I),  D~_II = D0_II - sum_j delta_(I,j)
            D0c = D0.tocsc()
            # pairs (i, I) with I in nbrs[i]: index k; grouped by column J[k]
            bycol = [[] for _ in range(nb)]
            for k in range(npair):
                bycol[J[k]].append(k)
            for Icol in range(nb):
                col = D0c[:, Icol]
                ii = col.indices; dv = col.data
                for (pa, pb) in pw:
                    def p(X):
                        return ((X[..., 0] - x[Icol, 0]) / h) ** pa * ((X[..., 1] - x[Icol, 1]) / h) ** pb
                    # d_c p at x_I: only for degree-1 monomials
                    dcp = 0.0
                    if (pa, pb) == ((1, 0) if c == 0 else (0, 1)):
                        dcp = 1.0 / h
                    p_I = 1.0 if (pa, pb) == (0, 0) else 0.0
                    target = Ec[Icol] * p_I - V[Icol] * dcp
                    lhs0 = np.sum(V[ii] * dv * p(x[ii]))
                    ks = bycol[Icol]
                    cs = list(ks); vs = list(V[I[ks]] * p(x[I[ks]]))
                    # diagonal: -V_I p(x_I) sum_j delta_(I,j)
                    if p_I != 0.0:
                        ks2 = list(range(start[Icol], start[Icol + 1]))
                        cs += ks2; vs += list(-V[Icol] * p_I * np.ones(len(ks2)))
                    sc = h / V[Icol]
                    rows += [r] * len(cs); cols += cs; vals += list(np.array(vs) * sc)
                    rhs.append((target - lhs0) * sc); r += 1
            A = sp.csr_matrix((vals, (rows, cols)), shape=(r, npair))
            b = np.array(rhs)
            dist = np.hypot(*(x[J] - x[I]).T)
            om = (self.re / dist - 1.0) ** self.wk
            AO = A @ sp.diags(om)
            AAt = (AO @ A.T).tocsc()
            lam = spla.spsolve(AAt + 1e-13 * sp.eye(r, format='csc'), b)
            delta = om * (A.T @ lam)
            res = A @ delta - b
            info[c] = dict(col_before=np.abs(b[nrow:]).max(), col_after=np.abs(res[nrow:]).max(), row_after=np.abs(res[:nrow]).max(),
                           rel_change=np.abs(delta).max() / np.abs(d0).max())
            Dn = sp.csr_matrix((d0 + delta, (I, J)), shape=(nb, nb))
            Dn = (Dn - sp.diags(np.asarray(Dn.sum(1)).ravel())).tocsr()
            out.append(Dn)
        return out[0], out[1], info
