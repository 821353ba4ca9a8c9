"""Independent checks of certified trajectory steps (SPEC §2), by sampling.

Import from tests as ``from solver.trajectory_checks import ...`` (``tests`` is on
``pythonpath``; ``tests/solver`` has no ``__init__.py`` and is the namespace package
``solver``, distinct from ``critera.solver``).

The checks use only the point kinematics of
:class:`critera.evaluation.ProblemFunctions` (``point_context``, ``criterion_point``,
``feasible_point``; ``evaluate`` for the messages), never the solver's interval code,
so that a wrong certificate cannot be confirmed by the code that produced it.  A step
is anything with the attributes of :class:`critera.solver.result.TrajectoryStep`
(``t0 t1 phi phi_range lower_bound upper_bound status reason``, and optionally
``value``).  A failed check raises :class:`AssertionError` with a message naming the
steps, times and φ at fault; a passed check returns a summary dict.

Sampling can only refute a certificate, never prove it.  The upper-bound side is
exact in that sense (a sampled infeasible point or criterion above UB is a bug).  The
lower-bound side is sampled in T too: a φ counts as feasible when it is feasible at
the ``n_T`` samples, and its worst value is the largest *sampled* criterion, which may
miss an interior maximum by O(C''·h²) (h the sample spacing; about 1e-3 for the
paper's examples at ``n_T = 7``).  A correct LB within that distance of the true
min-max could therefore be reported; keep ``tol`` above it when checking very tight
brackets.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["check_certified_steps", "check_lower_bounds", "check_tiling", "evaluate_points"]

# points per point_context call (each costs ~0.5 kB of intermediates)
MAX_POINTS = 200_000


def evaluate_points(funcs, phi, T, max_points: int = MAX_POINTS):
    """Criterion and feasibility at the poses ``(T[k], phi[k])`` (1-D arrays, same length).

    Vectorised, in chunks of at most ``max_points`` poses per ``point_context`` call.
    """
    phi = np.ascontiguousarray(phi, dtype=float).ravel()
    T = np.ascontiguousarray(T, dtype=float).ravel()
    if phi.shape != T.shape:
        raise ValueError(f"phi and T differ in length: {phi.size} != {T.size}")
    n = phi.size
    crit = np.empty(n)
    feas = np.empty(n, dtype=bool)
    for s in range(0, n, max_points):
        e = min(n, s + max_points)
        ctx = funcs.point_context(phi[s:e], T[s:e])
        crit[s:e] = funcs.criterion_point(ctx)
        feas[s:e] = funcs.feasible_point(ctx)
    return crit, feas


def _r(x) -> str:
    return repr(float(x))


def _fail(msg: str):
    raise AssertionError(msg)


def _first_per_step(bad, n=5):
    """The first offending sample of each of the first ``n`` offending steps."""
    _, first = np.unique(bad[:, 0], return_index=True)
    return bad[np.sort(first)[:n]]


def _T_range(funcs, T_range):
    if T_range is not None:
        return float(T_range[0]), float(T_range[1])
    tr = funcs.problem.trajectory
    if tr is None:
        raise ValueError("not a trajectory problem: pass T_range")
    return float(tr.T0), float(tr.T1)


def _step_text(k, s) -> str:
    return f"step {k} [{s.t0:.10g}, {s.t1:.10g}]"


def _why(funcs, phi, T) -> str:
    """The constraints violated at one pose (from ProblemFunctions.evaluate)."""
    ev = funcs.evaluate(float(phi), float(T))
    bad = [text or name for name, (ok, text) in ev.constraints.items() if not ok]
    return "; ".join(bad) or "all constraints hold"


def check_tiling(steps, T0: float, T1: float, t_tol: float = 1e-12) -> dict:
    """The steps tile ``[T0, T1]`` in order, without gap or overlap (to ``t_tol``).

    Every step has ``t0 < t1`` and a status ``"ok"`` or ``"failed"``; a failed step
    has a non-empty ``reason``.
    """
    steps = list(steps)
    if not steps:
        _fail("no steps")
    prev = T0
    max_gap = 0.0
    for k, s in enumerate(steps):
        if s.status not in ("ok", "failed"):
            _fail(f"{_step_text(k, s)}: status {s.status!r} is neither 'ok' nor 'failed'")
        if s.status == "failed" and not (isinstance(s.reason, str) and s.reason.strip()):
            _fail(f"{_step_text(k, s)}: failed without a reason")
        if not (math.isfinite(s.t0) and math.isfinite(s.t1) and s.t1 > s.t0):
            _fail(f"{_step_text(k, s)}: not an interval of positive length")
        gap = float(s.t0) - prev
        max_gap = max(max_gap, abs(gap))
        if abs(gap) > t_tol:
            what = "gap" if gap > 0 else "overlap"
            _fail(f"{_step_text(k, s)}: {what} of {abs(gap):.3g} after T = {prev:.10g}")
        prev = float(s.t1)
    gap = T1 - prev
    max_gap = max(max_gap, abs(gap))
    if abs(gap) > t_tol:
        _fail(f"the steps end at T = {prev:.10g}, not at T1 = {T1:.10g}")
    return {"steps": len(steps), "max_gap": max_gap}


def check_certified_steps(funcs, steps, n_T: int = 20, tol_rel: float = 1e-9, *,
                          accuracy: float | None = None, T_range=None,
                          t_tol: float = 1e-12, max_points: int = MAX_POINTS) -> dict:
    """Check the upper-bound side of every certified step by sampling.

    - the steps tile ``T_range`` (default: the problem's ``[T0, T1]``) in order
      (:func:`check_tiling`);
    - for every ``ok`` step: finite bounds, ``lo <= phi <= hi`` for
      ``phi_range = (lo, hi)``, ``LB <= UB`` and ``UB - LB <= accuracy`` (default: the
      problem's); at ``max(n_T, 2)`` times evenly spaced over ``[t0, t1]`` (both ends
      included) × φ in {lo, hi, (lo + hi)/2, phi}: feasible, and criterion
      ``<= UB + tol_rel·max(1, |UB|)``; the step's ``value``, if given, too.

    Returns a summary: ``steps``, ``ok``, ``failed``, ``points`` (poses evaluated),
    ``ok_duration`` and ``failed_duration`` (total T-length), ``failed``
    intervals with reasons (``failed_steps``), ``max_bracket`` (largest UB − LB),
    ``max_excess`` (largest sampled criterion − UB, ≤ the tolerance) and ``max_gap``.
    """
    T0, T1 = _T_range(funcs, T_range)
    eps = float(funcs.problem.accuracy if accuracy is None else accuracy)
    steps = list(steps)
    summary = check_tiling(steps, T0, T1, t_tol)
    ok_idx = [k for k, s in enumerate(steps) if s.status == "ok"]
    failed = [(float(s.t0), float(s.t1), s.reason) for s in steps if s.status == "failed"]

    max_bracket = -math.inf
    for k in ok_idx:
        s = steps[k]
        vals = [s.phi, s.lower_bound, s.upper_bound]
        if s.phi_range is None or any(v is None for v in vals):
            _fail(f"{_step_text(k, s)}: status ok but phi, phi_range or a bound is None")
        lo, hi = (float(v) for v in s.phi_range)
        phi, lb, ub = (float(v) for v in vals)
        if not all(math.isfinite(v) for v in (lo, hi, phi, lb, ub)):
            _fail(f"{_step_text(k, s)}: non-finite phi, phi_range or bound")
        if not lo <= phi <= hi:
            _fail(f"{_step_text(k, s)}: phi = {phi!r} outside phi_range [{lo!r}, {hi!r}]")
        if not lb <= ub:
            _fail(f"{_step_text(k, s)}: lower_bound {lb!r} > upper_bound {ub!r}")
        if not ub - lb <= eps:
            _fail(f"{_step_text(k, s)}: UB - LB = {ub - lb!r} > accuracy {eps!r}")
        max_bracket = max(max_bracket, ub - lb)
        v = getattr(s, "value", None)
        if v is not None:
            v = float(v)
            if not v <= ub + tol_rel * max(1.0, abs(ub)):
                _fail(f"{_step_text(k, s)}: value {v!r} > upper_bound {ub!r}")

    n_T = max(int(n_T), 2)
    points = 0
    max_excess = -math.inf
    if ok_idx:
        ok_steps = [steps[k] for k in ok_idx]
        lo = np.array([float(s.phi_range[0]) for s in ok_steps])
        hi = np.array([float(s.phi_range[1]) for s in ok_steps])
        ph = np.array([float(s.phi) for s in ok_steps])
        P = np.stack([lo, hi, 0.5 * (lo + hi), ph], axis=1)  # (n_ok, 4)
        t0 = np.array([float(s.t0) for s in ok_steps])
        t1 = np.array([float(s.t1) for s in ok_steps])
        u = np.linspace(0.0, 1.0, n_T)
        TT = t0[:, None] + (t1 - t0)[:, None] * u[None, :]
        TT[:, 0], TT[:, -1] = t0, t1  # both ends exactly
        ub = np.array([float(s.upper_bound) for s in ok_steps])
        shape = (len(ok_steps), 4, n_T)
        Pb = np.broadcast_to(P[:, :, None], shape)
        Tb = np.broadcast_to(TT[:, None, :], shape)
        crit, feas = evaluate_points(funcs, Pb.ravel(), Tb.ravel(), max_points)
        crit, feas = crit.reshape(shape), feas.reshape(shape)
        points = crit.size

        bad = np.argwhere(~feas)
        if bad.size:
            lines = []
            for i, j, m in _first_per_step(bad):
                s = ok_steps[i]
                lines.append(f"  {_step_text(ok_idx[i], s)}: phi = {_r(Pb[i, j, m])} "
                             f"({['lo', 'hi', 'mid', 'phi'][j]}) at T = {_r(Tb[i, j, m])}: "
                             f"{_why(funcs, Pb[i, j, m], Tb[i, j, m])}")
            _fail(f"{len(bad)} sampled poses of certified ranges are infeasible "
                  f"({len(np.unique(bad[:, 0]))} steps; the first of each):\n" + "\n".join(lines))
        tol = tol_rel * np.maximum(1.0, np.abs(ub))
        excess = crit - ub[:, None, None]
        over = ~(excess <= tol[:, None, None])  # nan counts as over
        bad = np.argwhere(over)
        if bad.size:
            lines = []
            for i, j, m in _first_per_step(bad):
                s = ok_steps[i]
                lines.append(f"  {_step_text(ok_idx[i], s)}: criterion {_r(crit[i, j, m])} > "
                             f"UB {_r(ub[i])} at phi = {_r(Pb[i, j, m])} "
                             f"({['lo', 'hi', 'mid', 'phi'][j]}), T = {_r(Tb[i, j, m])}")
            _fail(f"{len(bad)} sampled poses of certified ranges exceed the upper bound "
                  f"({len(np.unique(bad[:, 0]))} steps; the first of each):\n" + "\n".join(lines))
        max_excess = float(excess.max())

    summary.update(
        ok=len(ok_idx),
        failed=len(failed),
        points=points,
        ok_duration=float(sum(steps[k].t1 - steps[k].t0 for k in ok_idx)),
        failed_duration=float(sum(t1 - t0 for t0, t1, _ in failed)),
        failed_steps=failed,
        max_bracket=max_bracket if ok_idx else None,
        max_excess=max_excess if ok_idx else None,
    )
    return summary


def check_lower_bounds(funcs, steps, n_phi: int = 1000, n_T: int = 7, tol_rel: float = 1e-6,
                       tol_abs: float = 1e-6, *, n_refine: int = 200, refine_span: float = 2.0,
                       max_points: int = MAX_POINTS) -> dict:
    """Check the lower bound of every certified step against a dense sampled search.

    For every ``ok`` step: φ over ``n_phi`` values evenly spaced on [−π, π) plus the
    step's ``phi_range`` ends, midpoint and ``phi``, then ``n_refine`` more within
    ±``refine_span`` grid spacings of the best of those; T over ``max(n_T, 2)`` values
    evenly spaced on ``[t0, t1]`` (ends included).  A φ feasible at all its T samples
    has the worst (largest) sampled criterion as its value; the smallest value must be
    ``>= LB - (tol_rel·|LB| + tol_abs)``.  A step with no such φ at all (not even its
    own ``phi``) fails too.

    Returns a summary: ``checked`` (ok steps), ``points``, and per checked step (in
    order) ``t0``, ``grid_value`` (the smallest value found), ``grid_phi`` (where),
    ``slack`` (``grid_value - LB``, ≥ −tol); ``min_slack``; ``max_above_ub``
    (largest ``grid_value - UB``).
    """
    ok_steps = [(k, s) for k, s in enumerate(steps) if s.status == "ok"]
    out = {"checked": len(ok_steps), "points": 0, "t0": [], "grid_value": [], "grid_phi": [],
           "slack": [], "min_slack": None, "max_above_ub": None}
    if not ok_steps:
        return out
    n_T = max(int(n_T), 2)
    idx = [k for k, _ in ok_steps]
    S = [s for _, s in ok_steps]
    lb = np.array([float(s.lower_bound) for s in S])
    ub = np.array([float(s.upper_bound) for s in S])
    t0 = np.array([float(s.t0) for s in S])
    t1 = np.array([float(s.t1) for s in S])
    u = np.linspace(0.0, 1.0, n_T)
    TT = t0[:, None] + (t1 - t0)[:, None] * u[None, :]
    TT[:, 0], TT[:, -1] = t0, t1

    grid = np.linspace(-math.pi, math.pi, int(n_phi), endpoint=False)
    own = np.array([[float(s.phi_range[0]), float(s.phi_range[1]),
                     0.5 * (float(s.phi_range[0]) + float(s.phi_range[1])), float(s.phi)]
                    for s in S])
    P = np.concatenate([np.broadcast_to(grid, (len(S), grid.size)), own], axis=1)

    def best(P):
        shape = (P.shape[0], P.shape[1], n_T)
        crit, feas = evaluate_points(funcs, np.broadcast_to(P[:, :, None], shape).ravel(),
                                     np.broadcast_to(TT[:, None, :], shape).ravel(), max_points)
        crit, feas = crit.reshape(shape), feas.reshape(shape)
        ok_all = feas.all(axis=2)
        worst = np.where(ok_all, crit.max(axis=2), np.inf)
        worst[np.isnan(worst)] = np.inf  # not expected for a feasible pose
        j = np.argmin(worst, axis=1)
        rows = np.arange(P.shape[0])
        return worst[rows, j], P[rows, j], crit.size

    value, where, n1 = best(P)
    none = np.flatnonzero(~np.isfinite(value))
    if none.size:
        lines = [f"  {_step_text(idx[i], S[i])}" for i in none[:5]]
        _fail(f"{none.size} certified steps have no sampled φ feasible at all their T samples, "
              "not even their own phi:\n" + "\n".join(lines))
    n2 = 0
    if n_refine > 0:
        h = 2 * math.pi / int(n_phi)
        R = where[:, None] + np.linspace(-refine_span * h, refine_span * h, int(n_refine))[None, :]
        value2, where2, n2 = best(R)
        better = value2 < value
        value = np.where(better, value2, value)
        where = np.where(better, where2, where)

    tol = tol_rel * np.abs(lb) + tol_abs
    slack = value - lb
    bad = np.flatnonzero(~(slack >= -tol))
    if bad.size:
        lines = [f"  {_step_text(idx[i], S[i])}: LB {_r(lb[i])} > {_r(value[i])} (worst sampled "
                 f"criterion at phi = {_r(where[i])}, feasible at all {n_T} T samples)"
                 for i in bad[:5]]
        _fail(f"{bad.size} certified lower bounds are beaten by a sampled φ:\n" + "\n".join(lines))
    out.update(points=n1 + n2, t0=t0.tolist(), grid_value=value.tolist(), grid_phi=where.tolist(),
               slack=slack.tolist(), min_slack=float(slack.min()),
               max_above_ub=float((value - ub).max()))
    return out
