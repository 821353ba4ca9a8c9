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

The batch solver's answers get the same bound at each pose (:func:`batch_bounds`, every
pose of a chunk bounded together), and a map's points a bound over their whole cell, the
box of poses around the grid point (:func:`cell_bounds`): for every robot and every pose
within the tracking box of every pose of the cell, on the point's certified φ-range.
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
#: a map's cells (boxes of poses, often far wider than a pose's φ-range): rounds of
#: refinement, and boxes cut per cell and round (the infinite enclosures too), along the
#: pose only (the φ-range keeps its first pieces: cutting it too doubled the boxes and
#: left the bound where it was)
CELL_ROUNDS = 8
CELL_TOP = 4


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


def _split(boxes, first: int = 0):
    """Each box ``(lo_0, hi_0, lo_1, hi_1, …, owner)`` (φ and T, or φ and the partial
    pose) cut in two along each of its coordinates from number ``first`` on that is
    wide: the pieces cover the box."""
    for j in range(2 * first, len(boxes) - 1, 2):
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


def _bounds(funcs, boxes, nominal, m: int, upper=None, rounds: int = ROUNDS, top: int = 1,
            cut_infinite: bool = False, first: int = 0) -> list:
    """The largest upper bound over each owner's boxes (``m`` owners), refined for
    ``rounds`` rounds: each owner's ``top`` boxes with the largest bounds, where those are
    above ``nominal`` (its nominal upper bound) and finite (or, with ``cut_infinite``,
    infinite too), are cut (along the coordinates from number ``first`` on) and bounded
    again.  The boxes always cover what they covered.
    ``upper(funcs, *bounds)``: the bound over each box (:func:`_upper`, boxes φ × T, by
    default)."""
    upper = _upper if upper is None else upper
    own_at = len(boxes) - 1
    U = upper(funcs, *boxes[:own_at])
    for _ in range(rounds):
        own = boxes[own_at]
        order = np.lexsort((-U, own))  # per owner, its largest bounds first
        starts = np.r_[True, own[order][1:] != own[order][:-1]]
        rank = np.arange(order.size) - np.maximum.accumulate(np.where(starts, np.arange(order.size), 0))
        top_idx = order[rank < top]
        wide = np.zeros(top_idx.size, bool)
        for j in range(2 * first, own_at, 2):
            wide |= boxes[j + 1][top_idx] > boxes[j][top_idx]
        finite = ~np.isnan(U[top_idx]) if cut_infinite else np.isfinite(U[top_idx])
        cut_idx = top_idx[wide & (U[top_idx] > nominal[own[top_idx]]) & finite]
        if not cut_idx.size:
            break
        keep = np.ones(U.size, bool)
        keep[cut_idx] = False
        new = _split([a[cut_idx] for a in boxes], first)
        U = np.concatenate([U[keep], upper(funcs, *new[:own_at])])
        boxes = [np.concatenate([a[keep], b]) for a, b in zip(boxes, new)]
    best = np.full(m, -np.inf)
    np.maximum.at(best, boxes[own_at], U)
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


def _many_pieces(lo: np.ndarray, hi: np.ndarray, k: int):
    """``k`` pieces covering each range ``[lo[i], hi[i]]`` (one for a point), as
    ``(piece_lo, piece_hi, owner)``: consecutive pieces of a range share their edge, the
    first starts at ``lo[i]`` and the last ends at ``hi[i]``."""
    counts = np.where(hi > lo, k, 1)
    owner = np.repeat(np.arange(lo.size), counts)
    j = np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)
    c, a, b = counts[owner], lo[owner], hi[owner]
    p_lo, p_hi = a + (b - a) * (j / c), a + (b - a) * ((j + 1) / c)
    first, last = j == 0, j == c - 1
    p_lo[first], p_hi[last] = a[first], b[last]
    return p_lo, p_hi, owner


def _bounded(answers):
    """The indices of the answers with a certified φ-range, their ranges (m, 2) and their
    nominal upper bounds (−inf: none)."""
    idx = [i for i, a in enumerate(answers) if a is not None and a.phi_range is not None]
    rng = np.array([answers[i].phi_range for i in idx], float).reshape(-1, 2)
    nominal = np.array([-np.inf if answers[i].upper_bound is None else answers[i].upper_bound
                        for i in idx], float)
    return idx, rng, nominal


def _range_pieces(funcs, answers):
    """``(idx, nominal, piece_lo, piece_hi, owner)``: the answers with a certified φ-range
    (:func:`_bounded`) and :data:`PHI_PIECES` pieces of each range (:func:`_many_pieces`,
    ``owner`` indexing ``idx``); None without tolerances or without any such answer."""
    if funcs.geometry_box is None:
        return None
    idx, rng, nominal = _bounded(answers)
    if not idx:
        return None
    return (idx, nominal) + _many_pieces(rng[:, 0], rng[:, 1], PHI_PIECES)


def batch_bounds(funcs, answers, T) -> list:
    """``upper_bound_tolerances`` of each answer of a batch of poses (``answers``: a
    :class:`~critera.solver.result.PoseAnswer` or None per pose, pose ``i`` at the time
    ``T[i]`` of the batch problem's path, :mod:`critera.solver.batch`), all owners bounded
    together.  Guarantee: every robot within the tolerances, at every pose within the
    tracking box of pose ``i``, has its criterion at most ``out[i]`` on that answer's
    certified φ-range; None without tolerances, without a range, or where no finite bound
    was found."""
    out = [None] * len(answers)
    pieces = _range_pieces(funcs, answers)
    if pieces is None:
        return out
    idx, nominal, p_lo, p_hi, own = pieces
    t = np.asarray(T, float)[np.asarray(idx)][own]
    for i, u in zip(idx, _bounds(funcs, [p_lo, p_hi, t, t.copy(), own], nominal, len(idx))):
        out[i] = u
    return out


def _upper_cells(funcs, phi_lo, phi_hi, *pose) -> np.ndarray:
    """The criterion's upper bound over each box φ × partial pose (``pose``: lo, hi of x, y,
    z, ψ, θ in turn) for every robot and pose of the tolerance and tracking boxes (+inf
    where undefined)."""
    lo, hi = np.stack(pose[0::2], axis=1), np.stack(pose[1::2], axis=1)
    out = np.empty(phi_lo.size)
    for a in range(0, phi_lo.size, BATCH):
        b = min(phi_lo.size, a + BATCH)
        with quiet():
            ictx = funcs.pose_box_context(lo[a:b], hi[a:b], phi_lo[a:b], phi_hi[a:b])
            up = np.asarray(funcs.criterion_interval(ictx, actual=True).hi, float)
        out[a:b] = np.where(np.isnan(up), np.inf, up)
    return out


def cell_bounds(funcs, lo: np.ndarray, hi: np.ndarray, answers) -> list:
    """``upper_bound_tolerances`` of each map point over its cell: ``lo``, ``hi`` (n, 5)
    bound x, y, z, ψ, θ of point ``i``'s cell, ``answers[i]`` its answer (or None);
    ``funcs``: the pose problem's (a constant load: :meth:`pose_box_context`, else a
    :class:`~critera.errors.CriteraError`).  Guarantee: every robot within the tolerances,
    at every pose within the tracking box of every pose of the cell, has its criterion at
    most ``out[i]`` on that answer's certified φ-range; None without tolerances, without a
    range, or where no finite bound was found."""
    out = [None] * len(answers)
    pieces = _range_pieces(funcs, answers)
    if pieces is None:
        return out
    idx, nominal, p_lo, p_hi, own = pieces
    at = np.asarray(idx)[own]
    lo, hi = np.asarray(lo, float)[at], np.asarray(hi, float)[at]
    boxes = [p_lo, p_hi]
    for j in range(5):
        boxes += [lo[:, j].copy(), hi[:, j].copy()]
    for i, u in zip(idx, _bounds(funcs, boxes + [own], nominal, len(idx), _upper_cells,
                                 rounds=CELL_ROUNDS, top=CELL_TOP, cut_infinite=True,
                                 first=1)):
        out[i] = u
    return out
