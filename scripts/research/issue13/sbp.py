"""Galerkin (energy) particle scheme with a summation-by-parts corrected quadratic LS gradient
("lsmps-sbp"), on the body particles alone (no mirrors; symmetry planes are boundary pieces
with rollers).

Gradient:  D_c = D_LS,c + Delta_c  (c = x, y; nb x nb, stencil of the LS fit, rows sum to 0),
Delta_c of least (weighted) norm such that
  (i)  D_c is still exact for x, y, x^2, xy, y^2 at every particle (hard, weight `wq`),
  (ii) SBP:  V D_c + D_c^T V = E_c,  E_c = diag(ell_k n_c,k)  (ell_k: boundary length share of
       particle k on every boundary piece, symmetry planes included)  (soft, least squares).
Scheme:  K = B^T W V C B + alpha * K_stab (B = sym grad from D, W = diag(1,1,2) tensor
contraction), creep load G = B^T W V C_c, external load f_k = ell_k t_k, stress
sigma_i = C:(B U)_i - C_c eps_c,i.  For ANY D this makes the n=1 creep-rate operator
self-adjoint and negative semi-definite in <a,b> = sum V a:b;  (ii) makes the Galerkin rows equal
to collocation rows V_i (D.sigma)_i = ell_i (sigma n - t)_i (SAT form), i.e. consistent.
K_stab = mu sum_i V_i/re^2 sum_j w_ij |U_j - U_i - T2_i(r_ij)|^2, T2_i the fit's quadratic Taylor
polynomial at i (zero for quadratic fields)."""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree
from mpsls import (add_mirrors, voronoi_volumes, feet_of, ls_weights, interleave2, interleave3, Elastic)


class SbpModel:
    def __init__(self, x, geo, l0, el, radius=3.1, alpha=0.0, wq=1e3, sbp=True, moments=4, exact=2, wpow=0.0):
        self.wpow = wpow
        self.geo, self.l0, self.el = geo, l0, el
        self.variant = 'sbp'
        self.re = re = radius * l0
        nb = self.nb = len(x)
        depth = np.ceil(radius) * l0
        xall, partner, refl, kind, roller = add_mirrors(x, l0, depth, geo)
        self.V = voronoi_volumes(xall, nb, geo, l0)
        self.xall = x
        self.roller = roller[:nb]
        self.feet = feet_of(geo, x, l0)
        tree = cKDTree(x)
        lists = tree.query_ball_point(x, re - 1e-12 * re)
        self.nbrs = [np.array(sorted(j for j in L if j != i), dtype=int) for i, L in enumerate(lists)]
        rows, cols, vals = [[] for _ in range(5)], [[] for _ in range(5)], [[] for _ in range(5)]
        self.rcond = np.zeros(nb)
        for i in range(nb):
            q, rc = ls_weights(x, self.nbrs, i, re)
            self.rcond[i] = rc
            J = self.nbrs[i]
            for k in range(5):
                rows[k] += [i] * (len(J) + 1); cols[k] += list(J) + [i]; vals[k] += list(q[k]) + [-q[k].sum()]
        self.DLS = [sp.csr_matrix((vals[k], (rows[k], cols[k])), shape=(nb, nb)) for k in range(5)]
        self.exact = int(exact)
        self.E = self._boundary_quadrature()
        self.moment_info = {}
        if moments:
            self._correct_quadratures(int(moments))
        if sbp:
            self.Dx, self.Dy, self.sbp_info = self._sbp_correct(wq)
        else:
            self.Dx, self.Dy, self.sbp_info = self.DLS[0], self.DLS[1], {}
        # dofs (rollers only; no mirrors)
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
        Sx = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb))), shape=(nb, 2 * nb))
        Sy = sp.csr_matrix((np.ones(nb), (np.arange(nb), 2 * np.arange(nb) + 1)), shape=(nb, 2 * nb))
        B = interleave3(self.Dx @ Sx, self.Dy @ Sy, 0.5 * (self.Dy @ Sx + self.Dx @ Sy))
        self.Bn = (B @ self.P).tocsr()
        W = np.tile([1.0, 1.0, 2.0], nb)
        VW = sp.diags(np.repeat(self.V, 3) * W)
        C = sp.kron(sp.eye(nb), sp.csr_matrix(el.Cmat()))
        Cc = sp.kron(sp.eye(nb), sp.csr_matrix(el.Ccreep()))
        self.K = (self.Bn.T @ VW @ C @ self.Bn).tocsr()
        if alpha > 0:
            self.K = (self.K + alpha * self._stabiliser()).tocsr()
        self.G = (self.Bn.T @ VW @ Cc).tocsr()
        self.lu = spla.splu(self.K.tocsc())

    # boundary pieces: list of (tag, index array sorted along the piece, s coordinate, normals, length)
    def _pieces(self):
        g, x, tol = self.geo, self.xall, 1e-7 * self.l0
        r = np.hypot(x[:, 0], x[:, 1]); th = np.arctan2(x[:, 1], x[:, 0])
        out = []
        def add(tag, mask, s, nrm, L):
            idx = np.nonzero(mask)[0]
            o = np.argsort(s[idx]); idx = idx[o]
            out.append((tag, idx, s[idx], nrm[idx], L))
        add('inner', np.abs(r - g.a) < tol, th * g.a, -x / r[:, None], 0.5 * np.pi * g.a)
        if g.kind == 'tube':
            add('outer', np.abs(r - g.b) < tol, th * g.b, x / r[:, None], 0.5 * np.pi * g.b)
            ext = g.b
        else:
            add('right', np.abs(x[:, 0] - g.W) < tol, x[:, 1], np.tile([1.0, 0.0], (len(x), 1)), g.W)
            add('top', np.abs(x[:, 1] - g.W) < tol, x[:, 0], np.tile([0.0, 1.0], (len(x), 1)), g.W)
            ext = g.W
        add('symx', np.abs(x[:, 0]) < tol, x[:, 1] - g.a, np.tile([-1.0, 0.0], (len(x), 1)), ext - g.a)
        add('symy', np.abs(x[:, 1]) < tol, x[:, 0] - g.a, np.tile([0.0, -1.0], (len(x), 1)), ext - g.a)
        return out

    def _boundary_quadrature(self):
        """ell_k n_k per piece (trapezoid shares: half the distance to each neighbour on it)."""
        Ex = np.zeros(self.nb); Ey = np.zeros(self.nb)
        self.ell = {}
        for tag, idx, s, nrm, L in self._pieces():
            mids = np.r_[0.0, 0.5 * (s[1:] + s[:-1]), L]
            ell = np.diff(mids)
            self.ell[tag] = (idx, ell, nrm)
            Ex[idx] += ell * nrm[:, 0]; Ey[idx] += ell * nrm[:, 1]
        return Ex, Ey

    def _area_moments(self, deg):
        """int_Omega x^a y^b dA for a+b <= deg (Gauss-Legendre, exact to round-off)."""
        g = self.geo
        xg, wg = np.polynomial.legendre.leggauss(40)
        def polar(r0, r1):
            r = 0.5 * (r1 - r0) * (xg + 1) + r0; wr = 0.5 * (r1 - r0) * wg
            t = 0.25 * np.pi * (xg + 1); wt = 0.25 * np.pi * wg
            R, Tt = np.meshgrid(r, t, indexing='ij'); Wt = np.outer(wr, wt) * R
            return R * np.cos(Tt), R * np.sin(Tt), Wt
        out = {}
        for a_ in range(deg + 1):
            for b_ in range(deg + 1 - a_):
                if g.kind == 'tube':
                    X, Y, Wt = polar(g.a, g.b); out[(a_, b_)] = np.sum(Wt * X ** a_ * Y ** b_)
                else:
                    X, Y, Wt = polar(0.0, g.a)
                    out[(a_, b_)] = g.W ** (a_ + 1) / (a_ + 1) * g.W ** (b_ + 1) / (b_ + 1) - np.sum(Wt * X ** a_ * Y ** b_)
        return out

    def _correct_quadratures(self, bdeg):
        """Least-change corrections of the volumes V (exact for monomials of degree <= bdeg-1)
        and of the boundary shares ell (exact  sum ell n_c m = int d_c m dA  for degree <= bdeg),
        the compatibility conditions of a diagonal-norm SBP gradient."""
        x = self.xall; h = self.geo.a
        mom = self._area_moments(bdeg)
        # volumes
        A, I_ = [], []
        for (a_, b_), val in mom.items():
            if a_ + b_ <= bdeg - 1:
                A.append((x[:, 0] / h) ** a_ * (x[:, 1] / h) ** b_); I_.append(val / h ** (a_ + b_))
        A = np.array(A); I_ = np.array(I_)
        Wv = self.V ** 2
        r = I_ - A @ self.V
        lam = np.linalg.lstsq((A * Wv) @ A.T, r, rcond=None)[0]
        dV = Wv * (A.T @ lam)
        self.moment_info['V_rel_change_max'] = np.abs(dV / self.V).max()
        self.moment_info['V_moment_resid_before'] = np.abs(r).max()
        self.V = self.V + dV
        self.moment_info['V_moment_resid_after'] = np.abs(I_ - A @ self.V).max()
        # boundary shares
        ent = []
        for tag, (idx, ell, nrm) in self.ell.items():
            for k, i in enumerate(idx):
                ent.append((tag, k, i, ell[k], nrm[k]))
        xe = np.array([x[e[2]] for e in ent]) / h
        le = np.array([e[3] for e in ent]); ne = np.array([e[4] for e in ent])
        rows, rhs = [], []
        for (a_, b_), _ in mom.items():
            if a_ + b_ > bdeg:
                continue
            mval = xe[:, 0] ** a_ * xe[:, 1] ** b_
            # d/dx of (x/h)^a (y/h)^b = a/h (x/h)^(a-1)(y/h)^b
            ix = a_ / h * mom[(a_ - 1, b_)] / h ** (a_ - 1 + b_) if a_ > 0 else 0.0
            iy = b_ / h * mom[(a_, b_ - 1)] / h ** (a_ + b_ - 1) if b_ > 0 else 0.0
            rows.append(mval * ne[:, 0]); rhs.append(ix)
            rows.append(mval * ne[:, 1]); rhs.append(iy)
        Ab = np.array(rows); rb = np.array(rhs)
        Wl = le ** 2
        r = rb - Ab @ le
        lam = np.linalg.lstsq((Ab * Wl) @ Ab.T, r, rcond=None)[0]
        dl = Wl * (Ab.T @ lam)
        self.moment_info['ell_rel_change_max'] = np.abs(dl / le).max()
        self.moment_info['ell_resid_before'] = np.abs(r).max()
        le = le + dl
        self.moment_info['ell_resid_after'] = np.abs(rb - Ab @ le).max()
        pos = 0
        Ex = np.zeros(self.nb); Ey = np.zeros(self.nb)
        new = {}
        for tag, (idx, ell, nrm) in self.ell.items():
            n_ = len(idx); ell2 = le[pos:pos + n_]; pos += n_
            new[tag] = (idx, ell2, nrm)
            Ex[idx] += ell2 * nrm[:, 0]; Ey[idx] += ell2 * nrm[:, 1]
        self.ell = new
        self.E = (Ex, Ey)

    def _sbp_correct(self, wq):
        nb, x, V = self.nb, self.xall, self.V
        info = {}
        out = []
        # unknowns: off-diagonal entries (i, j) of the stencil, j in nbrs[i]
        I = np.concatenate([np.full(len(self.nbrs[i]), i) for i in range(nb)])
        J = np.concatenate(self.nbrs)
        npair = len(I)
        key = {(i, j): k for k, (i, j) in enumerate(zip(I, J))}
        partner = np.array([key[(j, i)] for i, j in zip(I, J)])
        h = self.l0
        for c, (D0, Ec) in enumerate(zip(self.DLS[:2], self.E)):
            d0 = np.asarray(D0[I, J]).ravel()
            diag0 = D0.diagonal()
            rows, cols, vals, rhs = [], [], [], []
            r = 0
            # (ii) off-diagonal SBP: V_i d_ij + V_j d_ji = 0 for each unordered pair (i<j)
            sel = np.nonzero(I < J)[0]
            for k in sel:
                kk = partner[k]
                rows += [r, r]; cols += [k, kk]; vals += [V[I[k]], V[J[k]]]
                rhs.append(-(V[I[k]] * d0[k] + V[J[k]] * d0[kk])); r += 1
            n_off = r
            # (ii) diagonal: 2 V_i (diag0_i - sum_j Delta_ij) = E_i
            start = np.r_[0, np.cumsum([len(n) for n in self.nbrs])]
            for i in range(nb):
                ks = np.arange(start[i], start[i + 1])
                rows += [r] * len(ks); cols += list(ks); vals += list(-2 * V[i] * np.ones(len(ks)))
                rhs.append(Ec[i] - 2 * V[i] * diag0[i]); r += 1
            n_sbp = r
            # (i) exactness for x, y, x^2, xy, y^2 (differences from x_i), scaled by h
            for i in range(nb):
                ks = np.arange(start[i], start[i + 1])
                d = (x[J[ks]] - x[i]) / h
                mons = (d[:, 0], d[:, 1], d[:, 0] ** 2, d[:, 0] * d[:, 1], d[:, 1] ** 2)[: (2 if self.exact == 1 else 5)]
                for m in mons:
                    rows += [r] * len(ks); cols += list(ks); vals += list(wq * m * V[i] / h)
                    rhs.append(0.0); r += 1
            A = sp.csr_matrix((vals, (rows, cols)), shape=(r, npair))
            b = np.array(rhs)
            res0 = np.abs(b[:n_sbp]).max()
            # min-norm least squares: delta = A^T (A A^T + eps I)^-1 b
            dist = np.hypot(*(x[J] - x[I]).T) / h
            om = dist ** self.wpow  # penalty weight of changing a far coefficient
            A = A @ sp.diags(om ** -0.5)
            rn = np.sqrt(np.asarray(A.multiply(A).sum(1)).ravel()); rn[rn == 0] = 1
            An = sp.diags(1 / rn) @ A; bn = b / rn
            AAt = (An @ An.T).tocsc()
            lam = spla.spsolve(AAt + 1e-12 * sp.eye(r, format='csc'), bn)
            delta = om ** -0.5 * (An.T @ lam)
            res = (A @ sp.diags(om ** 0.5)) @ delta - b
            A = A @ sp.diags(om ** 0.5)
            res = A @ delta - b
            info[c] = dict(sbp_before=res0, sbp_after=np.abs(res[:n_sbp]).max(), exact_after=np.abs(res[n_sbp:]).max() / wq,
                           rel=np.abs(res[:n_sbp]).max() / np.abs(Ec).max())
            Dn = sp.csr_matrix((d0 + delta, (I, J)), shape=(nb, nb))
            Dn = (Dn - sp.diags(np.asarray(Dn.sum(1)).ravel())).tocsr()
            out.append(Dn)
        return out[0], out[1], info

    def sbp_residual(self):
        V = sp.diags(self.V)
        r = []
        for D, Ec in zip((self.Dx, self.Dy), self.E):
            R = (V @ D + (V @ D).T - sp.diags(Ec)).tocsr()
            r.append(np.abs(R).max() / np.abs(Ec).max())
        return r

    def _stabiliser(self):
        nb = self.nb
        rows, cols, vals = [], [], []
        r0 = 0
        mu = self.el.mu
        for i in range(nb):
            J = self.nbrs[i]
            rr = self.xall[J] - self.xall[i]
            d = np.hypot(rr[:, 0], rr[:, 1]); w = self.re / d - 1
            basis = np.c_[rr[:, 0], rr[:, 1], 0.5 * rr[:, 0] ** 2, rr[:, 0] * rr[:, 1], 0.5 * rr[:, 1] ** 2]
            cols_i = np.r_[J, i]
            Q = np.vstack([np.asarray(self.DLS[k][i, cols_i].todense()).ravel() for k in range(5)])  # 5 x (nJ+1)
            Rl = -basis @ Q  # nJ x (nJ+1)
            Rl[np.arange(len(J)), np.arange(len(J))] += 1
            Rl[:, -1] -= 1
            sc = np.sqrt(mu * self.V[i] * w / self.re ** 2)
            Rl *= sc[:, None]
            for comp in range(2):
                rr_, cc_ = np.meshgrid(r0 + np.arange(len(J)), 2 * cols_i + comp, indexing='ij')
                rows.append(rr_.ravel()); cols.append(cc_.ravel()); vals.append(Rl.ravel())
                r0 += len(J)
        R = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(r0, 2 * nb)) @ self.P
        return (R.T @ R).tocsr()

    # ---- same interface as mpsls.Model
    def load(self, fn):
        f = np.zeros(2 * self.nb)
        for tag, (idx, ell, nrm) in self.ell.items():
            if tag.startswith('sym'):
                continue
            for k, i in enumerate(idx):
                f[2 * i:2 * i + 2] += ell[k] * fn(self.xall[i], nrm[k], tag)
        Tt = self.P.T
        return Tt @ f

    def solve(self, rhs):
        return self.lu.solve(rhs)

    def stress(self, x, ec):
        eps = (self.Bn @ x).reshape(-1, 3)
        s = eps @ self.el.Cmat().T - ec @ self.el.Ccreep().T
        a, b = self.el.szz_rows()
        return s, eps @ a + ec @ b

    def sigma_of(self, ec, f_ext):
        x = self.solve(f_ext + self.G @ ec.ravel())
        return self.stress(x, ec), x

    def rate_operator(self):
        nb = self.nb
        X = self.lu.solve(self.G.toarray())
        Eps = self.Bn @ X
        S = np.kron(np.eye(nb), self.el.Cmat()) @ Eps - np.kron(np.eye(nb), self.el.Ccreep())
        a, b = self.el.szz_rows()
        Szz = np.kron(np.eye(nb), a[None, :]) @ Eps + np.kron(np.eye(nb), b[None, :])
        Mx = np.zeros_like(S)
        sxx, syy, sxy = S[0::3], S[1::3], S[2::3]
        p = (sxx + syy + Szz) / 3
        Mx[0::3] = 1.5 * (sxx - p); Mx[1::3] = 1.5 * (syy - p); Mx[2::3] = 1.5 * sxy
        return Mx
