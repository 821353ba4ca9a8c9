"""Bounding: classify a batch of boxes by every constraint and enclose the criterion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from critera.intervals import compare
from critera.plugin.specs import classify_in_order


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

    def __call__(self, phi_lo, phi_hi, T_lo, T_hi, known=None, smear: bool = False,
                 criterion: bool = True, cut=None, mean_value: bool | None = None) -> BoxBounds:
        """Bound the boxes ``[phi_lo, phi_hi] × [T_lo, T_hi]``.

        ``known`` (int8 (n, k), optional) holds constraint states already proved
        on a parent box: a constraint proved (``1``) on a box holds on its
        sub-boxes, so only the undecided ones (``0``) are evaluated again.
        ``smear``: also return the context's split heuristic (``smear_phi``,
        ``smear_T``; see :meth:`IntervalContext.smear`).  ``criterion=False``: the
        constraints only (``L``, ``U`` are −inf, +inf).  ``cut`` (per box, optional):
        the criterion is first bounded by τ's direct enclosure alone; only the boxes
        whose ``L`` does not exceed their ``cut`` (and not proved infeasible) are
        bounded again with the mean-value form — the others keep the wider bounds,
        which are still bounds (and their smear is 0).
        """
        if cut is not None and criterion:
            return self._two_stage(phi_lo, phi_hi, T_lo, T_hi, known, smear, cut)
        B = self.B
        n = phi_lo.shape[0]
        k = len(self.constraints)
        self.evaluated += n
        T_lo = np.broadcast_to(np.asarray(T_lo, float), (n,))
        T_hi = np.broadcast_to(np.asarray(T_hi, float), (n,))
        ictx = self.funcs.interval_context(B.wrap(phi_lo, phi_hi), B.wrap(T_lo.copy(), T_hi.copy()),
                                           mean_value=mean_value)
        cls = np.zeros((n, k), np.int8) if known is None else known.copy()
        # one batch over all boxes; inherited answers are kept; each constraint sees the
        # states of those before it (ictx.states_so_far)
        classify_in_order(self.constraints, ictx, cls, cls == compare.UNDECIDED)
        status = cls.min(axis=1) if k else np.ones(n, np.int8)
        violated = np.where(status == compare.FALSE, np.argmin(cls, axis=1) if k else -1, -1)
        if criterion:
            C = self.funcs.criterion_interval(ictx)
            L = np.where(np.isnan(C.lo), -np.inf, C.lo)
            U = np.where(np.isnan(C.hi), np.inf, C.hi)
        else:
            L, U = np.full(n, -np.inf), np.full(n, np.inf)
        if smear:
            s_phi, s_T = ictx.smear()
        else:
            s_phi = s_T = None
        return BoxBounds(status, L, U, violated, cls, s_phi, s_T)

    def _two_stage(self, phi_lo, phi_hi, T_lo, T_hi, known, smear, cut) -> BoxBounds:
        """:meth:`__call__` with ``cut``: the direct bounds first (boxes with a finite
        ``cut`` only), the mean-value form only where they leave a box that could still
        be kept."""
        n = phi_lo.shape[0]
        T_lo = np.broadcast_to(np.asarray(T_lo, float), (n,))
        T_hi = np.broadcast_to(np.asarray(T_hi, float), (n,))
        cut = np.broadcast_to(np.asarray(cut, float), (n,))
        k = len(self.constraints)
        out = BoxBounds(np.zeros(n, np.int8), np.full(n, -np.inf), np.full(n, np.inf),
                        np.full(n, -1), np.zeros((n, k), np.int8) if known is None else known.copy(),
                        np.zeros(n) if smear else None, np.zeros(n) if smear else None)
        fin = np.flatnonzero(np.isfinite(cut))
        redo = np.flatnonzero(~np.isfinite(cut))
        if fin.size:
            first = self(phi_lo[fin], phi_hi[fin], T_lo[fin], T_hi[fin], out.cls[fin],
                         mean_value=False)
            _put(out, fin, first, smear=False)
            keep = ~(first.L > cut[fin]) & (first.status != compare.FALSE)
            redo = np.concatenate([redo, fin[keep]])
            self.evaluated -= int(keep.sum())  # one box, bounded in two stages
        if redo.size:
            b = self(phi_lo[redo], phi_hi[redo], T_lo[redo], T_hi[redo], out.cls[redo],
                     smear=smear)
            L0, U0 = out.L[redo], out.U[redo]
            _put(out, redo, b, smear)
            out.L[redo] = np.maximum(L0, b.L)  # both are bounds: keep the tighter
            out.U[redo] = np.minimum(U0, b.U)
        return out


def _put(out: BoxBounds, idx, b: BoxBounds, smear: bool) -> None:
    out.status[idx], out.violated[idx], out.cls[idx] = b.status, b.violated, b.cls
    out.L[idx], out.U[idx] = b.L, b.U
    if smear:
        out.smear_phi[idx], out.smear_T[idx] = b.smear_phi, b.smear_T


#: the least number of time samples in one iteration for which they are bounded in two
#: stages (the candidate points first, then the rest with a cut)
TWO_STAGE_MIN = 2048


class CellBounder(Bounder):
    """The bounder of the branch-and-bound loop: bounds the active cells of the buffer.

    Besides each cell's bounds over range × cell, a cell over a T-interval that the
    box bound left undecided or unbounded is also bounded at its centre time: a
    constant φ's worst criterion over the step is at least its criterion at any one
    time (kept as the cell's ``L``), and a constraint proved violated for every φ of the
    range at that time is returned to the closing rule, which rules the range out.
    Guarantee: every bound it sets holds on its cell (range × cell); it decides nothing.
    """

    def bound_active(self, F, boxes, cut=None, tiles=None):
        """Evaluate the active cells (candidate points, other time samples and T-cells in
        separate batches: a batch of samples needs no derivatives in T), count the boxes
        per problem in ``boxes``; returns ``(cells, violated)``, the cells proved to
        violate constraint ``violated`` for every φ of their range at their centre time
        (or None).  With ``cut`` (per problem: a level above which a range leaves by
        bound and cannot lower the problem's lower bound), a time sample whose direct
        bound is already above it skips the mean-value form (:meth:`Bounder.__call__`'s
        ``cut``); an upper bound proved in this very call, by a candidate point feasible
        on its whole problem (``tiles``), lowers the level too."""
        thin = F.c_Tlo == F.c_Thi
        pts = F.r_point[F.c_owner]
        dead = None
        level = cut
        # two stages pay on big batches only (each batch costs a few ms whatever its size)
        big = cut is not None and int(np.count_nonzero(F.c_active & thin)) >= TWO_STAGE_MIN
        batches = (((F.c_active & thin & pts, "points"), (F.c_active & thin & ~pts, "samples"))
                   if big else ((F.c_active & thin, "thin"),)) + ((F.c_active & ~thin, "cells"),)
        for act, kind in batches:
            act = np.flatnonzero(act)
            if act.size == 0:
                continue
            own = F.c_owner[act]
            b = self(F.r_lo[own], F.r_hi[own], F.c_Tlo[act], F.c_Thi[act], F.c_known[act],
                     smear=True, cut=level[F.r_step[own]] if kind == "samples" else None)
            np.add.at(boxes, F.r_step[own], 1)
            F.c_L[act] = np.maximum(F.c_L[act], b.L)
            F.c_U[act] = np.minimum(F.c_U[act], b.U)
            F.c_known[act] = b.cls
            F.c_status[act] = b.status
            F.c_violated[act] = b.violated
            F.c_sphi[act], F.c_sT[act] = b.smear_phi, b.smear_T
            F.c_active[act] = False
            if kind == "points" and tiles is not None:
                # a candidate point proved feasible at the single time of its problem:
                # its U bounds that problem's optimum (the closing rule takes it next)
                ok = (b.status == compare.TRUE) & tiles[F.r_step[own]]
                upper = np.full(cut.size, np.inf)
                np.minimum.at(upper, F.r_step[own[ok]], b.U[ok])
                level = np.minimum(cut, upper)
            if kind == "cells":
                dead = self._centre_time_bounds(F, act, b, boxes)
        return dead

    def _centre_time_bounds(self, F, act, b, boxes):
        """Bound the cells ``act`` the box bound ``b`` left undecided or unbounded at
        their centre time: the criterion there raises their ``L``; returns
        ``(cells, violated)`` where a constraint is violated for every φ (or None)."""
        sel = np.flatnonzero((b.status == compare.UNDECIDED) | ~np.isfinite(b.U))
        if sel.size == 0:
            return None
        cells = act[sel]
        own = F.c_owner[cells]
        Tc = 0.5 * (F.c_Tlo[cells] + F.c_Thi[cells])
        bt = self(F.r_lo[own], F.r_hi[own], Tc, Tc.copy())
        np.add.at(boxes, F.r_step[own], 1)
        F.c_L[cells] = np.maximum(F.c_L[cells], bt.L)
        dead = bt.status == compare.FALSE
        if not dead.any():
            return None
        return cells[dead], bt.violated[dead]
