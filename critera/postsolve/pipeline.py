"""The certified solve of a problem and its post-solve: the one
:class:`~critera.solver.result.Result` that ``critera solve``, the API
(:func:`critera.api.solve`) and the placement search share.

:func:`solve_problem` applies and checks the overrides, then :func:`solve_checked` runs
the solver (:mod:`critera.solver.pose`, :mod:`critera.solver.trajectory`) and, for a
trajectory, the post-solve (:func:`post_solve`: φ on its continuous branch, the
comparison laws, the smooth law, its turns and where it breaks a limit).  A caller that
has checked the options itself (the solve task, :mod:`critera.tasks.solve`) calls
:func:`solve_checked` and nothing is checked twice.
"""

from __future__ import annotations

from critera.errors import InputError
from critera.evaluation import ProblemFunctions
from critera.model.problem import problem_registry

__all__ = ["check_smooth_method", "criterion_text", "phi_limits", "post_solve",
           "solve_checked", "solve_poses", "solve_problem"]


def criterion_text(source: str) -> str:
    """The criteria file's text without comments, on one line (for reports)."""
    lines = [line.split("#", 1)[0].strip() for line in source.splitlines()]
    return " ".join(line for line in lines if line)



def solve_problem(problem, accuracy: float | None = None, det_min: float | None = None,
                  seed: int | None = None, backend: str | None = None, progress=None,
                  phi_rate_max: float | None = None, *, workers: int | None = None,
                  scheduler: str | None = None, checkpoint: str | None = None, resume: bool = False,
                  max_boxes: int | None = None, time_limit: float | None = None,
                  chunk_steps: int | None = None, phi_accel_max: float | None = None,
                  registry=None, smooth_method: str | None = None,
                  criterion_max: float | None = None, law_slack: float | None = None):
    """Solve a pose or a trajectory problem and post-solve it (laws, comparisons, checks);
    return a :class:`critera.solver.result.Result`.  The public form, whose docstring says
    what each option does and what the result holds, is :func:`critera.api.solve`; the
    overrides are checked here, once.
    """
    problem = problem.with_overrides(accuracy=accuracy, det_min=det_min, seed=seed,
                                     criterion_max=criterion_max, law_slack=law_slack)
    smooth_method = check_smooth_method(problem, smooth_method)
    return solve_checked(problem, backend, progress, phi_rate_max, workers=workers,
                         scheduler=scheduler, checkpoint=checkpoint, resume=resume,
                         max_boxes=max_boxes, time_limit=time_limit, chunk_steps=chunk_steps,
                         phi_accel_max=phi_accel_max, registry=registry,
                         smooth_method=smooth_method)


def solve_checked(problem, backend: str | None = None, progress=None,
                  phi_rate_max: float | None = None, *, workers: int | None = None,
                  scheduler: str | None = None, checkpoint: str | None = None,
                  resume: bool = False, max_boxes: int | None = None,
                  time_limit: float | None = None, chunk_steps: int | None = None,
                  phi_accel_max: float | None = None, registry=None,
                  smooth_method: str = "taut"):
    """:func:`solve_problem` of a problem whose overrides are applied and checked, with
    the smooth-law method checked (:func:`check_smooth_method`)."""
    import time

    t0 = time.perf_counter()
    funcs = ProblemFunctions(problem, problem_registry(problem, registry), backend=backend)
    from critera.solver.inputs import check_path

    check_path(funcs)  # a pose or path floating point cannot follow: an input error
    common = dict(criterion=criterion_text(problem.criterion.text), accuracy=problem.accuracy,
                  det_min=problem.det_min, det_rel_min=problem.det_rel_min,
                  seed=problem.seed, backend=funcs.backend.name)
    if problem.kind == "trajectory":
        return _solve_trajectory(funcs, t0, common, progress=progress, phi_rate_max=phi_rate_max,
                                 phi_accel_max=phi_accel_max, smooth_method=smooth_method,
                                 workers=workers, scheduler=scheduler, chunk_steps=chunk_steps,
                                 checkpoint=checkpoint, resume=resume, max_boxes=max_boxes,
                                 time_limit=time_limit)
    return _solve_pose(funcs, t0, common, progress=progress, max_boxes=max_boxes,
                       time_limit=time_limit)


def _solve_trajectory(funcs, t0, common, *, progress, phi_rate_max, phi_accel_max,
                      smooth_method, workers, scheduler, chunk_steps, checkpoint, resume,
                      max_boxes, time_limit):
    """:func:`solve` of a trajectory problem (``funcs``, started at ``t0``; ``common``: the
    fields every result carries): its chunks solved (on Dask with ``workers`` /
    ``scheduler``), then its laws (:func:`post_solve`)."""
    import time

    from critera.solver.chunks import CHUNK_STEPS
    from critera.solver.result import Result
    from critera.solver.trajectory import solve_trajectory

    problem = funcs.problem
    options = dict(chunk_steps=chunk_steps or CHUNK_STEPS, checkpoint=checkpoint,
                   resume=resume, max_boxes=max_boxes, time_limit=time_limit)
    from critera.solver.cluster import dask_client

    with dask_client(workers, scheduler) as client:
        run = solve_trajectory(funcs, problem.accuracy, problem.seed, progress=progress,
                               client=client, **options)
    status, reason, stop = run.status, run.reason, run.stop
    steps, comparisons, samples, smooth, turns = post_solve(funcs, run.steps, phi_rate_max,
                                                            phi_accel_max, smooth_method)
    if funcs.geometry_box is not None:  # the criterion over the tolerance box, per step
        import dataclasses

        from critera.postsolve.tolerance_bounds import step_bounds

        steps = [dataclasses.replace(s, upper_bound_tolerances=u)
                 for s, u in zip(steps, step_bounds(funcs, run.steps))]
    from critera.postsolve.law_checks import law_failures

    failures = law_failures(steps, smooth, turns["smooth"], problem.law_slack)
    return Result(kind="trajectory", status=status, elapsed_s=time.perf_counter() - t0,
                  steps=steps, comparisons=comparisons, samples=samples, reason=reason,
                  smooth=smooth, stopped=None if stop is None else stop.reason,
                  interrupted=bool(stop and stop.signal), turns=turns,
                  law_failures=failures, **common)


def _solve_pose(funcs, t0, common, *, progress, max_boxes, time_limit):
    """:func:`solve` of a pose problem (``funcs``, started at ``t0``; ``common``: the fields
    every result carries): a limit reached before anything is proved gives status
    ``partial`` and no bound."""
    import time

    from critera.postsolve.comparison_laws import compare_pose
    from critera.solver.limits import LimitReached, make_limits
    from critera.solver.pose import solve_pose
    from critera.solver.result import Result

    problem = funcs.problem
    try:
        status, answer, reason = solve_pose(funcs, problem.accuracy, problem.seed,
                                            progress=progress,
                                            limits=make_limits(max_boxes, time_limit))
    except LimitReached as exc:  # nothing proved: say so, no bound
        return Result(kind="pose", status="partial", elapsed_s=time.perf_counter() - t0,
                      pose=None, comparisons=[], reason=f"{exc}: nothing certified",
                      stopped=str(exc), **common)
    comparisons = compare_pose(funcs, answer) if answer is not None and answer.phi is not None else []
    if funcs.geometry_box is not None and answer is not None:  # the criterion over the box
        from critera.postsolve.tolerance_bounds import pose_bound

        answer.upper_bound_tolerances = pose_bound(funcs, answer)
    return Result(
        kind="pose",
        status="ok" if status == "ok" else ("infeasible" if status == "infeasible" else "partial"),
        elapsed_s=time.perf_counter() - t0,
        pose=answer,
        comparisons=comparisons,
        reason=reason,
        **common,
    )


def check_smooth_method(problem, method: str | None, option: str | None = None) -> str:
    """The smooth-law method to build (``method``, else the problem's own); a method that
    does not apply is refused before any work (``option``: the command-line option that
    gave ``method``, named in the refusal of minimax)."""
    from critera.model.problem import SMOOTH_LAWS, periodic_in_phi

    if method is None:
        if problem.trajectory is None:
            return "taut"
        if problem.trajectory.smooth_law is not None:
            return problem.trajectory.smooth_law
        # the default: the slack law, on its grid of φ modulo 2π where the problem allows
        periodic = periodic_in_phi(problem.criterion, problem.wrench)
        return "slack" if periodic else "taut"
    if method not in SMOOTH_LAWS:
        raise InputError(f"smooth law method '{method}': expected one of "
                         f"{', '.join(SMOOTH_LAWS)}", "<command line>")
    if method in ("minimax", "slack") and problem.kind == "trajectory" \
            and not periodic_in_phi(problem.criterion, problem.wrench):
        if method == "minimax" and option is not None:
            raise InputError(f"{option}: minimax needs a problem 2π-periodic in φ: the "
                             "criterion or the load uses phi itself", "<command line>")
        raise InputError(f"the {method} smooth law needs a problem 2π-periodic in φ: the "
                         "criterion or the load uses phi itself", "<command line>")
    return method


def post_solve(funcs, steps, phi_rate_max, phi_accel_max, smooth_method="slack"):
    """After a trajectory's solve: its steps on the continuous branch of φ, the sampled
    comparison laws, the smooth law (built by ``smooth_method``, under the rate and
    acceleration limits of :func:`phi_limits`) and both laws' turns at the step
    boundaries."""
    from critera.postsolve.comparison_laws import compare_trajectory
    from critera.postsolve.hold import hold_through_turns
    from critera.postsolve.smooth_law import is_periodic, sample_law, smooth_law
    from critera.postsolve.turns import law_turns
    from critera.postsolve.unwrap import lift_steps
    from critera.solver.bounding import Bounder
    from critera.solver.chunks import trim_malloc

    problem = funcs.problem
    # φ on its continuous branch for everything below and every output (the solver,
    # the chunks and the checkpoint keep the certified representative in [-π, π])
    steps = lift_steps(steps)
    comparisons, samples = compare_trajectory(funcs, steps)
    trim_malloc()  # after each phase: the resident size stays what is live, plus one phase
    tr = problem.trajectory
    rate, accel = phi_limits(problem, phi_rate_max, phi_accel_max)
    smooth = smooth_law(steps, rate, accuracy=problem.accuracy, periodic=is_periodic(problem),
                        accel_max=accel, time_unit="s" if tr.in_seconds else None)
    bounder = Bounder(funcs)  # can the platform turn at each step boundary?
    if smooth_method == "minimax":
        from critera.postsolve.minimax_law import minimax_law

        smooth = minimax_law(funcs, bounder, steps, smooth)
    elif smooth_method == "slack":
        from critera.postsolve.slack_law import slack_law

        smooth = slack_law(funcs, bounder, steps, smooth, problem.law_slack)
    else:
        smooth, _ = hold_through_turns(bounder, steps, smooth)
    trim_malloc()
    samples.smooth = sample_law(funcs, samples, smooth.phi, "smooth law")
    turns = {"optimal": law_turns(bounder, steps, [s.phi for s in steps]),
             "smooth": law_turns(bounder, steps, [s.phi for s in smooth.steps])}
    trim_malloc()
    return steps, comparisons, samples, smooth, turns


def phi_limits(problem, phi_rate_max=None, phi_accel_max=None):
    """``(rate, accel)``: the limits of the smooth law (radians per unit T, per unit T²;
    None: none).  Each is the override given, else the problem file's, else — when T is
    time in seconds — the robot file's (the machine's ``phi_rate_max_deg_s``,
    ``phi_accel_max_deg_s2``)."""
    tr = problem.trajectory
    rate = phi_rate_max if phi_rate_max is not None else tr.phi_rate_max
    accel = phi_accel_max if phi_accel_max is not None else tr.phi_accel_max
    if tr.in_seconds:
        rate = rate if rate is not None else problem.robot.phi_rate_max
        accel = accel if accel is not None else problem.robot.phi_accel_max
    return rate, accel


def solve_poses(problem, poses, accuracy: float | None = None, *, backend: str | None = None,
                max_boxes: int | None = None, time_limit: float | None = None,
                progress=None, workers: int = 1, registry=None,
                measure: bool = False, tolerance_bounds: bool = True):
    """Certify many partial poses at once with the robot, criterion, load and settings of
    the pose problem ``problem``: ``poses`` is an array (N, 5) of x, y, z (the robot's
    units), ψ, θ (radians).  Returns one :class:`critera.solver.batch.BatchPose` per pose,
    in order, each with the certificate of a pose problem (``status`` ``ok`` /
    ``infeasible`` / ``partial``, ``lower_bound``, ``upper_bound``, ``phi_range``,
    ``reason``), computed in shared vectorised batches.  ``workers`` > 1 shares the
    poses among forked processes.  ``progress(done, total)`` after each batch.
    ``measure``: each answer also bounds the measure of its pose's feasible φ set
    (``feasible_inner ≤ |set| ≤ feasible_outer``, rad) and names the constraint that
    rules out the most φ (``limiting``).  With ``[tolerance]`` or ``[tracking]``, each
    answer with a certified φ-range also gets ``upper_bound_tolerances``: the criterion
    of every robot within the tolerances, at every pose within the tracking box of its
    pose, is at most that on its φ-range (``tolerance_bounds=False``: left None)."""
    from critera.postsolve.tolerance_bounds import batch_bounds
    from critera.solver.batch import solve_problem_poses

    return solve_problem_poses(problem, poses, problem_registry(problem, registry),
                               accuracy=accuracy, backend=backend, max_boxes=max_boxes,
                               time_limit=time_limit, progress=progress, workers=workers,
                               measure=measure,
                               tolerance_bounds=batch_bounds if tolerance_bounds else None)
