"""Bounding: classify a batch of boxes by every constraint and enclose the criterion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from critera.intervals import compare


@dataclass
class BoxBounds:
    """Per box: ``status`` (1 certainly feasible, -1 certainly infeasible, 0
    undecided), the criterion enclosure ``[L, U]`` (−inf/+inf where unknown),
    ``violated`` (index of a constraint proved violated on the box, or −1) and
    ``undecided`` (bool (n, k): which constraints are still undecided)."""

    status: np.ndarray
    L: np.ndarray
    U: np.ndarray
    violated: np.ndarray
    undecided: np.ndarray


class Bounder:
    """Evaluates boxes φ × T through the registry's constraints and the criterion.

    Guarantee: ``status == 1`` only where every enabled constraint is proved on
    the whole box; ``status == -1`` only where one is proved violated on the
    whole box; ``L ≤ C ≤ U`` at every point of every box not proved infeasible.
    """

    def __init__(self, funcs):
        self.funcs = funcs
        self.B = funcs.backend
        self.constraints = funcs.constraints
        self.evaluated = 0

    def __call__(self, phi_lo, phi_hi, T_lo, T_hi) -> BoxBounds:
        B = self.B
        n = phi_lo.shape[0]
        self.evaluated += n
        phi = B.interval(phi_lo, phi_hi)
        T = B.interval(np.broadcast_to(T_lo, (n,)).astype(float), np.broadcast_to(T_hi, (n,)).astype(float))
        ictx = self.funcs.interval_context(phi, T)
        cls = np.stack([np.broadcast_to(np.asarray(c.classify(ictx), np.int8), (n,))
                        for c in self.constraints], axis=1) if self.constraints else np.ones((n, 0), np.int8)
        status = cls.min(axis=1) if cls.shape[1] else np.ones(n, np.int8)
        violated = np.where(status == compare.FALSE, np.argmin(cls, axis=1), -1)
        C = self.funcs.criterion_interval(ictx)
        L = np.where(np.isnan(C.lo), -np.inf, C.lo)
        U = np.where(np.isnan(C.hi), np.inf, C.hi)
        return BoxBounds(status, L, U, violated, cls == compare.UNDECIDED)
