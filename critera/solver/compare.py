"""Comparison laws against the optimal answer (point arithmetic: sampled, not certified)."""

from __future__ import annotations

import numpy as np

from critera.intervals.compile import compile_expression
from critera.solver.result import Comparison


def law_phi(funcs, law, T) -> np.ndarray:
    """φ of a comparison law at times ``T`` (its expression in T, psi, theta)."""
    T = np.atleast_1d(np.asarray(T, float))
    pose = funcs.partial_pose_point(T)
    expr = compile_expression(law.expr, funcs.registry.function_table())
    env = {"T": T, "psi": pose["psi"], "theta": pose["theta"], "x": pose["x"], "y": pose["y"],
           "z": pose["z"]}
    return np.broadcast_to(np.asarray(expr.point(env), float), T.shape)


def compare_pose(funcs, answer) -> list[Comparison]:
    """Each ``[[compare]]`` law at the pose, against the optimal φ's point value
    (all laws evaluated in one batch)."""
    laws = funcs.problem.compare
    if not laws:
        return []
    phi = np.concatenate([law_phi(funcs, law, [0.0]) for law in laws])
    ctx = funcs.point_context(phi)
    feasible = funcs.feasible_point(ctx)
    crit = funcs.criterion_point(ctx)
    c_opt = answer.value
    out = []
    for k, law in enumerate(laws):
        diff = float(crit[k]) - c_opt
        gain = 100.0 * diff / c_opt if c_opt else None
        out.append(Comparison(law.label, bool(feasible[k]), diff, diff, c_opt, float(crit[k]), gain, 1))
    return out
