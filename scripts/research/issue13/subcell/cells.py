"""Clipped Voronoi cells as polygons (with the curved boundary arcs as fine polylines), their
sub-cell quadrature (triangle fan from the particle to every cell edge; 1 point = centroid or
3 points = the degree-2 rule per triangle, weights = signed sub-areas), and the boundary
quadrature on the cell edges that lie on the domain boundary (2-point Gauss per edge, outward
chord normal, weight = half the edge length).

Used by sc.py.  Run `python cells.py` for a self-check (areas / moments vs exact)."""
import numpy as np
from scipy.spatial import cKDTree

TOL = 1e-10


def _clip_half(poly, m, d, tag):
    """Keep (y - m).d <= 0.  poly: list of (point, tag of the edge starting at point)."""
    out = []
    n = len(poly)
    for k in range(n):
        (a, ta), (b, _) = poly[k], poly[(k + 1) % n]
        fa, fb = (a - m) @ d, (b - m) @ d
        if fa <= 0:
            out.append((a, ta))
        if (fa < 0 < fb) or (fa > 0 > fb):
            t = fa / (fa - fb)
            I = a + t * (b - a)
            out.append((I, tag) if fa <= 0 else (I, ta))
    return out


def _clip_circle(poly, R, keep, tag):
    """keep='out': r >= R;  keep='in': r <= R.  The new edges get `tag` (chord placeholders,
    replaced by arcs later).  States on sub-intervals are decided at their midpoints."""
    def inside(p, tol=0.0):
        r = np.hypot(*p)
        return r >= R - tol if keep == 'out' else r <= R + tol
    out = []
    n = len(poly)
    for k in range(n):
        (a, ta), (b, _) = poly[k], poly[(k + 1) % n]
        e = b - a
        A = e @ e; B = 2 * a @ e; Cc = a @ a - R * R
        disc = B * B - 4 * A * Cc
        roots = []
        if disc > 0 and A > 0:
            s = np.sqrt(disc)
            for t in sorted([(-B - s) / (2 * A), (-B + s) / (2 * A)]):
                if 1e-12 < t < 1 - 1e-12:
                    roots.append(t)
        ts = [0.0] + roots + [1.0]
        st = [inside(a + 0.5 * (ts[m] + ts[m + 1]) * e) for m in range(len(ts) - 1)]
        if inside(a, TOL):
            out.append((a, ta if st[0] else tag))
        for m, t in enumerate(roots):
            before, after = st[m], st[m + 1]
            if before == after:
                continue
            out.append((a + t * e, tag if before else ta))
    return out


def _insert_arcs(poly, radii, dmax):
    """Replace every edge tagged with an arc tag by a polyline on that circle (chord <= dmax)."""
    out = []
    n = len(poly)
    for k in range(n):
        (a, ta), (b, _) = poly[k], poly[(k + 1) % n]
        out.append((a, ta))
        if ta in radii:
            R = radii[ta]
            t0, t1 = np.arctan2(a[1], a[0]), np.arctan2(b[1], b[0])
            dt = t1 - t0
            nseg = max(1, int(np.ceil(abs(dt) * R / dmax)))
            for s in range(1, nseg):
                th = t0 + dt * s / nseg
                out.append((np.array([R * np.cos(th), R * np.sin(th)]), ta))
    return out


def cell_polygons(x, geo, l0, dmax_frac=0.25):
    """Polygon (list of (point, edge tag)) of the clipped Voronoi cell of every particle.
    Edge tags: 'int' (between cells), 'symx', 'symy', 'inner', 'outer', 'right', 'top'."""
    tree = cKDTree(x)
    polys = []
    radii = {'inner': geo.a}
    if geo.kind == 'tube':
        radii['outer'] = geo.b
    for i in range(len(x)):
        c = x[i]
        h = 2.0 * l0
        poly = [(c + np.array(v, float), 'int') for v in ([-h, -h], [h, -h], [h, h], [-h, h])]
        near = tree.query_ball_point(c, 6 * l0)
        near = sorted(near, key=lambda j: np.hypot(*(x[j] - c)))
        for j in near:
            if j == i:
                continue
            d = x[j] - c
            if np.hypot(*d) > 2 * max(np.hypot(*(np.array([p for p, _ in poly]) - c).T)) + 1e-12:
                break
            poly = _clip_half(poly, 0.5 * (x[j] + c), d, 'int')
        poly = _clip_half(poly, np.zeros(2), np.array([-1.0, 0.0]), 'symx')
        poly = _clip_half(poly, np.zeros(2), np.array([0.0, -1.0]), 'symy')
        if geo.kind == 'plate':
            poly = _clip_half(poly, np.array([geo.W, 0.0]), np.array([1.0, 0.0]), 'right')
            poly = _clip_half(poly, np.array([0.0, geo.W]), np.array([0.0, 1.0]), 'top')
        poly = _clip_circle(poly, geo.a, 'out', 'inner')
        if geo.kind == 'tube':
            poly = _clip_circle(poly, geo.b, 'in', 'outer')
        poly = _insert_arcs(poly, radii, dmax_frac * l0)
        # drop duplicate consecutive points
        clean = []
        for p, t in poly:
            if clean and np.hypot(*(p - clean[-1][0])) < 1e-12 * l0:
                clean[-1] = (clean[-1][0], t)
                continue
            clean.append((p, t))
        if len(clean) > 1 and np.hypot(*(clean[0][0] - clean[-1][0])) < 1e-12 * l0:
            clean.pop()
        polys.append(clean)
    return polys


def quadrature(x, polys, rule=1):
    """Sub-cell quadrature: per cell i, triangles (x_i, v_k, v_k+1); rule 1: centroid, rule 3:
    points (2/3,1/6,1/6) etc.  Returns (owner i, point, weight) arrays, and the boundary
    quadrature (owner i, point, weight, outward normal, tag)."""
    qi, qx, qw = [], [], []
    bi, bx, bw, bn, bt = [], [], [], [], []
    gp = 0.5 / np.sqrt(3.0)
    for i, poly in enumerate(polys):
        c = x[i]
        n = len(poly)
        for k in range(n):
            (a, ta), (b, _) = poly[k], poly[(k + 1) % n]
            A = 0.5 * ((a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0]))
            if abs(A) > 1e-14 * 1e-4:
                if rule == 1:
                    qi.append(i); qx.append((c + a + b) / 3); qw.append(A)
                else:
                    for (l1, l2, l3) in ((2 / 3, 1 / 6, 1 / 6), (1 / 6, 2 / 3, 1 / 6), (1 / 6, 1 / 6, 2 / 3)):
                        qi.append(i); qx.append(l1 * c + l2 * a + l3 * b); qw.append(A / 3)
            if ta != 'int':
                e = b - a; L = np.hypot(*e)
                if L < 1e-14:
                    continue
                nrm = np.array([e[1], -e[0]]) / L
                for s in (0.5 - gp, 0.5 + gp):
                    bi.append(i); bx.append(a + s * e); bw.append(0.5 * L); bn.append(nrm); bt.append(ta)
    Q = dict(i=np.array(qi), x=np.array(qx), w=np.array(qw))
    Bq = dict(i=np.array(bi), x=np.array(bx), w=np.array(bw), n=np.array(bn), tag=np.array(bt))
    return Q, Bq


if __name__ == '__main__':
    from mpsls import Geo, conforming_set, exact_area
    for geo, l0 in ((Geo('tube', 1.0, 2.0), 0.1), (Geo('plate', 1.0, W=4.0), 0.1)):
        x = conforming_set(geo, l0)
        polys = cell_polygons(x, geo, l0)
        for rule in (1, 3):
            Q, B = quadrature(x, polys, rule)
            print(geo.kind, 'rule', rule, 'n', len(x), 'nq', len(Q['w']), 'nb', len(B['w']), 'area', Q['w'].sum(), 'exact', exact_area(geo),
                  'min w', Q['w'].min(), 'sum n ds', (B['w'][:, None] * B['n']).sum(0), 'int x dA', (Q['w'] * Q['x'][:, 0]).sum(),
                  'vs bdry int x^2/2 n_x', (B['w'] * 0.5 * B['x'][:, 0] ** 2 * B['n'][:, 0]).sum())


def edge_quadrature(x, polys, l0):
    """2-point Gauss points on EVERY edge of every cell: owner i, neighbour j across the edge
    (-1 on the domain boundary), point, weight, outward normal (of cell i), tag."""
    tree = cKDTree(x)
    gp = 0.5 / np.sqrt(3.0)
    oi, nj, px, pw, pn, pt = [], [], [], [], [], []
    for i, poly in enumerate(polys):
        n = len(poly)
        for k in range(n):
            (a, ta), (b, _) = poly[k], poly[(k + 1) % n]
            e = b - a; L = np.hypot(*e)
            if L < 1e-14 * l0:
                continue
            nrm = np.array([e[1], -e[0]]) / L
            j = -1
            if ta == 'int':
                d, idx = tree.query(0.5 * (a + b), k=3)
                cand = [jj for jj in idx if jj != i]
                j = cand[0]
            for s in (0.5 - gp, 0.5 + gp):
                oi.append(i); nj.append(j); px.append(a + s * e); pw.append(0.5 * L); pn.append(nrm); pt.append(ta)
    return dict(i=np.array(oi), j=np.array(nj), x=np.array(px), w=np.array(pw), n=np.array(pn), tag=np.array(pt))
