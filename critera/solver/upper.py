"""Upper-bound finder: rigorous upper bounds at candidate points φ₀.

A candidate is evaluated as the degenerate box ``{φ₀}`` (× the step's T-range),
so its upper bound and its feasibility are certified like any box.
"""

from __future__ import annotations

import numpy as np


class UpperBoundFinder:
    """Seeds and refreshes candidate points; deterministic for a given seed."""

    def __init__(self, seed: int = 0, n_seed: int = 32):
        self.rng = np.random.default_rng(seed)
        self.n_seed = n_seed

    def seeds(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """``n_seed`` random points in the union of the boxes, plus their midpoints."""
        w = hi - lo
        if w.size == 0:
            return np.empty(0)
        total = w.sum()
        if total <= 0:
            return 0.5 * (lo + hi)
        u = np.sort(self.rng.random(self.n_seed)) * total
        k = np.minimum(np.searchsorted(np.cumsum(w), u, side="right"), w.size - 1)
        start = np.cumsum(w) - w
        pts = lo[k] + np.clip(u - start[k], 0.0, w[k])
        return np.concatenate([pts, 0.5 * (lo + hi)])

    def candidates(self, lo: np.ndarray, hi: np.ndarray, L: np.ndarray, limit: int = 64) -> np.ndarray:
        """Midpoints of the most promising boxes (lowest lower bound first)."""
        if lo.size == 0:
            return np.empty(0)
        order = np.argsort(L, kind="stable")[:limit]
        return 0.5 * (lo[order] + hi[order])
