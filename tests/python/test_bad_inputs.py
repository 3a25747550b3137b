"""Every script on bad input: exit code 2 and one clear line on stderr (`SCRIPT: error:
...`, no traceback); unreadable data: exit code 1; --help: exit code 0.

Most cases call the scripts' main() in this process, through the same main_wrapper as the
command line (an interpreter start per case would take most of the suite's time);
test_command_line_gives_the_same_answers runs a sample of them as real commands and checks
that exit code and stderr are identical.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import re
import shutil
import subprocess

import h5py
import pytest

from mpspost.cli import main_wrapper

SCRIPTS = {  # script -> the arguments it needs besides RUN_DIR (OUT is replaced by a path)
    "plot_history.py": ["-o", "OUT.png"],
    "render_fields.py": ["--field", "von_mises", "-o", "OUT.png"],
    "export_xdmf.py": ["-o", "OUT.xdmf"],
}


def call(name, *args):
    """Runs scripts/NAME's main() in-process as the command line would (main_wrapper, and
    the exit code of an argparse SystemExit); returns a CompletedProcess."""
    module = importlib.import_module(name.removesuffix(".py"))
    out, err = io.StringIO(), io.StringIO()
    argv = [str(a) for a in args]
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main_wrapper(module.main, name, argv)
        except SystemExit as e:
            code = e.code
    return subprocess.CompletedProcess([name, *argv], code, out.getvalue(), err.getvalue())


def invoke(name, run_dir, tmp_path, *extra, runner=call):
    args = [a.replace("OUT", str(tmp_path / "out")) for a in SCRIPTS[name]]
    return runner(name, run_dir, *args, *extra)


def assert_one_line_error(p, name, pattern, code=2):
    assert p.returncode == code, f"exit {p.returncode}: {p.stdout}{p.stderr}"
    assert "Traceback" not in p.stderr
    assert re.fullmatch(rf"{re.escape(name)}: error: .*{pattern}.*\n", p.stderr), p.stderr


@pytest.fixture(scope="module")
def sym(run_case):
    return run_case("creep_plate_650C_symmetric", spacing=0.01)


def copy_of(run_dir, tmp_path):
    dst = tmp_path / "run"
    shutil.copytree(run_dir, dst)
    return dst


def foreign(d):
    for f in ("particles.h5", "creep.h5"):
        (d / f).unlink()
        with h5py.File(d / f, "w") as h:
            h["data"] = [1.0, 2.0]
    return r"not an mpscreep file \(no root attribute schema; expected mpscreep/1\)"


def old_schema(d):
    for f in ("particles.h5", "creep.h5"):
        with h5py.File(d / f, "a") as h:
            h.attrs["schema"] = "mpscreep/0"
    return r"schema mpscreep/0 is not supported; these scripts read mpscreep/1"


def wrong_stage(d):
    shutil.copy(d / "preload.h5", d / "creep.h5")
    return r"creep\.h5: is a preload file, expected a creep file \(creep\.h5\)"


def not_hdf5(d):
    (d / "creep.h5").write_text("time,U\n0,0\n")
    return r"creep\.h5: not an HDF5 file"


def missing_dataset(d):
    with h5py.File(d / "creep.h5", "a") as h:
        del h["time"]
    return r"creep\.h5: missing dataset /time"


BROKEN = {"foreign-hdf5": foreign, "old-schema": old_schema, "wrong-stage": wrong_stage,
          "not-hdf5": not_hdf5, "missing-dataset": missing_dataset}


@pytest.mark.parametrize("name", SCRIPTS)
def test_help(script, name):
    p = script(name, "--help")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"usage: {name}") and "exit codes:" in p.stdout


@pytest.mark.parametrize("name", SCRIPTS)
def test_not_a_run_directory(name, tmp_path):
    p = invoke(name, tmp_path / "nowhere", tmp_path)
    assert_one_line_error(p, name, "nowhere: no such directory")
    (tmp_path / "file.txt").write_text("x")
    p = invoke(name, tmp_path / "file.txt", tmp_path)
    assert_one_line_error(p, name, r"file\.txt: not a directory")
    (tmp_path / "empty").mkdir()
    p = invoke(name, tmp_path / "empty", tmp_path)
    assert_one_line_error(p, name, r"not an mpscreep run directory \(it has neither scene\.yaml nor particles\.h5")


@pytest.mark.parametrize("broken", BROKEN)
@pytest.mark.parametrize("name", SCRIPTS)
def test_foreign_or_broken_files(name, broken, sym, tmp_path):
    d = copy_of(sym, tmp_path)
    pattern = BROKEN[broken](d)
    assert_one_line_error(invoke(name, d, tmp_path), name, pattern)


@pytest.mark.parametrize("name", SCRIPTS)
def test_truncated_file_is_a_failure_not_bad_input(name, sym, tmp_path):
    d = copy_of(sym, tmp_path)
    data = (d / "creep.h5").read_bytes()
    (d / "creep.h5").write_bytes(data[: len(data) // 3])
    p = invoke(name, d, tmp_path)
    assert_one_line_error(p, name, r"creep\.h5: not a readable HDF5 file \(truncated or corrupt\?\)", code=1)


@pytest.fixture(scope="module")
def unfinished(mpscreep, repo_root, tmp_path_factory):
    """A march stopped with --stop-at (frames/, no creep.h5) and a creep scene run
    --until preload (no creep stage at all)."""
    out = {}
    for key, extra in (("stopped", ["--stop-at", "50"]), ("until", ["--until", "preload"])):
        d = tmp_path_factory.mktemp(key)
        p = mpscreep("run", repo_root / "configs" / "creep_plate_650C_symmetric.yaml", "--out", d,
                     "--quiet", "--set", "particles.spacing=0.01", *extra)
        assert p.returncode == 0, p.stderr
        out[key] = d
    assert (out["stopped"] / "frames").is_dir() and not (out["stopped"] / "creep.h5").exists()
    return out


@pytest.mark.parametrize("name", SCRIPTS)
def test_runs_without_creep_h5(name, unfinished, tmp_path):
    p = invoke(name, unfinished["stopped"], tmp_path)
    assert_one_line_error(p, name, r"the creep march has not finished \(3 output frames in frames/; "
                                   r"creep\.h5 is written when the march ends: `mpscreep resume ")
    p = invoke(name, unfinished["until"], tmp_path)
    assert_one_line_error(p, name, r"no creep\.h5 \(the run stopped before the creep stage")


def test_elastic_run_given_to_plot_history(run_case, tmp_path):
    p = invoke("plot_history.py", run_case("cantilever"), tmp_path)
    assert_one_line_error(p, "plot_history.py", r"an elastic run \(the scene has no material\.creep, "
                                                r"so there is no creep\.h5\); plot_history\.py needs a creep run")


@pytest.mark.parametrize("name", SCRIPTS)
def test_bad_options_and_outputs(name, sym, tmp_path):
    p = invoke(name, sym, tmp_path, "--no-such-option")
    assert_one_line_error(p, name, r"unrecognized arguments: --no-such-option \(see .* --help\)")
    args = [a.replace("OUT", str(tmp_path / "missing" / "out")) for a in SCRIPTS[name]]
    p = call(name, sym, *args)
    assert_one_line_error(p, name, r"the directory .*missing does not exist")
    args = [a.replace("OUT", str(tmp_path / "out")).replace(".png", ".jpg").replace(".xdmf", ".vtk")
            for a in SCRIPTS[name]]
    p = call(name, sym, *args)
    assert_one_line_error(p, name, r"the output name must end in \.(png|xdmf)")


def test_render_field_and_time_checks(sym, run_case, tmp_path):
    name = "render_fields.py"
    png = tmp_path / "x.png"
    p = call(name, sym, "--field", "von_mises", "--time", "50", "-o", png)
    assert_one_line_error(p, name, r"50 h is not an output time \(output times: 0, 1, 10, 100, 1000 h\)")
    p = call(name, sym, "--field", "sigma", "-o", png)
    assert_one_line_error(p, name, r"argument --field: invalid choice: 'sigma'")
    p = call(name, run_case("cantilever"), "--field", "eps_c", "-o", png)
    assert_one_line_error(p, name, r"eps_c: the creep strains eps_c1, eps_c2, eps_c3 were not written")
    p = call(name, run_case("cantilever"), "--field", "U", "--time", "5", "-o", png)
    assert_one_line_error(p, name, r"an elastic run has only the preload \(t = 0\), not t = 5 h")
    assert not png.exists()


def test_tolerance_check_needs_a_reference(run_case, tmp_path):
    p = call("plot_history.py", run_case("creep_fatigue_hold", spacing=0.01), "-o", tmp_path / "x.png",
               "--max-rel-diff", "0.01")
    assert_one_line_error(p, "plot_history.py", r"--max-rel-diff needs a reference, and there is none "
                                                r"\(the schedule starts unloaded")


@pytest.mark.parametrize("name", SCRIPTS)
def test_command_line_gives_the_same_answers(script, name, sym, unfinished, run_case, tmp_path):
    """A sample of the cases above as real commands: same exit code, same stderr."""
    d = copy_of(sym, tmp_path)
    wrong_stage(d)
    cases = [(tmp_path / "nowhere",), (d,), (unfinished["stopped"],), (sym, "--no-such-option")]
    if name == "plot_history.py":
        cases.append((run_case("cantilever"),))
    for run_dir, *extra in cases:
        cli = invoke(name, run_dir, tmp_path, *extra, runner=script)
        inproc = invoke(name, run_dir, tmp_path, *extra)
        assert cli.returncode == inproc.returncode == 2
        assert cli.stderr == inproc.stderr and cli.stderr.count("\n") == 1
