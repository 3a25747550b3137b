"""What the command-line scripts share: the argument parser and the exit-code wrapper."""

from __future__ import annotations

import argparse
import os
import sys

from .errors import EXIT_FAIL, EXIT_OK, EXIT_USAGE, Failure, InputError


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the description and epilog kept as written, and a usage error printed
    as one line (``PROG: error: MESSAGE (see PROG --help)``) with exit code 2."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def main_wrapper(main, prog: str, argv=None) -> int:
    """Runs ``main(argv)`` and returns the exit code: 0 when it returns None, 2 for an
    ``InputError``, 1 for a ``Failure``; either error is printed as one line
    ``PROG: error: MESSAGE`` on stderr, without a traceback (set MPSPOST_TRACEBACK=1 to see
    one). A usage error of the ArgumentParser exits with 2 (SystemExit) by itself."""
    try:
        rc = main(argv)
        return EXIT_OK if rc is None else int(rc)
    except InputError as e:
        _say(prog, e)
        return EXIT_USAGE
    except Failure as e:
        _say(prog, e)
        return EXIT_FAIL
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def _say(prog, e):
    if os.environ.get("MPSPOST_TRACEBACK"):
        import traceback

        traceback.print_exc()
    message = " ".join(str(e).split())  # one line, whatever the message holds
    print(f"{prog}: error: {message}", file=sys.stderr)
