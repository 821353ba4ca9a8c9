"""The box buffer of the branch-and-bound: a structure of arrays of φ-boxes."""

from __future__ import annotations

import numpy as np


class Frontier:
    """Live φ-boxes ``[lo, hi]`` with what their parent proved: the criterion's
    lower bound ``lb`` (−inf for new boxes) and the constraint states ``known``
    (int8 (n, k); 1 = proved on the parent, hence on the box), kept as arrays
    (no per-box objects).

    ``pop_all()`` hands every live box to the caller in one batch; the caller
    ``push``es back what it keeps.
    """

    def __init__(self, lo=(), hi=(), n_constraints: int = 0):
        self.lo = np.asarray(lo, dtype=float).ravel()
        self.hi = np.asarray(hi, dtype=float).ravel()
        self.lb = np.full(self.lo.shape, -np.inf)
        self.known = np.zeros((self.lo.size, n_constraints), np.int8)

    def __len__(self) -> int:
        return self.lo.shape[0]

    def push(self, lo, hi, lb, known) -> None:
        self.lo = np.concatenate([self.lo, np.asarray(lo, float).ravel()])
        self.hi = np.concatenate([self.hi, np.asarray(hi, float).ravel()])
        self.lb = np.concatenate([self.lb, np.asarray(lb, float).ravel()])
        self.known = np.concatenate([self.known, known])

    def pop_all(self):
        """``(lo, hi, lb, known)`` of every live box; the frontier is then empty."""
        out = self.lo, self.hi, self.lb, self.known
        self.lo, self.hi, self.lb = np.empty(0), np.empty(0), np.empty(0)
        self.known = self.known[:0]
        return out
