"""Rigorous bounds of the legs' distances over boxes of poses (docs/formats.md, "Leg
interference"): between the checked pieces of two legs (:func:`pair_gaps`), and between
each leg and each keep-out volume (:func:`keepout_gaps`).

The enclosures are computed with :mod:`critera.kinematics.segment_gaps` from the box's
enclosures of the leg vectors (the AB columns of ``M``: the near-exact ``r cos(φ + s)``
forms) and of the tool axis and ``C``.  A cheap test comes first: the distance between
the axis-aligned boxes that hold two legs' pieces (a leg and a platform cylinder) over
the whole box, rounded down, is a lower bound of theirs; a pair (leg) it proves clear
gets that bound and no more work.  Every bound returned holds at every pose of its box.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from critera.builtin.leg_points import _PAIRS, PAIR_I, PAIR_J, pair_fractions
from critera.intervals.backend import NUMPY_BACKEND
from critera.intervals.fpstate import quiet
from critera.kernel.legs import box_pair_gaps as compiled_box_pair_gaps
from critera.kernel.legs import cylinder_gaps as compiled_cylinder_gaps
from critera.kernel.legs import leg_boxes as compiled_leg_boxes
from critera.kernel.legs import segment_gaps as compiled_segment_gaps
from critera.intervals.rounding import step_down as _down
from critera.intervals.rounding import step_up as _up
from critera.kinematics.segment_gaps import (
    segment_box_gap,
    segment_cylinder_gap,
    segment_segment_gap,
)
from critera.model.body_margins import body_needs


def _exact(B, x):
    x = np.asarray(x, float)
    return B.wrap(x, x.copy())


def leg_vectors(ictx):
    """Enclosures of the leg vectors ``AB_i``: three intervals (n, 6)."""
    lo, hi = ictx.M_arrays  # (n, 6, 6), row = leg, columns 0..2 = AB_i
    return tuple(ictx.B.wrap(np.ascontiguousarray(lo[:, :, k]), np.ascontiguousarray(hi[:, :, k]))
                 for k in range(3))


def _along(B, A, AB, f):
    """``A + f·AB`` (exact ``A`` (m, 3) and ``f`` (m,), intervals ``AB`` (n, m) or (m,)):
    the three components in one addition and one multiplication, on a leading axis of
    three (the operations are elementwise: the same intervals as component by
    component)."""
    lo = [np.asarray(c.lo, float) for c in AB]
    hi = [np.asarray(c.hi, float) for c in AB]
    shape = lo[0].shape
    if len(shape) == 0 or any(a.shape != shape for a in lo + hi):
        return tuple(B.add(_exact(B, A[:, k]), B.mul(AB[k], _exact(B, f))) for k in range(3))
    At = np.asarray(A, float).T.reshape((3,) + (1,) * (len(shape) - 1) + shape[-1:])
    out = B.add(_exact(B, At), B.mul(B.wrap(np.stack(lo), np.stack(hi)), _exact(B, f)))
    olo, ohi = np.asarray(out.lo, float), np.asarray(out.hi, float)
    return tuple(B.wrap(olo[k], ohi[k]) for k in range(3))



def pair_need_interval(B, robot):
    """``(lo, hi)`` floats (15,), ``lo ≤ need ≤ hi`` for each pair: the radii plus the
    clearance, plus the tolerance margin when there is one (exact sums rounded outward,
    :mod:`critera.model.body_margins`)."""
    needs = body_needs(robot)
    if needs is not None:
        return needs.pair[0], needs.pair[1]
    legs = robot.legs
    s = B.add(B.add(_exact(B, legs.radius[PAIR_I]), _exact(B, legs.radius[PAIR_J])),
              _exact(B, np.full(15, legs.clearance)))
    return np.asarray(s.lo, float), np.asarray(s.hi, float)


def _piece_boxes(A, lo, hi, f0, f1):
    """Boxes ``(lo, hi)`` floats (n, m, 3) holding the pieces ``A + f·AB``, ``f ∈ [f0,
    f1]`` (``0 ≤ f0 ≤ f1``), for every ``AB`` in ``[lo, hi]`` (n, m, 3): the hull of the
    boxes of the two ends, each end rounded outward (one ulp per rounded operation)."""
    def end(f):
        f = f[:, None]
        if not np.any(f):
            return np.broadcast_to(A, lo.shape), np.broadcast_to(A, hi.shape)
        with quiet():
            return _down(A + _down(f * lo)), _up(A + _up(f * hi))
    (a_lo, a_hi), (b_lo, b_hi) = end(f0), end(f1)
    return np.minimum(a_lo, b_lo), np.maximum(a_hi, b_hi)


def pair_box_gaps(ictx):
    """Floats (n, 15), proved: ``dist ≥`` them between the checked pieces of the legs of
    each pair at every pose of each box: the distance between the axis-aligned boxes that
    hold the two pieces over the whole box (a cheap first test; 0 where they overlap)."""
    robot = ictx.robot
    if not robot.legs.zones:  # whole legs: the boxes of the six legs, taken in pairs
        lo, hi = _leg_boxes(ictx)
        got = compiled_box_pair_gaps(lo, hi, _PAIRS)  # the same floats, compiled
        if got is not None:
            return got
        return box_distance(lo[:, PAIR_I], hi[:, PAIR_I], lo[:, PAIR_J], hi[:, PAIR_J])
    lo, hi = ictx.M_arrays  # (n, 6, 6), row = leg, columns 0..2 = AB_i
    f0, f1 = pair_fractions(robot)
    A = robot.base
    Plo, Phi = _piece_boxes(A[PAIR_I], lo[:, PAIR_I, :3], hi[:, PAIR_I, :3], f0[:, 0], f1[:, 0])
    Qlo, Qhi = _piece_boxes(A[PAIR_J], lo[:, PAIR_J, :3], hi[:, PAIR_J, :3], f0[:, 1], f1[:, 1])
    return box_distance(Plo, Phi, Qlo, Qhi)


def _segment_gaps(B, P0, P1, Q0, Q1, skip_upper):
    """:func:`segment_segment_gap`'s bounds: through the compiled kernel (the same floats)
    where the build has it and ``B`` is the numpy backend, the numpy code otherwise."""
    if B is NUMPY_BACKEND:
        out = compiled_segment_gaps(P0, P1, Q0, Q1, skip_upper)
        if out is not None:
            return out
    return segment_segment_gap(B, P0, P1, Q0, Q1, skip_upper=skip_upper)


def _cylinder_gaps(B, P0, P1, C, W, ko, skip_upper):
    """:func:`segment_cylinder_gap`'s bounds for the cylinder ``ko``: compiled (the same
    floats) where the build has it and ``B`` is the numpy backend, the numpy code otherwise."""
    if B is NUMPY_BACKEND:
        out = compiled_cylinder_gaps(P0, P1, C, W, ko.radius, ko.start, ko.stop, skip_upper)
        if out is not None:
            return out
    return segment_cylinder_gap(B, P0, P1, C, W, ko.radius, ko.start, ko.stop,
                                skip_upper=skip_upper)


def pair_gaps(ictx, skip_upper=None):
    """``(lo, hi)`` floats (n, 15): ``lo ≤ dist ≤ hi`` between the checked pieces of the
    legs of each pair (:data:`PAIRS`), at every pose of each box (``skip_upper``: where
    ``lo`` is at least that, ``hi`` is ``inf``, not computed; the pairs whose pieces' boxes
    (:func:`pair_box_gaps`) are that far apart are left at that bound, ``lo``)."""
    robot, B = ictx.robot, ictx.B
    A = robot.base
    f0, f1 = pair_fractions(robot)
    if skip_upper is not None:
        first = pair_box_gaps(ictx)
        todo = ~(first >= np.asarray(skip_upper, float)[None, :])
        lo, hi = first.copy(), np.full(first.shape, np.inf)
        if todo.any():
            rows, cols = np.nonzero(todo)  # the open (box, pair) entries, in todo's order
            li, lj = PAIR_I[cols], PAIR_J[cols]
            Mlo, Mhi = ictx.M_arrays  # (n, 6, 6), row = leg, columns 0..2 = AB_i
            ABi = tuple(B.wrap(Mlo[rows, li, k], Mhi[rows, li, k]) for k in range(3))
            ABj = tuple(B.wrap(Mlo[rows, lj, k], Mhi[rows, lj, k]) for k in range(3))
            Ai, Aj = A[li], A[lj]
            P0, P1 = _along(B, Ai, ABi, f0[cols, 0]), _along(B, Ai, ABi, f1[cols, 0])
            Q0, Q1 = _along(B, Aj, ABj, f0[cols, 1]), _along(B, Aj, ABj, f1[cols, 1])
            lo[todo], hi[todo] = _segment_gaps(B, P0, P1, Q0, Q1,
                                               np.asarray(skip_upper, float)[cols])
        return lo, hi
    AB = leg_vectors(ictx)
    ABi = tuple(c[:, PAIR_I] for c in AB)
    ABj = tuple(c[:, PAIR_J] for c in AB)
    P0, P1 = _along(B, A[PAIR_I], ABi, f0[:, 0]), _along(B, A[PAIR_I], ABi, f1[:, 0])
    Q0, Q1 = _along(B, A[PAIR_J], ABj, f0[:, 1]), _along(B, A[PAIR_J], ABj, f1[:, 1])
    return _segment_gaps(B, P0, P1, Q0, Q1, skip_upper)




def axis_from_pose(ictx):
    """Enclosures of ``C`` and of the tool axis ``R·e_z = (sψ sθ, −cψ sθ, cθ)`` from the
    pose's intervals, (n, 1) each.  Angles the same for every box (one interval each, a
    pose problem's) are evaluated once — once per solve where the context shares a cache
    between its batches (``ictx.shared``, keyed by the angles' bounds) — and the axis
    broadcast to the boxes (the operations are elementwise: the same intervals as
    evaluated box by box)."""
    B, pose, n = ictx.B, ictx.pose, ictx.n
    col = lambda iv: _bcast(B, iv, n)  # noqa: E731
    psi, theta = pose["psi"], pose["theta"]
    C = (col(pose["x"]), col(pose["y"]), col(pose["z"]))
    if np.size(psi.lo) == 1 and np.size(theta.lo) == 1:
        return C, tuple(col(w) for w in _pose_axis_once(ictx, B, psi, theta))
    return C, _axis_of(B, col(psi), col(theta))


def _axis_of(B, psi, theta):
    """The tool axis ``(sψ sθ, −cψ sθ, cθ)`` over the intervals ``psi``, ``theta``."""
    sp, cp = B.sin(psi), B.cos(psi)
    st, ct = B.sin(theta), B.cos(theta)
    return B.mul(sp, st), B.neg(B.mul(cp, st)), ct


def _pose_axis_once(ictx, B, psi, theta):
    """:func:`_axis_of` the single intervals ``psi``, ``theta``, (1, 1) each, kept in the
    context's shared cache (where it has one) under the angles' bounds and the backend."""
    bounds = tuple(float(np.asarray(v, float).reshape(-1)[0])
                   for v in (psi.lo, psi.hi, theta.lo, theta.hi))
    shared = getattr(ictx, "shared", None)
    if any(b != b for b in bounds):  # an empty angle: nan bounds are no key
        shared = None
    key = ("leg_gaps.pose_axis", id(B)) + bounds
    if shared is not None and key in shared:
        return shared[key][1]
    W = _axis_of(B, _bcast(B, psi, 1), _bcast(B, theta, 1))
    if shared is not None:
        shared[key] = (B, W)  # B held: its id stays its own while the entry lives
    return W


def _bcast(B, iv, n):
    lo = np.broadcast_to(np.asarray(iv.lo, float).reshape(-1), (n,)).reshape((n, 1))
    hi = np.broadcast_to(np.asarray(iv.hi, float).reshape(-1), (n,)).reshape((n, 1))
    return B.wrap(lo.copy(), hi.copy())


def _frame_legs(platform):
    """Three platform joints ``(i0, i1, i2)`` spanning the largest triangle."""
    best, pick = -1.0, (0, 1, 2)
    for i0 in range(6):
        for i1 in range(i0 + 1, 6):
            for i2 in range(i1 + 1, 6):
                a = np.linalg.norm(np.cross(platform[i1] - platform[i0], platform[i2] - platform[i0]))
                if a > best:
                    best, pick = a, (i0, i1, i2)
    return pick


def _cross(B, U, V):
    return (B.sub(B.mul(U[1], V[2]), B.mul(U[2], V[1])),
            B.sub(B.mul(U[2], V[0]), B.mul(U[0], V[2])),
            B.sub(B.mul(U[0], V[1]), B.mul(U[1], V[0])))


def _idot(B, U, V):
    return B.add(B.add(B.mul(U[0], V[0]), B.mul(U[1], V[1])), B.mul(U[2], V[2]))


def axis_from_legs(ictx, AB):
    """Enclosures of ``C`` and of ``R·e_z`` from the leg vectors alone, (n, 1) each.

    The platform joints ``P_i = A_i + AB_i = C + R b_i`` give ``R u = P_1 − P_0`` and
    ``R v = P_2 − P_0`` for ``u = b_1 − b_0``, ``v = b_2 − b_0`` (three joints spanning
    a triangle), and ``R (u × v) = R u × R v``; a mobile vector ``x`` is ``α u + β v +
    γ (u × v)`` with ``(α, β, γ) = (v × m, m × u, m)·x / |m|²``, ``m = u × v``, so ``R x``
    is the same combination of the three.  This needs no angle: it is what bounds the
    tool axis where the pose's angles are wide (a controller's segment)."""
    B, robot = ictx.B, ictx.robot
    i = _frame_legs(robot.platform)
    P = [tuple(B.add(_exact(B, robot.base[k, c]), AB[c][:, k]).reshape((-1, 1))
               for c in range(3)) for k in i]
    b = [tuple(_exact(B, robot.platform[k, c]) for c in range(3)) for k in i]
    u = tuple(B.sub(b[1][c], b[0][c]) for c in range(3))
    v = tuple(B.sub(b[2][c], b[0][c]) for c in range(3))
    m = _cross(B, u, v)
    m2 = _idot(B, m, m)
    dual = (_cross(B, v, m), _cross(B, m, u), m)
    Ru = tuple(B.sub(P[1][c], P[0][c]) for c in range(3))
    Rv = tuple(B.sub(P[2][c], P[0][c]) for c in range(3))
    basis = (Ru, Rv, _cross(B, Ru, Rv))

    def rotate(x):  # R x for an exact mobile vector x (three intervals)
        coef = [B.div(_idot(B, d, x), m2) for d in dual]
        return tuple(B.add(B.add(B.mul(coef[0], basis[0][c]), B.mul(coef[1], basis[1][c])),
                           B.mul(coef[2], basis[2][c])) for c in range(3))

    W = rotate(tuple(_exact(B, v) for v in (0.0, 0.0, 1.0)))
    Rb0 = rotate(b[0])
    C = tuple(B.sub(P[0][c], Rb0[c]) for c in range(3))
    return C, W


def _axis_interval(ictx, AB):
    """``C`` and the tool axis, (n, 1) each: the intersection of the enclosures from the
    pose's angles and from the leg vectors (both hold; each is the tighter somewhere)."""
    B = ictx.B
    C1, W1 = axis_from_pose(ictx)
    C2, W2 = axis_from_legs(ictx, AB)
    return (tuple(B.intersect(a, b) for a, b in zip(C1, C2)),
            tuple(B.intersect(a, b) for a, b in zip(W1, W2)))


def _leg_boxes(ictx):
    """Boxes ``(lo, hi)`` floats (n, 6, 3) holding each whole leg over each box (the
    compiled kernel's where it has them: the same floats)."""
    lo, hi = ictx.M_arrays
    got = compiled_leg_boxes(lo, hi, ictx.robot.base)
    if got is not None:
        return got
    return _piece_boxes(ictx.robot.base, lo[:, :, :3], hi[:, :, :3], np.zeros(6), np.ones(6))


def box_distance(Plo, Phi, Qlo, Qhi):
    """Floats: a lower bound of the distance between the boxes ``[Plo, Phi]`` and ``[Qlo,
    Qhi]`` (..., 3), rounded down (0 where they overlap or a bound is NaN)."""
    with quiet():
        g = np.maximum(np.maximum(_down(Qlo - Phi), _down(Plo - Qhi)), 0.0)
        sq = np.maximum(_down(g * g), 0.0)
        total = _down(_down(sq[..., 0] + sq[..., 1]) + sq[..., 2])
        out = np.maximum(_down(np.sqrt(total)), 0.0)
    return np.where(np.isnan(out), 0.0, out)


def cylinder_box(B, C, W, ko):
    """Boxes ``(lo, hi)`` floats (n, 1, 3) holding the cylinder ``ko`` of axis ``W``
    through ``C`` (intervals (n, 1)): the hull of its axis's two ends, each widened by
    the radius (a disc of radius R across ``W`` spans at most R along any coordinate).
    The three coordinates on a leading axis, one operation each (elementwise: the same
    floats as coordinate by coordinate)."""
    R = _exact(B, np.array([[ko.radius]]))
    parts = [np.asarray(a, float) for V in (C, W) for c in V for a in (c.lo, c.hi)]
    if all(a.shape == parts[0].shape for a in parts):
        Cs = B.wrap(np.stack(parts[0:6:2]), np.stack(parts[1:6:2]))
        Ws = B.wrap(np.stack(parts[6::2]), np.stack(parts[7::2]))
        e0 = B.add(Cs, B.mul(Ws, _exact(B, np.array([[ko.start]]))))
        e1 = B.add(Cs, B.mul(Ws, _exact(B, np.array([[ko.stop]]))))
        lo = np.asarray(B.sub(B.min(e0, e1), R).lo, float)
        hi = np.asarray(B.add(B.max(e0, e1), R).hi, float)
        return np.stack(list(lo), axis=-1), np.stack(list(hi), axis=-1)
    lo, hi = [], []
    for k in range(3):
        e0 = B.add(C[k], B.mul(W[k], _exact(B, np.array([[ko.start]]))))
        e1 = B.add(C[k], B.mul(W[k], _exact(B, np.array([[ko.stop]]))))
        lo.append(np.asarray(B.sub(B.min(e0, e1), R).lo, float))
        hi.append(np.asarray(B.add(B.max(e0, e1), R).hi, float))
    return np.stack(lo, axis=-1), np.stack(hi, axis=-1)


def _take(B, V, shape, mask):
    """The vector of intervals ``V`` broadcast to ``shape``, at ``mask`` (boolean)."""
    return tuple(B.wrap(np.broadcast_to(np.asarray(c.lo, float), shape)[mask],
                        np.broadcast_to(np.asarray(c.hi, float), shape)[mask]) for c in V)


class BoxRows:
    """The boxes ``rows`` (boolean (n,)) of an interval context, as a context of their own
    for the functions of this module: its backend, robot, ``n``, ``M_arrays`` and pose
    (each taken at those rows; what is computed from them holds on those boxes)."""

    def __init__(self, ictx, rows):
        self.B, self.robot, self.n = ictx.B, ictx.robot, int(rows.sum())
        self._ictx, self._rows = ictx, rows

    @cached_property
    def M_arrays(self):
        lo, hi = self._ictx.M_arrays
        return lo[self._rows], hi[self._rows]

    @cached_property
    def pose(self):
        n, B = self._ictx.n, self.B
        out = {}
        for k, iv in self._ictx.pose.items():
            lo = np.broadcast_to(np.asarray(iv.lo, float).reshape(-1), (n,))[self._rows]
            hi = np.broadcast_to(np.asarray(iv.hi, float).reshape(-1), (n,))[self._rows]
            out[k] = B.wrap(lo, hi)
        return out


def keepout_gaps(ictx, skip_upper: bool = False):
    """``[(lo, hi), …]``, one per keep-out volume: floats (n, 6), bounds of each leg's
    distance to the volume at every pose of each box (``skip_upper``: a cylinder's ``hi``
    is ``inf`` where ``lo`` proves the leg clear of it; a leg whose box and a platform
    cylinder's box are that far apart (:func:`box_distance`) is left at that bound, and
    the boxes with no other leg need no tool axis from the legs)."""
    robot, B = ictx.robot, ictx.B
    AB = leg_vectors(ictx)
    A = robot.base
    P0 = tuple(_exact(B, A[:, k][None, :]) for k in range(3))
    P1 = None  # A + AB, computed when a volume needs it for every leg
    out = []
    axis = pose_axis = legs = None
    for ko in robot.keepouts:
        if P1 is None and not (ko.frame == "platform" and skip_upper):
            P1 = _along(B, A, AB, np.ones(6))
        if ko.kind == "box":
            out.append(segment_box_gap(B, P0, P1, np.array(ko.lo), np.array(ko.hi)))
            continue
        skip = keepout_need_interval(B, robot, ko)[1] if skip_upper else None
        if ko.frame == "platform" and skip_upper:
            pose_axis = axis_from_pose(ictx) if pose_axis is None else pose_axis
            legs = _leg_boxes(ictx) if legs is None else legs
            out.append(_platform_cylinder_gaps(ictx, ko, AB, pose_axis, legs, skip))
            continue
        if ko.frame == "platform":
            axis = _axis_interval(ictx, AB) if axis is None else axis
            C, W = axis
        else:
            C = tuple(_exact(B, np.array([[v]])) for v in (ko.center[0], ko.center[1], 0.0))
            W = tuple(_exact(B, np.array([[v]])) for v in (0.0, 0.0, 1.0))
        out.append(_cylinder_gaps(B, P0, P1, C, W, ko, skip))
    return out


#: a pose's enclosure of C and of the tool axis this narrow (relative to ``1 + |value|``)
#: is taken alone: the one from the leg vectors could not make it narrower by more than
#: rounding (it is computed for the wider ones: a T-cell's, a controller's segment's)
THIN_AXIS = 1e-10


def _thin(V):
    """Boolean (n,): every interval of the vector ``V`` ((n, 1) each) is within
    :data:`THIN_AXIS` of its size."""
    out = None
    for c in V:
        lo, hi = np.asarray(c.lo, float)[:, 0], np.asarray(c.hi, float)[:, 0]
        ok = (hi - lo) <= THIN_AXIS * (1.0 + np.abs(lo))
        out = ok if out is None else out & ok
    return out


def _platform_cylinder_gaps(ictx, ko, AB, pose_axis, legs, skip):
    """``(lo, hi)`` (n, 6) for the platform cylinder ``ko``, ``hi = inf`` where ``lo``
    reaches ``skip``: the boxes' first test (``legs``, the boxes of the legs, against the
    cylinder's box over the pose's axis) for every leg, then the separating planes for the
    legs it leaves open, on an axis from the pose's angles narrowed by the one from the
    leg vectors (where the pose's is not already thin, :data:`THIN_AXIS`)."""
    B, A = ictx.B, ictx.robot.base
    first = box_distance(*legs, *cylinder_box(B, *pose_axis, ko))  # (n, 6)
    rows = np.any(~(first >= skip[None, :]), axis=1)
    lo, hi = first.copy(), np.full(first.shape, np.inf)
    if not rows.any():
        return lo, hi
    sub = lambda V, r=rows: tuple(B.wrap(np.asarray(c.lo, float)[r],  # noqa: E731
                                         np.asarray(c.hi, float)[r]) for c in V)
    C, W = (list(sub(V)) for V in pose_axis)
    wide = ~(_thin(C) & _thin(W))  # (r,): the rows whose axis the legs may narrow
    if wide.any():
        r_wide = np.zeros(rows.shape, bool)
        r_wide[np.flatnonzero(rows)[wide]] = True
        C2, W2 = axis_from_legs(BoxRows(ictx, r_wide), sub(AB, r_wide))
        for V, V2 in ((C, C2), (W, W2)):
            for k in range(3):
                lo_k, hi_k = np.asarray(V[k].lo, float).copy(), np.asarray(V[k].hi, float).copy()
                both = B.intersect(B.wrap(lo_k[wide], hi_k[wide]), V2[k])
                lo_k[wide], hi_k[wide] = np.asarray(both.lo, float), np.asarray(both.hi, float)
                V[k] = B.wrap(lo_k, hi_k)
    todo = ~(first[rows] >= skip[None, :])  # (r, 6): the legs left open
    shape = todo.shape
    each = lambda V: _take(B, V, shape, todo)  # noqa: E731
    A_open = np.broadcast_to(A, shape + (3,))[todo]
    P0 = tuple(_exact(B, A_open[:, k]) for k in range(3))
    P1 = _along(B, A_open, each(sub(AB)), np.ones(len(A_open)))
    l2, h2 = _cylinder_gaps(B, P0, P1, each(C), each(W), ko,
                            np.broadcast_to(skip, shape)[todo])
    open_ = np.zeros(first.shape, bool)
    open_[rows] = todo
    lo[open_], hi[open_] = np.maximum(l2, first[open_]), h2
    return lo, hi


def keepout_need_interval(B, robot, ko):
    """``(lo, hi)`` floats (6,) around each leg's need from keep-out ``ko``, as
    :func:`pair_need_interval`."""
    needs = body_needs(robot)
    if needs is not None:
        lo, hi, _ = needs.keepout[robot.keepouts.index(ko)]
        return lo, hi
    clearance = robot.legs.clearance if ko.clearance is None else ko.clearance
    need = B.add(_exact(B, robot.legs.radius), _exact(B, np.full(6, clearance)))
    return np.asarray(need.lo, float), np.asarray(need.hi, float)

