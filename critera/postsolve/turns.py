"""The turns of a φ law at its step boundaries: can the machine turn there?

A law is constant on each step, so at the boundary ``T_k`` between steps ``k`` and
``k + 1`` the platform turns from ``φ_k`` to ``φ_{k+1}`` (on the continuous branch of
:mod:`critera.postsolve.unwrap`). Each step's certificate holds at ``T_k`` for its own
φ, not for the angles in between: when the two lie in different parts of the feasible
set, every way of turning at that pose passes through φ where some constraint fails.

For each turn, the sweep ``[min, max] × {T_k}`` is classified by every constraint with
interval arithmetic (bisected a few times where undecided):

- ``feasible``: every φ of the sweep is proved feasible at ``T_k``;
- ``infeasible``: some sub-interval of the sweep is proved to break a constraint (named):
  turning there at that pose goes through it, whichever way is taken in between;
- ``undecided``: neither was proved.

This is a statement at the pose of ``T_k``; a controller that moves the other
coordinates while it turns is certified by ``critera verify``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from critera.intervals import compare

#: bisection levels of an undecided sweep; turns smaller than this (rad) are not checked
LEVELS = 8
MIN_TURN = 1e-12
#: turns classified together (bounds the memory of a long path)
TURNS_PER_BATCH = 4096


def forget_thin_times(owner) -> None:
    """Forget what the problem functions ``owner`` (or a bounder's) keep per thin time (see
    :meth:`critera.evaluation.ProblemFunctions.clear_time_cache`; no certificate depends
    on it): called after each batch of boundary times, so that the memory of a long
    path's post-solve stays that of one batch (an object without it: nothing to do)."""
    clear = getattr(getattr(owner, "funcs", owner), "clear_time_cache", None)
    if clear is not None:
        clear()


@dataclass
class Turn:
    """The turn at the boundary ``T`` between steps ``step`` and ``step + 1``."""

    step: int
    T: float
    phi_from: float
    phi_to: float
    verdict: str  # "feasible", "infeasible", "undecided"
    constraint: str | None = None  # the constraint proved broken ("infeasible")

    def to_json(self) -> dict:
        return {"step": self.step, "T": self.T, "phi_from": self.phi_from,
                "phi_to": self.phi_to, "verdict": self.verdict, "constraint": self.constraint}

    def describe(self) -> str:
        d = math.degrees(self.phi_to - self.phi_from)
        what = {"infeasible": f"through φ proved to break {self.constraint}",
                "undecided": "through φ not proved feasible"}[self.verdict]
        return (f"at T = {self.T:.6g} (steps {self.step} → {self.step + 1}) the law turns φ by "
                f"{d:+.4f}° ({math.degrees(self.phi_from):.4f}° → "
                f"{math.degrees(self.phi_to):.4f}°) {what} at that pose")


def law_turns(bounder, steps, phi) -> list[Turn]:
    """The turns of the law ``phi`` (one φ per step, None / nan on a failed step) between
    consecutive steps ``steps`` (``t0``, ``t1``) that both have a φ and share their
    boundary, each with its verdict (see the module docstring)."""
    phi = np.array([np.nan if p is None else float(p) for p in phi])
    k = np.flatnonzero(np.isfinite(phi[:-1]) & np.isfinite(phi[1:])
                       & (np.abs(phi[1:] - phi[:-1]) > MIN_TURN))
    k = np.array([j for j in k if steps[j].t1 == steps[j + 1].t0], np.int64)
    if k.size == 0:
        return []
    T = np.array([steps[j].t1 for j in k], float)
    lo, hi = np.minimum(phi[k], phi[k + 1]), np.maximum(phi[k], phi[k + 1])
    verdict = np.empty(k.size, object)
    viol = np.empty(k.size, np.int64)
    for a in range(0, k.size, TURNS_PER_BATCH):  # each sweep on its own: batches change nothing
        s = slice(a, a + TURNS_PER_BATCH)
        verdict[s], viol[s] = sweep_verdicts(bounder, lo[s], hi[s], T[s])
        forget_thin_times(bounder)
    names = [c.name for c in bounder.constraints]
    return [Turn(int(j), float(t), float(phi[j]), float(phi[j + 1]), v,
                 names[c] if v == "infeasible" and c >= 0 else None)
            for j, t, v, c in zip(k, T, verdict, viol)]


def sweep_verdicts(bounder, lo, hi, T, feasible_only: bool = False):
    """Per sweep ``[lo, hi] × {T}``: its verdict and the constraint proved broken.  A
    sweep is feasible when every piece is proved feasible, infeasible as soon as one
    piece is proved infeasible; undecided pieces are halved up to :data:`LEVELS` times.

    ``feasible_only``: the caller needs only to know which sweeps are proved feasible
    (any other verdict is one to it).  Then, where the robot has tolerances, a sweep whose
    undecided piece has a midpoint φ that is not proved feasible on its own (the thin
    box ``[φ, φ]``) is given up, undecided: no piece holding that φ can be proved (the
    band of φ where the nominal robot is feasible and the tolerance box is not proved is
    never shrunk by halving, which only doubles its pieces).  A sweep is still called
    feasible only when every piece of it is proved so.

    A constraint proved on a piece holds on its halves and at its midpoint: those are
    bounded with the piece's states (the bounder's ``known``), so only the constraints
    still undecided are classified again."""
    n = lo.size
    verdict = np.full(n, "undecided", dtype=object)
    viol = np.full(n, -1)
    owner = np.arange(n)
    broken = np.zeros(n, bool)
    left = np.zeros(n, bool)  # a piece still undecided after the last level
    give_up = feasible_only and getattr(getattr(bounder, "funcs", None), "geometry_box", None) is not None
    known = None  # the states proved on each piece's parent
    for level in range(LEVELS + 1):
        b = bounder(lo, hi, T[owner], T[owner], known=known, criterion=False)
        bad = np.flatnonzero((b.status == compare.FALSE) & ~broken[owner])
        if bad.size:  # the first piece proved infeasible names the constraint
            o, first = np.unique(owner[bad], return_index=True)
            broken[o] = True
            verdict[o], viol[o] = "infeasible", b.violated[bad[first]]
        open_ = ~broken[owner] & ~left[owner] if give_up else ~broken[owner]
        und = np.flatnonzero((b.status == compare.UNDECIDED) & open_)
        if und.size == 0:
            break
        mid = 0.5 * (lo[und] + hi[und])
        if give_up and level < LEVELS:
            und, mid = _hopeful(bounder, und, mid, owner, T, left, b.cls)
            if und.size == 0:
                break
        halvable = (mid > lo[und]) & (mid < hi[und])
        if level == LEVELS or not halvable.all():
            left[owner[und]] = True
            und = und[halvable] if level < LEVELS else und[:0]
            mid = mid[halvable] if level < LEVELS else mid[:0]
            if und.size == 0:
                break
        owner = np.concatenate([owner[und], owner[und]])
        lo, hi = np.concatenate([lo[und], mid]), np.concatenate([mid, hi[und]])
        known = np.concatenate([b.cls[und], b.cls[und]])
    verdict[~broken & ~left] = "feasible"
    return verdict, viol


def _hopeful(bounder, und, mid, owner, T, left, cls):
    """The undecided pieces ``und`` (with midpoints ``mid``) whose midpoint is proved
    feasible as a thin box; the sweeps of the others are marked ``left`` (given up) and
    their pieces dropped.  ``cls``: the states of every piece (what is proved on a piece
    holds at its midpoint)."""
    thin = bounder(mid, mid.copy(), T[owner[und]], T[owner[und]], known=cls[und],
                   criterion=False)
    fails = thin.status != compare.TRUE
    left[owner[und[fails]]] = True
    keep = ~left[owner[und]]
    return und[keep], mid[keep]
