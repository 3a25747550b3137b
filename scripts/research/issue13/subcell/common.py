"""Shared case builders for the issue-13 scripts (tube, plate) and stress extraction."""
import numpy as np
from mpsls import Geo, conforming_set, Model, Elastic, lame, kirsch, exact_area
from sbp import SbpModel
from vci import VciModel
from pg import PgModel

def make(x, geo, l0, el, radius, variant, **kw):
    if variant.startswith('pg'):
        return PgModel(x, geo, l0, el, radius=radius, **kw)
    if variant.startswith('vci'):
        return VciModel(x, geo, l0, el, radius=radius, **kw)
    if variant.startswith('sbp'):
        return SbpModel(x, geo, l0, el, radius=radius, sbp=(variant == 'sbp'), **kw)
    return Model(x, geo, l0, el, radius=radius, variant=variant, **kw)


def tube_model(nwall=20, variant='rust', mode='lattice', radius=3.1, **kw):
    a, b = 1.0, 2.0
    l0 = (b - a) / nwall
    geo = Geo('tube', a, b)
    x = conforming_set(geo, l0, mode)
    el = Elastic(1.0, 0.3, 'strain')
    m = make(x, geo, l0, el, radius, variant, **kw)
    p = 1.0e-3
    f = m.load(lambda X, n, tag: -p * n if tag == 'inner' else 0 * n)
    return m, f, p

def plate_model(a_l0=10, variant='rust', radius=3.1, **kw):
    a = 1.0; W = 4.0; l0 = a / a_l0
    geo = Geo('plate', a, W=W)
    x = conforming_set(geo, l0)
    el = Elastic(1.0, 0.3, 'stress')
    m = make(x, geo, l0, el, radius, variant, **kw)
    s0 = 1.0e-3
    def t(X, n, tag):
        sxx, syy, sxy = kirsch(X[0], X[1], a, s0)
        S = np.array([[sxx, sxy], [sxy, syy]])
        return S @ n
    f = m.load(t)
    return m, f, s0

def polar(s, x):
    th = np.arctan2(x[:, 1], x[:, 0]); c, sn = np.cos(th), np.sin(th)
    srr = s[:, 0] * c * c + s[:, 1] * sn * sn + 2 * s[:, 2] * sn * c
    stt = s[:, 0] * sn * sn + s[:, 1] * c * c - 2 * s[:, 2] * sn * c
    return srr, stt

def bore_idx(m):
    r = np.hypot(m.xall[:m.nb, 0], m.xall[:m.nb, 1])
    return np.nonzero(np.abs(r - m.geo.a) < 1e-7 * m.l0)[0]
