"""The certified pose solver (the pose problem of docs/solver.md).

A pose is one problem of the batch branch-and-bound (:mod:`critera.solver.bnb`) at
a single time; its first ranges are the workspace arcs.  What the answer promises
(when ``status == "ok"``): every φ of ``phi_range`` is proved feasible and
``C(φ) ≤ upper_bound`` there; ``lower_bound ≤ C(φ)`` for every feasible φ, the
dropped undecided slivers included; and ``upper_bound − lower_bound ≤ accuracy``.
When the bracket closes only outside the slivers the status is ``not_closed``:
values below the bound may hide there.
"""

from __future__ import annotations

import math
import time

import numpy as np

from critera.intervals.fpstate import quiet, quietly
from critera.solver.bnb.closing import Verdict, no_arcs_status, verdict
from critera.solver.bnb.problems import solve_problems
from critera.solver.bounding import CellBounder
from critera.solver.events import PoseProgress
from critera.solver.initial import workspace_ranges
from critera.solver.limits import check_environment_or_raise
from critera.solver.reasons import pose_reason
from critera.solver.result import PoseAnswer


@quietly
def solve_pose(funcs, accuracy: float, seed: int = 0, width_min: float | None = None,
               progress=None, limits=None) -> tuple[str, PoseAnswer | None, str | None]:
    """Solve the pose problem of ``funcs.problem``; return (status, answer, reason).

    ``status`` is ``"ok"``, ``"infeasible"`` (no φ proved feasible; ``reason``
    names the constraint that emptied the set) or ``"not_closed"``.  ``limits``
    (:class:`critera.solver.limits.Limits`) may stop the search by raising.  The whole
    solve runs under ``np.errstate(all="ignore")`` (:func:`critera.intervals.fpstate.quietly`).
    """
    check_environment_or_raise()
    problem = funcs.problem
    t_start = time.perf_counter()
    width_min = problem.width_min if width_min is None else width_min
    lo, hi, leg_reason = workspace_ranges(funcs)
    if lo.size == 0:
        return no_arcs_status(), None, leg_reason
    bounder = CellBounder(funcs)

    def on_iteration(it, F, closing):
        real = ~F.r_point
        live_lb = float(F.r_lb[real].min()) if real.any() else math.inf
        lb = min(float(closing.lower[0]), float(closing.sliver_lower[0]), live_lb)
        progress(PoseProgress(it, int(real.sum()), bounder.evaluated, float(closing.best[0]),
                              lb, time.perf_counter() - t_start))

    T = np.zeros(1)
    (out,), _ = solve_problems(funcs, accuracy, width_min, T, T.copy(),
                               ranges=[np.column_stack([lo, hi])], dead=[()], bounder=bounder,
                               limits=limits, with_extents=False,
                               on_iteration=on_iteration if progress else None)
    names = [c.name for c in bounder.constraints]
    v = verdict(out, accuracy)
    answer = pose_answer(funcs, out, names, v)
    return out.status, answer, pose_reason(out, v, names, funcs, accuracy, width_min)


def pose_answer(funcs, out, names, v: Verdict, value: float | None = None) -> PoseAnswer:
    """The :class:`PoseAnswer` of a pose's outcome and verdict (``value``: the point
    criterion at the middle of the certified range, uncertified; computed when not
    given).  ``lower_bound``: the outcome's lower bound, None where none holds for every
    feasible φ; ``lower_bound_outside_slivers``: the verdict's, where only the rest of
    the feasible set is bounded to the accuracy."""
    if out.best_range is None:
        return PoseAnswer(None, None, None, None, None, out.boxes, out.dropped, out.iterations)
    phi_lo, phi_hi = out.best_range
    phi = 0.5 * (phi_lo + phi_hi)
    if value is None:
        with quiet():
            value = float(np.asarray(funcs.criterion_point(funcs.point_context(phi)),
                                     float).ravel()[0])
    dropped_by = {n: float(w) for n, w in zip(names, out.dropped_by) if w > 0}
    dropped_near = {names[i]: 0.5 * (a + b) for i, (a, b) in (out.slivers or {}).items()}
    lower = out.lower if math.isfinite(out.lower) else None
    return PoseAnswer(phi, (phi_lo, phi_hi), float(value), lower, out.best, out.boxes, out.dropped,
                      out.iterations, dropped_by, dropped_near,
                      lower_bound_outside_slivers=v.lower_outside_slivers)
