"""Petrov-Galerkin particle scheme: trial gradient = quadratic LS gradient D (exact for
quadratics), test gradient D^ = D + Delta with Delta_iI = w_iI (xi_I . p_I(x_i)), xi_I (3 per
column and direction) from the linear VCI column condition
   sum_i V_i D^_c,iI p(x_i) = E_c,I p(x_I) - V_I d_c p(x_I),  p in {1, x-x_I, y-y_I}.
K = B^T_test W V C B, creep load B^T_test W V C_c eps_c, stress sigma = C (B u - eps_c)."""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from sbp import SbpModel
from mpsls import interleave3


class PgModel(SbpModel):
    def __init__(self, *a, wk=1.0, diag=False, **kw):
        self.wk = wk; self.diagc = diag
        kw.setdefault('moments', 2)
        kw['sbp'] = False
        super().__init__(*a, **kw)
        self.variant = 'pg'
        nb = self.nb
        self.Tx, self.Ty = self._test_grad()
        Sx = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb))), shape=(nb, 2 * nb))
        Sy = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb) + 1)), shape=(nb, 2 * nb))
        Bt = interleave3(self.Tx @ Sx, self.Ty @ Sy, 0.5 * (self.Ty @ Sx + self.Tx @ Sy))
        self.Bt = (Bt @ self.P).tocsr()
        W = np.tile([1.0, 1.0, 2.0], nb)
        VW = sp.diags(np.repeat(self.V, 3) * W)
        C = sp.kron(sp.eye(nb), sp.csr_matrix(self.el.Cmat()))
        Cc = sp.kron(sp.eye(nb), sp.csr_matrix(self.el.Ccreep()))
        self.K = (self.Bt.T @ VW @ C @ self.Bn).tocsr()
        self.G = (self.Bt.T @ VW @ Cc).tocsr()
        self.lu = spla.splu(self.K.tocsc())

    def _test_grad(self):
        nb, x, V, h = self.nb, self.xall, self.V, self.l0
        out = []
        self.pg_info = {}
        for c, (D0, Ec) in enumerate(zip(self.DLS[:2], self.E)):
            D0c = D0.tocsc()
            rows, cols, vals = [], [], []
            maxrel = 0
            for I in range(nb):
                col = D0c[:, I]
                ii = col.indices; dv = col.data
                d = (x[ii] - x[I]) / h
                P = np.c_[np.ones(len(ii)), d]            # p(x_i), local
                lhs0 = (V[ii] * dv) @ P
                target = np.array([Ec[I], 0.0, 0.0]) - V[I] * np.array([0.0, 1.0 / h if c == 0 else 0.0, 1.0 / h if c == 1 else 0.0])
                dist = np.hypot(*(x[ii] - x[I]).T)
                w = np.where(ii == I, 1.0 if self.diagc else 0.0, np.maximum(self.re / np.maximum(dist, 1e-300) - 1.0, 0.0) ** self.wk)
                # Delta_iI = w_i (xi . P_i): sum_i V_i w_i P_i P_i^T xi = target - lhs0
                Mloc = (P * (V[ii] * w)[:, None]).T @ P
                xi = np.linalg.solve(Mloc, target - lhs0)
                delta = w * (P @ xi)
                maxrel = max(maxrel, np.abs(delta).max() / np.abs(dv).max())
                rows += list(ii); cols += [I] * len(ii); vals += list(dv + delta)
            out.append(sp.csr_matrix((vals, (rows, cols)), shape=(nb, nb)))
            self.pg_info[c] = maxrel
        return out
