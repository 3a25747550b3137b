"""Plane-stress P2 finite-element creep solver for the quarter plate with a hole (the core of
scripts/fe_reference/plate.py). Independent of the Rust code; the creep laws come from
scripts/mpspost/laws.py (vectorised here and checked against it point by point).

Geometry: 0 <= x <= W, 0 <= y <= H minus the disc r < a; symmetry u_x = 0 on x = 0,
u_y = 0 on y = 0; traction t_y on y = H (or the exact Kirsch traction for the check).

Discretisation
- Structured, graded mesh: a parameter square (xi radial, phi angular) mapped onto the
  region, x = (1 - f(xi)) a (cos th, sin th) + f(xi) P_out(phi), th = phi pi/2,
  P_out = (W, 2 phi H) for phi <= 1/2 and (2 (1 - phi) W, H) beyond, f(xi) =
  (e^(beta xi) - 1)/(e^beta - 1) (grading towards the hole). Each parameter cell is split
  into two triangles. Quadratic (isoparametric) triangles: every P2 node, edge midpoints
  included, is the image of its parameter point, so the hole is represented to O(h^3).
- P2 displacement (skfem ElementVector(ElementTriP2)), 6-point Gauss rule (intorder 4).
- Plane stress as the project (src/material/elastic.rs): sigma = lam (tr(eps - eps_c)) I +
  2 mu (eps - eps_c) with lam = E nu / (1 - nu^2), in-plane components only; the creep
  strain is deviatoric in 3-D (eps_c,zz = -(eps_c,xx + eps_c,yy)), which does not enter the
  in-plane stress. Components are stored [xx, yy, xy] with tensor (not engineering) shear.
- Creep state at every quadrature point: three unit strains eps_1, eps_2, eps_3 (each
  [xx, yy, xy]), the "units" hardening of src/integrate.rs:
      d eps_k/dt = r_k(q) (C_k(q) n - eps_k),  k = 1, 2 (hardening units),
      d eps_3/dt = edot_m(q) n                   (steady unit),
  q = von Mises stress (sigma_zz = 0), n = (3/2) s / q. Norton is the steady unit alone
  (edot_m = A q^n), so d eps_c/dt = (3/2) A q^(n-1) s.
- Time integration: Alexander's 3-stage, L-stable, stiffly accurate SDIRK of order 3
  (gamma = 0.435866521508459) on a prescribed (log-spaced) grid of steps. Each stage is a
  backward-Euler-like problem with step gamma h from a known state Z: at every point
  Y_k = (Z_k + tau r_k C_k n)/(1 + tau r_k) (k = 1, 2), Y_3 = Z_3 + tau edot_m n,
  tau = gamma h, and the stress solves sigma = D (eps - sum_k Y_k(sigma)) (local Newton,
  analytic 3x3 Jacobian). The global equilibrium int B^T sigma = f is solved by Newton
  with the consistent tangent, assembled and factorised (scipy splu) once per step and
  refactorised only when the convergence slows.
- Point values: "probes" are extra material points carried along with the quadrature
  points (same state equations, same stage solves, strain from the P2 field of one
  element evaluated at the point) that do not feed back into equilibrium. A point that is
  a mesh vertex (the hole points) gets one probe per adjacent element; the reported value
  is their mean (the element-wise values are kept).
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from skfem import (CellBasis, ElementTriP2, ElementVector, FacetBasis, LinearForm, MeshTri,
                   MeshTri2, asm)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from mpspost import laws  # noqa: E402

# geometry and material of the references
A_HOLE = 0.01
W_PLATE = 0.04
H_PLATE = 0.04
E_MOD = 144199.0
NU = 0.3
T_NOM = 88.263

NMAT = np.array([[1.0, -0.5, 0.0], [-0.5, 1.0, 0.0], [0.0, 0.0, 1.5]])  # n = N sigma / q
QMAT = np.array([[1.0, -0.5, 0.0], [-0.5, 1.0, 0.0], [0.0, 0.0, 3.0]])  # q^2 = s.Q s


# ---------------------------------------------------------------------------------------
# creep laws (vectorised)
# ---------------------------------------------------------------------------------------

class NortonV:
    """Steady unit only: edot_m = A q^n (Q = 0)."""

    has_hardening = False

    def __init__(self, A, n):
        self.A, self.n = float(A), float(n)
        ref = laws.Norton(self.A, self.n, temperature=650.0)
        for s in (1.0, 50.0, 88.263, 250.0):
            got = self.params(np.array([s]))["edm"][0]
            assert abs(got - ref.units(s).edot_m) <= 1e-13 * abs(got), (got, ref.units(s))

    def params(self, q):
        q = np.maximum(q, 0.0)
        edm = self.A * q ** self.n
        dedm = self.n * self.A * q ** (self.n - 1.0) if self.n != 1.0 else np.full_like(q, self.A)
        z = np.zeros_like(q)
        return dict(r1=z, C1=z, r2=z, C2=z, edm=edm, dr1=z, dC1=z, dr2=z, dC2=z, dedm=dedm)

    def describe(self):
        return f"norton A = {self.A:.10e} /MPa^{self.n:g}/h, n = {self.n:g}"


def _logsinh(x):
    x = np.asarray(x, dtype=float)
    big = x > 20.0
    out = np.empty_like(x)
    out[big] = x[big] - math.log(2.0) + np.log1p(-np.exp(-2.0 * x[big]))
    out[~big] = np.log(np.sinh(x[~big]))
    return out


def _coth(x):
    return 1.0 / np.tanh(x)


class Ornl304HV:
    """laws.Ornl304H (hardening units) vectorised, with analytic derivatives in q (MPa)."""

    has_hardening = True

    def __init__(self, temperature=650.0):
        self.ref = laws.Ornl304H(temperature, hardening="units")
        r = self.ref
        self.sf = r.stress_factor  # MPa per psi
        self.ef = r.strain_factor  # fraction per percent
        self.c = r
        qs = np.concatenate([np.geomspace(1e-3, 600.0, 200), [41.3685, 41.37, 88.263]])
        p = self.params(qs)
        for i, s in enumerate(qs):
            u = r.units(float(s))
            for key, val in (("C1", u.C1), ("r1", u.r1), ("C2", u.C2), ("r2", u.r2), ("edm", u.edot_m)):
                assert abs(p[key][i] - val) <= 1e-12 * abs(val) + 1e-300, (key, s, p[key][i], val)
        # derivatives against central differences
        qd = np.array([20.0, 60.0, 88.263, 150.0, 300.0])
        h = 1e-5 * qd
        pp, pm, p0 = self.params(qd + h), self.params(qd - h), self.params(qd)
        for key in ("C1", "r1", "C2", "r2", "edm"):
            fd = (pp[key] - pm[key]) / (2 * h)
            an = p0["d" + key]
            assert np.all(np.abs(fd - an) <= 1e-6 * np.abs(an) + 1e-300), (key, fd, an)

    def params(self, q):
        c = self.c
        q = np.maximum(np.asarray(q, dtype=float), 1e-12)
        s = q / self.sf
        xr = c.beta_r * s / c.n_r
        xe = c.beta_e * s / c.n_e
        ln_sr = c.n_r * _logsinh(xr) - c.q_over_rt
        ln_se = c.n_e * _logsinh(xe) - c.q_over_rt
        r1 = c.D * np.exp(ln_sr)
        r2 = c.B * np.exp(ln_sr)
        edm = c.A * np.exp(ln_se) * self.ef
        C2 = c.C * np.exp(math.log(c.A) + ln_se - math.log(c.B) - ln_sr) * self.ef
        lin = c.G + c.H * s
        act = (s >= c.sigma_crit) & (lin > 0.0)
        C1 = np.where(act, lin, 0.0) * self.ef
        dlr = c.beta_r * _coth(xr) / self.sf  # d ln r / dq
        dle = c.beta_e * _coth(xe) / self.sf
        return dict(r1=r1, C1=C1, r2=r2, C2=C2, edm=edm,
                    dr1=r1 * dlr, dC1=np.where(act, c.H / self.sf * self.ef, 0.0),
                    dr2=r2 * dlr, dC2=C2 * (dle - dlr), dedm=edm * dle,
                    C1_lin=lin * self.ef, dC1_lin=np.full_like(q, c.H / self.sf * self.ef))

    def describe(self):
        return self.ref.describe()


# ---------------------------------------------------------------------------------------
# mesh
# ---------------------------------------------------------------------------------------

def plate_map(xi, phi, beta, a=A_HOLE, W=W_PLATE, H=H_PLATE):
    th = 0.5 * np.pi * phi
    ix, iy = a * np.cos(th), a * np.sin(th)
    ox = np.where(phi <= 0.5, W, 2.0 * (1.0 - phi) * W)
    oy = np.where(phi <= 0.5, 2.0 * phi * H, H)
    f = np.expm1(beta * xi) / math.expm1(beta) if beta != 0 else xi
    return np.array([ix + f * (ox - ix), iy + f * (oy - iy)])


def plate_mesh(nt, nr, beta):
    """Quadratic triangle mesh: nt cells along the hole (even), nr radially."""
    assert nt % 2 == 0
    I, J = np.meshgrid(np.arange(nr + 1), np.arange(nt + 1), indexing="ij")
    xi = (I / nr).ravel()
    phi = (J / nt).ravel()
    p = plate_map(xi, phi, beta)
    idx = lambda i, j: i * (nt + 1) + j  # noqa: E731
    tris = []
    for i in range(nr):
        for j in range(nt):
            v00, v10, v01, v11 = idx(i, j), idx(i + 1, j), idx(i, j + 1), idx(i + 1, j + 1)
            tris.append((v00, v10, v11))
            tris.append((v00, v11, v01))
    t = np.array(tris).T
    # counter-clockwise
    x0, x1, x2 = p[:, t[0]], p[:, t[1]], p[:, t[2]]
    area = (x1[0] - x0[0]) * (x2[1] - x0[1]) - (x2[0] - x0[0]) * (x1[1] - x0[1])
    neg = area < 0
    t[1, neg], t[2, neg] = t[2, neg].copy(), t[1, neg].copy()
    m1 = MeshTri(p, t, sort_t=False)
    M = MeshTri2.from_mesh(m1)
    nv = m1.p.shape[1]
    par = np.array([xi, phi])
    mid = 0.5 * (par[:, M.facets[0]] + par[:, M.facets[1]])
    doflocs = M.doflocs.copy()
    doflocs[:, nv:nv + M.facets.shape[1]] = plate_map(mid[0], mid[1], beta)
    from dataclasses import replace
    return replace(M, doflocs=doflocs)


def level_mesh(level, beta=2.2):
    """The refinement sequence: nt = 8 * 2^level cells on the hole, nr = 3/4 nt radially."""
    nt = 8 * 2 ** level
    nr = 6 * 2 ** level
    return plate_mesh(nt, nr, beta), nt, nr


# ---------------------------------------------------------------------------------------
# solver
# ---------------------------------------------------------------------------------------

SDIRK_G = 0.43586652150845899942
_t2 = 0.5 * (1.0 + SDIRK_G)
_b1 = -0.25 * (6 * SDIRK_G ** 2 - 16 * SDIRK_G + 1)
_b2 = 0.25 * (6 * SDIRK_G ** 2 - 20 * SDIRK_G + 5)
SDIRK_A = np.array([[SDIRK_G, 0, 0], [_t2 - SDIRK_G, SDIRK_G, 0], [_b1, _b2, SDIRK_G]])
assert abs(SDIRK_A[2].sum() - 1.0) < 1e-14
# embedded second-order weights on the first two stages: sum b = 1, sum b c = 1/2
SDIRK_BHAT = np.array([1.0 - (1 - 2 * SDIRK_G) / (1 - SDIRK_G), (1 - 2 * SDIRK_G) / (1 - SDIRK_G), 0.0])


class StepFailure(Exception):
    pass


class Plate:
    def __init__(self, mesh, law, E=E_MOD, nu=NU, traction=T_NOM, probes=(), load="uniform",
                 W=W_PLATE, H=H_PLATE):
        self.mesh = mesh
        self.law = law
        self.E, self.nu = E, nu
        lam = E * nu / (1 - nu * nu)
        mu = E / (2 * (1 + nu))
        self.D = np.array([[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, 2 * mu]])
        self.Mshear = np.array([1.0, 1.0, 2.0])
        el = ElementVector(ElementTriP2())
        ib = CellBasis(mesh, el, intorder=4)
        self.ib = ib
        self.ndof = ib.N
        nel = mesh.t.shape[1]
        nq = ib.dx.shape[1]
        B = np.zeros((nel, nq, 3, 12))
        for i in range(12):
            g = ib.basis[i][0].grad  # (comp, deriv, nel, nq)
            B[:, :, 0, i] = g[0, 0]
            B[:, :, 1, i] = g[1, 1]
            B[:, :, 2, i] = 0.5 * (g[0, 1] + g[1, 0])
        self.B = B
        self.wq = ib.dx  # (nel, nq)
        self.dofs = ib.element_dofs.T  # (nel, 12)
        self.nqp = nel * nq
        self.area = float(self.wq.sum())
        # constraints
        fx = ib.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1")
        fy = ib.get_dofs(lambda x: np.isclose(x[1], 0.0)).all("u^2")
        fixed = np.unique(np.concatenate([fx, fy]))
        free = np.setdiff1d(np.arange(self.ndof), fixed)
        self.free = free
        red = -np.ones(self.ndof, dtype=int)
        red[free] = np.arange(free.size)
        # CSR pattern of the reduced stiffness
        rows = np.repeat(self.dofs, 12, axis=1).ravel()
        cols = np.tile(self.dofs, (1, 12)).ravel()
        rr, cc = red[rows], red[cols]
        keep = (rr >= 0) & (cc >= 0)
        self._keep = keep
        key = rr[keep].astype(np.int64) * free.size + cc[keep]
        uniq, inv = np.unique(key, return_inverse=True)
        self._inv = inv
        self._nnz = uniq.size
        r_u = (uniq // free.size).astype(np.int32)
        c_u = (uniq % free.size).astype(np.int32)
        self._pattern = (r_u, c_u)
        # load
        if load == "uniform":
            fb = FacetBasis(mesh, el, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], H)))
            self.f = asm(LinearForm(lambda v, w: traction * v[1]), fb)
        elif load == "kirsch":
            fb1 = FacetBasis(mesh, el, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], H)))
            fb2 = FacetBasis(mesh, el, facets=mesh.facets_satisfying(lambda x: np.isclose(x[0], W)))

            def ftop(v, w):
                sxx, syy, sxy = kirsch(w.x[0], w.x[1], traction)
                return sxy * v[0] + syy * v[1]

            def fright(v, w):
                sxx, syy, sxy = kirsch(w.x[0], w.x[1], traction)
                return sxx * v[0] + sxy * v[1]
            self.f = asm(LinearForm(ftop), fb1) + asm(LinearForm(fright), fb2)
        else:
            raise ValueError(load)
        self.traction = traction
        self.W = W
        # top-edge mean u_y functional: int u_y dx / W
        fbt = FacetBasis(mesh, el, facets=mesh.facets_satisfying(lambda x: np.isclose(x[1], H)))
        self.g_uy = asm(LinearForm(lambda v, w: v[1] / W), fbt)
        # probes: list of (name, x, y)
        self.probe_names = []
        self.probe_B = []
        self.probe_dofs = []
        self.probe_owner = []  # index of the named point per probe
        self.points = list(probes)
        for k, (name, px, py) in enumerate(self.points):
            found = self._locate(px, py)
            if not found:
                raise RuntimeError(f"probe {name} ({px}, {py}) not found in the mesh")
            for e, X in found:
                bp = CellBasis(mesh, el, quadrature=(X.reshape(2, 1), np.array([1.0])),
                               elements=np.array([e]))
                Bp = np.zeros((3, 12))
                for i in range(12):
                    g = bp.basis[i][0].grad[:, :, 0, 0]
                    Bp[0, i] = g[0, 0]
                    Bp[1, i] = g[1, 1]
                    Bp[2, i] = 0.5 * (g[0, 1] + g[1, 0])
                self.probe_B.append(Bp)
                self.probe_dofs.append(bp.element_dofs[:, 0])
                self.probe_owner.append(k)
        self.probe_B = np.array(self.probe_B)
        self.probe_dofs = np.array(self.probe_dofs)
        self.probe_owner = np.array(self.probe_owner)
        self.npr = len(self.probe_owner)
        self.np_all = self.nqp + self.npr

    def _locate(self, px, py, tol=1e-10):
        m = self.mesh
        P = m.doflocs[:, :]  # vertices + midpoints
        # candidate elements by vertex bounding box (curved edges bulge little)
        xt = m.p[:, m.t]  # (2, 3, nel)
        lo = xt.min(axis=1)
        hi = xt.max(axis=1)
        span = (hi - lo).max(axis=0)
        cand = np.nonzero((lo[0] - 0.1 * span <= px) & (px <= hi[0] + 0.1 * span) &
                          (lo[1] - 0.1 * span <= py) & (py <= hi[1] + 0.1 * span))[0]
        mp = m.mapping()
        out = []
        x = np.array([[px], [py]])
        for e in cand:
            try:
                X = mp.invF(x[:, None, :], tind=np.array([e]))
            except Exception:
                continue
            Xe = X[:, 0, 0]
            Fx = mp.F(X, tind=np.array([e]))[:, 0, 0]
            if (np.hypot(*(Fx - x[:, 0])) < 1e-12 * W_PLATE and Xe.min() >= -tol
                    and Xe.sum() <= 1 + tol):
                # snap reference coordinates that sit on vertices/edges
                Xe = np.where(np.abs(Xe) < 1e-9, 0.0, Xe)
                out.append((int(e), Xe))
        del P
        return out

    # -- field operators -------------------------------------------------------------
    def strains(self, u):
        ue = u[self.dofs]
        eq = np.einsum("eqai,ei->eqa", self.B, ue).reshape(-1, 3)
        if self.npr:
            ep = np.einsum("pai,pi->pa", self.probe_B, u[self.probe_dofs])
            return np.vstack([eq, ep])
        return eq

    def fint(self, sig_q):
        s = sig_q.reshape(self.B.shape[0], self.B.shape[1], 3) * self.Mshear
        s = s * self.wq[:, :, None]
        fe = np.einsum("eqai,eqa->ei", self.B, s)
        return np.bincount(self.dofs.ravel(), fe.ravel(), minlength=self.ndof)

    def stiffness(self, Dt_q):
        """Reduced (free-free) tangent from the 3x3 point tangents d sigma/d eps (CSC)."""
        nel, nq = self.B.shape[:2]
        Dt = Dt_q.reshape(nel, nq, 3, 3) * (self.Mshear[None, None, :, None] * self.wq[:, :, None, None])
        T = np.einsum("eqab,eqbj->eqaj", Dt, self.B)
        Ke = np.einsum("eqai,eqaj->eij", self.B, T)
        data = np.bincount(self._inv, Ke.ravel()[self._keep], minlength=self._nnz)
        n = self.free.size
        return sp.csc_matrix((data, (self._pattern[0], self._pattern[1])), shape=(n, n))

    # -- local constitutive stage solve ----------------------------------------------
    def _ytot(self, Z, sig, tau, jac=True, mode=None):
        """Unit strains Y(sigma) of a stage and d(sum Y)/d sigma. `mode` (int per point, or
        None = 0) selects C1: 0 the law's C1 = max(G + H s, 0) (a kink at s0 = -G/H, just
        above sigma_crit), +1 its linear branch G + H s, -1 zero. The smooth branches are
        used to solve the points whose Newton iteration cycles across the kink."""
        Qs = sig @ QMAT.T
        q = np.sqrt(np.maximum(np.einsum("na,na->n", sig, Qs), 0.0))
        qs = np.maximum(q, 1e-30)
        n = (sig @ NMAT.T) / qs[:, None]
        p = self.law.params(q)
        Y = np.empty_like(Z)
        F = tau * p["edm"]
        dF = tau * p["dedm"]
        if self.law.has_hardening:
            for k, (r, C, dr, dC) in enumerate((("r1", "C1", "dr1", "dC1"), ("r2", "C2", "dr2", "dC2"))):
                rk, Ck, drk, dCk = p[r], p[C], p[dr], p[dC]
                if k == 0 and mode is not None:
                    Ck = np.where(mode > 0, p["C1_lin"], np.where(mode < 0, 0.0, Ck))
                    dCk = np.where(mode > 0, p["dC1_lin"], np.where(mode < 0, 0.0, dCk))
                g = 1.0 / (1.0 + tau * rk)
                f = tau * rk * Ck * g
                Y[:, k] = g[:, None] * Z[:, k] + f[:, None] * n
                F = F + f
                dF = dF + tau * g * g * (drk * Ck + rk * dCk * (1.0 + tau * rk))
        else:
            Y[:, 0] = Z[:, 0]
            Y[:, 1] = Z[:, 1]
        Y[:, 2] = Z[:, 2] + (tau * p["edm"])[:, None] * n
        Ytot = Y.sum(axis=1)
        if not jac:
            return Y, Ytot, None
        dq = Qs / qs[:, None]  # d q / d sigma
        dn = (NMAT[None] - n[:, :, None] * dq[:, None, :]) / qs[:, None, None]
        dY = F[:, None, None] * dn + dF[:, None, None] * n[:, :, None] * dq[:, None, :]
        if self.law.has_hardening:
            for r, dr in (("r1", "dr1"), ("r2", "dr2")):
                rk, drk = p[r], p[dr]
                g = 1.0 / (1.0 + tau * rk)
                dg = -tau * drk * g * g
                k = 0 if r == "r1" else 1
                dY += (dg[:, None] * Z[:, k])[:, :, None] * dq[:, None, :]
        return Y, Ytot, dY

    def _newton(self, Z, eps, tau, sig, tol, mode=None):
        """Newton with backtracking on the points given; returns sig, Y, dY, rn and a mask
        of the points where the line search failed (their values are the last iterate)."""
        D = self.D
        Y, Yt, dY = self._ytot(Z, sig, tau, mode=mode)
        R = sig - (eps - Yt) @ D.T
        rn = np.abs(R).max(axis=1)
        failed = np.zeros(sig.shape[0], dtype=bool)
        act = np.nonzero(rn > tol)[0]
        for it in range(100):
            if act.size == 0:
                break
            Za, ea, sa, Ra, rna = Z[act], eps[act], sig[act], R[act], rn[act]
            ma = None if mode is None else mode[act]
            J = np.matmul(D, dY[act])
            J[:, 0, 0] += 1.0
            J[:, 1, 1] += 1.0
            J[:, 2, 2] += 1.0
            ds = solve3(J, Ra)
            alpha = np.ones(act.size)
            for _ in range(12):
                trial = sa - alpha[:, None] * ds
                Yn, Ytn, dYn = self._ytot(Za, trial, tau, mode=ma)
                Rn = trial - (ea - Ytn) @ D.T
                rnn = np.abs(Rn).max(axis=1)
                ok = (rnn < (1 - 1e-4 * alpha) * rna) | (rnn <= tol)
                if ok.all():
                    break
                alpha = np.where(ok, alpha, 0.5 * alpha)
            bad = ~ok
            if bad.any():
                failed[act[bad]] = True
                trial[bad], Yn[bad], dYn[bad], Rn[bad], rnn[bad] = sa[bad], Y[act[bad]], dY[act[bad]], Ra[bad], rna[bad]
            sig[act], Y[act], dY[act], R[act], rn[act] = trial, Yn, dYn, Rn, rnn
            act = act[(rnn > tol) & ok]
        failed |= rn > tol
        return sig, Y, dY, rn, failed

    def local(self, Z, eps, tau, sig0, tol=1e-10):
        """Stage stress at all points: sigma = D (eps - sum Y(sigma)), Newton + backtracking
        (only the points not yet converged are iterated). Points where Newton cycles across
        the kink of C1 are solved on both smooth branches and the consistent one is kept."""
        D = self.D
        sig, Y, dY, rn, failed = self._newton(Z, eps, tau, sig0.copy(), tol)
        if failed.any():
            if not self.law.has_hardening:
                raise RuntimeError(f"local Newton failed at {failed.sum()} points (max residual {rn[failed].max():.3e})")
            idx = np.nonzero(failed)[0]
            best = None
            for md in (1, -1):
                mode = np.full(idx.size, md)
                s_m, Y_m, dY_m, rn_m, f_m = self._newton(Z[idx], eps[idx], tau, sig0[idx].copy(), tol, mode=mode)
                # residual of the true law at the branch solution
                Yt_true, Ytt, dY_true = self._ytot(Z[idx], s_m, tau)
                r_true = np.abs(s_m - (eps[idx] - Ytt) @ D.T).max(axis=1)
                r_true = np.where(f_m, np.inf, r_true)
                if best is None:
                    best = [s_m, Yt_true, dY_true, r_true]
                else:
                    take = r_true < best[3]
                    best[0][take], best[1][take], best[2][take], best[3][take] = s_m[take], Yt_true[take], dY_true[take], r_true[take]
            if not (best[3] <= 10 * tol).all():
                raise RuntimeError(f"local Newton failed on both C1 branches (max residual {best[3].max():.3e})")
            sig[idx], Y[idx], dY[idx] = best[0], best[1], best[2]
            self.n_branch = getattr(self, "n_branch", 0) + idx.size
        J = np.matmul(D, dY)
        J[:, 0, 0] += 1.0
        J[:, 1, 1] += 1.0
        J[:, 2, 2] += 1.0
        Dt = solve3(J, np.broadcast_to(D, J.shape))
        return sig, Y, Dt

    # -- the march ------------------------------------------------------------------
    def elastic(self):
        K = self.stiffness(np.broadcast_to(self.D, (self.nqp, 3, 3)))
        lu = splu(K)
        u = np.zeros(self.ndof)
        u[self.free] = lu.solve(self.f[self.free])
        eps = self.strains(u)
        return u, eps @ self.D.T

    def step(self, Y, u, sig, h, rtol_global=1e-10):
        """One SDIRK3 step of size h from (Y, u, sig). Returns the new state, the embedded
        error estimate (max |y3 - y2_hat| over all points, units and components, strain)
        and counters. Raises StepFailure when a local or the global Newton fails."""
        tau = SDIRK_G * h
        kst = []
        fnorm = self.fnorm
        nfact = nsolve = 0
        lu = self._lu if self._lu_tau == tau else None
        need_factor = lu is None
        for i in range(3):
            Z = Y.copy()
            for j in range(i):
                Z += h * SDIRK_A[i, j] * kst[j]
            try:
                eps = self.strains(u)
                sig, Yi, Dt = self.local(Z, eps, tau, sig)
                rprev = None
                for it in range(30):
                    r = (self.fint(sig[:self.nqp]) - self.f)[self.free]
                    rn = np.linalg.norm(r)
                    if rn <= rtol_global * fnorm:
                        break
                    if need_factor or (rprev is not None and rn > 0.01 * rprev):
                        lu = splu(self.stiffness(Dt[:self.nqp]))
                        nfact += 1
                        need_factor = False
                    du = np.zeros(self.ndof)
                    du[self.free] = -lu.solve(r)
                    nsolve += 1
                    u = u + du
                    eps = self.strains(u)
                    sig, Yi, Dt = self.local(Z, eps, tau, sig)
                    rprev = rn
                else:
                    raise StepFailure(f"global Newton did not converge (|r|/|f| = {rn / fnorm:.2e})")
            except RuntimeError as ex:
                raise StepFailure(str(ex))
            kst.append((Yi - Z) / tau)
        self._lu, self._lu_tau = lu, tau
        err_vec = h * ((SDIRK_A[2, 0] - SDIRK_BHAT[0]) * kst[0] + (SDIRK_A[2, 1] - SDIRK_BHAT[1]) * kst[1]
                       + SDIRK_A[2, 2] * kst[2])
        err = float(np.abs(err_vec).max())
        return Yi, u, sig, err, nfact, nsolve

    def march(self, t_out, tol=1e-9, h0=1e-7, verbose=False):
        """Adaptive SDIRK3 from the elastic state at t = 0 through the output times t_out
        (increasing, > 0), landing on each. Local error control: the embedded second-order
        estimate (max-norm over all unit strains, absolute, strain) <= tol; step factor
        0.9 (tol/err)^(1/3) in [0.2, 3]; a step whose local Newton or global Newton fails
        is rejected and retried at a quarter of the size."""
        u, sig = self.elastic()
        self.u0 = u.copy()
        self.fnorm = np.linalg.norm(self.f[self.free])
        self._lu, self._lu_tau = None, None
        Y = np.zeros((self.np_all, 3, 3))
        times = [0.0]
        ps = [sig[self.nqp:].copy()]
        uy = [float(self.g_uy @ u)]
        stats = dict(nfact=0, nsolve=0, nstep=0, nrej=0, nfail=0)
        t = 0.0
        h = h0
        k = 0
        t_out = np.asarray(t_out, dtype=float)
        while k < len(t_out):
            target = t_out[k]
            land = t + h >= target * (1 - 1e-12) - 1e-300 or t + 1.05 * h >= target
            hh = target - t if land else h
            try:
                Yn, un, sn, err, nf, ns = self.step(Y, u, sig, hh)
            except StepFailure as ex:
                stats["nfail"] += 1
                if verbose:
                    print(f"  step failure at t = {t:.4e}, h = {hh:.3e}: {ex}", flush=True)
                h = 0.25 * hh
                if h < 1e-14:
                    raise
                continue
            stats["nfact"] += nf
            stats["nsolve"] += ns
            fac = min(3.0, max(0.2, 0.9 * (tol / max(err, 1e-300)) ** (1.0 / 3.0)))
            if err <= tol:
                t = target if land else t + hh
                Y, u, sig = Yn, un, sn
                stats["nstep"] += 1
                if land:
                    times.append(t)
                    ps.append(sig[self.nqp:].copy())
                    uy.append(float(self.g_uy @ u))
                    k += 1
                    if verbose and k % 10 == 0:
                        print(f"  t = {t:.4e} h, steps {stats['nstep']}, rejected {stats['nrej']}, h {hh:.3e}", flush=True)
                h = hh * fac if not land else max(h, hh) * fac if err > 0.1 * tol else max(h, hh * fac)
            else:
                stats["nrej"] += 1
                h = hh * fac
        self.u, self.sig, self.Y = u, sig, Y
        return dict(t=np.array(times), probes=np.array(ps), uy=np.array(uy), **stats)

    def march_grid(self, t_steps, verbose=False):
        """SDIRK3 over the prescribed step ends t_steps (increasing, > 0) from the elastic
        state at t = 0, recording at every step end. A step whose local or global Newton
        fails (the stage equations of the units model can have several roots when the step
        is large, see README) is replaced by 4 equal sub-steps (recursively). Also returns
        the largest embedded error estimate of the steps (strain)."""
        u, sig = self.elastic()
        self.u0 = u.copy()
        self.fnorm = np.linalg.norm(self.f[self.free])
        self._lu, self._lu_tau = None, None
        Y = np.zeros((self.np_all, 3, 3))
        times = [0.0]
        ps = [sig[self.nqp:].copy()]
        uy = [float(self.g_uy @ u)]
        stats = dict(nfact=0, nsolve=0, nstep=0, nsplit=0, errmax=0.0)

        def advance(t0, t1, Y, u, sig, depth=0):
            try:
                Yn, un, sn, err, nf, ns = self.step(Y, u, sig, t1 - t0)
            except StepFailure as ex:
                if depth >= 6:
                    raise
                stats["nsplit"] += 1
                if verbose:
                    print(f"  split [{t0:.4e}, {t1:.4e}]: {ex}", flush=True)
                for j in range(4):
                    Y, u, sig = advance(t0 + (t1 - t0) * j / 4, t0 + (t1 - t0) * (j + 1) / 4, Y, u, sig, depth + 1)
                return Y, u, sig
            stats["nfact"] += nf
            stats["nsolve"] += ns
            stats["nstep"] += 1
            stats["errmax"] = max(stats["errmax"], err)
            return Yn, un, sn

        t = 0.0
        for tn in t_steps:
            Y, u, sig = advance(t, tn, Y, u, sig)
            t = tn
            times.append(t)
            ps.append(sig[self.nqp:].copy())
            uy.append(float(self.g_uy @ u))
        self.u, self.sig, self.Y = u, sig, Y
        return dict(t=np.array(times), probes=np.array(ps), uy=np.array(uy), **stats)

    def point_values(self, probe_sig):
        """Mean over the probes of each named point: (..., npoints, 3) and the spread."""
        npts = len(self.points)
        shape = probe_sig.shape[:-2]
        mean = np.zeros(shape + (npts, 3))
        spread = np.zeros(shape + (npts, 3))
        for k in range(npts):
            sel = self.probe_owner == k
            v = probe_sig[..., sel, :]
            mean[..., k, :] = v.mean(axis=-2)
            spread[..., k, :] = v.max(axis=-2) - v.min(axis=-2)
        return mean, spread


def solve3(J, R):
    """Batched 3x3 solve J X = R (R of shape (n, 3) or (n, 3, k)) by cofactors."""
    a, b, c = J[:, 0, 0], J[:, 0, 1], J[:, 0, 2]
    d, e, f = J[:, 1, 0], J[:, 1, 1], J[:, 1, 2]
    g, h, i = J[:, 2, 0], J[:, 2, 1], J[:, 2, 2]
    A = e * i - f * h
    Bc = -(d * i - f * g)
    Cc = d * h - e * g
    det = a * A + b * Bc + c * Cc
    inv = np.empty_like(J)
    inv[:, 0, 0] = A
    inv[:, 1, 0] = Bc
    inv[:, 2, 0] = Cc
    inv[:, 0, 1] = -(b * i - c * h)
    inv[:, 1, 1] = a * i - c * g
    inv[:, 2, 1] = -(a * h - b * g)
    inv[:, 0, 2] = b * f - c * e
    inv[:, 1, 2] = -(a * f - c * d)
    inv[:, 2, 2] = a * e - b * d
    inv /= det[:, None, None]
    if R.ndim == 2:
        return np.einsum("nab,nb->na", inv, R)
    return np.matmul(inv, R)


def kirsch(x, y, s):
    """Kirsch's infinite-plate stresses for remote tension s along y, hole radius A_HOLE."""
    # load along x at the mirrored point (y, x), then swap xx <-> yy
    X, Yy = y, x
    r2 = X * X + Yy * Yy
    th = np.arctan2(Yy, X)
    a2 = A_HOLE ** 2 / r2
    a4 = a2 * a2
    c2, c4, s2, s4 = np.cos(2 * th), np.cos(4 * th), np.sin(2 * th), np.sin(4 * th)
    sxx = s * (1 - a2 * (1.5 * c2 + c4) + 1.5 * a4 * c4)
    syy = s * (-a2 * (0.5 * c2 - c4) - 1.5 * a4 * c4)
    sxy = s * (-a2 * (0.5 * s2 + s4) + 1.5 * a4 * s4)
    return syy, sxx, sxy


def log_steps(t_end=1000.0, per_decade=40, t_first=1e-6):
    k = int(round(per_decade * math.log10(t_end / t_first)))
    return t_first * 10.0 ** (np.arange(k + 1) / per_decade)
