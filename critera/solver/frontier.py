"""The box buffer of the branch-and-bound: a structure of arrays of φ-boxes."""

from __future__ import annotations

import numpy as np


class Frontier:
    """Live φ-boxes ``[lo, hi]`` with the lower bound ``lb`` inherited from their
    parent (−inf for new boxes), kept as float arrays (no per-box objects).

    ``pop_all()`` hands every live box to the caller in one batch; the caller
    ``push``es back what it keeps.
    """

    def __init__(self, lo=(), hi=(), lb=None):
        self.lo = np.asarray(lo, dtype=float).ravel()
        self.hi = np.asarray(hi, dtype=float).ravel()
        self.lb = np.full(self.lo.shape, -np.inf) if lb is None else np.asarray(lb, float).ravel()

    def __len__(self) -> int:
        return self.lo.shape[0]

    def push(self, lo, hi, lb) -> None:
        self.lo = np.concatenate([self.lo, np.asarray(lo, float).ravel()])
        self.hi = np.concatenate([self.hi, np.asarray(hi, float).ravel()])
        self.lb = np.concatenate([self.lb, np.asarray(lb, float).ravel()])

    def pop_all(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = self.lo, self.hi, self.lb
        self.lo, self.hi, self.lb = np.empty(0), np.empty(0), np.empty(0)
        return out
