"""What every command of the ``critera`` command line shares: the click group, the
handling of errors and the consoles (the exit codes and how bad input is reported:
:mod:`critera.cli`; the checks of options and outputs are the tasks',
:mod:`critera.tasks.options`).  With :mod:`critera.report` the command line is the
only code that imports rich.
"""

from __future__ import annotations

import functools
import importlib
import sys

import click

from critera import __version__
from critera.cli.version import bounding_line
from critera.errors import CriteraError, InputWarning
from critera.tasks.options import EXIT_BAD_INPUT


#: The width of the tables when the output is not a terminal (a file, a pipe): wide
#: enough that no cell is ever cut (rich's default there is 80 columns).
FILE_WIDTH = 10_000


def make_console(stderr: bool = False):
    """A rich console on standard output (or error).  On a terminal it takes the
    terminal's width; written to a file or a pipe, every table is drawn at its full
    width (:data:`FILE_WIDTH`), so that no number is cut to ``1.137763e+…``."""
    from rich.console import Console

    con = Console(stderr=stderr, highlight=False)
    if not con.is_terminal:
        con.width = FILE_WIDTH
    return con


def report_error(exc: CriteraError) -> None:
    text = str(exc)
    if getattr(exc, "filename", None) is None:
        text = f"error: {text}"
    click.echo(text, err=True)


def handle_errors(fn):
    """Turn critera's own errors into a message on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import warnings

        import numpy as np

        try:
            # floating-point exceptions are part of interval arithmetic (inf, nan are
            # handled where they arise): no numpy RuntimeWarning ever reaches the user
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                # notes on the input (critera.errors.InputWarning): on stderr, each once,
                # FILE:LINE:COL: warning: …; they never change the exit code
                warnings.simplefilter("default", InputWarning)
                from critera.model.guards import NoLoadWarning

                warnings.simplefilter("error", NoLoadWarning)  # τ without a load: refused
                shown = warnings.showwarning

                def show(message, category, filename, lineno, file=None, line=None):
                    if isinstance(message, InputWarning):
                        click.echo(str(message), err=True)
                    else:  # pragma: no cover - another library's warning
                        shown(message, category, filename, lineno, file, line)

                warnings.showwarning = show
                return fn(*args, **kwargs)
        except CriteraError as exc:
            report_error(exc)
            sys.exit(getattr(exc, "exit_code", EXIT_BAD_INPUT))
        except InputWarning as exc:  # a warning the command line refuses (NoLoadWarning)
            report_error(exc.as_error() if hasattr(exc, "as_error") else exc)
            sys.exit(EXIT_BAD_INPUT)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            sys.exit(130)

    return wrapper


#: Each command's module in :mod:`critera.cli`, imported only when the command is run (or
#: its help, or the list of commands, is drawn): a run of ``critera solve`` imports none
#: of the other commands' modules (tests/cli/test_cold_start.py checks it).
COMMAND_MODULES = {
    "animate": "views", "check": "files", "eval": "files", "export": "exporting",
    "init": "files", "map": "maps", "place": "placing", "plugins": "files",
    "show": "views", "solve": "solving", "verify": "verifying",
}


class LazyGroup(click.Group):
    """A click group whose commands are defined by the modules of
    :data:`COMMAND_MODULES`, each imported the first time one of its commands is asked
    for (the module adds its commands to the group as it is imported)."""

    def list_commands(self, ctx):
        return sorted(set(self.commands) | set(COMMAND_MODULES))

    def get_command(self, ctx, cmd_name):
        if cmd_name not in self.commands and cmd_name in COMMAND_MODULES:
            importlib.import_module(f"critera.cli.{COMMAND_MODULES[cmd_name]}")
        return self.commands.get(cmd_name)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]},
             epilog="Start with: critera init myproject && critera solve myproject/problem.toml. "
                    "Shell completion (bash): eval \"$(_CRITERA_COMPLETE=bash_source critera)\" "
                    "(zsh_source, fish_source for zsh and fish; README).")
@click.version_option(__version__, "-V", "--version", prog_name="critera",
                      message="%(prog)s, version %(version)s\n" + bounding_line())
def main():
    """Certified planning of the free rotation φ of a hexapod machine tool.

    Exit codes: 0 success, 1 solved but infeasible or failed, 2 bad input.
    """
