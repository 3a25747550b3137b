"""Symmetric sub-cell Galerkin scheme with a LIFTED reconstruction gradient ("sc-lift").

Per particle i: the quadratic LS fit (stencil r_e = 3.1 l0) defines, in the clipped Voronoi
cell Omega_i, the polynomial  u^i(x) = u_i + sum_k D_k[i,:] U b_k(x - x_i)  (exact for quadratics).
Across cell edges u^i and u^j differ (jumps).  The strain at a quadrature point x_q of cell i is
the cellwise gradient plus a BR1-type lifting of the jumps onto linear polynomials of the cell:
    G~_c u (x_q) = d_c u^i(x_q) + p(x_q)^T M_i^-1  sum_{g in dOmega_i} w_g (u^(g) - u^i(x_g)) p(x_g) n_c,g
with p = (1, (x-x_i)/h, (y-y_i)/h), M_i = sum_{q in i} w_q p p^T, and the edge value
u^(g) = (u^i + u^j)/2 on an interior edge, u^i on a free/loaded edge (no lifting), 0 for the
normal component on a symmetry plane (roller) and u^i for the tangential one.
Quadrature: cells.py (triangle fan, rule 3 = degree-2 exact, needed for the patch test).
Since G~ is exact for quadratics AND satisfies the divergence identity (the lifted gradients
telescope over cells), the symmetric Galerkin K = sum_q w_q B~_q^T W C B~_q with loads
f_I = sum_b w_b Psi_I(x_b) t(x_b) passes the quadratic patch test; being symmetric, the creep
operator (eps_c at the quadrature points, creep load sum_q w_q B~_q^T W C_c eps_c,q) is
self-adjoint and <= 0.
Usage: from lift import LiftModel (same interface as sc.ScModel); t_sc.py lift 3 ..."""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from sc import ScModel
from cells import cell_polygons, edge_quadrature
from mpsls import interleave3


class LiftModel(ScModel):
    def __init__(self, x, geo, l0, el, radius=3.1, rule=3, own_psi_out=False, vol='none', **kw):
        self.own_psi_out = own_psi_out
        self.vol = vol
        kw['test'] = 'plain'
        super().__init__(x, geo, l0, el, radius=radius, rule=rule, **kw)
        self.variant = 'sc-lift'
        nb, nq = self.nb, self.nq
        E = edge_quadrature(x, cell_polygons(x, geo, l0), l0)
        self.Eq = E
        h = l0
        PsiOwn = self._psi_at(E['i'], E['x'])
        jj = np.where(E['j'] >= 0, E['j'], E['i'])
        PsiNb = self._psi_at(jj, E['x'])
        intr = (E['j'] >= 0).astype(float)
        Jint = sp.diags(0.5 * intr) @ (PsiNb - PsiOwn)              # interior jumps ({u} - u^i)
        symx = (E['tag'] == 'symx').astype(float); symy = (E['tag'] == 'symy').astype(float)
        Jsx = sp.diags(-symx) @ PsiOwn                              # u_x = 0 on x = 0
        Jsy = sp.diags(-symy) @ PsiOwn                              # u_y = 0 on y = 0
        # lifting matrices A_c (nq x ng): p_q^T M_i^-1 p_g w_g n_c,g  within each cell
        order_q = np.argsort(self.Q['i'], kind='stable'); oq = self.Q['i'][order_q]
        sq = np.searchsorted(oq, np.arange(nb + 1))
        order_g = np.argsort(E['i'], kind='stable'); og = E['i'][order_g]
        sg = np.searchsorted(og, np.arange(nb + 1))
        rows, cols, vx, vy = [], [], [], []
        self.Mcond = np.zeros(nb)
        Ap_r, Ap_c, Ap_x, Ap_y = [], [], [], []   # same at the particle (p = (1,0,0))
        for i in range(nb):
            qi = order_q[sq[i]:sq[i + 1]]; gi = order_g[sg[i]:sg[i + 1]]
            Pq = np.c_[np.ones(len(qi)), (self.Q['x'][qi] - x[i]) / h]
            Pg = np.c_[np.ones(len(gi)), (E['x'][gi] - x[i]) / h]
            M = (Pq * self.Q['w'][qi][:, None]).T @ Pq
            self.Mcond[i] = np.linalg.cond(M)
            Mi = np.linalg.inv(M)
            core = Pq @ Mi @ (Pg * E['w'][gi][:, None]).T            # nq_i x ng_i
            R, Cg = np.meshgrid(qi, gi, indexing='ij')
            rows.append(R.ravel()); cols.append(Cg.ravel())
            vx.append((core * E['n'][gi, 0][None, :]).ravel()); vy.append((core * E['n'][gi, 1][None, :]).ravel())
            corep = (Mi[0] @ (Pg * E['w'][gi][:, None]).T)
            Ap_r.append(np.full(len(gi), i)); Ap_c.append(gi); Ap_x.append(corep * E['n'][gi, 0]); Ap_y.append(corep * E['n'][gi, 1])
        ng = len(E['w'])
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        Ax = sp.csr_matrix((np.concatenate(vx), (rows, cols)), shape=(nq, ng))
        Ay = sp.csr_matrix((np.concatenate(vy), (rows, cols)), shape=(nq, ng))
        r_, c_ = np.concatenate(Ap_r), np.concatenate(Ap_c)
        Apx = sp.csr_matrix((np.concatenate(Ap_x), (r_, c_)), shape=(nb, ng))
        Apy = sp.csr_matrix((np.concatenate(Ap_y), (r_, c_)), shape=(nb, ng))
        Gx0, Gy0 = self.Gx, self.Gy   # cellwise gradients at q
        # component-specific lifted gradients
        self.Gxx = (Gx0 + Ax @ (Jint + Jsx)).tocsr()   # d/dx of u_x
        self.Gyx = (Gy0 + Ay @ Jint).tocsr()           # d/dy of u_x
        self.Gxy = (Gx0 + Ax @ Jint).tocsr()           # d/dx of u_y
        self.Gyy = (Gy0 + Ay @ (Jint + Jsy)).tocsr()   # d/dy of u_y
        self.Bn = self._strain4(self.Gxx, self.Gyx, self.Gxy, self.Gyy)
        Bp = self._strain4(self.D1x + Apx @ (Jint + Jsx), self.D1y + Apy @ Jint, self.D1x + Apx @ Jint, self.D1y + Apy @ (Jint + Jsy))
        if vol != 'none':
            # volumetric (in-plane trace) part replaced by a field with fewer constraints
            th_q = self.Bn[0::3] + self.Bn[1::3]
            if vol == 'p0':      # cell mean (B-bar, one constraint per cell)
                Avg = sp.csr_matrix((self.Q['w'] / self.V[self.Q['i']], (self.Q['i'], np.arange(nq))), shape=(nb, nq))
                thb = sp.csr_matrix((np.ones(nq), (np.arange(nq), self.Q['i'])), shape=(nq, nb)) @ (Avg @ th_q)
            else:                # 'node': nodal trace Theta_i = tr G~(x_i), linear Taylor from its LS gradient
                Th = Bp[0::3] + Bp[1::3]
                d = self.Q['x'] - x[self.Q['i']]
                Sel = sp.csr_matrix((np.ones(nq), (np.arange(nq), self.Q['i'])), shape=(nq, nb))
                thb = Sel @ Th + sp.diags(d[:, 0]) @ (Sel @ (self.D1x @ Th)) + sp.diags(d[:, 1]) @ (Sel @ (self.D1y @ Th))
            corr = 0.5 * (thb - th_q)
            Bx, By, Bs = self.Bn[0::3] + corr, self.Bn[1::3] + corr, self.Bn[2::3]
            self.Bn = interleave3(Bx.tocsr(), By.tocsr(), Bs.tocsr()).tocsr()
            if vol == 'p0':
                Bp = interleave3((self.Efit @ Bx).tocsr(), (self.Efit @ By).tocsr(), (self.Efit @ Bs).tocsr()).tocsr()
        self.Bt = self.Bn
        C = sp.kron(sp.eye(nq), sp.csr_matrix(el.Cmat()))
        Cc = sp.kron(sp.eye(nq), sp.csr_matrix(el.Ccreep()))
        self.K = (self.Bn.T @ self.WV @ C @ self.Bn).tocsr()
        self.K = (0.5 * (self.K + self.K.T)).tocsr()
        self.G = (self.Bn.T @ self.WV @ Cc).tocsr()
        self.lu = spla.splu(self.K.tocsc())
        if not own_psi_out:
            self.Bp = Bp

    def _strain4(self, Gxx, Gyx, Gxy, Gyy):
        nb = self.nb
        Sx = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb))), shape=(nb, 2 * nb))
        Sy = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb) + 1)), shape=(nb, 2 * nb))
        B = interleave3(Gxx @ Sx, Gyy @ Sy, 0.5 * (Gyx @ Sx + Gxy @ Sy))
        return (B @ self.P).tocsr()
