"""A constant φ certified on a whole step: every constraint proved and the criterion
bounded over T-cells tiling it (:func:`constant_bounds`, many at once).  What the taut
smooth law holds through a turn (:mod:`.hold`) and what the minimax law is built of
(:mod:`.minimax_law`) are certified by it.
"""

from __future__ import annotations

import numpy as np

from critera.intervals import compare

#: T-cells a step is first cut into, and the rounds of halving
CELLS = 4
ROUNDS = 6
#: boxes bounded in one call
CHUNK = 20_000


#: steps certified together (the cells of a block are halved together: a block's cells,
#: up to ``CELLS · 2**ROUNDS`` a step, bound the memory)
STEP_BLOCK = 4_096


def constant_bounds(bounder, t0, t1, phi, eps: float = np.inf, settle: float = -np.inf,
                    cells: int = CELLS, rounds: int = ROUNDS):
    """:func:`_constant_bounds` of :data:`STEP_BLOCK` steps at a time: each step is
    bisected on its own, so its guarantee (see there) holds whatever the blocks; a path
    of more steps may get bounds that differ in the last bits (the batch a box is bounded
    in can move its rounding)."""
    n = phi.size
    if n <= STEP_BLOCK:
        return _constant_bounds(bounder, t0, t1, phi, eps, settle, cells, rounds)
    upper, lower = np.empty(n), np.empty(n)
    for a in range(0, n, STEP_BLOCK):
        s = slice(a, a + STEP_BLOCK)
        upper[s], lower[s] = _constant_bounds(bounder, t0[s], t1[s], phi[s], eps, settle,
                                              cells, rounds)
    return upper, lower


def _constant_bounds(bounder, t0, t1, phi, eps, settle, cells, rounds):
    """``(upper, lower)``: per ``i``, an upper bound of the criterion over
    ``[t0[i], t1[i]]`` at the constant ``phi[i]`` when every constraint is proved there
    (else nan), and a proved lower bound of its maximum there (all at once).

    The step is cut into ``cells`` T-cells; a cell is halved again while it is undecided
    or its upper bound exceeds the best proved lower bound of the step's maximum (the
    largest ``L`` of its cells) by more than ``eps``, up to ``rounds`` times — so the
    bound is within about ``eps`` of the true maximum where the rounds suffice.  A cell
    whose upper bound is at most ``settle`` is not cut again (a bound below it is good
    enough for the caller; ``eps = inf``: only undecided cells are cut)."""
    n = phi.size
    cuts = t0[:, None] + (t1 - t0)[:, None] * np.linspace(0.0, 1.0, cells + 1)[None, :]
    cuts[:, 0], cuts[:, -1] = t0, t1
    lo, hi = cuts[:, :-1].ravel(), cuts[:, 1:].ravel()
    owner = np.repeat(np.arange(n), cells)
    worst = np.full(n, -np.inf)  # the largest upper bound of the cells settled
    floor = np.full(n, -np.inf)  # a proved lower bound of each step's maximum
    dead = np.zeros(n, bool)
    for r in range(rounds + 1):
        status = np.empty(owner.size, object)
        L, U = np.empty(owner.size), np.empty(owner.size)
        for a in range(0, owner.size, CHUNK):
            s = slice(a, a + CHUNK)
            p = phi[owner[s]]
            b = bounder(p, p, lo[s], hi[s])
            status[s], L[s], U[s] = b.status, b.L, b.U
        dead[owner[status == compare.FALSE]] = True
        proved = status == compare.TRUE
        np.maximum.at(floor, owner[proved], L[proved])
        with np.errstate(invalid="ignore"):
            tight = proved & ((U <= floor[owner] + eps) | (U <= settle))
        last = r == rounds
        done = proved & (tight | last)
        np.maximum.at(worst, owner[done], U[done])
        split = ~done & ~dead[owner]
        if last:
            dead[owner[split]] = True  # undecided after the last round
        if not split.any() or last:
            break
        mid = 0.5 * (lo[split] + hi[split])
        owner = np.concatenate([owner[split], owner[split]])
        lo, hi = np.concatenate([lo[split], mid]), np.concatenate([mid, hi[split]])
    return np.where(dead | ~np.isfinite(worst), np.nan, worst), floor
