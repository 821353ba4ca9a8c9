"""The task of ``critera solve``: its options checked once, the problem loaded, solved and
post-solved (:mod:`critera.postsolve.pipeline`), the outputs and the program written.

:func:`run_solve` takes the options as parsed (:class:`SolveOptions`) and a *view* (the
command line's; see :class:`SolveView`) that draws the progress, the summary and the
notes; it returns the exit code: 0 success, 1 solved but infeasible or failed (or a
program refused), 2 bad input (an output that could not be written).  Bad options and
files raise :class:`~critera.errors.InputError` before any work.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Protocol

from critera.postsolve.pipeline import (
    check_smooth_method,
    solve_checked,
    solve_poses,
    solve_problem,
)
from critera.tasks.options import EXIT_BAD_INPUT, option_error
from critera.tasks.solve_checks import check_options, check_tolerances, check_trajectory_only
from critera.tasks.solve_outputs import law_refusal, write_gcode, write_outputs

__all__ = ["SolveOptions", "SolveView", "run_solve", "solve_poses", "solve_problem"]


@dataclass
class SolveOptions:
    """The options of ``critera solve`` as the command line parsed them (None: not given;
    angles in degrees, as typed)."""

    accuracy: float | None = None
    det_min: float | None = None
    seed: int | None = None
    dt: float | None = None
    backend: str | None = None
    json_out: str | None = None
    csv_out: str | None = None
    plot_out: str | None = None
    actuators_out: str | None = None
    law: str | None = None
    phi_rate_max_deg: float | None = None
    workers: int | None = None
    scheduler: str | None = None
    checkpoint: str | None = None
    resume: bool = False
    max_boxes: int | None = None
    time_limit: float | None = None
    chunk_steps: int | None = None
    quiet: bool = False
    gcode_out: str | None = None
    post: str = "linuxcnc-genhexkins"
    allow_partial: bool = False
    phi_accel_max_deg_s2: float | None = None
    verify_gcode: bool | None = None
    smooth_law: str | None = None
    path_tolerance: float | None = None
    axis_tolerance_deg: float | None = None
    criterion_max: float | None = None
    angles_as_written: bool = False
    law_slack: float | None = None
    from_pose: str | None = None


class SolveView(Protocol):
    """What the task shows, drawn by the command line."""

    def progress(self):
        """A context manager giving the solver's progress callback (or None)."""

    def summary(self, result, problem, law: str, ruled_out, to_stderr: bool) -> None:
        """The result's summary (``ruled_out``: a pose's φ each constraint rules out)."""

    def note(self, text: str) -> None:
        """A line on standard error."""

    def error(self, exc) -> None:
        """An error (an output not written), on standard error."""


def run_solve(problem: str, o: SolveOptions, view: SolveView, registry,
              started: float | None = None) -> int:
    """``critera solve PROBLEM`` with the options ``o`` and the plugins of ``registry``
    (the default one: the command line's): check, load, solve, post-solve, write; returns
    the exit code (see the module).  ``started`` (:func:`time.monotonic`; default: now):
    when the run began, the start of ``--time-limit``, which bounds the program's
    verification too."""
    from critera.model.machine import start_pose

    started = time.monotonic() if started is None else started
    check_tolerances(o.gcode_out, o.path_tolerance, o.axis_tolerance_deg)
    targets, verify_gcode = check_options(registry, o, view)
    prob, reads = _load(problem, o, registry, targets)
    start = start_pose(prob.robot, o.from_pose) if o.gcode_out else None
    law = o.law or ("smooth" if o.gcode_out else "optimal")
    smooth_method = check_smooth_method(prob, o.smooth_law, "--smooth-law")
    # every override checked (with the messages of the file's settings) before solving
    prob = prob.with_overrides(accuracy=o.accuracy, det_min=o.det_min, seed=o.seed, dt=o.dt,
                               criterion_max=o.criterion_max, law_slack=o.law_slack)
    rate = None if o.phi_rate_max_deg is None else math.radians(o.phi_rate_max_deg)
    accel = None if o.phi_accel_max_deg_s2 is None else math.radians(o.phi_accel_max_deg_s2)
    if accel is not None and not (prob.trajectory is not None and prob.trajectory.in_seconds):
        raise option_error("--phi-accel-max-deg-s2", "needs T in seconds: set [trajectory] "
                                                     'time = "feed" or "seconds" in the problem file')
    with stoppable(), view.progress() as progress:
        result = solve_checked(prob, o.backend, progress, rate, workers=o.workers,
                               scheduler=o.scheduler, checkpoint=o.checkpoint,
                               resume=o.resume, max_boxes=o.max_boxes,
                               time_limit=o.time_limit, chunk_steps=o.chunk_steps,
                               phi_accel_max=accel, smooth_method=smooth_method)
    _tolerance_scale(prob, result, o.backend)
    errors, written = write_outputs(result, prob, o, law, reads)
    if not o.quiet:
        from critera.report.writers import STDOUT

        ruled_out = _ruled_out(prob, o.backend) if result.kind == "pose" else None
        # with an output on standard output the summary goes to stderr
        view.summary(result, prob, law, ruled_out,
                     STDOUT in (o.json_out, o.csv_out, o.gcode_out))
    refused = law_refusal(result, law, o, view)
    if o.gcode_out and (o.allow_partial or not refused):
        more, not_written = _program(result, prob, o, law, verify_gcode, started, start, view)
        errors += more
        refused = refused or not_written
    for exc in errors:
        view.error(exc)
    if result.stopped:
        view.note(f"stopped: {result.stopped}; the steps certified so far are kept"
                  + (f" ({', '.join(written)} written, status partial)" if written else
                     " (status partial)"))
    return EXIT_BAD_INPUT if errors else 1 if refused else result.exit_code


def _load(problem, o: SolveOptions, registry, targets):
    """``(problem, reads)``: the problem file loaded (recording the files it reads; MAPLE
    angles that look like degrees refused unless ``--angles-as-written``), then the
    checks that need it: no output over an input or another output, the options of
    trajectory problems, ``--from``."""
    from critera.model.guards import degrees_refused
    from critera.model.problem_files import load_problem
    from critera.model.tomlsource import recording_reads
    from critera.tasks.options import check_distinct, check_not_inputs

    with recording_reads() as reads, degrees_refused(not o.angles_as_written):
        prob = load_problem(problem, registry)
    check_distinct(targets)
    check_not_inputs(targets, reads)
    check_trajectory_only(prob, problem, (
        ("--csv", o.csv_out), ("--actuators", o.actuators_out), ("--gcode", o.gcode_out),
        ("--law", o.law), ("--smooth-law", o.smooth_law), ("--law-slack", o.law_slack),
        ("--phi-rate-max-deg", o.phi_rate_max_deg),
        ("--workers", o.workers), ("--scheduler", o.scheduler), ("--checkpoint", o.checkpoint),
        ("--chunk-steps", o.chunk_steps)))
    if o.from_pose is not None and o.gcode_out is None:
        raise option_error("--from", "is the start pose of the program of --gcode OUT; "
                                     "give --gcode")
    return prob, reads


def _program(result, prob, o: SolveOptions, law, verify_gcode, started, start, view):
    """The program of ``--gcode`` (:func:`critera.tasks.solve_outputs.write_gcode`) with its
    tolerances (the options', else the problem's ``[trajectory] path_tolerance``, else the
    defaults) and the deadline of ``--time-limit``."""
    from critera.postsolve.path_follow import default_tolerance

    path_tolerance = o.path_tolerance
    if path_tolerance is None:  # the problem's [trajectory] path_tolerance, if given
        path_tolerance = prob.trajectory.path_tolerance
    tolerance = default_tolerance(prob.robot.units, path_tolerance, o.axis_tolerance_deg)
    deadline = None if o.time_limit is None else started + o.time_limit
    return write_gcode(o.gcode_out, result, prob, o.post, law, o.allow_partial, o.backend,
                       verify_gcode, o.quiet, view, tolerance, deadline, start)


def _tolerance_scale(prob, result, backend) -> None:
    """A pose, or some steps of a trajectory, refused under the tolerances but certified
    for the nominal robot: the largest scale of the tolerance box that still certifies it
    (every step of a trajectory), by bisection (a few solves of the pose, or of the refused
    T-ranges alone), kept on the result as ``tolerance_scale`` for the outputs."""
    if result.status == "ok" or not prob.robot.has_tolerances:
        return
    from critera.model.tolerance import largest_scale, largest_trajectory_scale

    if result.kind == "pose":
        found = largest_scale(prob, lambda q: solve_problem(q, backend=backend))
    elif result.stopped is not None:  # a run stopped early: its steps are not all tried
        return
    else:
        found = largest_trajectory_scale(
            prob, result.steps, lambda q: solve_problem(q, backend=backend).status == "ok")
    if found is not None:
        result.tolerance_scale = found


def _ruled_out(prob, backend) -> dict | None:
    """For a robot with legs as bodies ([legs]): the φ each constraint is proved to rule
    out at the pose (a second, measuring solve of the one pose), so that a φ-range cut by
    leg_interference or keepout says so; None otherwise."""
    if prob.robot.legs is None or prob.pose is None:
        return None
    p = prob.pose
    (bp,) = solve_poses(prob, [[p.x, p.y, p.z, p.psi, p.theta]], backend=backend, measure=True,
                        tolerance_bounds=False)
    return bp.ruled_out


class stoppable:
    """SIGTERM stops the work like Ctrl-C (:class:`KeyboardInterrupt`): what is certified
    is kept and written (status partial); the previous handler is restored however the
    work ends."""

    def __enter__(self):
        import signal

        self.previous = signal.signal(signal.SIGTERM, _sigterm)
        return self

    def __exit__(self, *exc):
        import signal

        signal.signal(signal.SIGTERM, self.previous)
        return False


def _sigterm(signum, frame):
    raise KeyboardInterrupt
