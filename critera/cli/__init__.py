"""The ``critera`` command line (click).  With :mod:`critera.report` the only code
that imports rich.

Exit codes: 0 success; 1 solved but the pose (or some step) is infeasible or
failed; 2 bad input.  Bad input — in a file or on the command line — is
reported on stderr as ``FILE:LINE:COL: message`` with the source line and a
caret (``<command line>: --option: message`` for options, ``FILE: message``
for a file that cannot be read at all), never with a traceback.  Usage
errors found by click itself (a missing option, a value that is not a number)
are printed by click, also with exit code 2.

``main`` (the click group, :mod:`critera.cli.common`) is imported when it is first asked
for: ``python -m critera --version`` (:func:`run`) prints the version without click.
"""

from __future__ import annotations

import sys

__all__ = ["main", "run"]

#: the arguments that :func:`run` answers without click: exactly one of these
VERSION_ARGS = ("--version", "-V")


def run(argv: list[str] | None = None):
    """The entry point of ``python -m critera`` and of the ``critera`` script: exactly
    ``--version`` (or ``-V``) prints :func:`critera.cli.version.version_message` and
    returns 0 without importing click; every other command line goes to the click group
    :data:`main`, unchanged."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 1 and args[0] in VERSION_ARGS:
        from critera.cli.version import version_message

        sys.stdout.write(version_message() + "\n")
        sys.stdout.flush()
        return 0
    from critera.cli.common import main as group

    return group(argv)  # None: click reads sys.argv itself, as before


def __getattr__(name):
    if name == "main":  # the click group, imported on first use (tests, scripts)
        from critera.cli.common import main as group

        return group
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":  # pragma: no cover
    run()
