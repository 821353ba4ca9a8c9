"""The criterion's bound over the tolerance and tracking boxes, for the certified answers.

The branch-and-bound closes the criterion's bracket ``[LB, UB]`` for the nominal robot at
the commanded poses (its accuracy ε is the nominal robot's).  Where tolerances move the
joints or the pose (:func:`critera.model.tolerance.geometry_box`), each certified answer
also gets ``upper_bound_tolerances``: an upper bound of the criterion for **every** robot
within the tolerances at **every** pose within the tracking box, on the answer's certified
φ-range (a pose) or on its φ-range at every T of the step (a trajectory step), from the
criterion's enclosures over those boxes (``ProblemFunctions.criterion_interval(…,
actual=True)``, :mod:`critera.kinematics.tolerance_box`) on the range cut into a few pieces
(and the step into a few T-cells).  Guarantee: every such robot and pose has its criterion
at most that bound there; None where no finite bound was found.
"""

from __future__ import annotations

import math

import numpy as np

from critera.intervals.fpstate import quiet

#: pieces of a certified φ-range, and T-cells of a step, the bound starts from; rounds of
#: refinement of the boxes that carry the bound
PHI_PIECES = 4
T_PIECES = 16
ROUNDS = 8
BATCH = 16_384


def _pieces(lo: float, hi: float, k: int):
    """``k`` pieces covering ``[lo, hi]`` (one for a point), as (lo, hi) arrays."""
    if not hi > lo:
        return np.array([lo]), np.array([hi])
    edges = np.linspace(lo, hi, k + 1)
    edges[0], edges[-1] = lo, hi
    return edges[:-1].copy(), edges[1:].copy()


def _upper(funcs, phi_lo, phi_hi, T_lo, T_hi) -> np.ndarray:
    """The criterion's upper bound over each box for every robot and pose of the
    tolerance and tracking boxes (+inf where undefined)."""
    B = funcs.backend
    out = np.empty(phi_lo.size)
    for a in range(0, phi_lo.size, BATCH):
        b = min(phi_lo.size, a + BATCH)
        with quiet():
            ictx = funcs.interval_context(B.wrap(phi_lo[a:b].copy(), phi_hi[a:b].copy()),
                                          B.wrap(T_lo[a:b].copy(), T_hi[a:b].copy()))
            hi = np.asarray(funcs.criterion_interval(ictx, actual=True).hi, float)
        out[a:b] = np.where(np.isnan(hi), np.inf, hi)
    return out


def _split(boxes):
    """Each box ``(φ_lo, φ_hi, T_lo, T_hi, owner)`` cut in two along each of φ and T that
    is wide: the pieces cover the box."""
    for j in (0, 2):
        lo, hi = boxes[j], boxes[j + 1]
        w = np.flatnonzero(hi > lo)
        if not w.size:
            continue
        mid = 0.5 * (lo[w] + hi[w])
        second = [a[w].copy() for a in boxes]
        boxes[j + 1][w] = mid
        second[j] = mid
        boxes = [np.concatenate([a, b]) for a, b in zip(boxes, second)]
    return boxes


def _bounds(funcs, boxes, nominal, m: int) -> list:
    """The largest upper bound over each owner's boxes (``m`` owners), refined for
    :data:`ROUNDS` rounds: each owner's box that carries its bound, where that is above
    ``nominal`` (its nominal upper bound), is cut and bounded again.  The boxes always
    cover what they covered."""
    U = _upper(funcs, *boxes[:4])
    for _ in range(ROUNDS):
        own = boxes[4]
        order = np.lexsort((-U, own))  # per owner, its largest bound first
        first = order[np.r_[True, own[order][1:] != own[order][:-1]]]
        wide = (boxes[1][first] > boxes[0][first]) | (boxes[3][first] > boxes[2][first])
        cut_idx = first[wide & (U[first] > nominal[own[first]]) & np.isfinite(U[first])]
        if not cut_idx.size:
            break
        keep = np.ones(U.size, bool)
        keep[cut_idx] = False
        new = _split([a[cut_idx] for a in boxes])
        U = np.concatenate([U[keep], _upper(funcs, *new[:4])])
        boxes = [np.concatenate([a[keep], b]) for a, b in zip(boxes, new)]
    best = np.full(m, -np.inf)
    np.maximum.at(best, boxes[4], U)
    return [_finite(v) for v in best]


def _finite(x: float):
    return float(x) if math.isfinite(x) else None


def pose_bound(funcs, answer):
    """``upper_bound_tolerances`` of a pose's answer (None without tolerances or a range)."""
    if funcs.geometry_box is None or answer is None or answer.phi_range is None:
        return None
    lo, hi = _pieces(*answer.phi_range, PHI_PIECES)
    z = np.zeros(lo.size)
    nominal = np.array([answer.upper_bound if answer.upper_bound is not None else -np.inf])
    return _bounds(funcs, [lo, hi, z, z.copy(), np.zeros(lo.size, int)], nominal, 1)[0]


def step_bounds(funcs, steps) -> list:
    """``upper_bound_tolerances`` of each step (certified representatives, in order; None
    for a step not certified, or without tolerances)."""
    out = [None] * len(steps)
    if funcs.geometry_box is None:
        return out
    parts, index = [], []
    for i, s in enumerate(steps):
        if s.status != "ok" or s.phi_range is None:
            continue
        plo, phi = _pieces(*s.phi_range, PHI_PIECES)
        tlo, thi = _pieces(float(s.t0), float(s.t1), T_PIECES)
        P, T = np.meshgrid(np.arange(plo.size), np.arange(tlo.size), indexing="ij")
        parts.append((plo[P.ravel()], phi[P.ravel()], tlo[T.ravel()], thi[T.ravel()],
                      np.full(P.size, len(index))))
        index.append(i)
    if not parts:
        return out
    boxes = [np.concatenate([p[j] for p in parts]) for j in range(5)]
    nominal = np.array([steps[i].upper_bound if steps[i].upper_bound is not None else -np.inf
                        for i in index])
    for i, u in zip(index, _bounds(funcs, boxes, nominal, len(index))):
        out[i] = u
    return out

