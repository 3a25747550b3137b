"""Sub-cell (stress-point) Galerkin particle scheme on boundary-conforming particles.

Particles: mpsls.conforming_set (lattice + one conforming layer).  Body particles only (no
mirrors); symmetry planes are boundary pieces with rollers (as sbp.py).
Per particle i: quadratic LS fit (mpsls.ls_weights, r_e = 3.1 l0, body-only stencil), rows
D = (dx, dy, dxx, dxy, dyy).  Quadrature points x_q in the clipped Voronoi cell of i (cells.py:
triangle fan, rule 1 or 3), weight w_q = sub-area.  Shape functions of the fit at x = x_i + d:
    Psi(x) = e_i + sum_k D_k[i,:] b_k(d),  b = (dx, dy, dx^2/2, dx dy, dy^2/2),
gradient at x_q (exact for quadratics):
    G_x,q = D_x,i + d_x D_xx,i + d_y D_xy,i ,   G_y,q = D_y,i + d_x D_xy,i + d_y D_yy,i .
Trial strain B_q u = sym(G_q u).  Test gradient:
  test='plain': the same G_q (symmetric Galerkin, K = sum_q w_q B_q^T W C B_q);
  test='pg'   : G~_q = G_q + Delta_q, per column I and direction c
                Delta_c,qI = om_qI xi_cI . p_I(x_q),  p_I = (1, (x-x_I)/h, (y-y_I)/h),
                om_qI = max(r_e/|x_q - x_I| - 1, 0)^wk (on the support of column I),
                xi from the 3x3 VCI column condition
                sum_q w_q G~_c,qI p(x_q) = sum_b w_b Psi_I(x_b) p(x_b) n_c,b - sum_q w_q Psi_I(x_q) d_c p
                (Petrov-Galerkin: K = sum_q w_q B~_q^T W C B_q);
  test='sym'  : the same corrected gradient used as trial and test (symmetric).
Loads (consistent with the test functions): f_I = sum_b w_b Psi_I(x_b) t(x_b) [+ body force
sum_q w_q Psi_I(x_q) b(x_q)].  Creep: state eps_c at every quadrature point; creep load
G eps_c = sum_q w_q B~_q^T W C_c eps_c,q; stress sigma_q = C (B_q u) - C_c eps_c,q.
Particle (output) stress: sigma_i = C(sym D1_i u) - C_c eps_c(x_i), eps_c(x_i) from a linear LS
fit of the cell's point values (cell mean if the cell has < 3 points).
W = diag(1,1,2) (tensor contraction with eps_xy).

Usage: from sc import ScModel;  see t_sc.py (elastic tables), spec_sc.py, march_sc.py."""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree
from mpsls import ls_weights, feet_of, Geo, conforming_set, Elastic, interleave3
from cells import cell_polygons, quadrature


class ScModel:
    def __init__(self, x, geo, l0, el, radius=3.1, rule=1, test='plain', wk=1.0, own=True, vdeg=1):
        self.geo, self.l0, self.el, self.test, self.rule, self.wk = geo, l0, el, test, rule, wk
        self.variant = 'sc-' + test
        self.re = re = radius * l0
        nb = self.nb = len(x)
        self.xall = x
        tree = cKDTree(x)
        lists = tree.query_ball_point(x, re - 1e-12 * re)
        self.nbrs = [np.array(sorted(j for j in L if j != i), dtype=int) for i, L in enumerate(lists)]
        self.q = []  # per particle: 5 x (nJ+1) weights over cols = [J..., i]
        self.cols = []
        for i in range(nb):
            qq, _ = ls_weights(x, self.nbrs, i, re)
            Q = np.c_[qq, -qq.sum(1)]
            self.q.append(Q); self.cols.append(np.r_[self.nbrs[i], i])
        polys = cell_polygons(x, geo, l0)
        self.Q, self.Bq = quadrature(x, polys, rule)
        self.V = np.bincount(self.Q['i'], self.Q['w'], minlength=nb)
        self.nq = len(self.Q['w'])
        # roller dofs
        r = np.hypot(x[:, 0], x[:, 1]); tol = 1e-7 * l0
        self.roller = np.zeros((nb, 2))
        self.roller[np.abs(x[:, 0]) < tol] = [-1.0, 0.0]
        self.roller[np.abs(x[:, 1]) < tol] = [0.0, -1.0]
        first = np.zeros(nb, int); count = np.zeros(nb, int); T = []; nd = 0
        for p in range(nb):
            first[p] = nd
            if np.any(self.roller[p] != 0):
                n_ = self.roller[p]; T.append(np.array([[-n_[1]], [n_[0]]])); count[p] = 1; nd += 1
            else:
                T.append(np.eye(2)); count[p] = 2; nd += 2
        self.ndof, self.first, self.count, self.T = nd, first, count, T
        pr, pc, pv = [], [], []
        for p in range(nb):
            for a in range(2):
                for c in range(count[p]):
                    pr.append(2 * p + a); pc.append(first[p] + c); pv.append(T[p][a, c])
        self.P = sp.csr_matrix((pv, (pr, pc)), shape=(2 * nb, nd))
        # gradient and shape-function matrices at the quadrature points (scalar, nq x nb)
        self.Gx, self.Gy = self._grad_at(self.Q['i'], self.Q['x'])
        self.PsiQ = self._psi_at(self.Q['i'], self.Q['x'])
        self.PsiB = self._psi_at(self.Bq['i'], self.Bq['x'])
        self.info = {}
        if test == 'plain':
            Tx, Ty = self.Gx, self.Gy
        else:
            Tx, Ty = self._vci_test(own, vdeg)
        if test == 'sym':
            self.Gx, self.Gy = Tx, Ty
        self.Tx, self.Ty = Tx, Ty
        self.Bn = self._strain(self.Gx, self.Gy)   # 3nq x ndof
        self.Bt = self._strain(Tx, Ty)
        W = np.tile([1.0, 1.0, 2.0], self.nq)
        self.WV = sp.diags(np.repeat(self.Q['w'], 3) * W)
        C = sp.kron(sp.eye(self.nq), sp.csr_matrix(el.Cmat()))
        Cc = sp.kron(sp.eye(self.nq), sp.csr_matrix(el.Ccreep()))
        self.K = (self.Bt.T @ self.WV @ C @ self.Bn).tocsr()
        self.G = (self.Bt.T @ self.WV @ Cc).tocsr()
        self.lu = spla.splu(self.K.tocsc())
        # particle-centred output: D1 strain at the particle and eps_c fit
        self.D1x, self.D1y = self._grad_at(np.arange(nb), x, first_only=True)
        self.Bp = self._strain(self.D1x, self.D1y)
        self._ec_fit()

    # ------------------------------------------------------------------ building blocks
    def _grad_at(self, owner, pts, first_only=False):
        rx, cx, vx, vy = [], [], [], []
        for k, (i, p) in enumerate(zip(owner, pts)):
            Q = self.q[i]; cols = self.cols[i]
            d = p - self.xall[i]
            if first_only:
                gx, gy = Q[0], Q[1]
            else:
                gx = Q[0] + d[0] * Q[2] + d[1] * Q[3]
                gy = Q[1] + d[0] * Q[3] + d[1] * Q[4]
            rx.append(np.full(len(cols), k)); cx.append(cols); vx.append(gx); vy.append(gy)
        rx, cx = np.concatenate(rx), np.concatenate(cx)
        sh = (len(owner), self.nb)
        return sp.csr_matrix((np.concatenate(vx), (rx, cx)), shape=sh), sp.csr_matrix((np.concatenate(vy), (rx, cx)), shape=sh)

    def _psi_at(self, owner, pts):
        rr, cc, vv = [], [], []
        for k, (i, p) in enumerate(zip(owner, pts)):
            Q = self.q[i]; cols = self.cols[i]
            d = p - self.xall[i]
            bvec = np.array([d[0], d[1], 0.5 * d[0] ** 2, d[0] * d[1], 0.5 * d[1] ** 2])
            v = bvec @ Q
            v[-1] += 1.0
            rr.append(np.full(len(cols), k)); cc.append(cols); vv.append(v)
        return sp.csr_matrix((np.concatenate(vv), (np.concatenate(rr), np.concatenate(cc))), shape=(len(owner), self.nb))

    def _strain(self, Gx, Gy):
        n = Gx.shape[0]; nb = self.nb
        Sx = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb))), shape=(nb, 2 * nb))
        Sy = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb) + 1)), shape=(nb, 2 * nb))
        B = interleave3(Gx @ Sx, Gy @ Sy, 0.5 * (Gy @ Sx + Gx @ Sy))
        return (B @ self.P).tocsr()

    def _vci_test(self, own, vdeg):
        """Column-wise VCI correction of the test gradient (linear p; vdeg=2 adds quadratics)."""
        x, h, re = self.xall, self.l0, self.re
        wq, xq = self.Q['w'], self.Q['x']
        wb, xb, nb_ = self.Bq['w'], self.Bq['x'], self.Bq['n']
        self.natural = np.array([0.0 if t.startswith('sym') else 1.0 for t in self.Bq['tag']])
        out = []
        PsiQc = self.PsiQ.tocsc(); PsiBc = self.PsiB.tocsc()
        maxrel = []
        for c, G0 in enumerate((self.Gx, self.Gy)):
            G0c = G0.tocsc()
            rows, cols, vals = [], [], []
            mr = 0.0
            for I in range(self.nb):
                sl = slice(G0c.indptr[I], G0c.indptr[I + 1])
                qi = G0c.indices[sl]; gv = G0c.data[sl]
                d = (xq[qi] - x[I]) / h
                Pm = [np.ones(len(qi)), d[:, 0], d[:, 1]]
                dP = [0.0, (1.0 / h) if c == 0 else 0.0, (1.0 / h) if c == 1 else 0.0]
                if vdeg >= 2:
                    Pm += [d[:, 0] ** 2, d[:, 0] * d[:, 1], d[:, 1] ** 2]
                Pm = np.array(Pm).T
                # targets
                sb = slice(PsiBc.indptr[I], PsiBc.indptr[I + 1])
                bi = PsiBc.indices[sb]; pb = PsiBc.data[sb]
                db = (xb[bi] - x[I]) / h
                PB = [np.ones(len(bi)), db[:, 0], db[:, 1]]
                if vdeg >= 2:
                    PB += [db[:, 0] ** 2, db[:, 0] * db[:, 1], db[:, 1] ** 2]
                PB = np.array(PB).T
                nat = self.natural[bi]          # symmetry-plane points carry only reactions / zero shear
                tgt = (wb[bi] * pb * nb_[bi, c] * nat) @ PB
                sq = slice(PsiQc.indptr[I], PsiQc.indptr[I + 1])
                qq = PsiQc.indices[sq]; pq = PsiQc.data[sq]
                dq = (xq[qq] - x[I]) / h
                if vdeg >= 2:
                    g = [np.zeros(len(qq)), np.full(len(qq), dP[1]), np.full(len(qq), dP[2])]
                    if c == 0:
                        g += [2 * dq[:, 0] / h, dq[:, 1] / h, np.zeros(len(qq))]
                    else:
                        g += [np.zeros(len(qq)), dq[:, 0] / h, 2 * dq[:, 1] / h]
                    gP = np.array(g).T
                else:
                    gP = np.tile(dP, (len(qq), 1))
                tgt = tgt - (wq[qq] * pq) @ gP
                lhs0 = (wq[qi] * gv) @ Pm
                dist = np.hypot(*(xq[qi] - x[I]).T)
                om = np.maximum(re / np.maximum(dist, 1e-6 * h) - 1.0, 0.0) ** self.wk
                if not own:
                    om = np.where(self.Q['i'][qi] == I, 0.0, om)
                Ml = (Pm * (wq[qi] * om)[:, None]).T @ Pm
                xi = np.linalg.solve(Ml, tgt - lhs0)
                delta = om * (Pm @ xi)
                rel = np.abs(delta).max() / np.abs(gv).max()
                if rel > mr:
                    mr = rel; self.info.setdefault('worst', {})[c] = (I, tuple(x[I]), len(qi), np.linalg.cond(Ml))
                rows.append(qi); cols.append(np.full(len(qi), I)); vals.append(gv + delta)
            out.append(sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=G0.shape))
            maxrel.append(mr)
        self.info['vci_max_rel_change'] = maxrel
        return out

    def _ec_fit(self):
        """Linear LS fit of point values in each cell, evaluated at the particle: nb x nq."""
        rows, cols, vals = [], [], []
        order = np.argsort(self.Q['i'], kind='stable')
        owner = self.Q['i'][order]
        starts = np.searchsorted(owner, np.arange(self.nb + 1))
        for i in range(self.nb):
            idx = order[starts[i]:starts[i + 1]]
            d = (self.Q['x'][idx] - self.xall[i]) / self.l0
            w = np.abs(self.Q['w'][idx])
            A = np.c_[np.ones(len(idx)), d]
            M = (A * w[:, None]).T @ A
            if len(idx) >= 3 and np.linalg.cond(M) < 1e8:
                coef = np.linalg.solve(M, (A * w[:, None]).T)[0]
            else:
                coef = w / w.sum()
            rows.append(np.full(len(idx), i)); cols.append(idx); vals.append(coef)
        self.Efit = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(self.nb, self.nq))

    # ------------------------------------------------------------------ loads / solve
    def load(self, fn, body=None):
        """f = sum_b w_b Psi_I(x_b) t(x_b)  (+ sum_q w_q Psi_I(x_q) b(x_q)); fn(point, normal, tag)."""
        T = np.array([fn(p, n, t) if not t.startswith('sym') else np.zeros(2)
                      for p, n, t in zip(self.Bq['x'], self.Bq['n'], self.Bq['tag'])])
        f = np.zeros(2 * self.nb)
        f[0::2] = self.PsiB.T @ (self.Bq['w'] * T[:, 0]); f[1::2] = self.PsiB.T @ (self.Bq['w'] * T[:, 1])
        if body is not None:
            bq = np.array([body(p) for p in self.Q['x']])
            f[0::2] += self.PsiQ.T @ (self.Q['w'] * bq[:, 0]); f[1::2] += self.PsiQ.T @ (self.Q['w'] * bq[:, 1])
        return self.P.T @ f

    def solve(self, rhs):
        return self.lu.solve(rhs)

    def stress_q(self, u, ecq):
        eps = (self.Bn @ u).reshape(-1, 3)
        s = eps @ self.el.Cmat().T - ecq @ self.el.Ccreep().T
        a, b = self.el.szz_rows()
        return s, eps @ a + ecq @ b

    def stress(self, u, ecq):
        """Particle stress sigma_i = C sym(D1 u)_i - C_c eps_c(x_i) (and sigma_zz)."""
        eps = (self.Bp @ u).reshape(-1, 3)
        ecp = self.Efit @ ecq
        s = eps @ self.el.Cmat().T - ecp @ self.el.Ccreep().T
        a, b = self.el.szz_rows()
        return s, eps @ a + ecp @ b

    def sigma_q_of(self, ecq, f_ext):
        u = self.solve(f_ext + self.G @ ecq.ravel())
        return self.stress_q(u, ecq), u

    def rate_operator(self):
        """Dense M (3nq x 3nq): eps_c,q -> (3/2) dev sigma_q (Norton n=1, A=1, no load)."""
        nq = self.nq
        X = self.lu.solve(self.G.toarray())
        Eps = self.Bn @ X
        S = np.kron(np.eye(nq), self.el.Cmat()) @ Eps - np.kron(np.eye(nq), self.el.Ccreep())
        a, b = self.el.szz_rows()
        Szz = np.kron(np.eye(nq), a[None, :]) @ Eps + np.kron(np.eye(nq), b[None, :])
        Mx = np.zeros_like(S)
        sxx, syy, sxy = S[0::3], S[1::3], S[2::3]
        p = (sxx + syy + Szz) / 3
        Mx[0::3] = 1.5 * (sxx - p); Mx[1::3] = 1.5 * (syy - p); Mx[2::3] = 1.5 * sxy
        return Mx


def _cls(kw):
    if kw.get('test') == 'lift':
        from lift import LiftModel
        kw = dict(kw); kw.pop('test'); kw.setdefault('vol', 'none'); kw.pop('vdeg', None); kw.pop('wk', None); kw.pop('own', None)
        return LiftModel, kw
    return ScModel, kw


def tube(nwall, **kw):
    a, b = 1.0, 2.0; l0 = (b - a) / nwall
    geo = Geo('tube', a, b); x = conforming_set(geo, l0)
    cls, kw = _cls(kw)
    m = cls(x, geo, l0, Elastic(1.0, 0.3, 'strain'), **kw)
    p = 1e-3
    f = m.load(lambda X, n, tag: -p * n if tag == 'inner' else 0 * n)
    return m, f, p


def plate(a_l0, **kw):
    from mpsls import kirsch
    a = 1.0; W = 4.0; l0 = a / a_l0
    geo = Geo('plate', a, W=W); x = conforming_set(geo, l0)
    cls, kw = _cls(kw)
    m = cls(x, geo, l0, Elastic(1.0, 0.3, 'stress'), **kw)
    s0 = 1e-3
    def t(X, n, tag):
        if tag == 'inner':
            return 0 * n
        sxx, syy, sxy = kirsch(X[0], X[1], a, s0)
        return np.array([[sxx, sxy], [sxy, syy]]) @ n
    f = m.load(t)
    return m, f, s0
