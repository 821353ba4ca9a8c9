"""The minimax smooth law: a φ law the machine can follow, with the smallest certified
maximum of the criterion.

The optimal law takes each step's best φ, and may turn φ between steps through angles
where the machine leaves its workspace or nears a singularity (:mod:`.turns`).  This law
takes, on each step, one φ of a grid of ``GRID_DEG`` degrees on [−180°, 180°) such that

* the constant φ is certified on the whole step: every constraint holds and the
  criterion is at most the step's ``bound`` (interval bounds over T-cells tiling the
  step, undecided cells halved, as a held step of the taut smooth law is certified);
* every turn between consecutive steps is proved feasible at the boundary pose: each
  grid cell ``[φ_j, φ_j + GRID]`` it sweeps is proved feasible there (the same
  classification as a turn's);
* with a rate limit, each turn is within it (``|Δφ| ≤ rate · (d_k + d_{k+1}) / 2``);

and among such laws it minimises, over each run of adjacent certified steps, first the
largest ``bound`` (a bottleneck path), then the total variation of φ (a shortest path
among the laws with that largest bound).  Both are exact on the grid: the law is optimal
among the grid laws whose certificates the bounder proves, not among all laws.  Where
no grid φ is certified on a step, the run is cut there and that step has no φ.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from critera.intervals.rounding import up_float
from critera.postsolve.constant_phi import CHUNK, constant_bounds
from critera.postsolve.smooth_law import SmoothStep
from critera.postsolve.turns import forget_thin_times, sweep_verdicts
from critera.solver.arcs import TWO_PI_HI, arc_set_contains
from critera.solver.dead_times import arcs_at

GRID_DEG = 2.0
#: point samples per step and grid φ that guide what is certified
SAMPLES = 5


#: certified steps whose workspace arcs are computed together (bounds the memory)
CANDIDATE_STEPS = 1024


def grid_candidates(funcs, steps, ok, grid) -> np.ndarray:
    """``(n_steps, m)``: the grid φ inside the workspace arcs at each certified step's
    ends and middle (a superset of those that can be held on the step).  The arcs are
    computed :data:`CANDIDATE_STEPS` steps at a time (each time on its own, so the
    answer does not depend on the blocks): the memory is one block's."""
    out = np.zeros((len(steps), grid.size), bool)
    ks_all = np.flatnonzero(ok)
    for a in range(0, ks_all.size, CANDIDATE_STEPS):
        ks = ks_all[a:a + CANDIDATE_STEPS]
        t0 = np.fromiter((steps[k].t0 for k in ks), float, ks.size)
        t1 = np.fromiter((steps[k].t1 for k in ks), float, ks.size)
        times = np.stack([t0, 0.5 * (t0 + t1), t1], axis=1)
        uniq, inv = np.unique(times.ravel(), return_inverse=True)
        inside = np.array([arc_set_contains(r.arcs, grid) for r in arcs_at(funcs, uniq)])
        out[ks] = inside[inv.reshape(times.shape)].all(axis=1)
        forget_thin_times(funcs)  # the block's thin times: not needed again
    return out


def sampled_maxima(funcs, steps, cand, grid) -> np.ndarray:
    """``(n_steps, m)``: the criterion's largest value over ``SAMPLES`` times of each
    step at each candidate φ, by point kinematics (nan where a sample is infeasible, or
    not a candidate).  Only a guide for what to certify: nothing is claimed from it.

    The candidates are taken in row-major order, a chunk of ``CHUNK // SAMPLES`` at a
    time, each chunk's nodes found from its rows only: the memory is one chunk's, not
    one array per candidate of the whole path."""
    out = np.full(cand.shape, np.nan)
    per_row = np.count_nonzero(cand, axis=1)
    total = int(per_row.sum())
    if total == 0:
        return out
    ends = np.cumsum(per_row)  # nodes in rows 0..r
    u = np.linspace(0.0, 1.0, SAMPLES)
    rows = CHUNK // SAMPLES
    for a in range(0, total, rows):  # a chunk of nodes at a time: bounded memory
        b = min(a + rows, total)
        r0 = int(np.searchsorted(ends, a, side="right"))
        r1 = int(np.searchsorted(ends, b - 1, side="right")) + 1
        k, j = np.nonzero(cand[r0:r1])
        skip = a - (int(ends[r0 - 1]) if r0 else 0)
        k, j = k[skip:skip + b - a] + r0, j[skip:skip + b - a]
        t0 = np.fromiter((steps[i].t0 for i in k), float, k.size)
        t1 = np.fromiter((steps[i].t1 for i in k), float, k.size)
        T = (t0[:, None] + (t1 - t0)[:, None] * u[None, :]).ravel()
        phi = np.repeat(grid[j], SAMPLES)
        with np.errstate(all="ignore"):
            ctx = funcs.point_context(phi, T)
            c = funcs.criterion_point(ctx).reshape(-1, SAMPLES)
            feas = funcs.feasible_point(ctx).reshape(-1, SAMPLES).all(axis=1)
        out[k, j] = np.where(feas & np.isfinite(c).all(axis=1), c.max(axis=1), np.nan)
    return out


def certified_nodes(bounder, steps, grid, nodes, eps, settle):
    """``(n_steps, m)``: the certified bounds of the ``nodes`` (a bool mask; nan
    elsewhere and where not certified)."""
    out = np.full(nodes.shape, np.nan)
    k, j = np.nonzero(nodes)
    if k.size:
        t0 = np.array([steps[i].t0 for i in k], float)
        t1 = np.array([steps[i].t1 for i in k], float)
        out[k, j] = constant_bounds(bounder, t0, t1, grid[j], eps, settle)[0]
    return out


def boundary_cells(bounder, T, grid) -> np.ndarray:
    """``(len(T), m)``: True where the grid cell ``[φ_j, φ_j + h]`` is proved feasible
    at the boundary time ``T[i]``."""
    m = grid.size
    ends = np.append(grid[1:], up_float(grid[0] + TWO_PI_HI))  # φ_{j+1}; φ_0 + 2π
    out = np.zeros((T.size, m), bool)
    rows = max(1, CHUNK // m)
    for a in range(0, T.size, rows):  # some boundaries at a time: bounded memory
        t = T[a:a + rows]
        verdict, _ = sweep_verdicts(bounder, np.tile(grid, t.size), np.tile(ends, t.size),
                                    np.repeat(t, m), feasible_only=True)
        out[a:a + rows] = (verdict == "feasible").reshape(t.size, m)
        forget_thin_times(bounder)  # these boundaries' thin times: memory stays one block's
    return out


def grid_moves(cells, limit_cells):
    """``(m, m)`` arrays for one boundary: ``d[a, b]`` the number of grid steps of the
    shortest move from node ``a`` to node ``b`` through proved-feasible cells (inf if
    none, or beyond ``limit_cells``), ``s[a, b]`` its direction (+1 up, −1 down, 0).

    Read-only arrays; the last boundary's are kept and given again for the same ``cells``
    and ``limit_cells`` (neighbouring boundaries often have the same feasible cells)."""
    key = (cells.shape, cells.dtype.str, cells.tobytes(), limit_cells)
    last = _last_moves[0]  # one read: (key, arrays), or None
    if last is not None and last[0] == key:
        return last[1]
    m = cells.size
    a, b, up, down, a_up, b_down, still = _move_geometry(m)
    bad = np.concatenate([~cells, ~cells]).astype(np.int64)
    P = np.concatenate([[0], np.cumsum(bad)])  # infeasible cells among 0..i−1 (doubled)
    up_ok = (P[a_up] - P[a]) == 0  # cells a, a+1, …, a+up−1
    down_ok = (P[b_down] - P[b]) == 0  # cells b, …, b+down−1 (from a downwards to b)
    d_up = np.where(up_ok, up, np.inf)
    d_down = np.where(down_ok, down, np.inf)
    d = np.minimum(d_up, d_down)
    s = np.where(d_up <= d_down, 1, -1)
    s[still] = 0
    d[still] = 0
    if limit_cells is not None:
        d = np.where(d <= limit_cells, d, np.inf)
    d.flags.writeable = False
    s.flags.writeable = False
    _last_moves[0] = (key, (d, s))
    return d, s


_last_moves: list = [None]  # grid_moves' last (key, arrays), replaced in one assignment


@functools.lru_cache(maxsize=4)
def _move_geometry(m: int):
    """What :func:`grid_moves` needs of an ``m``-cell grid whatever the cells: the nodes
    ``a`` (column) and ``b`` (row), the steps ``up = (b − a) mod m`` and ``down = (a − b)
    mod m``, the indices ``a + up`` and ``b + down``, and where ``up`` is 0 (read-only)."""
    a = np.arange(m)[:, None]
    b = np.arange(m)[None, :]
    up = (b - a) % m
    down = (a - b) % m
    out = (a, b, up, down, a + up, b + down, up == 0)
    for x in out:
        x.flags.writeable = False
    return out


def _plan_run(bounds, move):
    """``(path, turns)``: the grid index of each step of the longest prefix of a run of
    steps (``bounds`` (L, m)) that a law can cross, and each of its turns in signed grid
    steps: the least largest bound, then the least total variation.  ``move(k)`` gives
    boundary ``k``'s ``(d, s)`` (:func:`grid_moves`), computed again where needed rather than
    kept, so a long path needs memory for one boundary at a time.  None when the first
    step has no node."""
    L, m = bounds.shape
    node = np.where(np.isfinite(bounds), bounds, np.inf)
    B = node[0]
    if not np.isfinite(B).any():
        return None
    for k in range(1, L):  # bottleneck: the best largest bound of a path ending at each node
        d, _ = move(k - 1)
        reach = np.where(np.isfinite(d), B[:, None], np.inf).min(axis=0)
        nxt = np.maximum(reach, node[k])
        if not np.isfinite(nxt).any():  # no law crosses this boundary: the run ends here
            L = k
            break
        B = nxt
    best = float(B.min())
    allowed = node[:L] <= best
    V = np.where(allowed[0], 0.0, np.inf)
    back = np.empty((max(L - 1, 0), m), np.int64)
    turn = np.zeros((max(L - 1, 0), m), np.int64)  # the signed move that reaches each node
    cols = np.arange(m)
    for k in range(1, L):
        d, sign = move(k - 1)
        total = V[:, None] + d
        back[k - 1] = np.argmin(total, axis=0)
        V = np.where(allowed[k], total[back[k - 1], cols], np.inf)
        reached = np.isfinite(V)
        turn[k - 1, reached] = (sign[back[k - 1], cols] * d[back[k - 1], cols])[reached]
    j = int(np.argmin(V))
    path, turns = [j], []
    for k in range(L - 2, -1, -1):
        turns.append(int(turn[k, j]))
        j = int(back[k, j])
        path.append(j)
    path.reverse()
    turns.reverse()
    return path, turns


def minimax_law(funcs, bounder, steps, law):
    """The minimax smooth law (see the module docstring) of the solver's ``steps``, as a
    :class:`~critera.postsolve.smooth_law.SmoothLaw` built on ``law`` (the taut smooth
    law: its rate limit and settings are kept, its steps and totals replaced).

    The law is planned on point samples first, to learn which grid φ are worth
    certifying: the nodes of that plan are certified, which gives a certified largest
    bound ``C``; then every node whose sampled maximum is at most ``C`` (no other can be
    on a law whose certified bound is below ``C``), to ``ε`` (``[accuracy]``) where its
    bound could matter; the law is planned again on those certified bounds alone."""
    from critera.postsolve.law_totals import with_steps

    h = math.radians(GRID_DEG)
    grid = -math.pi + h * np.arange(int(round(360.0 / GRID_DEG)))
    n = len(steps)
    ok = np.array([s.status == "ok" and s.phi is not None for s in steps], bool)
    eps = float(funcs.problem.accuracy)
    sampled = sampled_maxima(funcs, steps, grid_candidates(funcs, steps, ok, grid), grid)
    has = np.isfinite(sampled).any(axis=1)
    joined = [k for k in range(n - 1) if has[k] and has[k + 1] and steps[k].t1 == steps[k + 1].t0]
    T = np.array([steps[k].t1 for k in joined], float)
    cells = boundary_cells(bounder, T, grid) if T.size else np.zeros((0, grid.size), bool)
    cell_of = dict(zip(joined, cells))
    guide = _plan(steps, sampled, cell_of, has, law, h)
    if not guide:
        none = [SmoothStep(s.t0, s.t1, None, None, None) for s in steps]
        return dataclasses.replace(with_steps(law, steps, none), method="minimax")
    floor = max(float(sampled[k, j]) for k, (j, _) in guide.items())
    on_guide = np.zeros(sampled.shape, bool)
    on_guide[list(guide), [j for j, _ in guide.values()]] = True
    first = certified_nodes(bounder, steps, grid, on_guide, eps, floor)
    ceiling = float(np.max(first[on_guide])) if np.isfinite(first[on_guide]).all() else np.inf
    with np.errstate(invalid="ignore"):
        nodes = np.isfinite(sampled) & (sampled <= ceiling) & ~on_guide
    rest = certified_nodes(bounder, steps, grid, nodes, eps, floor)
    bounds = np.where(on_guide, first, rest)
    has = np.isfinite(bounds).any(axis=1)
    cell_of = {k: c for k, c in cell_of.items() if has[k] and has[k + 1]}
    chosen = lifted(_plan(steps, bounds, cell_of, has, law, h), grid, h)
    new = [SmoothStep(s.t0, s.t1, None, None, None) for s in steps]
    # the exported φ are the lifted values: each is certified again at that very float
    ks = np.array(sorted(chosen), int)
    if ks.size:
        phi = np.array([chosen[k] for k in ks], float)
        t0 = np.array([steps[k].t0 for k in ks], float)
        t1 = np.array([steps[k].t1 for k in ks], float)
        for k, p, b in zip(ks, phi, constant_bounds(bounder, t0, t1, phi, eps)[0]):
            if np.isfinite(b):
                new[k] = law_step(steps[k], float(p), float(b))
    return dataclasses.replace(with_steps(law, steps, new), method="minimax")


def _plan(steps, bounds, cell_of, has, law, h) -> dict:
    """``{step: (grid index, (previous step, turn in grid steps) or None)}``: the law
    planned run by run (see :func:`_plan_run`)."""
    n = len(steps)
    out = {}
    k = 0
    while k < n:
        if not has[k]:
            k += 1
            continue
        run = [k]
        while run[-1] in cell_of:
            run.append(run[-1] + 1)
        def move(i, run=run):
            return grid_moves(cell_of[run[i]], _limit(law, steps, run[i], h))

        planned = _plan_run(bounds[run], move)
        if planned is None:
            k = run[-1] + 1
            continue
        path, turns = planned
        for i, j in enumerate(path):
            out[run[i]] = (j, turns[i - 1] if i else None)
        k = run[len(path) - 1] + 1
    return out


def lifted(plan: dict, grid, h) -> dict:
    """``{step: φ}``: the planned grid values on the continuous branch (each turn added
    to the previous step's φ; a run's first φ lifted next to the step before it)."""
    chosen = {}
    for k in sorted(plan):
        j, turn = plan[k]
        if turn is not None:
            chosen[k] = chosen[k - 1] + turn * h
            continue
        phi = float(grid[j])
        if k - 1 in chosen:
            phi += 2 * math.pi * round((chosen[k - 1] - phi) / (2 * math.pi))
        chosen[k] = phi
    return chosen


def _limit(law, steps, a: int, h: float) -> int | None:
    """The most grid steps a turn between steps ``a`` and ``a + 1`` may make under the
    law's rate limit (None: no limit)."""
    if law.rate_max is None:
        return None
    d = 0.5 * ((steps[a].t1 - steps[a].t0) + (steps[a + 1].t1 - steps[a + 1].t0))
    return math.floor(law.rate_max * d / h * (1 + 1e-12))


def law_step(step, phi: float, bound: float) -> SmoothStep:
    """The law's step at ``phi`` (lifted; the grid value it holds is ``phi`` mod 2π):
    range ``"optimal"`` when it lies in the step's certified ε-optimal range."""
    rng = "feasible"
    if step.phi_range is not None:
        lo, hi = step.phi_range
        shift = 2 * math.pi * round(((lo + hi) / 2 - phi) / (2 * math.pi))
        if lo <= phi + shift <= hi:
            rng = "optimal"
    return SmoothStep(step.t0, step.t1, float(phi), rng, bound, float(phi), float(phi))
