"""compare_runs.py: identical runs agree exactly, a changed creep rate is found and measured
as h5py measures it, runs at other spacings are compared through their history only, and bad
input exits with 2 and one line on stderr.

The runs are the clamped plate of configs/creep_plate_650C.yaml at spacing 0.005 m (200 body
particles) with a 100 h hold, about a second each."""

from __future__ import annotations

import contextlib
import csv
import importlib
import io
import re
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from mpspost.cli import main_wrapper

SHORT = ("loading.1.hold.duration=100", "output.times=[1,10,100]")
NAME = "compare_runs.py"


def call(*args):
    """compare_runs.py's main() in this process, as the command line runs it (main_wrapper and
    the exit code of an argparse SystemExit); a CompletedProcess."""
    module = importlib.import_module("compare_runs")
    out, err = io.StringIO(), io.StringIO()
    argv = [str(a) for a in args]
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main_wrapper(module.main, NAME, argv)
        except SystemExit as e:
            code = e.code
    return subprocess.CompletedProcess([NAME, *argv], code, out.getvalue(), err.getvalue())


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def one_line_error(p, pattern, code=2):
    assert p.returncode == code, f"exit {p.returncode}: {p.stdout}{p.stderr}"
    assert "Traceback" not in p.stderr
    assert re.fullmatch(rf"{re.escape(NAME)}: error: .*{pattern}.*\n", p.stderr), p.stderr


@pytest.fixture(scope="module")
def base(run_case):
    return run_case("creep_plate_650C", *SHORT)


@pytest.fixture(scope="module")
def twin(mpscreep, repo_root, tmp_path_factory):
    """The same scene run again, on one thread."""
    d = tmp_path_factory.mktemp("twin")
    args = ["run", repo_root / "configs" / "creep_plate_650C.yaml", "--out", d, "--quiet",
            "--threads", "1", "--set", "particles.spacing=0.005"]
    for s in SHORT:
        args += ["--set", s]
    p = mpscreep(*args)
    assert p.returncode == 0, p.stderr
    return d


def history_h5(path):
    with h5py.File(path / "creep.h5", "r") as f:
        return {n: f["history"][n][()] for n in ["time", *f["history"].attrs["names"]]}


def test_identical_runs_agree_exactly(script, base, twin, tmp_path):
    out = tmp_path / "same.csv"
    p = script(NAME, base, twin, "--csv", out)
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stderr == ""
    assert "scenes: the same (output.dir aside)" in p.stdout
    assert "particles: identical (230)" in p.stdout
    assert "output times compared: 0, 1, 10, 100 h" in p.stdout
    assert "history: the same step times in both" in p.stdout
    rows = read_csv(out)
    fields = {r["name"] for r in rows if r["quantity"] == "field"}
    series = {r["name"] for r in rows if r["quantity"] == "history"}
    assert fields == {"U", "R", "D", "strain", "stress", "stress_zz", "von_mises",
                      "eps_c1", "eps_c2", "eps_c3"}
    assert "strain_creep_axial_mean" in series and "time_step" not in series
    assert len(rows) == 4 * len(fields) + len(series)
    assert all(float(r["max_abs"]) == 0.0 and float(r["max_rel"]) == 0.0 and r["within"] == "yes"
               for r in rows)
    assert f"result: all {len(rows)} differences within the tolerance; every difference is zero" in p.stdout


def test_a_faster_creep_rate_is_found_and_measured(run_case, base, tmp_path):
    """alpha = 1.1: exit 1, and every reported difference is the one h5py gives."""
    fast = run_case("creep_plate_650C", *SHORT, "material.creep.alpha=1.1")
    out = tmp_path / "alpha.csv"
    p = call(base, fast, "--csv", out)
    one_line_error(p, r"\d+ of \d+ differences exceed --rtol 1e-06 --atol 0; largest max_rel", code=1)
    assert "scenes differ in 1 key (A / B; - absent):\n  material.creep.alpha: 1.0 / 1.1\n" in p.stdout
    rows = {(r["quantity"], r["name"], r["time_h"]): r for r in read_csv(out)}

    with h5py.File(base / "particles.h5", "r") as fa, h5py.File(fast / "particles.h5", "r") as fb:
        assert np.array_equal(fa["particles/position"][()], fb["particles/position"][()])
    with h5py.File(base / "creep.h5", "r") as fa, h5py.File(fast / "creep.h5", "r") as fb:
        times = fa["time"][()]
        assert np.array_equal(times, fb["time"][()])
        for name in fa["fields"]:
            for k, t in enumerate(times):
                a, b = fa["fields"][name][k], fb["fields"][name][k]
                r = rows[("field", name, repr(float(t)))]
                max_abs = np.max(np.abs(a - b))
                scale = max(np.max(np.abs(a)), np.max(np.abs(b)))
                assert float(r["max_abs"]) == max_abs, (name, t)
                assert float(r["scale"]) == scale, (name, t)
                assert float(r["max_rel"]) == (max_abs / scale if scale > 0 else 0.0), (name, t)
                assert r["within"] == ("yes" if max_abs <= 1e-6 * scale else "no")
                if t == 0:  # the elastic preload does not depend on the creep rate
                    assert max_abs == 0.0
                if max_abs > 0:
                    i = int(r["at_particle"])
                    assert np.max(np.abs(a[i] - b[i])) == max_abs
    # The creep strain of the first unit at 100 h: a visible difference, in the table too.
    r = rows[("field", "eps_c1", "100.0")]
    assert 0.001 < float(r["max_rel"]) < 0.2 and r["within"] == "no"
    line = next(s for s in p.stdout.splitlines() if re.match(r"field\s+eps_c1\s+100\s", s))
    assert f"{float(r['max_abs']):.4e}" in line and line.endswith("NO")

    # The history: other steps, so both interpolated onto the step times of either run.
    assert "history: the runs took different steps" in p.stdout
    ha, hb = history_h5(base), history_h5(fast)
    t = np.union1d(ha["time"], hb["time"])  # both end at 100 h
    for name in ("stress_axial_mean", "strain_creep_axial_mean"):
        d = np.abs(np.interp(t, ha["time"], ha[name]) - np.interp(t, hb["time"], hb[name]))
        r = rows[("history", name, "")]
        assert int(r["n"]) == len(t)
        assert float(r["max_abs"]) == pytest.approx(d.max(), rel=1e-12, abs=0)
        assert float(r["at_time_h"]) == t[np.argmax(d)]


def test_other_spacing_compares_the_history_only(run_case, base, tmp_path):
    coarse = run_case("creep_plate_650C", *SHORT, spacing=0.01)
    out = tmp_path / "spacing.csv"
    p = call(base, coarse, "--csv", out)
    assert p.returncode == 1, p.stdout + p.stderr
    assert ("fields: not compared: the particle sets differ (A: 200 body particles at spacing "
            "0.005 m, B: 50 at 0.01 m; 0 at the same positions); comparing the history series only"
            ) in p.stdout
    assert "particles.spacing: 0.005 / 0.01" in p.stdout
    rows = read_csv(out)
    assert rows and all(r["quantity"] == "history" for r in rows)
    ha, hb = history_h5(base), history_h5(coarse)
    t = np.union1d(ha["time"], hb["time"])
    name = "strain_creep_axial_mean"
    a, b = np.interp(t, ha["time"], ha[name]), np.interp(t, hb["time"], hb[name])
    r = next(r for r in rows if r["name"] == name)
    assert float(r["max_abs"]) == pytest.approx(np.max(np.abs(a - b)), rel=1e-12, abs=0)
    worst = max(float(r["max_rel"]) for r in rows)
    assert 0.01 < worst < 0.5
    # Within a tolerance above the largest difference: exit 0.
    p = call(base, coarse, "--rtol", f"{1.01 * worst:.6g}")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "result: all" in p.stdout and p.stderr == ""


def test_clamp_and_symmetry_share_the_body_particles(run_case, base):
    """Another boundary condition: the same body particles, other ghosts and mirrors; the
    fields are compared over the body, the result matches a direct computation."""
    sym = run_case("creep_plate_650C_symmetric", *SHORT)
    p = call(sym, base, "--fields", "von_mises", "--series", "none", "--rtol", "1")
    assert p.returncode == 0, p.stdout + p.stderr
    assert ("particles: the same 200 body particles; fields compared at the 200 particles both "
            "runs have (A 299, B 230;") in p.stdout
    with h5py.File(sym / "particles.h5", "r") as f:
        pa, ka = f["particles/position"][()], f["particles/kind"][()]
    with h5py.File(base / "particles.h5", "r") as f:
        pb, kb = f["particles/position"][()], f["particles/kind"][()]
    ia, ib = np.nonzero(ka == 0)[0], np.nonzero(kb == 0)[0]
    ia, ib = ia[np.lexsort(pa[ia].T)], ib[np.lexsort(pb[ib].T)]
    assert np.allclose(pa[ia], pb[ib], rtol=0, atol=1e-12)
    with h5py.File(sym / "creep.h5", "r") as fa, h5py.File(base / "creep.h5", "r") as fb:
        a, b = fa["fields/von_mises"][3][ia], fb["fields/von_mises"][3][ib]
    line = next(s for s in p.stdout.splitlines() if re.match(r"field\s+von_mises\s+100\s", s))
    assert f" {np.max(np.abs(a - b)):.4e} " in line


@pytest.fixture(scope="module")
def stopped(mpscreep, repo_root, tmp_path_factory):
    d = tmp_path_factory.mktemp("stopped")
    p = mpscreep("run", repo_root / "configs" / "creep_plate_650C.yaml", "--out", d, "--quiet",
                 "--set", "particles.spacing=0.01", "--stop-at", "50")
    assert p.returncode == 0, p.stderr
    return d


def test_bad_input_exits_with_2(run_case, base, twin, stopped, tmp_path):
    coarse = run_case("creep_plate_650C", *SHORT, spacing=0.01)
    elastic = run_case("tension")
    (tmp_path / "empty").mkdir()
    cases = [
        ((tmp_path / "nowhere", base), r"nowhere: no such directory"),
        ((base, tmp_path / "empty"), r"not an mpscreep run directory"),
        ((elastic, base), r"is an elastic run \(no material\.creep\) and .* a creep run: "
                          r"compare runs of the same kind"),
        ((base, stopped), r"the creep march has not finished"),
        ((base,), r"the following arguments are required: RUN_B \(see compare_runs\.py --help\)"),
        ((base, twin, "--no-such-option"), r"unrecognized arguments: --no-such-option"),
        ((base, twin, "--rtol", "-1"), r"argument --rtol: expected a number >= 0, got '-1'"),
        ((base, twin, "--atol", "nan"), r"argument --atol: expected a number >= 0"),
        ((base, twin, "--csv", tmp_path / "missing" / "x.csv"), r"the directory .*missing does not exist"),
        ((base, twin, "--csv", tmp_path / "x.txt"), r"the output name must end in \.csv"),
        ((base, twin, "--fields", "U,sigma"), r"--fields: sigma: not fields of both runs \(fields of both: "),
        ((base, twin, "--series", "nothing"), r"--series: nothing: not history series of both runs"),
        ((base, coarse, "--fields", "U"), r"--fields: the particle sets differ \(200 and 50 body particles\)"),
        ((base, twin, "--fields", "none", "--series", "none"), r"nothing to compare \(--fields none; --series none\)"),
        ((elastic, run_case("cantilever")), r"nothing to compare \(the particle sets differ; elastic runs have no history\)"),
    ]
    for args, pattern in cases:
        one_line_error(call(*args), pattern)
    assert not (tmp_path / "x.txt").exists()


def test_elastic_runs_compare_the_preload(run_case):
    d = run_case("tension")
    p = call(d, d)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "output times compared: 0 h (the preload of elastic runs)" in p.stdout
    assert "history: none (elastic runs)" in p.stdout


def test_command_line_help_and_a_truncated_file(script, base, twin, tmp_path):
    p = script(NAME, "--help")
    assert p.returncode == 0 and p.stdout.startswith(f"usage: {NAME}")
    assert "exit codes:" in p.stdout and "--rtol 1e-06, --atol 0" in p.stdout
    d = tmp_path / "run"
    shutil.copytree(twin, d)
    data = (d / "creep.h5").read_bytes()
    (d / "creep.h5").write_bytes(data[: len(data) // 3])
    p = script(NAME, base, d)
    one_line_error(p, r"creep\.h5: not a readable HDF5 file \(truncated or corrupt\?\)", code=1)
