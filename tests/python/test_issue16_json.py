"""Issue 16: `mpscreep check --json` and `mpscreep inspect --json` follow their documented
JSON Schemas (docs/schema/check.schema.json, docs/schema/inspect.schema.json; docs/cli.md),
checked with a full JSON Schema 2020-12 validator (jsonschema, pinned in
scripts/requirements.txt). The Rust tests (tests/pipeline/issue16_cli.rs) check the same
with a validator of the subset the schemas use.
"""

from __future__ import annotations

import json

import jsonschema
import pytest


def load_schema(repo_root, name):
    schema = json.loads((repo_root / "docs" / "schema" / name).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def json_of(result):
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_issue16_check_json_follows_its_schema(mpscreep, repo_root):
    validator = load_schema(repo_root, "check.schema.json")
    scenes = sorted((repo_root / "configs").glob("*.yaml")) + [repo_root / "tests/bad_input/base_elastic_valid.yaml"]
    kinds = set()
    for scene in scenes:
        report = json_of(mpscreep("check", "--json", scene))
        errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(report)]
        assert not errors, f"{scene.name}: {errors}"
        kinds.add("creep" if report["creep"] else "elastic")
        if report["boundary_conforming"]:
            kinds.add("conforming")
    assert kinds == {"creep", "elastic", "conforming"}
    # The validator sees a broken report (so that this test can fail).
    report["particles"]["total"] = "many"
    assert not validator.is_valid(report)


def test_issue16_inspect_json_follows_its_schema(mpscreep, repo_root, tmp_path):
    validator = load_schema(repo_root, "inspect.schema.json")
    run = tmp_path / "run"
    done = mpscreep("run", "tests/bad_input/base_valid.yaml", "--out", run, "--threads", "1", "--quiet")
    assert done.returncode == 0, done.stderr
    files = sorted(run.glob("*.h5")) + sorted((run / "restart").glob("*.h5"))
    assert len(files) >= 4
    for f in files:
        summary = json_of(mpscreep("inspect", "--json", f))
        errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(summary)]
        assert not errors, f"{f.name}: {errors}"
        assert summary["attributes"]["schema"] == "mpscreep/1"


@pytest.mark.parametrize("command", ["check", "inspect"])
def test_issue16_json_refusal_is_the_text_refusal(mpscreep, repo_root, command):
    """Bad input with --json: the same one-line error and exit code 2, nothing on stdout."""
    bad = {"check": "tests/bad_input/unknown_key_particles.yaml", "inspect": "tests/bad_input/not_hdf5.h5"}[command]
    plain = mpscreep(command, bad)
    as_json = mpscreep(command, "--json", bad)
    assert as_json.returncode == plain.returncode == 2
    assert as_json.stdout == ""
    assert as_json.stderr == plain.stderr
