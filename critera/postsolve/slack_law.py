"""The slack smooth law (the default): the least φ motion whose certified largest bound
stays within ``law_slack`` of the optimal law's, every turn proved feasible.

Let ``C*`` be the optimal law's largest certified bound (the largest ``upper_bound`` of
the certified steps) and ``budget = C* + law_slack · |C*|``.  On the grid of the minimax
law (:mod:`.minimax_law`, ``GRID_DEG`` degrees) the law takes on each step one φ such that

* the constant φ is certified on the whole step with a bound at most ``budget`` (every
  constraint proved and the criterion bounded over T-cells tiling the step,
  :func:`~critera.postsolve.constant_phi.constant_bounds`);
* every turn between consecutive steps sweeps only grid cells proved feasible at the
  boundary pose (:func:`~critera.postsolve.minimax_law.boundary_cells`);
* every turn is at most ``turn_max`` grid steps where the rate limit (or, without one,
  :data:`DEFAULT_TURN_DEG` per boundary) says so;

and among such laws it has the least total variation (a shortest path on the grid), ties
going to the φ of lower sampled criterion.  What is certified is only what it needs:
the law is planned on point samples, the nodes it takes are certified (to ``budget``),
nodes proved above it are ruled out and the law planned again, until every node taken is
certified (after ``LAZY_ROUNDS`` rounds every remaining candidate is certified at once).
Each node is certified at the very float the law exports (its grid value lifted to the
continuous branch of φ).
So the cost is a few certifications of one node per step, not of the whole grid.

Where no law within the budget crosses a boundary, the run is cut there (the next steps
start a new run); a step with no certified node has no φ.  Both are reported by
:func:`critera.postsolve.law_checks.law_failures`, which refuses such a law for a program.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from critera.postsolve.constant_phi import constant_bounds
from critera.postsolve.law_totals import with_steps
from critera.postsolve.minimax_law import (GRID_DEG, boundary_cells, grid_candidates, grid_moves,
                                           law_step, lifted, sampled_maxima)
from critera.postsolve.smooth_law import SmoothStep
from critera.solver.chunks import trim_malloc

#: without any rate limit, the largest turn between two consecutive steps (degrees)
DEFAULT_TURN_DEG = 30.0
#: rounds of planning on samples and certifying the nodes taken, before certifying all
LAZY_ROUNDS = 12
#: weight, per step, of the sampled criterion (relative to the budget) against radians of
#: motion: only breaks ties between laws of equal motion
TIE_WEIGHT = 1e-5


def law_budget(steps, slack: float) -> float | None:
    """``C* + slack · |C*|``, ``C*`` the largest certified bound of the optimal law
    (None without a certified step)."""
    ub = [float(s.upper_bound) for s in steps if s.status == "ok" and s.upper_bound is not None]
    if not ub:
        return None
    top = max(ub)
    return top + slack * abs(top)


def slack_law(funcs, bounder, steps, law, slack: float):
    """The slack smooth law (see the module docstring) of the solver's ``steps`` as a
    :class:`~critera.postsolve.smooth_law.SmoothLaw` built on ``law`` (the taut law: its
    rate limit and settings are kept, its steps and totals replaced); ``method`` is
    ``"slack"`` and ``budget`` the bound it keeps."""
    h = math.radians(GRID_DEG)
    grid = -math.pi + h * np.arange(int(round(360.0 / GRID_DEG)))
    n = len(steps)
    budget = law_budget(steps, slack)
    empty = [SmoothStep(s.t0, s.t1, None, None, None) for s in steps]
    if budget is None:
        return dataclasses.replace(with_steps(law, steps, empty), method="slack", budget=None)
    ok = np.array([s.status == "ok" and s.phi is not None for s in steps], bool)
    with np.errstate(invalid="ignore"):
        sampled = sampled_maxima(funcs, steps, grid_candidates(funcs, steps, ok, grid), grid)
        allowed = np.isfinite(sampled) & (sampled <= budget)
    has = allowed.any(axis=1)
    joined = [k for k in range(n - 1) if has[k] and has[k + 1] and steps[k].t1 == steps[k + 1].t0]
    T = np.array([steps[k].t1 for k in joined], float)
    trim_malloc()  # the sampling's temporaries handed back before the sweeps
    cells = boundary_cells(bounder, T, grid) if T.size else np.zeros((0, grid.size), bool)
    trim_malloc()
    cell_of = dict(zip(joined, cells))
    limits = [_turn_cells(law, steps, k, h) for k in range(n - 1)]
    # TIE_WEIGHT · (sampled / |budget|) on the allowed nodes, 0 elsewhere, in place
    cost = np.divide(sampled, max(abs(budget), 1e-300), out=sampled)
    cost[~allowed] = 0.0
    cost *= TIE_WEIGHT
    del sampled
    eps = float(funcs.problem.accuracy)
    proved: dict = {}  # (step, φ) -> its certified bound (nan: not certified)
    for rnd in range(LAZY_ROUNDS + 1):
        if rnd == LAZY_ROUNDS:  # certify every candidate left at its grid value
            _certify_all(bounder, steps, grid, allowed, eps, budget)
        plan = _plan(steps, allowed, cost, cell_of, limits)
        chosen = lifted(plan, grid, h)
        todo = [k for k in sorted(chosen) if (k, chosen[k]) not in proved]
        if todo:  # the exported φ are the lifted values: certified at that very float
            phi = np.array([chosen[k] for k in todo], float)
            t0 = np.array([steps[k].t0 for k in todo], float)
            t1 = np.array([steps[k].t1 for k in todo], float)
            for k, p, b in zip(todo, phi, constant_bounds(bounder, t0, t1, phi, eps, budget)[0]):
                proved[(k, float(p))] = float(b)
        bad = [k for k in chosen if not proved[(k, chosen[k])] <= budget]
        if not bad:
            break
        for k in bad:
            allowed[k, plan[k][0]] = False
    new = list(empty)
    for k, p in chosen.items():
        if proved[(k, p)] <= budget:
            new[k] = law_step(steps[k], float(p), proved[(k, p)])
    return dataclasses.replace(with_steps(law, steps, new), method="slack", budget=budget)


def _certify_all(bounder, steps, grid, allowed, eps: float, budget: float) -> None:
    """Rule out of ``allowed`` (in place) every node not certified within ``budget``."""
    k, j = np.nonzero(allowed)
    if k.size:
        t0 = np.array([steps[i].t0 for i in k], float)
        t1 = np.array([steps[i].t1 for i in k], float)
        b = constant_bounds(bounder, t0, t1, grid[j], eps, budget)[0]
        with np.errstate(invalid="ignore"):
            allowed[k[~(b <= budget)], j[~(b <= budget)]] = False


def _turn_cells(law, steps, a: int, h: float) -> int | None:
    """The most grid steps a turn between steps ``a`` and ``a + 1`` may make: under the
    law's rate limit, else :data:`DEFAULT_TURN_DEG`."""
    if law.rate_max is None:
        return math.floor(math.radians(DEFAULT_TURN_DEG) / h * (1 + 1e-12))
    d = 0.5 * ((steps[a].t1 - steps[a].t0) + (steps[a + 1].t1 - steps[a + 1].t0))
    return math.floor(law.rate_max * d / h * (1 + 1e-12))


def _plan(steps, allowed, cost, cell_of, limits) -> dict:
    """``{step: (grid index, turn in grid steps from the previous step or None)}``: the
    least-motion law on the ``allowed`` nodes, run by run (a run ends where no allowed
    law crosses a boundary, or where steps are not adjacent)."""
    n = len(steps)
    has = allowed.any(axis=1)
    out: dict = {}
    k = 0
    while k < n:
        if not has[k]:
            k += 1
            continue
        end = k + 1  # the run is steps k .. end − 1 (views of the rows, not copies)
        while end - 1 in cell_of and has[end]:
            end += 1
        path, turns = least_motion(allowed[k:end], cost[k:end],
                                   lambda i, k=k: grid_moves(cell_of[k + i], limits[k + i]))
        for i, j in enumerate(path):
            out[k + i] = (j, turns[i - 1] if i else None)
        k += len(path)
    return out


def least_motion(allowed, cost, move):
    """``(path, turns)``: for a run of steps (``allowed``, ``cost``: (L, m)), the grid
    index of each step of the longest prefix an allowed law can cross, of the least total
    motion plus ``cost`` of its nodes, and each turn in signed grid steps.  ``move(k)``
    gives boundary ``k``'s ``(d, s)`` (:func:`~critera.postsolve.minimax_law.grid_moves`).
    The first step must have an allowed node.  The back pointers and turns are kept in
    the smallest integer types that hold ``m``: a long run needs about ``3·m`` bytes a step."""
    L, m = allowed.shape
    h = 2 * math.pi / m
    V = np.where(allowed[0], cost[0], np.inf)
    back = np.empty((max(L - 1, 0), m), np.min_scalar_type(m))
    turn = np.empty((max(L - 1, 0), m), np.promote_types(np.min_scalar_type(-m), np.int16))
    crossed = 0  # boundaries crossed
    cols = np.arange(m)
    for k in range(1, L):
        d, sign = move(k - 1)
        total = V[:, None] + h * d
        b = np.argmin(total, axis=0)
        nxt = np.where(allowed[k], total[b, cols] + cost[k], np.inf)
        if not np.isfinite(nxt).any():  # no allowed law crosses this boundary
            break
        with np.errstate(invalid="ignore"):
            t = np.where(np.isfinite(d[b, cols]), sign[b, cols] * d[b, cols], 0)
        back[k - 1] = b
        turn[k - 1] = t
        crossed = k
        V = nxt
    j = int(np.argmin(V))
    path, turns = [j], []
    for k in range(crossed - 1, -1, -1):
        turns.append(int(turn[k][j]))
        j = int(back[k][j])
        path.append(j)
    path.reverse()
    turns.reverse()
    return path, turns
