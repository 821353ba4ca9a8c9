"""The command line: solve: its options parsed, the task run
(:func:`critera.tasks.solve.run_solve`: load, solve, post-solve, write) and what it
shows drawn (:class:`TerminalView`)."""

from __future__ import annotations

import sys
import time

import click

from critera.cli.common import handle_errors, main, make_console, report_error

#: critera.model.problem.SMOOTH_LAWS, written out: importing the model (sympy, numpy) only
#: to draw --help would make every start of the command line slow (`critera --version`);
#: tests/cli/test_cold_start.py checks that the two agree
SMOOTH_LAWS = ("slack", "taut", "minimax")


@main.command()
@click.argument("problem", type=click.Path())
@click.option("--accuracy", type=float, default=None, help="ε: the width of the certified bracket.")
@click.option("--det-min", type=float, default=None, help="Singularity threshold on |det M|.")
@click.option("--seed", type=int, default=None, help="Seed of the random candidate points.")
@click.option("--dt", type=float, default=None, help="Step of the φ law (trajectory problems).")
@click.option("--backend", default=None, help="Interval backend (a registered name).")
@click.option("-o", "--json", "json_out", type=click.Path(), default=None,
              help="(-o) Write the result as JSON (docs/formats.md, with a \"provenance\" "
                   "object: version, inputs and their sha256, robot, criterion, load, "
                   "units, conventions of docs/conventions.md); '-': standard output.")
@click.option("--csv", "csv_out", type=click.Path(), default=None,
              help="Write the steps as CSV, one row per step (trajectory problems); "
                   "'-': standard output.")
@click.option("--plot", "plot_out", type=click.Path(), default=None,
              help="Draw the criterion and φ along the path into OUT.png; for a pose, the "
                   "criterion against φ, the infeasible φ shaded, the certified answer marked.")
@click.option("--actuators", "actuators_out", type=click.Path(), default=None,
              help="Write the leg lengths at every step boundary to OUT.csv and their certified "
                   "range over every step to OUT_ranges.csv (trajectory problems; "
                   "lengths in the robot file's units, e.g. columns x_mm, rho1_mm).")
@click.option("--law", type=click.Choice(["optimal", "smooth"]), default=None,
              help="The φ law of --csv, --actuators, --plot and --gcode (trajectory "
                   "problems; default: smooth with --gcode, else optimal). A smooth law "
                   "that breaks a limit (law_slack, a turn not proved feasible, the rate or "
                   "acceleration limit) exits 1 and writes no program unless --allow-partial.")
@click.option("--criterion-max", type=float, default=None,
              help="A hard limit on the criterion, a constraint like the others: no "
                   "certified φ, law or turn exceeds it; a step where none can is failed "
                   "with that reason (overrides criterion_max of the problem file).")
@click.option("--law-slack", type=float, default=None,
              help="How far the smooth law's largest certified bound may exceed the optimal "
                   "law's, a fraction (default 0.05: 5 %; overrides law_slack).")
@click.option("--smooth-law", "smooth_law", type=click.Choice(SMOOTH_LAWS),
              default=None,
              help="How the smooth φ law is built (trajectory problems): slack (default: "
                   "the least φ motion whose largest certified bound is within --law-slack "
                   "of the optimal law's, every turn proved feasible, on a 2° grid of φ), "
                   "taut (the least φ variation within the certified ranges, held through "
                   "turns the machine cannot make) or minimax (every turn proved feasible, "
                   "the least certified maximum of the criterion; on the same grid). "
                   "Overrides [trajectory] smooth_law.")
@click.option("--phi-rate-max-deg", type=float, default=None,
              help="Largest rate of the smooth φ law, degrees per unit T (overrides "
                   "[trajectory] phi_rate_max_deg and, T in seconds, the robot file's "
                   "phi_rate_max_deg_s).")
@click.option("--phi-accel-max-deg-s2", type=float, default=None,
              help="Acceleration limit of the smooth φ law, degrees per second² (T in "
                   "seconds: [trajectory] time = \"feed\" or \"seconds\"); a law that breaks "
                   "it is refused for a program. Overrides [trajectory] phi_accel_max_deg_s2 "
                   "and the robot file's.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Run the chunks of a trajectory on a local Dask cluster of N processes.")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT",
              help="Run the chunks on an existing dask.distributed cluster.")
@click.option("--checkpoint", type=click.Path(), default=None,
              help="Append each certified chunk to this JSON-lines file as it finishes.")
@click.option("--resume", is_flag=True, help="Skip the chunks the --checkpoint file holds.")
@click.option("--max-boxes", type=click.IntRange(min=1), default=None,
              help="Stop (status partial) when a chunk's frontier exceeds this many boxes.")
@click.option("--time-limit", type=float, default=None,
              help="Stop (status partial) after this many seconds.")
@click.option("--chunk-steps", type=click.IntRange(min=1), default=None,
              help="Nominal steps per chunk (default 200).")
@click.option("--gcode", "gcode_out", type=click.Path(), default=None,
              help="Write a program for the controller along --law: a block at every CL "
                   "point and step boundary, blocks added until it follows the path within "
                   "--path-tolerance and --axis-tolerance-deg (trajectory problems; '-': "
                   "standard output). Refused (exit 1) unless every step is certified, or "
                   "--allow-partial.")
@click.option("--post", default="linuxcnc-genhexkins", show_default=True,
              help="The post-processor of --gcode (a registered name: linuxcnc-genhexkins, "
                   "legs, or a plugin's).")
@click.option("--allow-partial", is_flag=True,
              help="--gcode of a partial result: the uncertified spans are commented out, "
                   "each followed by M0.")
@click.option("--verify/--no-verify", "verify_gcode", default=None,
              help="--gcode: verify the program as the controller executes it (linear "
                   "interpolation between blocks), add blocks where a segment is not proved, "
                   "and write it only when every segment is proved (else exit 1; docs/verify.md). "
                   "The default wherever the post reads its dialect back (linuxcnc-genhexkins); "
                   "--no-verify writes the program unverified between blocks.")
@click.option("--path-tolerance", type=float, default=None,
              help="--gcode: the largest distance of the tool point from the CL path (or the "
                   "path's formulas) between blocks, in the robot's length unit; blocks are "
                   "added until it is proved [default: 0.005 mm, 0.0002 in].")
@click.option("--axis-tolerance-deg", type=float, default=None,
              help="--gcode: the largest angle of the tool axis from the path's between "
                   "blocks, degrees [default: 0.01].")
@click.option("--angles-as-written", is_flag=True,
              help="Solve a MAPLE path whose ψ or θ look like degrees (ψ beyond ±2π, θ "
                   "outside [0, π/2]) as written, in radians; without it the solve stops "
                   "at the assignment (exit 2).")
@click.option("--from", "from_pose", default=None, metavar='"X Y Z A B C"',
              help="--gcode: the machine's start pose (x y z in the robot's unit, roll pitch "
                   "yaw A B C in degrees; overrides the robot file's [machine] start): the "
                   "verified program begins with a certified approach from it (refused, exit "
                   "1, when none is found). Without a start pose the first move is preceded "
                   "by M0.")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no summary on the terminal.")
@handle_errors
def solve(problem, accuracy, det_min, seed, dt, backend, json_out, csv_out, plot_out,
          actuators_out, law, phi_rate_max_deg, workers, scheduler, checkpoint, resume,
          max_boxes, time_limit, chunk_steps, quiet, gcode_out=None, post="linuxcnc-genhexkins",
          allow_partial=False, phi_accel_max_deg_s2=None, verify_gcode=None, smooth_law=None,
          path_tolerance=None, axis_tolerance_deg=None, criterion_max=None,
          angles_as_written=False, law_slack=None, from_pose=None):
    """Solve a problem with certified bounds (exit 1 if infeasible or failed).

    On a terminal a progress bar shows the steps certified; the summary (and the
    comparison table) follows.  Outputs are written JSON first; one that cannot
    be written is reported with exit code 2 after the others are written.  No
    output may name an input of the run, another output, or a missing directory.
    Written to a file or a pipe, the tables are drawn at full width.

    Frames, the z-x-z Euler angles (R = Rz(ψ)·Rx(θ)·Rz(φ)), the sign of τ and the
    units: docs/conventions.md; file formats and outputs: docs/formats.md.
    """
    from critera.api import default_registry
    from critera.tasks.solve import SolveOptions, run_solve

    started = time.monotonic()  # --time-limit bounds the run, the program's verification too
    registry = default_registry()  # a plugin that fails to load: exit 2
    options = SolveOptions(
        accuracy=accuracy, det_min=det_min, seed=seed, dt=dt, backend=backend,
        json_out=json_out, csv_out=csv_out, plot_out=plot_out, actuators_out=actuators_out,
        law=law, phi_rate_max_deg=phi_rate_max_deg, workers=workers, scheduler=scheduler,
        checkpoint=checkpoint, resume=resume, max_boxes=max_boxes, time_limit=time_limit,
        chunk_steps=chunk_steps, quiet=quiet, gcode_out=gcode_out, post=post,
        allow_partial=allow_partial, phi_accel_max_deg_s2=phi_accel_max_deg_s2,
        verify_gcode=verify_gcode, smooth_law=smooth_law, path_tolerance=path_tolerance,
        axis_tolerance_deg=axis_tolerance_deg, criterion_max=criterion_max,
        angles_as_written=angles_as_written, law_slack=law_slack, from_pose=from_pose)
    sys.exit(run_solve(problem, options, TerminalView(quiet), registry, started))


class TerminalView:
    """What ``critera solve`` shows (:class:`critera.tasks.solve.SolveView`): a progress bar
    on stderr unless ``quiet``, the summary (and the comparison table), notes and errors
    on stderr."""

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def progress(self):
        from critera.report.progress import progress_callback, quiet_callback

        if self.quiet:  # no console (nor rich) unless a warning is to be printed
            return quiet_callback(lambda: make_console(stderr=True))
        return progress_callback(make_console(stderr=True))

    def summary(self, result, prob, law, ruled_out, to_stderr) -> None:
        from rich.text import Text

        from critera.model.tolerance import scale_words, tolerance_words
        from critera.report.summary import print_pose_result, print_trajectory_result

        con = make_console(stderr=to_stderr)
        if result.kind == "trajectory":
            print_trajectory_result(con, result, law)
        else:
            print_pose_result(con, result, ruled_out)
        con.print(Text(tolerance_words(prob.robot),
                       style="yellow" if not prob.robot.has_tolerances else ""))
        scale = result.tolerance_scale
        if scale is not None:
            con.print(Text(scale_words(scale, result.kind), style="yellow"))

    def note(self, text: str) -> None:
        click.echo(text, err=True)

    def error(self, exc) -> None:
        report_error(exc)
