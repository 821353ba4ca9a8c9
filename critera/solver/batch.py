"""Many poses at once: N partial poses solved as N problems of one branch-and-bound.

The poses become the knots ``T = 0, 1, …, N−1`` of a tabulated path, and pose ``i`` the
problem at the single time ``T = i``: every pose gets the certificate of a pose
problem (see :mod:`critera.solver.pose`), while the bounds of all poses are computed
in the same vectorised batches.  Chunks of :data:`BATCH_POSES` poses keep memory flat.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from critera.errors import CriteraError
from critera.intervals.fpstate import quiet, quietly
from critera.model.toolpath import COORDS, ToolPathTable
from critera.solver.bnb.closing import Status, batch_status, no_arcs_status, verdict
from critera.solver.bnb.problems import solve_problems
from critera.solver.dead_times import arcs_at
from critera.solver.feasible_set import feasible_measures
from critera.solver.initial import empty_arcs_reason
from critera.solver.limits import check_environment_or_raise
from critera.solver.pose import pose_answer
from critera.solver.reasons import pose_reason
from critera.solver.result import PoseAnswer

BATCH_POSES = 500  # poses per batch of the branch-and-bound
#: many poses: wider first ranges and a coarser point scan than for one pose (each
#: box of a batch has its own pose, so a box costs more than at a single pose)
BATCH_INITIAL_WIDTH = 0.025
BATCH_SCAN_GRID = 64


@dataclass
class BatchPose:
    """The certified answer at pose ``index`` of a batch (``pose``: x, y, z, ψ, θ in
    the robot's units and radians).  ``status`` is ``ok``, ``infeasible`` (no φ is
    feasible: proved) or ``partial`` (the bracket did not close, or nothing could be
    proved feasible: ``reason`` says why); ``answer`` holds the bracket and the
    certified φ-range with the guarantee of a pose problem."""

    index: int
    pose: tuple
    status: str
    answer: PoseAnswer | None
    reason: str | None
    #: with ``measure=True``: the certified bounds ``inner ≤ |feasible φ set| ≤ outer``
    #: (rad, :mod:`critera.solver.feasible_set`) and the name of the constraint that
    #: rules out the most φ (None: no φ is ruled out by a constraint)
    feasible_inner: float | None = None
    feasible_outer: float | None = None
    limiting: str | None = None
    #: the middle of the widest run of φ proved feasible (rad; None: none or not measured)
    feasible_centre: float | None = None
    #: with ``measure=True``: per constraint, the width of φ (rad) it is proved to rule out
    #: (each box counted for the first constraint proved violated on it; ``workspace``
    #: also counts the φ outside the workspace arcs), only those ruling out some φ
    ruled_out: dict | None = None

    @property
    def lower_bound(self):
        return None if self.answer is None else self.answer.lower_bound

    @property
    def upper_bound(self):
        return None if self.answer is None else self.answer.upper_bound

    @property
    def phi_range(self):
        return None if self.answer is None else self.answer.phi_range

    @property
    def phi(self):
        return None if self.answer is None else self.answer.phi

    @property
    def upper_bound_tolerances(self):
        """With tolerances: the criterion of every robot within them, at every pose within
        the tracking box of this pose, is at most this on ``phi_range``
        (:func:`critera.postsolve.tolerance_bounds.batch_bounds`); None: none given."""
        return None if self.answer is None else self.answer.upper_bound_tolerances

    def to_json(self) -> dict:
        out = {"index": self.index, "pose": dict(zip(COORDS, map(float, self.pose))),
               "status": self.status, "reason": self.reason}
        out.update(self.answer.to_json() if self.answer is not None else {
            "phi": None, "phi_range": None, "lower_bound": None, "upper_bound": None})
        if self.feasible_inner is not None:
            out.update(feasible_inner=self.feasible_inner, feasible_outer=self.feasible_outer,
                       limiting=self.limiting)
        return out


def check_poses(poses) -> np.ndarray:
    """The poses as a float array (N, 5) of finite numbers, or a :class:`CriteraError`."""
    arr = np.asarray(poses, dtype=float)
    if arr.ndim == 1 and arr.size == 5:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 5:
        raise CriteraError(f"poses must be an array of shape (N, 5) (x, y, z, psi, theta), "
                           f"not {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = map(int, np.argwhere(bad)[0])
        raise CriteraError(f"pose {i}: {COORDS[j]} is not a finite number ({arr[i, j]})")
    return arr


def batch_problem(problem, poses: np.ndarray):
    """The problem whose tabulated path visits ``poses`` at ``T = 0, 1, …``."""
    from critera.model.problem import Trajectory

    used = set(problem.criterion.symbol_names())
    for e in problem.wrench.exprs.values():
        used |= {s.name for s in getattr(e, "free_symbols", ())}
    if "T" in used:
        raise CriteraError("the criterion or the load depends on T: a batch of poses has no T "
                           "(solve such poses one at a time)")
    n = poses.shape[0]
    knots = poses if n >= 2 else np.vstack([poses, poses])
    table = ToolPathTable(np.arange(knots.shape[0], dtype=float),
                          *(knots[:, i].copy() for i in range(5)), source="poses",
                          info={"format": "poses"})
    tr = Trajectory({}, None, 0.0, float(knots.shape[0] - 1), 1.0, 1.0, table)
    return dataclasses.replace(problem, pose=None, trajectory=tr, compare=[])


def solve_poses(funcs, poses, accuracy: float, width_min: float | None = None,
                limits=None, progress=None, start: int = 0,
                stop: int | None = None, measure: bool = False,
                tolerance_bounds=None) -> list[BatchPose]:
    """Certify the poses ``start … stop − 1`` of ``poses`` ((N, 5): x, y, z, ψ, θ) for
    the functions ``funcs`` of :func:`batch_problem` (pose ``i`` is at ``T = i``); one
    :class:`BatchPose` each, in order.  ``progress(done, total)`` is called after each
    batch of poses.  ``measure``: also bound the measure of each pose's feasible φ set.
    ``tolerance_bounds(funcs, answers, T)``: with tolerances, each answer's
    ``upper_bound_tolerances`` (:func:`critera.postsolve.tolerance_bounds.batch_bounds`,
    given by the layer above; None: left None)."""
    check_environment_or_raise()
    poses = check_poses(poses)
    width_min = funcs.problem.width_min if width_min is None else width_min
    out: list[BatchPose] = []
    stop = poses.shape[0] if stop is None else stop
    for a in range(start, stop, BATCH_POSES):
        b = min(stop, a + BATCH_POSES)
        out += _solve_chunk(funcs, poses, a, b, accuracy, width_min, limits, measure,
                            tolerance_bounds)
        funcs.clear_time_cache()
        if progress is not None:
            progress(b - start, stop - start)
    return out


@quietly  # one errstate for the chunk, not one per interval operation
def _solve_chunk(funcs, poses, a, b, accuracy, width_min, limits, measure=False,
                 tolerance_bounds=None) -> list[BatchPose]:
    T = np.arange(a, b, dtype=float)
    res = arcs_at(funcs, T)
    ranges = [np.asarray(r.arcs, float).reshape(-1, 2) for r in res]
    outs, bounder = solve_problems(funcs, accuracy, width_min, T, T.copy(), ranges=ranges,
                                   dead=[()] * T.size, limits=limits, neighbours=False,
                                   with_extents=False, initial_width=BATCH_INITIAL_WIDTH,
                                   scan_grid=BATCH_SCAN_GRID)
    names = [c.name for c in bounder.constraints]
    values = _point_values(funcs, outs, T)
    fm = feasible_measures(bounder, T, ranges) if measure else None
    result = []
    for i, (o, r) in enumerate(zip(outs, ranges)):
        k = a + i
        if r.size == 0:
            result.append(BatchPose(k, tuple(poses[k]), no_arcs_status(), None,
                                    empty_arcs_reason(res[i], funcs.problem.robot)))
            continue
        v = verdict(o, accuracy)
        answer = pose_answer(funcs, o, names, v, value=values[i])
        reason = _reason(o, v, names, funcs, k, accuracy, width_min)
        result.append(BatchPose(k, tuple(poses[k]), batch_status(o), answer, reason))
    if tolerance_bounds is not None and funcs.geometry_box is not None:  # the chunk at once
        answers = [bp.answer for bp in result]
        for ans, u in zip(answers, tolerance_bounds(funcs, answers, T)):
            if ans is not None:
                ans.upper_bound_tolerances = u
    if fm is not None:
        for i, bp in enumerate(result):
            bp.feasible_inner, bp.feasible_outer = float(fm.inner[i]), float(fm.outer[i])
            bp.limiting = _limiting(names, fm.violated[i], fm.arcs[i])
            bp.ruled_out = _ruled_out(names, fm.violated[i], fm.arcs[i])
            c = float(fm.centre[i])
            bp.feasible_centre = c if math.isfinite(c) else None
    return result


def _limiting(names, violated, arcs) -> str | None:
    """The constraint that rules out the most φ at a pose (the φ outside the workspace
    arcs count for ``workspace``); None when none rules out any."""
    out = np.array(violated, float)
    if "workspace" in names:
        out[names.index("workspace")] += max(2.0 * math.pi - arcs, 0.0)
    elif 2.0 * math.pi - arcs > 0:
        return "workspace"
    return names[int(np.argmax(out))] if out.size and out.max() > 1e-12 else None


def _ruled_out(names, violated, arcs) -> dict:
    """``name -> width`` (rad) of the φ each constraint is proved to rule out at a pose
    (the φ outside the workspace arcs count for ``workspace``), widest first."""
    out = {n: float(w) for n, w in zip(names, violated)}
    out["workspace"] = out.get("workspace", 0.0) + max(2.0 * math.pi - float(arcs), 0.0)
    return dict(sorted(((n, w) for n, w in out.items() if w > 1e-12), key=lambda t: -t[1]))


def _point_values(funcs, outs, T) -> np.ndarray:
    """The point criterion at the middle of each pose's certified range (nan: none),
    in one vectorised evaluation (uncertified, as a pose's ``value``)."""
    mid = np.array([np.nan if o.best_range is None else 0.5 * sum(o.best_range) for o in outs])
    out = np.full(T.size, np.nan)
    has = np.flatnonzero(np.isfinite(mid))
    if has.size:
        with quiet():
            c = funcs.criterion_point(funcs.point_context(mid[has], T[has]))
        out[has] = np.broadcast_to(np.asarray(c, float), (has.size,))
    return out


def _reason(o, v, names, funcs, k, accuracy, width_min):
    """The pose reason, with the point evaluations at pose ``k`` (T = k)."""
    if o.status == Status.OK:
        return None
    return pose_reason(o, v, names, _AtTime(funcs, float(k)), accuracy, width_min)


class _AtTime:
    """``funcs`` with its point context pinned to one time (for the reasons' samples)."""

    def __init__(self, funcs, T: float):
        self._funcs, self._T = funcs, T
        self.problem = funcs.problem

    def point_context(self, phi, T=None):
        phi = np.atleast_1d(np.asarray(phi, float))
        return self._funcs.point_context(phi, np.full(phi.shape, self._T))

    def __getattr__(self, name):
        return getattr(self._funcs, name)


def solve_problem_poses(problem, poses, registry=None, *, accuracy: float | None = None,
                        backend: str | None = None, max_boxes: int | None = None,
                        time_limit: float | None = None, progress=None,
                        workers: int = 1, measure: bool = False,
                        tolerance_bounds=None) -> list[BatchPose]:
    """Certify the poses ``poses`` ((N, 5): x, y, z, ψ, θ, radians) with the robot,
    criterion, load, constraints and settings of the pose problem ``problem`` (its own
    ``[pose]`` is not used); one :class:`BatchPose` per pose, in order.  ``workers`` > 1
    shares the poses among that many forked processes (where the platform forks; else
    in process); each pose is certified however they are shared (its bracket may differ
    within ε, as the batches it is cut with differ).
    ``measure``: also the certified measures of each pose's feasible φ set.
    ``tolerance_bounds``: with tolerances, the function that gives each answer's
    ``upper_bound_tolerances`` (see :func:`solve_poses`; None: left None)."""
    from critera.evaluation import ProblemFunctions
    from critera.solver.limits import make_limits

    poses = check_poses(poses)
    problem = problem.with_overrides(accuracy=accuracy)
    funcs = ProblemFunctions(batch_problem(problem, poses), registry, backend=backend)
    limits = make_limits(max_boxes, time_limit)
    if workers > 1 and poses.shape[0] >= 2 * workers and _can_fork():
        return _solve_forked(funcs, poses, problem.accuracy, limits, int(workers), progress,
                             measure, tolerance_bounds)
    return solve_poses(funcs, poses, problem.accuracy, limits=limits, progress=progress,
                       measure=measure, tolerance_bounds=tolerance_bounds)


def _can_fork() -> bool:
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


_FORKED = {}  # what forked workers inherit: the functions, poses and settings


def _forked_part(bounds):
    a, b = bounds
    funcs, poses, accuracy, limits, measure, bounds_too = _FORKED["job"]
    return solve_poses(funcs, poses, accuracy, limits=limits, start=a, stop=b, measure=measure,
                       tolerance_bounds=bounds_too)


def _solve_forked(funcs, poses, accuracy, limits, workers, progress, measure=False,
                  tolerance_bounds=None):
    """The poses in ``workers`` contiguous parts on forked processes (results in order)."""
    import multiprocessing

    n = poses.shape[0]
    cuts = np.linspace(0, n, workers + 1).astype(int)
    parts = list(zip(cuts[:-1].tolist(), cuts[1:].tolist()))
    _FORKED["job"] = (funcs, poses, accuracy, limits, measure, tolerance_bounds)
    try:
        with multiprocessing.get_context("fork").Pool(workers) as pool:
            out = []
            for part in pool.imap(_forked_part, parts):
                out += part
                if progress is not None:
                    progress(len(out), n)
    finally:
        _FORKED.clear()
    return out
