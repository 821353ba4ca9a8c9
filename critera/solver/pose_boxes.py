"""Certified cells: one φ feasible for every partial pose of a box of poses.

A map's grid point stands for itself only.  A *cell* — the box of partial poses around
it, e.g. ``[x − h/2, x + h/2] × [y − h/2, y + h/2]`` — is certified at ``φ`` when every
enabled constraint is proved, with interval arithmetic, on the whole box × {φ}: wherever
the part lands inside the cell, the machine can work with that φ.  The box is bisected
(along its non-degenerate coordinates) for a few levels where the first test is
undecided; the cell is certified only if every piece is proved.
"""

from __future__ import annotations

import numpy as np

from critera.intervals import compare
from critera.plugin.specs import classify_in_order

#: levels of bisection of an undecided cell (each level halves every wide coordinate)
DEPTH = 3
BATCH_BOXES = 65_536


def certify_boxes(funcs, lo: np.ndarray, hi: np.ndarray, phi: np.ndarray,
                  depth: int = DEPTH) -> np.ndarray:
    """``ok[i]`` True only where every constraint of ``funcs`` (a pose problem's
    :class:`~critera.evaluation.ProblemFunctions`, constant load) holds at ``φ = phi[i]``
    for every partial pose of the box ``[lo[i], hi[i]]`` ((n, 5): x, y, z, ψ, θ); False
    where it could not be proved (nan ``phi``: False)."""
    lo, hi, phi = np.asarray(lo, float), np.asarray(hi, float), np.asarray(phi, float)
    ok = np.isfinite(phi)
    owner = np.flatnonzero(ok)
    blo, bhi = lo[owner], hi[owner]
    for level in range(depth + 1):
        if owner.size == 0:
            break
        st = _status(funcs, blo, bhi, phi[owner])
        last = level == depth
        fail = (st == compare.FALSE) | ((st == compare.UNDECIDED) & last)
        ok[owner[fail]] = False
        und = np.flatnonzero((st == compare.UNDECIDED) & ok[owner])
        if last or und.size == 0:
            break
        owner, blo, bhi = _halve(owner[und], blo[und], bhi[und])
    return ok


def _halve(owner, lo, hi):
    """Every box cut in two along each of its wide coordinates (2**d pieces)."""
    for j in range(lo.shape[1]):
        wide = hi[:, j] > lo[:, j]
        if not wide.any():
            continue
        w = np.flatnonzero(wide)
        mid = 0.5 * (lo[w, j] + hi[w, j])
        lo2, hi2 = lo[w].copy(), hi[w].copy()
        hi[w, j] = mid
        lo2[:, j] = mid
        owner = np.concatenate([owner, owner[w]])
        lo, hi = np.concatenate([lo, lo2]), np.concatenate([hi, hi2])
    return owner, lo, hi


def _status(funcs, lo, hi, phi) -> np.ndarray:
    """The constraints' joint state on each box (1 proved, −1 violated, 0 undecided)."""
    out = np.empty(lo.shape[0], np.int8)
    for a in range(0, lo.shape[0], BATCH_BOXES):
        b = min(lo.shape[0], a + BATCH_BOXES)
        ictx = funcs.pose_box_context(lo[a:b], hi[a:b], phi[a:b], phi[a:b])
        cls = classify_in_order(funcs.constraints, ictx,
                                np.ones((b - a, len(funcs.constraints)), np.int8))
        out[a:b] = cls.min(axis=1) if cls.shape[1] else 1
    return out
