"""``critera map``: certify every point of a grid of partial poses.

Each grid point is a partial pose solved as ``critera solve`` would solve the problem
with that ``[pose]`` (the batch solver, :func:`critera.postsolve.pipeline.solve_poses`), with the
measures of its feasible φ set (:mod:`critera.solver.feasible_set`).  Nothing between
the grid points is claimed, but what the certified cells say, and, with tolerances, each
point's ``upper_bound_tolerances``: a bound on the criterion over its whole cell
(:func:`map_bounds`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from critera.errors import CriteraError
from critera.mapping.grid import MapGrid
from critera.model.toolpath import COORDS

#: poses per Dask task (with --scheduler / --workers through Dask)
DASK_CHUNK = 500

CERTIFICATE = ("certified at each grid point: feasible / infeasible proved, criterion "
               "bracket [LB, UB], feasible-φ measure between inner and outer; between the "
               "points only what the certified cells say")
CELLS = ("a certified cell (cell = yes) is the box of poses around its grid point, half a "
         "grid step each way on every mapped axis: every pose in it is feasible at the one "
         "φ given (cell_phi_deg)")


@dataclass
class MapResult:
    """The certified answers at the grid points (``points[i]``: a
    :class:`~critera.solver.batch.BatchPose` with its feasible measures), in the order
    of :meth:`MapGrid.poses`."""

    problem: object
    grid: MapGrid
    points: list
    accuracy: float
    elapsed: float
    workers: int = 1
    stopped: str | None = None
    counts: dict = field(default_factory=dict)
    #: per point: the cell around it certified at ``cell_phi`` (True), not proved
    #: (False); None when cells were not certified (``cells_note`` says why)
    cells: np.ndarray | None = None
    cell_phi: np.ndarray | None = None
    cells_note: str | None = None
    #: with tolerances (:func:`map_bounds`), per point: the criterion of every robot
    #: within them, at every pose within the tracking box of every pose of the point's
    #: cell, is at most this on the point's certified φ-range (None: no finite bound, or
    #: no range); None without tolerances
    upper_bound_tolerances: list | None = None

    def feasible(self) -> np.ndarray:
        """Per point: 1 a φ-range proved feasible, −1 proved infeasible, 0 undecided."""
        out = np.zeros(len(self.points), np.int8)
        for i, p in enumerate(self.points):
            if p.status == "infeasible":
                out[i] = -1
            elif p.phi_range is not None or (p.feasible_inner or 0.0) > 0.0:
                out[i] = 1
        return out

    def column(self, name: str) -> np.ndarray:
        """A numeric column over the points (nan where there is none), radians as given."""
        def get(p):
            v = getattr(p, name)
            return np.nan if v is None else float(v)

        return np.array([get(p) for p in self.points], float)

    def rows(self) -> list[dict]:
        """One dict per point: the varied coordinates (option units), the full pose (the
        robot's units, degrees), the verdict and the certified numbers."""
        coords = self.grid.coordinates()
        feas = self.feasible()
        verdict = {1: "yes", -1: "no", 0: "undecided"}
        out = []
        for i, p in enumerate(self.points):
            r = {a.name: float(c[i]) for a, c in zip(self.grid.axes, coords)}
            pose = dict(zip(COORDS, map(float, p.pose)))
            r.update(x=pose["x"], y=pose["y"], z=pose["z"],
                     psi_deg=math.degrees(pose["psi"]), theta_deg=math.degrees(pose["theta"]))
            rng = p.phi_range
            r.update(status=p.status, feasible=verdict[int(feas[i])],
                     limiting=p.limiting if feas[i] == -1 or p.limiting else None,
                     lower_bound=p.lower_bound, upper_bound=p.upper_bound,
                     phi_deg=None if p.phi is None else math.degrees(p.phi),
                     phi_lo_deg=None if rng is None else math.degrees(rng[0]),
                     phi_hi_deg=None if rng is None else math.degrees(rng[1]),
                     feasible_inner_deg=_deg(p.feasible_inner),
                     feasible_outer_deg=_deg(p.feasible_outer),
                     cell=None if self.cells is None else ("yes" if self.cells[i] else "no"),
                     cell_phi_deg=None if self.cells is None or not self.cells[i]
                     else math.degrees(self.cell_phi[i]),
                     reason=p.reason)
            if self.upper_bound_tolerances is not None:
                r["upper_bound_tolerances"] = self.upper_bound_tolerances[i]
            out.append(r)
        return out

    def summary(self) -> dict:
        feas = self.feasible()
        st = [p.status for p in self.points]
        return {"points": len(self.points), "feasible": int((feas == 1).sum()),
                "infeasible": int((feas == -1).sum()), "undecided": int((feas == 0).sum()),
                "ok": st.count("ok"), "partial": st.count("partial"),
                "cells_certified": None if self.cells is None else int(self.cells.sum()),
                "elapsed_s": round(self.elapsed, 3), "workers": self.workers}

    def to_json(self) -> dict:
        return {"kind": "map", "certificate": CERTIFICATE, "accuracy": self.accuracy,
                "cells": CELLS if self.cells is not None else self.cells_note,
                "axes": [a.to_json() for a in self.grid.axes],
                "fixed": {c: self.grid.fixed[c] for c in COORDS},
                "summary": self.summary(), "stopped": self.stopped,
                "points": self.rows()}


def _deg(v):
    return None if v is None else math.degrees(v)


def pose_problem_at(problem, T: float):
    """The pose problem of the trajectory problem ``problem`` at the time ``T``: its
    ``[pose]`` is the path's pose at ``T`` (placement applied, evaluated in floating
    point: what is certified is the map around that pose, which the map's JSON lists
    under ``fixed``), its load the problem's with ``T`` set to ``T``; the robot,
    criterion, constraints and settings are the problem's.  ``[[compare]]`` laws that
    vary with T are dropped (a map has no law)."""
    import dataclasses

    import sympy

    from critera.evaluation import ProblemFunctions
    from critera.model.problem import PartialPose, Wrench, exact_rational

    tr = problem.trajectory
    if tr is None:
        raise CriteraError(f"{problem.path} is a pose problem: it has no T")
    T = float(T)
    if not (math.isfinite(T) and tr.T0 <= T <= tr.T1):
        raise CriteraError(f"T = {T:g} is outside the time range [{tr.T0:g}, {tr.T1:g}] of "
                           f"the trajectory of {problem.path}")
    point = ProblemFunctions(problem).partial_pose_point(T)
    pose = PartialPose(**{c: float(point[c][0]) for c in COORDS})
    if not all(math.isfinite(v) for v in pose.as_dict().values()):
        raise CriteraError(f"the path of {problem.path} is not a finite pose at T = {T:g}: "
                           f"{pose.as_dict()}")
    at = exact_rational(T)

    def at_T(e):
        e = sympy.sympify(e)
        return e.xreplace({s: at for s in e.free_symbols if s.name == "T"})

    wrench = Wrench({k: at_T(e) for k, e in problem.wrench.exprs.items()},
                    problem.wrench.filename)
    crit = problem.criterion
    if any(s.name == "T" for s in sympy.sympify(crit.expr).free_symbols):
        crit = dataclasses.replace(crit, expr=at_T(crit.expr))
    return dataclasses.replace(problem, pose=pose, trajectory=None, wrench=wrench,
                               criterion=crit,
                               compare=[c for c in problem.compare if c.is_constant])


def solve_map(problem, grid: MapGrid, accuracy: float | None = None, *, workers: int = 1,
              scheduler: str | None = None, progress=None, time_limit: float | None = None,
              backend: str | None = None, registry=None, cells: bool = True) -> MapResult:
    """Certify the grid's poses with the pose problem ``problem`` (its robot, criterion,
    load, constraints and settings).  ``workers`` forked processes, or with ``scheduler``
    (a Dask scheduler's address) the Dask cluster there; ``progress(done, total)`` as
    points are done.  Every point is certified however they are shared.  ``cells``:
    also certify the cell around each feasible point (:func:`certify_cells`).

    Ctrl-C (KeyboardInterrupt) or ``time_limit`` (seconds) stops the run between two
    batches of points: the points certified so far are kept, the others are answered
    ``partial`` with the reason "not solved", and ``stopped`` says why."""
    if problem.pose is None:
        raise CriteraError("critera map needs a pose problem (a [pose] table): the "
                           "coordinates not mapped are taken from it")
    eps = problem.accuracy if accuracy is None else float(accuracy)
    poses = grid.poses()
    t0 = time.perf_counter()
    run = _dask_points if scheduler else _local_points
    points, stopped = run(problem, poses, eps, workers, scheduler, progress, backend,
                          registry, time_limit)
    points = _fill(points, poses, stopped)
    res = MapResult(problem, grid, points, eps, 0.0, workers=int(workers or 1), stopped=stopped)
    funcs = None
    if cells or problem.robot.has_tolerances:
        from critera.evaluation import ProblemFunctions

        funcs = ProblemFunctions(problem, registry, backend=backend)
    if cells:
        certify_cells(res, backend=backend, registry=registry, funcs=funcs)
    if funcs is not None and funcs.geometry_box is not None:
        res.upper_bound_tolerances = map_bounds(res, funcs)
    res.elapsed = time.perf_counter() - t0
    return res


#: points per call of the batch solver between two checks of the time limit (× workers)
LOCAL_CHUNK = 1000


def _local_points(problem, poses, eps, workers, scheduler, progress, backend, registry,
                  time_limit):
    """The points solved here (forked ``workers``), in chunks; ``(points, stopped)``."""
    from critera.postsolve.pipeline import solve_poses

    n = poses.shape[0]
    chunk = LOCAL_CHUNK * max(1, int(workers or 1))
    out, stopped, t0 = [], None, time.perf_counter()
    try:
        for a in range(0, n, chunk):
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                stopped = f"the time limit of {time_limit:g} s was reached"
                break
            step = None if progress is None else (lambda d, t, a=a: progress(a + d, n))
            part = solve_poses(problem, poses[a:a + chunk], eps, backend=backend,
                               progress=step, workers=workers, registry=registry,
                               measure=True, tolerance_bounds=False)
            for p in part:
                p.index += a
            out += part
    except KeyboardInterrupt:
        stopped = "interrupted"
    return out, stopped


def _fill(points, poses, stopped) -> list:
    """All the grid's points in order: those not solved (the run stopped) answered
    ``partial``, nothing claimed."""
    from critera.solver.batch import BatchPose

    got = {p.index: p for p in points}
    why = f"not solved: the run stopped ({stopped})" if stopped else "not solved"
    return [got.get(i) or BatchPose(i, tuple(map(float, poses[i])), "partial", None, why)
            for i in range(poses.shape[0])]


def cell_boxes(grid: MapGrid) -> tuple[np.ndarray, np.ndarray]:
    """The cells of the grid's points, ``(lo, hi)`` (N, 5) in pose units: half a grid step
    each way on every mapped axis (none on an axis of one point)."""
    poses = grid.poses()
    half = np.zeros(5)
    for a in grid.axes:
        if a.values.size > 1:
            step = (a.values[-1] - a.values[0]) / (a.values.size - 1) * a.factor
            half[COORDS.index(a.coord)] = 0.5 * abs(step)
    return poses - half, poses + half


def certify_cells(res: MapResult, backend=None, registry=None, funcs=None) -> None:
    """Try each feasible point's cell at the middle of its widest certified-feasible
    φ-run; sets ``res.cells`` and ``res.cell_phi`` (or ``res.cells_note``).  ``funcs``:
    the problem's functions, if already built."""
    from critera.errors import CriteraError
    from critera.evaluation import ProblemFunctions
    from critera.solver.pose_boxes import certify_boxes

    if funcs is None:
        funcs = ProblemFunctions(res.problem, registry, backend=backend)
    phi = np.array([np.nan if p.feasible_centre is None else p.feasible_centre
                    for p in res.points])
    lo, hi = cell_boxes(res.grid)
    try:
        res.cells = certify_boxes(funcs, lo, hi, phi)
    except CriteraError as exc:
        res.cells_note = f"cells not certified: {exc}"
        return
    res.cell_phi = phi


def map_bounds(res: MapResult, funcs) -> list:
    """Per point of ``res``, its ``upper_bound_tolerances`` over its cell
    (:func:`critera.postsolve.tolerance_bounds.cell_bounds`; the cell of
    :func:`cell_boxes`, whether or not it is certified): every robot within the
    tolerances, at every pose within the tracking box of every pose of the cell, has its
    criterion at most that on the point's certified φ-range.  None where there is no
    range or no finite bound, and for every point where the load depends on the pose
    (boxes of poses need a constant load)."""
    from critera.postsolve.tolerance_bounds import cell_bounds

    lo, hi = cell_boxes(res.grid)
    try:
        return cell_bounds(funcs, lo, hi, [p.answer for p in res.points])
    except CriteraError:
        return [None] * len(res.points)


def _dask_part(problem, poses, eps, backend, offset):
    """One Dask task: the poses of a chunk (indices from ``offset``)."""
    from critera.postsolve.pipeline import solve_poses

    out = solve_poses(problem, poses, eps, backend=backend, measure=True,
                      tolerance_bounds=False)
    for p in out:
        p.index += offset
    return out


def _dask_points(problem, poses, eps, workers, scheduler, progress, backend, registry,
                 time_limit):
    """The points solved on the Dask cluster at ``scheduler``; ``(points, stopped)``."""
    from critera.solver.cluster import dask_client

    n = poses.shape[0]
    got, done, stopped, t0 = [], 0, None, time.perf_counter()
    with dask_client(workers, scheduler) as client:
        from distributed import as_completed

        futs = [client.submit(_dask_part, problem, poses[a:a + DASK_CHUNK], eps, backend, a,
                              pure=False)
                for a in range(0, n, DASK_CHUNK)]
        try:
            for fut in as_completed(futs):
                part = fut.result()
                got += part
                done += len(part)
                if progress is not None:
                    progress(done, n)
                if time_limit is not None and time.perf_counter() - t0 > time_limit \
                        and done < n:
                    stopped = f"the time limit of {time_limit:g} s was reached"
                    break
        except KeyboardInterrupt:
            stopped = "interrupted"
        if stopped:
            client.cancel(futs)
    return got, stopped
