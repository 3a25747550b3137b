"""Core of the issue-13 prototype: particle sets, the quadratic least-squares (LSMPS type A)
operators of src/operators.rs::quadratic, and the `lsmps` discretisation of src/schemes/lsmps.rs
with its creep pseudo-force, reduced exactly as src/system.rs does (rollers on symmetry planes,
mirror particles behind them).  Variants of the creep coupling and a Galerkin alternative are
options of `Model` (see `Model.__init__`).

Geometries (boundary-conforming, like `particles.boundary_layers: 1`):
  * quarter thick tube a < r < b (plane strain, internal pressure), symmetry planes x=0, y=0
    (`tube(...)`, square lattice + one conforming layer on both arcs, as src/conforming.rs; or
    polar rings);
  * quarter plate [0,W]^2 minus a hole of radius a (plane stress), symmetry planes, Kirsch
    tractions (remote sigma0 along y) on x=W and y=W (`plate(...)`).
Units: E = 1 (any), A = 1: rates are in units of E*A.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

TOL = 1e-9


# ----------------------------------------------------------------------------- geometry
class Geo:
    """Domain description: quadrant, optional outer box W, arcs (radius, side) and planes."""

    def __init__(self, kind, a, b=None, W=None):
        self.kind, self.a, self.b, self.W = kind, a, b, W

    def inside(self, p, eps=1e-9):
        r = np.hypot(p[..., 0], p[..., 1])
        ok = (p[..., 0] >= -eps) & (p[..., 1] >= -eps) & (r >= self.a - eps)
        if self.kind == 'tube':
            ok &= r <= self.b + eps
        else:
            ok &= (p[..., 0] <= self.W + eps) & (p[..., 1] <= self.W + eps)
        return ok


def _arc_points(r, l0):
    n = max(1, int(round(0.5 * np.pi * r / l0)))
    th = np.linspace(0, 0.5 * np.pi, n + 1)
    return np.c_[r * np.cos(th), r * np.sin(th)]


def _seg_points(p0, p1, l0):
    L = np.hypot(*(np.subtract(p1, p0)))
    n = max(1, int(round(L / l0)))
    t = np.linspace(0, 1, n + 1)[:, None]
    return np.asarray(p0) * (1 - t) + np.asarray(p1) * t


def conforming_set(geo, l0, mode='lattice'):
    """Body particles: layer 0 on the free/loaded pieces, lattice (anchored at the origin) at
    least 0.6 l0 from them (src/conforming.rs with one layer).  mode='rings': polar rings
    (tube only).  Returns positions and the list of on-boundary pieces per particle."""
    dmin = 0.6 * l0
    pts = []
    if geo.kind == 'tube':
        pieces = [('arc', geo.a, -1), ('arc', geo.b, +1)]
    else:
        W = geo.W
        pieces = [('arc', geo.a, -1), ('seg', (W, 0.0), (W, W), (1.0, 0.0)), ('seg', (0.0, W), (W, W), (0.0, 1.0))]
    if mode == 'rings':
        assert geo.kind == 'tube'
        nr = int(round((geo.b - geo.a) / l0))
        for k in range(nr + 1):
            r = geo.a + k * (geo.b - geo.a) / nr
            pts.append(_arc_points(r, (geo.b - geo.a) / nr))
        x = np.unique(np.round(np.vstack(pts), 12), axis=0)
        return x
    for pc in pieces:
        q = _arc_points(pc[1], l0) if pc[0] == 'arc' else _seg_points(pc[1], pc[2], l0)
        # drop points within dmin/2 of a symmetry plane but not on it
        keep = []
        for p in q:
            bad = False
            for c in (0, 1):
                if TOL * l0 < abs(p[c]) < 0.5 * dmin:
                    bad = True
            if not bad:
                keep.append(p)
        pts.extend(keep)
    conf = []
    for p in pts:
        if conf:
            d = np.hypot(*(np.asarray(conf) - p).T)
            if d.min() <= 1e-6 * l0 or d.min() < dmin:
                continue
        conf.append(p)
    conf = np.asarray(conf)
    ext = (geo.b if geo.kind == 'tube' else geo.W)
    m = int(np.ceil(ext / l0)) + 1
    I, J = np.meshgrid(np.arange(0, m + 1), np.arange(0, m + 1), indexing='ij')
    lat = np.c_[I.ravel() * l0, J.ravel() * l0]
    lat = lat[geo.inside(lat, 1e-9 * l0)]
    tree = cKDTree(conf)
    d, _ = tree.query(lat)
    r = np.hypot(lat[:, 0], lat[:, 1])
    dpiece = np.abs(r - geo.a)
    if geo.kind == 'tube':
        dpiece = np.minimum(dpiece, np.abs(r - geo.b))
    else:
        dpiece = np.minimum(dpiece, np.minimum(np.abs(lat[:, 0] - geo.W), np.abs(lat[:, 1] - geo.W)))
    lat = lat[(d >= dmin) & (dpiece >= dmin)]
    return np.vstack([conf, lat])


def feet_of(geo, x, l0):
    """Traction-row feet (normal per foot) of boundary particles: conforming particles lie on
    their pieces (foot = particle).  Returns list per particle of (normal, tag)."""
    feet = [[] for _ in range(len(x))]
    r = np.hypot(x[:, 0], x[:, 1])
    tol = 1e-7 * l0
    for i, p in enumerate(x):
        if abs(r[i] - geo.a) < tol:
            feet[i].append((-p / r[i], 'inner'))
        if geo.kind == 'tube' and abs(r[i] - geo.b) < tol:
            feet[i].append((p / r[i], 'outer'))
        if geo.kind == 'plate':
            if abs(p[0] - geo.W) < tol:
                feet[i].append((np.array([1.0, 0.0]), 'right'))
            if abs(p[1] - geo.W) < tol:
                feet[i].append((np.array([0.0, 1.0]), 'top'))
    return feet


def add_mirrors(x, l0, depth, geo):
    """Mirror particles behind x=0 then y=0 (src/stages/generate.rs): image of every particle
    (mirrors included) within `depth` of the plane; particles on a plane become rollers."""
    n = len(x)
    pos = list(x)
    partner = list(range(n))
    refl = [np.eye(2) for _ in range(n)]
    kind = ['free'] * n
    roller = [np.zeros(2) for _ in range(n)]
    ext = geo.b if geo.kind == 'tube' else geo.W
    planes = [(np.array([-1.0, 0.0]), 1), (np.array([0.0, -1.0]), 0)]  # normal, along-coordinate
    for nrm, ac in planes:
        S = np.eye(2) - 2 * np.outer(nrm, nrm)
        lo, hi = geo.a, ext
        cur = len(pos)
        for p in range(cur):
            q = pos[p]
            d = q @ nrm
            along = q[ac]
            if along < lo - depth - TOL or along > hi + depth + TOL:
                continue
            if abs(d) <= TOL * l0:
                if kind[p] == 'free':
                    roller[p] = nrm.copy()
                continue
            if d > 0 or -d > depth + TOL * l0:
                continue
            m = q - 2 * d * nrm
            if kind[p] == 'mirror':
                src, R = partner[p], S @ refl[p]
            else:
                src, R = p, S
            pos.append(m); partner.append(src); refl.append(R); kind.append('mirror'); roller.append(np.zeros(2))
    return np.asarray(pos), np.asarray(partner), np.asarray(refl), np.asarray(kind), np.asarray(roller)


def _clip(poly, m, d):
    """Clip convex polygon to (y-m).d <= 0."""
    out = []
    n = len(poly)
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        fa, fb = (a - m) @ d, (b - m) @ d
        if fa <= 0:
            out.append(a)
        if (fa < 0 < fb) or (fa > 0 > fb):
            t = fa / (fa - fb)
            out.append(a + t * (b - a))
    return out


def _area(poly):
    if len(poly) < 3:
        return 0.0
    P = np.asarray(poly)
    return 0.5 * np.sum(P[:, 0] * np.roll(P[:, 1], -1) - P[:, 1] * np.roll(P[:, 0], -1))


def _disc_clip_area(poly, R, ngon=2048):
    """Area of convex poly inside the disc r <= R (disc as a fine inscribed-area-corrected n-gon)."""
    P = np.asarray(poly)
    if np.all(np.hypot(P[:, 0], P[:, 1]) <= R):
        return _area(poly)
    # polygon of equal area to the disc
    Rn = R * np.sqrt(2 * np.pi / (ngon * np.sin(2 * np.pi / ngon)))
    # only the arc part near the poly matters: clip the disc polygon by the poly's edges
    c = P.mean(0)
    th0 = np.arctan2(c[1], c[0])
    th = np.linspace(0, 2 * np.pi, ngon, endpoint=False) + th0
    disc = [np.array([Rn * np.cos(t), Rn * np.sin(t)]) for t in th]
    out = disc
    n = len(P)
    for k in range(n):
        a, b = P[k], P[(k + 1) % n]
        e = b - a
        out_n = np.array([e[1], -e[0]])  # outward normal of a ccw polygon
        out = _clip_np(out, a, out_n)
        if len(out) < 3:
            return 0.0
    return _area(out)


def _clip_np(poly, m, d):
    P = np.asarray(poly)
    f = (P - m) @ d
    n = len(P)
    res = []
    for k in range(n):
        fa, fb = f[k], f[(k + 1) % n]
        a, b = P[k], P[(k + 1) % n]
        if fa <= 0:
            res.append(a)
        if (fa < 0 < fb) or (fa > 0 > fb):
            t = fa / (fa - fb)
            res.append(a + t * (b - a))
    return res


def voronoi_volumes(xall, nbody, geo, l0):
    """Voronoi cells of body particles among all particles, clipped to the domain (exact for
    the straight parts, the arcs by equal-area 2048-gons)."""
    tree = cKDTree(xall)
    V = np.zeros(nbody)
    for i in range(nbody):
        c = xall[i]
        h = 2.0 * l0
        poly = [c + np.array(v) for v in ([-h, -h], [h, -h], [h, h], [-h, h])]
        near = tree.query_ball_point(c, 6 * l0)
        near = sorted(near, key=lambda j: np.hypot(*(xall[j] - c)))
        for j in near:
            if j == i:
                continue
            d = xall[j] - c
            dist = np.hypot(*d)
            if dist > 2 * max(np.hypot(*(np.asarray(poly) - c).T)) + 1e-12:
                break
            poly = _clip(poly, 0.5 * (xall[j] + c), d)
        # quadrant (and box)
        poly = _clip(poly, np.zeros(2), np.array([-1.0, 0.0]))
        poly = _clip(poly, np.zeros(2), np.array([0.0, -1.0]))
        if geo.kind == 'plate':
            poly = _clip(poly, np.array([geo.W, 0.0]), np.array([1.0, 0.0]))
            poly = _clip(poly, np.array([0.0, geo.W]), np.array([0.0, 1.0]))
        A = _area(poly)
        if len(poly) >= 3:
            A -= _disc_clip_area(poly, geo.a)
            if geo.kind == 'tube':
                A -= _area(poly) - _disc_clip_area(poly, geo.b)
        V[i] = A
    return V


def exact_area(geo):
    if geo.kind == 'tube':
        return 0.25 * np.pi * (geo.b ** 2 - geo.a ** 2)
    return geo.W ** 2 - 0.25 * np.pi * geo.a ** 2


# ----------------------------------------------------------------------------- material
class Elastic:
    def __init__(self, E, nu, plane):
        self.E, self.nu, self.plane = E, nu, plane
        self.mu = E / (2 * (1 + nu))
        self.lam = E * nu / (1 - nu * nu) if plane == 'stress' else E * nu / ((1 + nu) * (1 - 2 * nu))

    def Cmat(self):
        """3x3 in (xx, yy, xy-tensor) -> (sxx, syy, sxy)."""
        l, m = self.lam, self.mu
        return np.array([[l + 2 * m, l, 0], [l, l + 2 * m, 0], [0, 0, 2 * m]])

    def Ccreep(self):
        """sigma_c = Ccreep eps_c (in-plane), src/material/elastic.rs::creep_stress."""
        if self.plane == 'stress':
            return self.Cmat()
        return 2 * self.mu * np.eye(3)

    def szz_rows(self):
        """sigma_zz = a . eps + b . eps_c (plane strain), zero in plane stress."""
        if self.plane == 'stress':
            return np.zeros(3), np.zeros(3)
        return np.array([self.lam, self.lam, 0.0]), np.array([2 * self.mu, 2 * self.mu, 0.0])


def dev_rate(s, szz):
    """(3/2) dev(sigma) in-plane components (xx, yy, xy) -- Norton n=1 with A=1."""
    p = (s[..., 0] + s[..., 1] + szz) / 3.0
    return 1.5 * np.stack([s[..., 0] - p, s[..., 1] - p, s[..., 2]], -1)


def von_mises(s, szz):
    return np.sqrt(0.5 * ((s[..., 0] - s[..., 1]) ** 2 + (s[..., 1] - szz) ** 2 + (szz - s[..., 0]) ** 2) + 3 * s[..., 2] ** 2)


# ----------------------------------------------------------------------------- operators
def ls_weights(xall, nbrs, i, re):
    """q_ij (5 x nJ) of src/operators.rs::quadratic::weights."""
    J = nbrs[i]
    r = xall[J] - xall[i]
    d = np.hypot(r[:, 0], r[:, 1])
    w = re / d - 1.0
    X, Y = r[:, 0] / re, r[:, 1] / re
    P = np.c_[X, Y, X * X, X * Y, Y * Y]
    M = (P * w[:, None]).T @ P
    q = np.linalg.solve(M, (P * w[:, None]).T)
    h = np.array([1 / re, 1 / re, 2 / re ** 2, 1 / re ** 2, 2 / re ** 2])
    ev = np.linalg.eigvalsh(M)
    return h[:, None] * q, ev.min() / ev.max()


class Model:
    """The lsmps system on one particle set.

    variant (how creep enters and how equilibrium is written):
      'rust'      : the current Rust lsmps: body rows -V (Navier with LS second derivatives),
                    creep body force -V D1.sigma_c (LS first derivatives of sigma_c), traction
                    rows c (C:eps(D1 U) - sigma_c,i).n at the particle (foot = particle),
                    particle stress C:(sym D1 U - eps_c).
      'composed'  : body rows -V D1.(sigma_p) with sigma_p = C:(sym D1 U)_p - sigma_c,p at every
                    particle of the stencil (mirrors by reflection): equilibrium of the very
                    stress that drives creep; traction rows as 'rust'.
      'galerkin'  : K = P^T B^T Vol C B P + stabilisation, creep load P^T B^T Vol sigma_c,
                    traction as nodal forces t * ell (boundary arc length share); B = sym D1 (LS
                    gradient at the particle).  Symmetric.  Options: stab (alpha).
    """

    def __init__(self, x, geo, l0, el, radius=3.1, variant='rust', stab=0.0, vci=False, traction=None):
        self.geo, self.l0, self.el, self.variant = geo, l0, el, variant
        self.re = re = radius * l0
        self.nb = nb = len(x)
        depth = np.ceil(radius) * l0
        xall, partner, refl, kind, roller = add_mirrors(x, l0, depth, geo)
        self.xall, self.partner, self.refl, self.kind, self.roller = xall, partner, refl, kind, roller
        self.V = voronoi_volumes(xall, nb, geo, l0)
        self.feet = feet_of(geo, x, l0)
        self.surf = np.array([len(f) > 0 for f in self.feet])
        tree = cKDTree(xall)
        lists = tree.query_ball_point(xall[:nb], re - 1e-12 * re)
        self.nbrs = [np.array(sorted(j for j in L if j != i), dtype=int) for i, L in enumerate(lists)]
        # LS weights of body particles
        rows, cols, vals = [[] for _ in range(5)], [[] for _ in range(5)], [[] for _ in range(5)]
        self.rcond = np.zeros(nb)
        for i in range(nb):
            q, rc = ls_weights(xall, self.nbrs, i, re)
            self.rcond[i] = rc
            J = self.nbrs[i]
            for k in range(5):
                rows[k] += [i] * (len(J) + 1)
                cols[k] += list(J) + [i]
                vals[k] += list(q[k]) + [-q[k].sum()]
        N = len(xall)
        self.D = [sp.csr_matrix((vals[k], (rows[k], cols[k])), shape=(nb, N)) for k in range(5)]
        # dof map: U_all (2N) = P x
        first = np.zeros(nb, int); count = np.zeros(nb, int); T = []
        nd = 0
        for p in range(nb):
            first[p] = nd
            if np.any(roller[p] != 0):
                n_ = roller[p]
                T.append(np.array([[-n_[1]], [n_[0]]])); count[p] = 1; nd += 1
            else:
                T.append(np.eye(2)); count[p] = 2; nd += 2
        self.ndof, self.first, self.count, self.T = nd, first, count, T
        pr, pc, pv = [], [], []
        for p in range(N):
            q = partner[p]
            Tq = T[q] if p < nb else refl[p] @ T[q]
            for a in range(2):
                for c in range(count[q]):
                    pr.append(2 * p + a); pc.append(first[q] + c); pv.append(Tq[a, c])
        self.P = sp.csr_matrix((pv, (pr, pc)), shape=(2 * N, nd))
        # own eps_c (3 nb) -> all-particle eps_c (3 N) with mirrors transformed
        er, ec, ev = [], [], []
        for p in range(N):
            q = partner[p]; R = refl[p]
            # e' = R e R^T, components (xx, yy, xy)
            Mx = np.zeros((3, 3))
            for k, (i1, j1) in enumerate([(0, 0), (1, 1), (0, 1)]):
                for m_, E in enumerate([np.array([[1, 0], [0, 0.]]), np.array([[0, 0], [0, 1.]]), np.array([[0, 1], [1, 0.]])]):
                    Mx[k, m_] = (R @ E @ R.T)[i1, j1]
            for k in range(3):
                for m_ in range(3):
                    if Mx[k, m_] != 0:
                        er.append(3 * p + k); ec.append(3 * q + m_); ev.append(Mx[k, m_])
        self.Emap = sp.csr_matrix((ev, (er, ec)), shape=(3 * N, 3 * nb))
        self._build_ops()
        self._assemble(stab)
        self.traction_fn = traction
        self.lu = spla.splu(self.K.tocsc())

    # ---- derivative operators on the interleaved all-particle displacement vector
    def _build_ops(self):
        N = len(self.xall)
        Sx = sp.csr_matrix((np.ones(N), (np.arange(N), 2 * np.arange(N))), shape=(N, 2 * N))
        Sy = sp.csr_matrix((np.ones(N), (np.arange(N), 2 * np.arange(N) + 1)), shape=(N, 2 * N))
        D = self.D
        # grad: rows (own) -> [ux,x, ux,y, uy,x, uy,y]
        self.ux_x, self.ux_y = D[0] @ Sx, D[1] @ Sx
        self.uy_x, self.uy_y = D[0] @ Sy, D[1] @ Sy
        # strain (xx, yy, xy) interleaved 3*nb  x 2N
        nb = self.nb
        self.B = interleave3(self.ux_x, self.uy_y, 0.5 * (self.ux_y + self.uy_x))
        self.Bn = self.B @ self.P  # strain from unknowns
        # component selectors for eps arrays of all particles (3N)
        self.Ex = [sp.csr_matrix((np.ones(N), (np.arange(N), 3 * np.arange(N) + k)), shape=(N, 3 * N)) for k in range(3)]

    def _stress_from_eps(self):
        """sparse 3nb x 3nb block diag C."""
        return sp.kron(sp.eye(self.nb), sp.csr_matrix(self.el.Cmat()))

    def _assemble(self, stab):
        el, nb, N = self.el, self.nb, len(self.xall)
        l, m = el.lam, el.mu
        V = self.V
        D = self.D
        Sx = sp.csr_matrix((np.ones(N), (np.arange(N), 2 * np.arange(N))), shape=(N, 2 * N))
        Sy = sp.csr_matrix((np.ones(N), (np.arange(N), 2 * np.arange(N) + 1)), shape=(N, 2 * N))
        C = self._stress_from_eps()
        Cc = sp.kron(sp.eye(nb), sp.csr_matrix(el.Ccreep()))
        # selector own rows of Emap (3nb x 3nb) = identity on own
        self.Cc = Cc
        surf = self.surf
        # traction rows: c * sum_f (sigma(U) - sigma_c) n_f   (foot = particle)
        Nrow = np.zeros((2 * nb, 3 * nb))  # sigma (3nb) -> traction (2nb) summed over feet
        Nr, Nc, Nv = [], [], []
        for i in range(nb):
            c = V[i] / self.l0
            for (n_, tag) in self.feet[i]:
                # t_x = sxx nx + sxy ny ; t_y = sxy nx + syy ny
                Nr += [2 * i, 2 * i, 2 * i + 1, 2 * i + 1]
                Nc += [3 * i, 3 * i + 2, 3 * i + 2, 3 * i + 1]
                Nv += [c * n_[0], c * n_[1], c * n_[0], c * n_[1]]
        self.Ntr = sp.csr_matrix((Nv, (Nr, Nc)), shape=(2 * nb, 3 * nb))
        # Tsel^T: reduce particle rows (2nb) to dofs
        tr, tc, tv = [], [], []
        for p in range(nb):
            for c_ in range(self.count[p]):
                for a in range(2):
                    tr.append(self.first[p] + c_); tc.append(2 * p + a); tv.append(self.T[p][a, c_])
        self.Tt = sp.csr_matrix((tv, (tr, tc)), shape=(self.ndof, 2 * nb))
        body = sp.diags((~surf).astype(float).repeat(2))
        srf = sp.diags(surf.astype(float).repeat(2))
        Vb = sp.diags(np.repeat(V, 2))
        # divergence of an all-particle stress field (3N) at own particles: (2nb x 3N)
        Dx, Dy = D[0], D[1]
        div = interleave2(Dx @ self.Ex[0] + Dy @ self.Ex[2], Dx @ self.Ex[2] + Dy @ self.Ex[1])
        self.div = div
        if self.variant in ('rust', 'composed'):
            if self.variant == 'rust':
                Lx = (l + 2 * m) * D[2] @ Sx + m * D[4] @ Sx + (l + m) * D[3] @ Sy
                Ly = (l + m) * D[3] @ Sx + m * D[2] @ Sy + (l + 2 * m) * D[4] @ Sy
                Lnav = interleave2(Lx, Ly)  # 2nb x 2N
                Rbody = -Vb @ Lnav @ self.P
            else:
                # sigma of every particle from unknowns: own C B P; mirrors: R sigma R^T ->
                # use Emap on own strains (strain transforms like eps_c).
                Sall = self.Emap @ (C @ self.Bn)  # 3N x ndof
                Rbody = -Vb @ div @ Sall
            Rtr = self.Ntr @ (C @ self.Bn)
            Kp = body @ Rbody + srf @ Rtr
            # creep load (2nb x 3nb own eps_c): body: -V div(sigma_c all); traction: c sigma_c,i n
            Ccall = sp.kron(sp.eye(N), sp.csr_matrix(el.Ccreep()))
            Gbody = -Vb @ div @ Ccall @ self.Emap
            Gtr = self.Ntr @ Cc
            self.G = self.Tt @ (body @ Gbody + srf @ Gtr)
            self.K = (self.Tt @ Kp).tocsr()
        elif self.variant == 'galerkin':
            Vol3 = sp.diags(np.repeat(V, 3))
            self.K = (self.Bn.T @ Vol3 @ C @ self.Bn).tocsr()
            if stab > 0:
                self.K = (self.K + stab * self._stabiliser()).tocsr()
            self.G = (self.Bn.T @ Vol3 @ Cc).tocsr()
        self.K.eliminate_zeros()

    def _stabiliser(self):
        """alpha-free stabiliser: sum_i V_i/re^2 sum_j w_ij |U_j - U_i - (Taylor_2 of fit at i)(r_ij)|^2 * mu,
        zero for quadratic fields (the fit's residual)."""
        el, nb, N = self.el, self.nb, len(self.xall)
        rows, cols, vals = [], [], []
        r_ = 0
        wts = []
        for i in range(nb):
            J = self.nbrs[i]
            r = self.xall[J] - self.xall[i]
            d = np.hypot(r[:, 0], r[:, 1])
            w = self.re / d - 1
            # Taylor polynomial of fit: phi_i + sum_k q_k (phi - phi_i) * basis(r)
            basis = np.c_[r[:, 0], r[:, 1], 0.5 * r[:, 0] ** 2, r[:, 0] * r[:, 1], 0.5 * r[:, 1] ** 2]  # (nJ,5)
            Q = np.vstack([np.asarray(self.D[k][i, :].todense()).ravel() for k in range(5)])  # 5 x N
            # residual_j = phi_j - phi_i - basis_j . (Q phi)
            for jj, j in enumerate(J):
                rowv = -basis[jj] @ Q
                rowv[j] += 1
                rowv[i] -= 1
                nz = np.nonzero(np.abs(rowv) > 0)[0]
                sc = np.sqrt(el.mu * self.V[i] * w[jj] / self.re ** 2)
                for comp in range(2):
                    rows += [r_] * len(nz); cols += list(2 * nz + comp); vals += list(sc * rowv[nz])
                    r_ += 1
        R = sp.csr_matrix((vals, (rows, cols)), shape=(r_, 2 * N)) @ self.P
        return R.T @ R

    # ---- loads and solution
    def load(self, fn):
        """External load vector for a traction function fn(point, normal, tag) -> t."""
        f = np.zeros(2 * self.nb)
        if self.variant in ('rust', 'composed'):
            for i in range(self.nb):
                c = self.V[i] / self.l0
                for (n_, tag) in self.feet[i]:
                    f[2 * i:2 * i + 2] += c * fn(self.xall[i], n_, tag)
        else:
            for i, ell_list in self.boundary_lengths().items():
                for (n_, tag, ell) in ell_list:
                    f[2 * i:2 * i + 2] += ell * fn(self.xall[i], n_, tag)
        return self.Tt @ f

    def boundary_lengths(self):
        """Edge-length share of each boundary particle on each of its pieces (midpoint rule
        along the piece: half the distance to each neighbour on it)."""
        out = {}
        tags = {}
        for i in range(self.nb):
            for (n_, tag) in self.feet[i]:
                tags.setdefault(tag, []).append(i)
        for tag, idx in tags.items():
            idx = np.array(idx)
            p = self.xall[idx]
            if tag in ('inner', 'outer'):
                s = np.arctan2(p[:, 1], p[:, 0]) * np.hypot(p[:, 0], p[:, 1])
                L = 0.5 * np.pi * (self.geo.a if tag == 'inner' else self.geo.b)
            elif tag == 'right':
                s = p[:, 1]; L = self.geo.W
            else:
                s = p[:, 0]; L = self.geo.W
            lo = 0.0 if tag in ('inner', 'outer') else (0.0 if tag == 'top' else 0.0)
            o = np.argsort(s)
            ss = s[o]
            s0 = 0.0 if tag in ('inner', 'outer') else 0.0
            mids = np.r_[s0 if tag in ('inner', 'outer') else ss[0] * 0, 0.5 * (ss[1:] + ss[:-1]), L]
            if tag in ('right', 'top'):
                mids[0] = 0.0  # pieces run from the symmetry plane / hole to the corner
            for k, oi in enumerate(o):
                i = idx[oi]
                n_ = [f for f in self.feet[i] if f[1] == tag][0][0]
                out.setdefault(i, []).append((n_, tag, mids[k + 1] - mids[k]))
        return out

    def solve(self, rhs):
        return self.lu.solve(rhs)

    def eps_c_all(self, ec):
        return self.Emap @ ec.ravel()

    def stress(self, x, ec):
        """Particle stress (nb x 3) and sigma_zz for unknowns x and own creep strains ec (nb x 3)."""
        eps = (self.Bn @ x).reshape(-1, 3)
        s = eps @ self.el.Cmat().T - ec @ self.el.Ccreep().T
        a, b = self.el.szz_rows()
        szz = eps @ a + ec @ b
        return s, szz

    def sigma_of(self, ec, f_ext):
        x = self.solve(f_ext + self.G @ ec.ravel())
        return self.stress(x, ec), x

    def rate_operator(self):
        """Dense M (3nb x 3nb): eps_c -> (3/2) dev sigma for Norton n=1, A=1, no load."""
        nb = self.nb
        X = self.lu.solve(self.G.toarray())  # ndof x 3nb
        Eps = self.Bn @ X  # 3nb x 3nb
        Cm = np.kron(np.eye(nb), self.el.Cmat())
        Ccm = np.kron(np.eye(nb), self.el.Ccreep())
        S = Cm @ Eps - Ccm
        a, b = self.el.szz_rows()
        A = np.kron(np.eye(nb), a[None, :]); Bz = np.kron(np.eye(nb), b[None, :])
        Szz = A @ Eps + Bz
        # dev rate
        Mx = np.zeros_like(S)
        sxx, syy, sxy = S[0::3], S[1::3], S[2::3]
        p = (sxx + syy + Szz) / 3
        Mx[0::3] = 1.5 * (sxx - p); Mx[1::3] = 1.5 * (syy - p); Mx[2::3] = 1.5 * sxy
        return Mx


def interleave2(A, B):
    n = A.shape[0]
    P = sp.vstack([A, B]).tocsr()
    perm = np.empty(2 * n, int); perm[0::2] = np.arange(n); perm[1::2] = n + np.arange(n)
    return P[perm]


def interleave3(A, B, C):
    n = A.shape[0]
    P = sp.vstack([A, B, C]).tocsr()
    perm = np.empty(3 * n, int)
    perm[0::3] = np.arange(n); perm[1::3] = n + np.arange(n); perm[2::3] = 2 * n + np.arange(n)
    return P[perm]


# ----------------------------------------------------------------------------- closed forms
def lame(r, a, b, p):
    k = a * a / (b * b - a * a)
    return p * k * (1 - b * b / r ** 2), p * k * (1 + b * b / r ** 2)  # sr, st


def bailey(r, a, b, p, n):
    q = 2.0 / n
    den = (b / a) ** q - 1
    st = p * (1 + (q - 1) * (b / r) ** q) / den
    sr = -p * ((b / r) ** q - 1) / den
    return sr, st


def kirsch(x, y, a, s0):
    """Kirsch stress for remote s0 along y (hole radius a), in Cartesian components."""
    r = np.hypot(x, y); th = np.arctan2(y, x)
    # standard Kirsch for load along x at angle th; load along y: rotate by 90 deg: th' = th - pi/2
    t = th - 0.5 * np.pi
    q = (a / r) ** 2
    srr = 0.5 * s0 * (1 - q) + 0.5 * s0 * (1 - 4 * q + 3 * q * q) * np.cos(2 * t)
    stt = 0.5 * s0 * (1 + q) - 0.5 * s0 * (1 + 3 * q * q) * np.cos(2 * t)
    srt = -0.5 * s0 * (1 + 2 * q - 3 * q * q) * np.sin(2 * t)
    c, s = np.cos(th), np.sin(th)
    sxx = srr * c * c + stt * s * s - 2 * srt * s * c
    syy = srr * s * s + stt * c * c + 2 * srt * s * c
    sxy = (srr - stt) * s * c + srt * (c * c - s * s)
    return sxx, syy, sxy
