"""The ``critera`` command line (click).  With :mod:`critera.report` the only code
that imports rich.

Exit codes: 0 success; 1 solved but the pose (or some step) is infeasible or
failed; 2 bad input.  Bad input — in a file or on the command line — is
reported on stderr as ``FILE:LINE:COL: message`` with the source line and a
caret (``<command line>: --option: message`` for options, ``FILE: message``
for a file that cannot be read at all), never with a traceback.  Usage
errors found by click itself (a missing option, a value that is not a number)
are printed by click, also with exit code 2.
"""

# the commands: each module adds its own to ``main`` when it is imported, which the group
# does the first time one of its commands is asked for (critera.cli.common.COMMAND_MODULES)
from critera.cli.common import main

__all__ = ["main"]

if __name__ == "__main__":  # pragma: no cover
    main()
