"""The ``critera`` command line (click).  With :mod:`critera.report` the only code
that imports rich.  Errors go to stderr; bad input exits with code 2, never with
a traceback."""

from __future__ import annotations

import functools
import math
import sys

import click

from critera import __version__
from critera.errors import CriteraError


def _console(stderr: bool = False):
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


def handle_errors(fn):
    """Turn critera's own errors into a message on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except CriteraError as exc:
            click.echo(f"error: {exc}" if not _is_located(exc) else str(exc), err=True)
            sys.exit(getattr(exc, "exit_code", 2))

    return wrapper


def _is_located(exc) -> bool:
    return getattr(exc, "filename", None) is not None


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="critera")
def main():
    """Certified planning of the free rotation φ of a hexapod machine tool."""


@main.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@handle_errors
def check(files):
    """Parse and validate criteria, MAPLE, robot and problem files."""
    from critera.api import check_file
    from critera.report.tables import print_check

    con = _console()
    failed = False
    for path in files:
        try:
            summary = check_file(path)
        except CriteraError as exc:
            failed = True
            click.echo(str(exc), err=True)
            continue
        print_check(con, path, summary)
    if failed:
        sys.exit(2)


@main.command("eval")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--phi-deg", type=float, required=True, help="The rotation φ, in degrees.")
@click.option("--T", "T", type=float, default=None, help="Time on the trajectory (trajectory problems).")
@click.option("--det-min", type=float, default=None, help="Override the singularity threshold.")
@handle_errors
def eval_(problem, phi_deg, T, det_min):
    """Point evaluation at one φ: leg lengths, det M, τ, criterion, constraints."""
    from critera.api import evaluate, load_problem
    from critera.report.tables import print_evaluation

    prob = load_problem(problem)
    if det_min is not None:
        prob = prob.with_overrides(det_min=det_min)
    if not math.isfinite(phi_deg):
        raise CriteraError("--phi-deg must be a finite number")
    result = evaluate(prob, math.radians(phi_deg), T)
    print_evaluation(_console(), prob, result)


@main.command()
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--accuracy", type=float, default=None, help="ε: the width of the certified bracket.")
@click.option("--det-min", type=float, default=None, help="Singularity threshold on |det M|.")
@click.option("--seed", type=int, default=None, help="Seed of the random candidate points.")
@click.option("--backend", default=None, help="Interval backend (a registered name).")
@click.option("--json", "json_out", type=click.Path(dir_okay=False), default=None,
              help="Write the result as JSON (SPEC §5).")
@click.option("--quiet", is_flag=True, help="No summary on the terminal.")
@handle_errors
def solve(problem, accuracy, det_min, seed, backend, json_out, quiet):
    """Solve a pose problem with certified bounds."""
    from critera.api import load_problem
    from critera.api import solve as api_solve
    from critera.report.summary import print_pose_result
    from critera.report.writers import write_json

    for name, value in (("--accuracy", accuracy), ("--det-min", det_min)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CriteraError(f"{name} must be a positive number, got {value:g}")
    prob = load_problem(problem)
    result = api_solve(prob, accuracy=accuracy, det_min=det_min, seed=seed, backend=backend)
    if json_out:
        write_json(json_out, result.to_json())
    if not quiet:
        print_pose_result(_console(), result)
    sys.exit(result.exit_code)


@main.command()
@handle_errors
def plugins():
    """Installed plugins, their versions and the hooks they implement."""
    from critera.plugin.manager import load_plugins
    from critera.report.tables import print_plugins

    print_plugins(_console(), load_plugins())


if __name__ == "__main__":  # pragma: no cover
    main()
