"""Thick tube under internal pressure, plane strain, Norton creep: a 1-D axisymmetric
finite-element reference (case 4 of tests/data/fe_reference/README.md).

Problem: inner radius a = 0.01 m, outer b = 0.02 m, internal pressure p, outer surface free,
plane strain (eps_z = 0), E = 144199 MPa, nu = 0.3, Norton creep eps_dot_eq = A sigma_eq^n
(n = 5: A = 1e-5/88.263^5, n = 1: A = 1e-5/88.263; per MPa^n per h) with J2 flow
eps_dot_c = (3/2) (eps_dot_eq / sigma_eq) s (deviatoric, so eps_c,z = -(eps_c,r + eps_c,t)).

Stress (the project's plane-strain convention, src/material/elastic.rs):
    sigma_i = lam tr(eps) + 2 mu (eps_i - eps_c,i),  i = r, theta, z,  eps_z = 0,
so sigma_z = lam (eps_r + eps_t) + 2 mu (eps_c,r + eps_c,t).

Method: not a displacement FE. A first attempt with radial P2 elements (full Gauss
integration) showed a locking-like error that grows with the creep strain: once the
(deviatoric, volume-preserving) creep strain outgrows the elastic strain, the
displacement must represent the incompressible field u ~ 1/r to a small fraction of the
elastic strain, and at t = 1e5 h the n = 5 bore hoop stress was still 7 % off with 64
elements (the error grows linearly with the creep strain). Instead, equilibrium and
compatibility are integrated in closed form for a deviatoric eigenstrain (see Tube), so
the stress is an exact affine function of the creep-strain distribution; that
distribution lives at N+1 Chebyshev-Gauss-Lobatto nodes in r (r = a and r = b among them)
and the running integrals use the spectral integration matrix. The ODE
dy/dt = g(sigma(y)) of the nodal states is integrated with scipy's Radau (analytic
Jacobian dg/dsigma S); each reported time is the end of an integration span. Convergence
is shown in N (8 ... 48) and in rtol (1e-9 ... 1e-12).

Usage:  python tube.py [--out DIR]   (writes tube_norton_n5.csv, tube_norton_n1.csv, and
tube_convergence.txt).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np
from numpy.polynomial import chebyshev as C
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "mpspost"))
sys.path.insert(0, os.path.join(HERE, ".."))
from mpspost import laws  # noqa: E402

E_MOD = 144199.0
NU = 0.3
A_IN = 0.01
B_OUT = 0.02
SIG_NOM = 88.263
# Bore von Mises of the elastic Lame solution = p * VM_FACTOR (computed below); p chosen
# so that it is ~100 MPa.
P_INT = 43.2


def lame_elastic(p, a, b, r, nu):
    """Elastic Lame stresses (plane strain): sigma_r, sigma_t, sigma_z at r."""
    k = p * a * a / (b * b - a * a)
    sr = k * (1.0 - b * b / (r * r))
    st = k * (1.0 + b * b / (r * r))
    return sr, st, nu * (sr + st)


def bailey(p, a, b, r, n):
    """Stationary (Bailey) plane-strain Norton solution: sigma_r, sigma_t, sigma_z at r."""
    m = 2.0 / n
    den = (b / a) ** m - 1.0
    sr = -p * ((b / r) ** m - 1.0) / den
    st = p * (1.0 + (m - 1.0) * (b / r) ** m) / den
    return sr, st, 0.5 * (sr + st)


def von_mises3(s1, s2, s3):
    return np.sqrt(0.5 * ((s1 - s2) ** 2 + (s2 - s3) ** 2 + (s3 - s1) ** 2))


def cheb_nodes_and_integral(N, a, b):
    """Chebyshev-Gauss-Lobatto nodes r_0 = a < ... < r_N = b and the matrix Q with
    (Q f)_i = int_a^{r_i} f dr for the degree-N interpolant of f (spectral accuracy)."""
    x = -np.cos(np.pi * np.arange(N + 1) / N)
    V = C.chebvander(x, N)
    Vinv = np.linalg.inv(V)
    Iint = np.zeros((N + 2, N + 1))
    for j in range(N + 1):
        e = np.zeros(N + 1)
        e[j] = 1.0
        Iint[:, j] = C.chebint(e, lbnd=-1.0)
    Q = C.chebvander(x, N + 1) @ Iint @ Vinv * (0.5 * (b - a))
    return 0.5 * (a + b) + 0.5 * (b - a) * x, Q


class Tube:
    """Plane-strain tube with a deviatoric eigenstrain c = (c_r, c_t, c_z = -c_r - c_t).

    Equilibrium and compatibility integrate in closed form (k = 2 mu / (lam + 2 mu)):
        F(r) = int_a^r (c_r - c_t)/rho drho,   G(r) = k int_a^r (c_r + F) rho drho,
        sigma_r = 2 mu F + (lam + mu) C1 - 2 mu (G + C2)/r^2,
        sigma_t = lam k (c_r + F) + (lam + mu) C1 + 2 mu (G + C2)/r^2 - 2 mu c_t,
        sigma_z = lam k (c_r + F) + lam C1 + 2 mu (c_r + c_t),
    with C1, C2 from sigma_r(a) = -p, sigma_r(b) = 0 (c = 0 gives Lame's solution). The
    state lives at N+1 Chebyshev-Gauss-Lobatto nodes (r = a and r = b among them) and the
    running integrals use the spectral integration matrix, so the stress is affine in the
    state, sigma = sigma_0 + S y, exactly (no locking as the creep strain outgrows the
    elastic strain, unlike a displacement FE in plane strain)."""

    def __init__(self, N, n=5.0, A=None, p=P_INT, a=A_IN, b=B_OUT, E=E_MOD, nu=NU):
        self.n = float(n)
        self.A = float(A) if A is not None else 1e-5 / SIG_NOM ** self.n
        self.p, self.a, self.b = p, a, b
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E / (2 * (1 + nu))
        self.lam, self.mu = lam, mu
        k = 2 * mu / (lam + 2 * mu)
        r, Q = cheb_nodes_and_integral(N, a, b)
        self.r = r
        npt = N + 1
        self.npt = npt
        I = np.eye(npt)
        Z = np.zeros((npt, npt))
        # linear maps from y = [c_r; c_t] (2 npt)
        Cr = np.hstack([I, Z])
        Ct = np.hstack([Z, I])
        Fm = Q @ ((Cr - Ct) / r[:, None])
        Gm = k * Q @ ((Cr + Fm) * r[:, None])
        # constants: M [C1, C2] = rhs, rhs = rhs0 + Rm y
        M = np.array([[lam + mu, -2 * mu / a ** 2], [lam + mu, -2 * mu / b ** 2]])
        rhs0 = np.array([-p, 0.0])
        Rm = np.vstack([-(2 * mu * Fm[0] - 2 * mu * Gm[0] / a ** 2),
                        -(2 * mu * Fm[-1] - 2 * mu * Gm[-1] / b ** 2)])
        Minv = np.linalg.inv(M)
        c0 = Minv @ rhs0
        Cm = Minv @ Rm  # (2, 2 npt)
        one = np.ones(npt)
        inv_r2 = 1.0 / r ** 2
        Sr = 2 * mu * Fm + (lam + mu) * np.outer(one, Cm[0]) - 2 * mu * inv_r2[:, None] * (Gm + np.outer(one, Cm[1]))
        St = lam * k * (Cr + Fm) + (lam + mu) * np.outer(one, Cm[0]) + 2 * mu * inv_r2[:, None] * (Gm + np.outer(one, Cm[1])) - 2 * mu * Ct
        Sz = lam * k * (Cr + Fm) + lam * np.outer(one, Cm[0]) + 2 * mu * (Cr + Ct)
        self.S = np.vstack([Sr, St, Sz])
        s0r = (lam + mu) * c0[0] - 2 * mu * c0[1] * inv_r2
        s0t = (lam + mu) * c0[0] + 2 * mu * c0[1] * inv_r2
        s0z = lam * c0[0] * one
        self.sig0 = np.concatenate([s0r, s0t, s0z])
        self.probe = (0, npt - 1)

    def stress(self, y):
        s = self.sig0 + self.S @ y
        return s[:self.npt], s[self.npt:2 * self.npt], s[2 * self.npt:]

    def rhs(self, t, y):
        sr, st, sz = self.stress(y)
        m = (sr + st + sz) / 3.0
        q = np.sqrt(1.5 * ((sr - m) ** 2 + (st - m) ** 2 + (sz - m) ** 2))
        fac = 1.5 * self.A * np.where(q > 0, q ** (self.n - 1.0), 0.0)
        return np.concatenate([fac * (sr - m), fac * (st - m)])

    def jac(self, t, y):
        sr, st, sz = self.stress(y)
        npt = self.npt
        m = (sr + st + sz) / 3.0
        s = np.array([sr - m, st - m, sz - m])
        q = np.maximum(np.sqrt(1.5 * (s ** 2).sum(0)), 1e-300)
        n = self.n
        acoef = 1.5 * self.A * q ** (n - 1.0)
        bcoef = 1.5 * self.A * (n - 1.0) * 1.5 * q ** (n - 3.0)
        Pd = np.eye(3) - 1.0 / 3.0
        J = np.zeros((2 * npt, 2 * npt))
        for i in range(2):
            acc = np.zeros((npt, 2 * npt))
            for j in range(3):
                acc += (acoef * Pd[i, j] + bcoef * s[i] * s[j])[:, None] * self.S[j * npt:(j + 1) * npt]
            J[i * npt:(i + 1) * npt] = acc
        return J

    def march(self, times, rtol=1e-11):
        """Stresses (sigma_r, sigma_t, sigma_z) at r = a and r = b at the given times."""
        y = np.zeros(2 * self.npt)
        out = []
        t0 = 0.0
        nfev = 0
        for t in times:
            if t > t0:
                sol = solve_ivp(self.rhs, (t0, t), y, method="Radau", rtol=rtol,
                                atol=rtol * 1e-3, jac=self.jac)
                assert sol.success, sol.message
                y = sol.y[:, -1]
                nfev += sol.nfev
                t0 = t
            sr, st, sz = self.stress(y)
            out.append(np.array([[sr[k], st[k], sz[k]] for k in self.probe]))
        self.nfev = nfev
        return np.array(out)


def output_times(t_end, per_decade=20, t_first=1e-3):
    k = int(round(per_decade * math.log10(t_end / t_first)))
    ts = t_first * 10.0 ** (np.arange(k + 1) / per_decade)
    return np.concatenate([[0.0], ts])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "tests", "data", "fe_reference"))
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    log = []

    def say(s=""):
        print(s, flush=True)
        log.append(s)

    # the law from the project's Python implementation (checks the vectorised rate)
    for n in (5.0, 1.0):
        A = 1e-5 / SIG_NOM ** n
        law = laws.Norton(A, n, temperature=650.0)
        for s in (10.0, 88.263, 150.0):
            assert abs(law.units(s).edot_m - A * s ** n) <= 1e-14 * A * s ** n
    sr, st, sz = lame_elastic(P_INT, A_IN, B_OUT, A_IN, NU)
    vm_el = float(von_mises3(sr, st, sz))
    say(f"p = {P_INT} MPa; elastic bore stresses (Lame, plane strain) sigma_r {sr:.6f}, "
        f"sigma_t {st:.6f}, sigma_z {sz:.6f}, von Mises {vm_el:.4f} MPa")
    for n in (5.0, 1.0):
        A = 1e-5 / SIG_NOM ** n
        tag = f"n{int(n)}"
        t_end = 1e5 if n == 5 else 1e5
        times = output_times(t_end)
        say(f"\n== Norton n = {n:g}, A = {A:.6e} /MPa^n/h ==")
        res = {}
        Ns = (8, 12, 16, 24, 32, 48)
        cases = [(N, 1e-11) for N in Ns] + [(32, 1e-9), (32, 1e-10), (48, 1e-12)]
        for N, rtol in cases:
            t0 = time.time()
            tube = Tube(N, n=n, A=A)
            res[(N, rtol)] = tube.march(times, rtol=rtol)
            say(f"N {N:3d} rtol {rtol:.0e}: {time.time() - t0:.1f} s, nfev {tube.nfev}, "
                f"sigma_t(a) at t=0 {res[(N, rtol)][0, 0, 1]:.10f}, at t_end {res[(N, rtol)][-1, 0, 1]:.10f}")
        best = res[(48, 1e-12)]
        say("node-count convergence (rtol 1e-11): sigma_t(a), sigma_t(b), sigma_z(a); |value - value(N=48)|")
        idx = {tt: int(np.argmin(abs(times - tt))) for tt in (0.0, 1.0, 10.0, 100.0, 1000.0, 1e4, t_end)}
        for tt, i in idx.items():
            for comp, (pi, ci) in {"sigma_t(a)": (0, 1), "sigma_t(b)": (1, 1), "sigma_z(a)": (0, 2)}.items():
                v = np.array([res[(N, 1e-11)][i, pi, ci] for N in Ns])
                say(f"  t={tt:g} {comp}: " + " ".join(f"{x:.10f}" for x in v) +
                    "  |diff| " + " ".join(f"{abs(x - v[-1]):.1e}" for x in v[:-1]))
        dmesh = np.abs(res[(32, 1e-11)] - res[(48, 1e-11)])
        say(f"max over all times and probes |N32 - N48| = {dmesh.max():.2e} MPa")
        for rt in (1e-9, 1e-10):
            dmax = np.max(np.abs(res[(32, rt)] - res[(32, 1e-11)]))
            say(f"time: max |sigma(rtol {rt:.0e}) - sigma(rtol 1e-11)| over all times, N 32: {dmax:.2e} MPa")
        dt12 = np.abs(res[(48, 1e-12)] - res[(48, 1e-11)])
        say(f"time: max |sigma(rtol 1e-11) - sigma(rtol 1e-12)|, N 48: {dt12.max():.2e} MPa")
        err = np.maximum(dmesh, dt12)
        err = np.maximum(err, 1e-9)
        srb, stb, szb = bailey(P_INT, A_IN, B_OUT, A_IN, n)
        _, stb_b, _ = bailey(P_INT, A_IN, B_OUT, B_OUT, n)
        say(f"Bailey stationary: sigma_t(a) {stb:.10f}, sigma_t(b) {stb_b:.10f}, sigma_z(a) {szb:.10f}")
        say(f"1-D solution at t = {t_end:g} h: sigma_t(a) {best[-1, 0, 1]:.10f} (rel. diff {best[-1, 0, 1] / stb - 1:.2e}), "
            f"sigma_t(b) {best[-1, 1, 1]:.10f} (rel. diff {best[-1, 1, 1] / stb_b - 1:.2e}), "
            f"sigma_z(a) {best[-1, 0, 2]:.10f}")
        # transient time: the last time a bore quantity is outside 0.1 % of its stationary
        # value; bracketed on the output grid, then located on a 2000-point log grid inside
        # the bracket (a second march of the N = 48 model).
        tube48 = Tube(48, n=n, A=A)
        _, stb_b2, _ = bailey(P_INT, A_IN, B_OUT, B_OUT, n)
        qb = float(von_mises3(srb, stb, szb))

        def series_of(arr, which):
            if which == "sigma_t(a)":
                return arr[:, 0, 1], stb
            if which == "sigma_z(a)":
                return arr[:, 0, 2], szb
            if which == "sigma_t(b)":
                return arr[:, 1, 1], stb_b2
            return von_mises3(arr[:, 0, 0], arr[:, 0, 1], arr[:, 0, 2]), qb

        ttr = {}
        for which in ("sigma_t(a)", "sigma_t(b)", "sigma_z(a)", "von Mises(a)"):
            ser, target = series_of(best, which)
            bad = np.abs(ser / target - 1.0) > 1e-3
            if not bad.any():
                ttr[which] = 0.0
                continue
            k = int(np.max(np.nonzero(bad)[0]))
            if k + 1 >= len(ser):
                ttr[which] = float("inf")
                continue
            t0, t1 = times[k], times[k + 1]
            fine = np.concatenate([times[:k + 1], t0 * (t1 / t0) ** (np.arange(1, 2001) / 2000.0)])
            arr = tube48.march(fine, rtol=1e-12)
            ser2, _ = series_of(arr, which)
            bad2 = np.nonzero(np.abs(ser2 / target - 1.0) > 1e-3)[0]
            ttr[which] = float(fine[min(int(bad2.max()) + 1, len(fine) - 1)])
        say("transient time (the bore value stays within 0.1 % of Bailey's after it; resolution 0.006 %): " +
            ", ".join(f"{k} {v:.5g} h" for k, v in ttr.items()) + f"; t_end = {t_end:g} h")
        ttr_t, ttr_z, ttr_q = ttr["sigma_t(a)"], ttr["sigma_z(a)"], ttr["von Mises(a)"]
        fn = os.path.join(args.out, f"tube_norton_{tag}.csv")
        with open(fn, "w") as fh:
            fh.write(f"# Thick tube, plane strain, internal pressure p = {P_INT} MPa, a = {A_IN} m, b = {B_OUT} m, "
                     f"E = {E_MOD} MPa, nu = {NU}; Norton creep eps_dot_eq = A sigma_eq^n, n = {n:g}, A = {A:.10e} /MPa^n/h,\n"
                     "# J2 flow eps_dot_c = 1.5 A sigma_eq^(n-1) s (deviatoric, eps_c,z = -(eps_c,r + eps_c,t)).\n"
                     "# Made by scripts/fe_reference/tube.py: 1-D axisymmetric plane-strain solution, equilibrium and compatibility\n"
                     "# integrated in closed form for a deviatoric eigenstrain, creep state at 49 Chebyshev-Gauss-Lobatto nodes (r = a, b\n"
                     "# among them), spectral running integrals, scipy Radau rtol 1e-12 with analytic Jacobian; rows are integration span ends.\n"
                     f"# err_* = estimated absolute error (MPa): max(|N32 - N48|, |rtol 1e-11 - rtol 1e-12|), floored at 1e-9.\n"
                     f"# Bailey stationary: sigma_t(a) = {stb:.10f}, sigma_t(b) = {stb_b:.10f}, sigma_z(a) = {szb:.10f} MPa;\n"
                     f"# transient time (value within 0.1 % of stationary for all later t): sigma_t(a) {ttr_t:.5g} h, "
                     f"sigma_t(b) {ttr['sigma_t(b)']:.5g} h, sigma_z(a) {ttr_z:.5g} h, von Mises(a) {ttr_q:.5g} h.\n")
            fh.write("t_h,sigma_r_a,sigma_t_a,sigma_z_a,sigma_r_b,sigma_t_b,sigma_z_b,"
                     "err_sigma_t_a,err_sigma_z_a,err_sigma_t_b\n")
            for i, tt in enumerate(times):
                v = best[i]
                fh.write(f"{tt:.6e},{v[0,0]:.10f},{v[0,1]:.10f},{v[0,2]:.10f},{v[1,0]:.10f},{v[1,1]:.10f},{v[1,2]:.10f},"
                         f"{err[i,0,1]:.2e},{err[i,0,2]:.2e},{err[i,1,1]:.2e}\n")
        say(f"wrote {fn}")
    with open(os.path.join(args.out, "tube_convergence.txt"), "w") as fh:
        fh.write("# Output of scripts/fe_reference/tube.py\n")
        fh.write("\n".join(log) + "\n")


if __name__ == "__main__":
    main()
