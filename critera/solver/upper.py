"""Upper-bound finder: candidate points φ₀ for rigorous upper bounds.

The finder only *proposes* points, using plain point arithmetic (uncertified);
the loop evaluates each candidate as the degenerate box ``{φ₀}`` (× the step's
T-range), so the upper bound it yields and its feasibility are certified like
any box.  Deterministic for a given seed.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

PointEval = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]  # φ -> (feasible, criterion)


class UpperBoundFinder:
    """Seeds from a grid refined around its best feasible points, then box midpoints.

    ``point_eval(phi)`` returns ``(feasible, criterion)`` arrays for an array of φ.
    """

    def __init__(self, point_eval: PointEval | None = None, seed: int = 0, n_seed: int = 8,
                 grid: int = 256, keep: int = 4, rounds: int = 3, per_round: int = 32,
                 per_iteration: int = 8):
        self.point_eval = point_eval
        self.rng = np.random.default_rng(seed)
        self.n_seed, self.grid, self.keep = n_seed, grid, keep
        self.rounds, self.per_round = rounds, per_round
        self.per_iteration = per_iteration

    def _random_points(self, lo, hi, count) -> np.ndarray:
        w = hi - lo
        total = w.sum()
        if w.size == 0:
            return np.empty(0)
        if total <= 0:
            return 0.5 * (lo + hi)
        u = np.sort(self.rng.random(count)) * total
        cum = np.cumsum(w)
        k = np.minimum(np.searchsorted(cum, u, side="right"), w.size - 1)
        return lo[k] + np.clip(u - (cum - w)[k], 0.0, w[k])

    def seeds(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Random points and a refined grid over the union of the boxes ``[lo, hi]``
        (the boxes' midpoints instead of the grid when there is no point evaluator)."""
        pts = self._random_points(lo, hi, self.n_seed)
        if self.point_eval is None or lo.size == 0:
            return np.concatenate([pts, 0.5 * (lo + hi)])
        total = float(np.sum(hi - lo))
        grid = _union_grid(lo, hi, self.grid) if total > 0 else 0.5 * (lo + hi)
        best = self._best(grid)
        step = total / self.grid
        offsets = np.linspace(-1.0, 1.0, self.per_round)
        found = [best]
        for _ in range(self.rounds):
            if best.size == 0:
                break
            trial = (best[:, None] + step * offsets[None, :]).ravel()
            trial = trial[_inside(trial, lo, hi)]
            best = self._best(np.concatenate([best, trial]))
            found.append(best)
            step *= 2.0 / self.per_round
        return np.concatenate([pts] + found)

    def _best(self, phi: np.ndarray) -> np.ndarray:
        ok, crit = self.point_eval(phi)
        good = ok & np.isfinite(crit)
        if not good.any():
            return np.empty(0)
        idx = np.flatnonzero(good)
        order = idx[np.argsort(crit[idx], kind="stable")[: self.keep]]
        return phi[order]

    def candidates(self, lo: np.ndarray, hi: np.ndarray, L: np.ndarray) -> np.ndarray:
        """Midpoints of the most promising boxes (lowest inherited lower bound first)."""
        if lo.size == 0:
            return np.empty(0)
        order = np.argsort(L, kind="stable")[: self.per_iteration]
        return 0.5 * (lo[order] + hi[order])


def _union_grid(lo, hi, count) -> np.ndarray:
    """``count`` equispaced points over the union of the disjoint sorted boxes."""
    w = hi - lo
    cum = np.cumsum(w)
    u = np.linspace(0.0, cum[-1], count)
    k = np.minimum(np.searchsorted(cum, u, side="right"), w.size - 1)
    return lo[k] + np.clip(u - (cum - w)[k], 0.0, w[k])


def _inside(phi, lo, hi) -> np.ndarray:
    """Which φ lie in the union of the disjoint sorted boxes."""
    k = np.searchsorted(lo, phi, side="right") - 1
    k = np.clip(k, 0, lo.size - 1)
    return (phi >= lo[k]) & (phi <= hi[k])
