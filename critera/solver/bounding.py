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
    ``cls`` (int8 (n, k): the state of each constraint on each box)."""

    status: np.ndarray
    L: np.ndarray
    U: np.ndarray
    violated: np.ndarray
    cls: np.ndarray
    smear_phi: np.ndarray | None = None
    smear_T: np.ndarray | None = None

    @property
    def undecided(self) -> np.ndarray:
        return self.cls == compare.UNDECIDED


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

    def __call__(self, phi_lo, phi_hi, T_lo, T_hi, known=None, smear: bool = False) -> BoxBounds:
        """Bound the boxes ``[phi_lo, phi_hi] × [T_lo, T_hi]``.

        ``known`` (int8 (n, k), optional) holds constraint states already proved
        on a parent box: a constraint proved (``1``) on a box holds on its
        sub-boxes, so only the undecided ones (``0``) are evaluated again.
        ``smear``: also return the context's split heuristic (``smear_phi``,
        ``smear_T``; see :meth:`IntervalContext.smear`).
        """
        B = self.B
        n = phi_lo.shape[0]
        k = len(self.constraints)
        self.evaluated += n
        T_lo = np.broadcast_to(np.asarray(T_lo, float), (n,))
        T_hi = np.broadcast_to(np.asarray(T_hi, float), (n,))
        wrap = getattr(B, "wrap", B.interval)
        ictx = self.funcs.interval_context(wrap(phi_lo, phi_hi), wrap(T_lo.copy(), T_hi.copy()))
        cls = np.zeros((n, k), np.int8) if known is None else known.copy()
        for j, c in enumerate(self.constraints):
            todo = cls[:, j] == compare.UNDECIDED
            if todo.any():  # one batch over all boxes; inherited answers are kept
                new = np.broadcast_to(np.asarray(c.classify(ictx), np.int8), (n,))
                cls[:, j] = np.where(todo, new, cls[:, j])
        status = cls.min(axis=1) if k else np.ones(n, np.int8)
        violated = np.where(status == compare.FALSE, np.argmin(cls, axis=1) if k else -1, -1)
        C = self.funcs.criterion_interval(ictx)
        L = np.where(np.isnan(C.lo), -np.inf, C.lo)
        U = np.where(np.isnan(C.hi), np.inf, C.hi)
        if smear and hasattr(ictx, "smear"):
            s_phi, s_T = ictx.smear()
        else:
            s_phi = s_T = None
        return BoxBounds(status, L, U, violated, cls, s_phi, s_T)
