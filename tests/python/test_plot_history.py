"""plot_history.py and its references (mpspost.laws, mpspost.reference).

The references are checked three ways: against independent numerical integrations written
here (scipy, other formulations than mpspost's), against the 304H numbers published in
docs/creep-laws.md, and against runs of the release binary, which they must follow within
stated tolerances: 1e-6 relative for the creep curve at constant load (a closed form the
march integrates exactly per unit), 5e-3 for relaxation (the march's time-step error at
time.tolerance 1e-4, shown to shrink as the tolerance is tightened).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mpspost.laws import NortonBailey, Ornl304H, from_spec
from mpspost.reference import creep_curve, relaxation, scene_reference
from mpspost.run import Run

CREEP_TOL = 1e-6
RELAX_TOL = 5e-3


def parse_table(stdout: str):
    """(rows [(t, sim, ref, rel)], max rel diff) of plot_history.py's printout."""
    rows, worst = [], None
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:1] == ["time_h"]) + 1
    for line in lines[start:]:
        tok = line.split()
        if len(tok) < 4 or not re.match(r"^[-+0-9.e]+$", tok[0]):
            break
        rows.append(tuple(float("nan") if x == "-" else float(x) for x in tok[:4]))
    m = re.search(r"max \|rel_diff\| at the output times: (\S+)", stdout)
    if m:
        worst = float(m.group(1))
    return rows, worst


def simulated_and_reference(run_dir):
    """(output times, simulated, reference) of a run, through the Python API."""
    run = Run(run_dir)
    ref = scene_reference(run.scene)
    assert ref.kind is not None, ref.reason
    hist = run.history()
    key, series = ("stress", "stress_axial_mean") if ref.kind == "relaxation" else \
        ("creep", "strain_creep_axial_mean")
    t = run.times()
    rows = [int(np.nonzero(hist["time"] == x)[0][-1]) for x in t]  # exact rows at output times
    return t, hist[series][rows], ref.evaluate(t)[key]


def rel_diff(sim, ref):
    ok = ref != 0
    return np.abs(sim[ok] - ref[ok]) / np.abs(ref[ok])


# --- the references on their own ------------------------------------------------------


def test_ornl_304h_reproduces_the_documented_coefficients_and_curve():
    # docs/creep-laws.md §3.1: 650 °C, 88.263 MPa, to the published digits.
    u = Ornl304H(650.0).units(88.263)
    for got, want in ((u.C1, 2.915e-3), (u.r1, 6.127e-2), (u.C2, 2.987e-3), (u.r2, 6.127e-3),
                      (u.edot_m, 3.660e-6)):
        assert got == pytest.approx(want, rel=5e-4)
    eps = creep_curve(Ornl304H(650.0), 88.263, [1.0, 10.0, 100.0, 1000.0])
    np.testing.assert_allclose(eps, [1.95e-4, 1.550e-3, 4.643e-3, 9.556e-3], rtol=2e-3)


@pytest.mark.parametrize("T,sigma,alpha", [(650.0, 88.263, 1.0), (600.0, 104.0, 1.0), (600.0, 60.0, 3.0)])
def test_closed_form_equals_an_ode_integration_of_the_unit_model(T, sigma, alpha):
    law = Ornl304H(T, alpha=alpha)
    u = law.units(sigma)

    def rhs(t, y):  # two Kelvin units and a Maxwell unit at constant stress
        return [u.r1 * (u.C1 - y[0]), u.r2 * (u.C2 - y[1]), u.edot_m]

    times = [0.1, 1.0, 10.0, 100.0, 1000.0, 1e4]
    sol = solve_ivp(rhs, (0.0, times[-1]), [0.0, 0.0, 0.0], method="DOP853", t_eval=times,
                    rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(creep_curve(law, sigma, times), sol.y.sum(axis=0), rtol=1e-9)
    # The rate factor alpha is a factor on the time scale (docs/creep-laws.md §4).
    np.testing.assert_allclose(law.strain(sigma, times),
                               Ornl304H(T).strain(sigma, alpha * np.asarray(times)), rtol=1e-12)


def _stress_ode(rate, y0, times):
    """Relaxation integrated with the stress as the first state: dσ/dt = −E ε̇_c (LSODA),
    the formulation of the prototypes, not mpspost's (creep strains as state, Radau)."""
    sol = solve_ivp(rate, (0.0, times[-1]), y0, method="LSODA", t_eval=times, rtol=1e-11, atol=1e-12)
    assert sol.success
    return sol.y[0]


@pytest.mark.parametrize("hardening", ["units", "time", "strain"])
def test_relaxation_ode_equals_an_independent_integration(hardening):
    law, sigma0, E = Ornl304H(600.0), 104.0, 148919.0
    times = np.array([0.1, 1.0, 10.0, 100.0, 1000.0])

    if hardening == "units":
        def rate(t, y):
            u = law.units(max(y[0], 0.0))
            d1, d2 = u.r1 * (u.C1 - y[1]), u.r2 * (u.C2 - y[2])
            return [-E * (d1 + d2 + u.edot_m), d1, d2]
        y0 = [sigma0, 0.0, 0.0]
    elif hardening == "time":
        def rate(t, y):
            return [-E * float(law.rate(max(y[0], 0.0), t))]
        y0 = [sigma0]
    else:
        def rate(t, y):
            s = max(y[0], 1e-9)
            ec = (sigma0 - y[0]) / E
            ts = 0.0 if ec <= 0 else brentq(lambda x: float(law.strain(s, x)) - ec, 0.0, 1e9, xtol=1e-14)
            return [-E * float(law.rate(s, ts))]
        y0 = [sigma0]

    ours = relaxation(law, sigma0, E, times, hardening=hardening).stress
    np.testing.assert_allclose(ours, _stress_ode(rate, y0, times), rtol=2e-7)
    # The three rules agree at first and part at long times (docs/creep-laws.md §2):
    # values at 1000 h, MPa (the prototype blackburn304.py prints 41.87 and 45.37 for time
    # and strain hardening).
    want = {"units": 46.309, "time": 41.869, "strain": 45.373}[hardening]
    assert ours[-1] == pytest.approx(want, abs=2e-3)


def test_norton_bailey_relaxation_has_the_closed_form_of_time_hardening():
    # Time hardening with n = 1: dσ/dt = −E m A σ α^m t^(m−1) → σ = σ0 exp(−E A (α t)^m).
    law = NortonBailey(A=1e-7, n=1.0, m=0.5, alpha=2.0, hardening="time")
    t = np.array([0.5, 5.0, 50.0, 500.0])
    r = relaxation(law, 100.0, 150000.0, t)
    np.testing.assert_allclose(r.stress, 100.0 * np.exp(-150000.0 * 1e-7 * (2.0 * t) ** 0.5), rtol=1e-7)


# --- the references against the binary ------------------------------------------------


def test_symmetric_plate_follows_the_closed_form(run_case, script, tmp_path):
    d = run_case("creep_plate_650C_symmetric")
    png = tmp_path / "sym.png"
    p = script("plot_history.py", d, "-o", png, "--max-rel-diff", CREEP_TOL)
    assert p.returncode == 0, p.stderr
    assert "reference: closed form at 88.263 MPa" in p.stdout
    rows, worst = parse_table(p.stdout)
    assert [r[0] for r in rows] == [0.0, 1.0, 10.0, 100.0, 1000.0]
    # The printed reference is the closed form computed here.
    ref = creep_curve(Ornl304H(650.0), 88.263, [r[0] for r in rows])
    np.testing.assert_allclose([r[2] for r in rows[1:]], ref[1:], rtol=1e-9)
    assert worst < CREEP_TOL
    assert png.stat().st_size > 20_000


def test_relaxation_follows_the_ode(run_case, script, tmp_path):
    d = run_case("relaxation_600C")
    p = script("plot_history.py", d, "-o", tmp_path / "r.png", "--logx", "--max-rel-diff", RELAX_TOL)
    assert p.returncode == 0, p.stderr
    assert "reference: relaxation ODE (units) from 104 MPa, E = 148919 MPa" in p.stdout
    rows, worst = parse_table(p.stdout)
    assert rows[0][1] == pytest.approx(104.0, rel=1e-12)
    assert rows[-1][0] == 1000.0 and rows[-1][1] == pytest.approx(46.3, abs=0.1)
    assert 0 < worst < RELAX_TOL


def test_relaxation_difference_is_the_time_step_error(run_case):
    """The difference to the reference shrinks as time.tolerance is tightened, so it is the
    march's time discretisation, not an error of the reference."""
    worst = {}
    for tol in ("1e-4", "1e-6"):
        _, sim, ref = simulated_and_reference(run_case("relaxation_600C", f"time.tolerance={tol}",
                                                       spacing=0.01))
        worst[tol] = rel_diff(sim, ref).max()
    assert worst["1e-6"] < worst["1e-4"] / 5
    assert worst["1e-6"] < 5e-4


CASES = [  # (config, --set values, tolerance): the Python laws against the Rust ones
    ("creep_plate_650C_symmetric", ("material.creep.alpha=3",), CREEP_TOL),
    ("creep_plate_650C_symmetric", ("material.creep={law: norton, A: 1.0e-12, n: 3}",), CREEP_TOL),
    ("creep_plate_650C_symmetric", ("material.creep={law: norton-bailey, A: 1.0e-10, n: 3, m: 0.5}",), CREEP_TOL),
    ("creep_plate_650C_symmetric", (
        "material.creep={law: blackburn, form: sinh, A: 1.38e13, B: 2.518e13, C: 5, D: 2.518e14, "
        "G: -0.257143, H: 4.28571e-5, beta_r: [-2.252e-4, 5.407e-7], n_r: 3.5, "
        "beta_e: [-3.652e-4, 7.518e-7], n_e: 6, Q: 67000, R: 1.987, sigma_crit: 6000, "
        "stress_unit: psi, strain_unit: percent}",), CREEP_TOL),
    ("creep_plate_650C_symmetric", (
        "material.creep={law: blackburn, form: table, temperatures: [600, 700], tables: ["
        "{stress: [20, 50, 100, 150], C1: [0, 1.0e-3, 3.0e-3, 5.0e-3], r1: [1.0e-3, 1.0e-2, 6.0e-2, 2.0e-1], "
        "C2: [1.0e-4, 1.0e-3, 3.0e-3, 4.0e-3], r2: [1.0e-4, 1.0e-3, 6.0e-3, 2.0e-2], "
        "edot_m: [1.0e-9, 1.0e-7, 4.0e-6, 3.0e-5]}, "
        "{stress: [20, 60, 100, 140], C1: [0, 2.0e-3, 4.0e-3, 6.0e-3], r1: [2.0e-3, 2.0e-2, 8.0e-2, 3.0e-1], "
        "C2: [2.0e-4, 2.0e-3, 4.0e-3, 5.0e-3], r2: [2.0e-4, 2.0e-3, 8.0e-3, 3.0e-2], "
        "edot_m: [2.0e-9, 2.0e-7, 8.0e-6, 6.0e-5]}]}",), CREEP_TOL),
    ("relaxation_600C", ("material.creep.hardening=time",), RELAX_TOL),
    ("relaxation_600C", ("material.creep.hardening=strain",), RELAX_TOL),
    ("relaxation_600C", ("material.creep={law: norton-bailey, A: 1.0e-10, n: 3, m: 0.5}",), RELAX_TOL),
]


@pytest.mark.parametrize("config,sets,tol", CASES, ids=["alpha3", "norton", "norton-bailey", "sinh",
                                                        "table", "relax-time", "relax-strain",
                                                        "relax-norton-bailey"])
def test_every_law_follows_its_reference(run_case, config, sets, tol):
    t, sim, ref = simulated_and_reference(run_case(config, *sets, spacing=0.01))
    assert len(t) == 5
    worst = rel_diff(sim, ref).max()
    assert worst < tol, f"max relative difference {worst:.3e}"


def test_reference_is_built_from_the_scene_not_the_results(run_case):
    scene = Run(run_case("relaxation_600C")).scene
    ref = scene_reference(scene)
    assert (ref.kind, ref.sigma, ref.E) == ("relaxation", 104.0, 148919.0)
    assert ref.law.describe().startswith("ornl-304h band 1100-1500F")
    # A compressive traction gives the same curve with the opposite sign.
    scene["boundary"][2]["traction"] = [0.0, 104.0]
    neg = scene_reference(scene)
    t = [1.0, 100.0]
    np.testing.assert_allclose(neg.evaluate(t)["stress"], -ref.evaluate(t)["stress"], rtol=1e-12)


def test_clamped_plate_has_no_reference_unless_nominal(run_case, script, tmp_path):
    d = run_case("creep_plate_650C")
    p = script("plot_history.py", d, "-o", tmp_path / "c.png")
    assert p.returncode == 0, p.stderr
    assert "reference: none (not a uniform-stress scene: condition 'top'" in p.stdout
    # The nominal curve is drawn, and it is far from the clamped plate's (16 % at 1000 h):
    # a tolerance of 5 % fails with exit code 1 (the PNG is still written).
    p = script("plot_history.py", d, "-o", tmp_path / "n.png", "--reference", "nominal",
               "--max-rel-diff", "0.05")
    assert p.returncode == 1, p.stdout + p.stderr
    assert re.fullmatch(r"plot_history\.py: error: max \|rel_diff\| \S+ exceeds --max-rel-diff 0\.05\n",
                        p.stderr)
    rows, worst = parse_table(p.stdout)
    assert 0.1 < worst < 0.3
    assert (tmp_path / "n.png").is_file()


def test_reasons_for_no_reference():
    base = {"material": {"plane": "stress", "E": 1.0e5, "temperature": 650.0,
                         "creep": {"law": "ornl-304h"}},
            "geometry": {"rectangle": {"min": [0, 0], "max": [1, 2]}},
            "boundary": [{"name": "l", "edge": "left", "symmetry": True},
                         {"name": "t", "edge": "top", "symmetry": True},
                         {"name": "b", "edge": "bottom", "traction": [0.0, -50.0]}],
            "loading": [{"load": {"factor": 1.0}}, {"hold": {"duration": 10.0}}],
            "output": {"history": {"axis": "y"}}}
    assert scene_reference(base).kind == "creep"
    assert scene_reference(base).sigma == 50.0

    def reason(change):
        import copy

        s = copy.deepcopy(base)
        change(s)
        r = scene_reference(s)
        assert r.kind is None
        return r.reason

    assert "elastic" in reason(lambda s: s["material"].pop("creep"))
    assert "plane strain" in reason(lambda s: s["material"].update(plane="strain"))
    assert "shear" in reason(lambda s: s["boundary"][2].update(traction=[1.0, -50.0]))
    assert "unloaded" in reason(lambda s: s["loading"][0]["load"].update(factor=0.0))
    assert "history axis x" in reason(lambda s: s["output"]["history"].update(axis="x"))
    assert "300.0 °C" in reason(lambda s: s["material"].update(temperature=300.0))
    # A segment edge (a map, not a side name) is a non-uniform case, not a crash.
    assert "non-uniform" in reason(lambda s: s["boundary"].append(
        {"name": "g", "edge": {"segment": [[0, 0], [0, 1]]}, "clamp": True}))


def test_law_from_spec_rejects_what_it_cannot_evaluate():
    from mpspost.laws import LawError

    with pytest.raises(LawError, match="799-1500"):
        from_spec({"law": "ornl-304h"}, 300.0)
    with pytest.raises(LawError, match="missing m"):
        from_spec({"law": "norton-bailey", "A": 1.0, "n": 2.0}, 600.0)
    with pytest.raises(LawError, match="unknown law"):
        from_spec({"law": "garofalo"}, 600.0)
    assert math.isinf(Ornl304H(650.0).time_at_strain(0.0, 1e-3))
