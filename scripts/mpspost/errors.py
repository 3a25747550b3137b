"""The two kinds of error of mpspost, and the exit codes the scripts map them to."""

from __future__ import annotations

EXIT_OK = 0
EXIT_FAIL = 1
EXIT_USAGE = 2


class InputError(Exception):
    """Bad input: a missing or foreign directory or file, a file of another schema or
    stage, a missing dataset, an output time or field the run does not have, a bad option.
    The scripts print its message on one line and exit with code 2."""


class Failure(Exception):
    """The work failed for a reason other than the input: data that libhdf5 cannot read
    (a truncated or corrupt file), a file that cannot be written, a render that failed, a
    comparison outside the tolerance the user asked for. Exit code 1."""
