"""The legs' pieces that are checked for interference, what each pair (leg and volume)
needs, and the distances at points, in floating point (docs/formats.md, "Leg interference").

Leg ``i`` is the segment from its base joint ``A_i`` to its platform joint ``B_i = A_i +
AB_i``.  A pair of legs is checked on the pieces :func:`pair_fractions` gives (the whole
legs unless the pair shares a joint region).  What is here samples: it proves nothing
(the keep-out distances by alternating projections from a cylinder's axis, then a
golden-section search for the close calls); the point checks, the explanations at a
pose and the drawings use it.  The pairs' point check (:func:`pairs_clear`) gives the
verdicts of comparing every distance with its need, computing the distances only for the
pairs two cheap lower bounds leave close; the keep-outs' (:func:`keepouts_clear`) alike,
with one cheap lower bound of a cylinder's distance.  The enclosures over boxes are in
:mod:`critera.builtin.leg_gaps`.
"""

from __future__ import annotations

import numpy as np

from critera.kernel.legs import cylinder_tests as compiled_cylinder_tests
from critera.kernel.legs import pair_tests as compiled_pair_tests
from critera.kinematics.segment_gaps import (
    closest_parameters_c,
    point_box_distance,
    point_cylinder_distance,
    segment_body_distance,
    segment_box_distance,
    segment_cylinder_distance,
)
from critera.model.body_margins import body_needs
from critera.model.leg_bodies import PAIRS

#: the first and the second leg of each pair of :data:`~critera.model.leg_bodies.PAIRS`
PAIR_I = np.array([i for i, _ in PAIRS])
PAIR_J = np.array([j for _, j in PAIRS])


# ---------------------------------------------------------------------- the pieces checked
def pair_fractions(robot):
    """``(f0, f1)``, floats (15, 2): the piece ``A + f·AB``, ``f ∈ [f0, f1]``, of legs i and
    j of each pair (:data:`PAIRS`) that is checked (``[0, 1]`` unless the pair shares a
    joint region)."""
    legs = robot.legs
    f0, f1 = np.zeros((15, 2)), np.ones((15, 2))
    for p, (i, j) in enumerate(PAIRS):
        ends = legs.zones.get((i, j))
        if ends is None:
            continue
        u = np.array([legs.joint_zone / robot.leg_min[i], legs.joint_zone / robot.leg_min[j]])
        u = np.minimum(u, 0.5)
        if ends[0]:
            f0[p] = u
        if ends[1]:
            f1[p] = 1.0 - u
    return f0, f1


def pair_need(robot):
    """What each pair's pieces must be apart (floats (15,), messages and points): the
    radii plus the clearance, plus the pair's tolerance margin when the robot's tolerances
    move its joints (:mod:`critera.model.body_margins`, the sum rounded up)."""
    needs = body_needs(robot)
    if needs is not None:
        return needs.pair[1]
    legs = robot.legs
    return legs.radius[PAIR_I] + legs.radius[PAIR_J] + legs.clearance


def keepout_need(robot, k):
    """What each leg must be from keep-out ``k`` (floats (6,)), as :func:`pair_need`."""
    needs = body_needs(robot)
    if needs is not None:
        return needs.keepout[k][1]
    legs, ko = robot.legs, robot.keepouts[k]
    return legs.radius + (legs.clearance if ko.clearance is None else ko.clearance)


def margin_words(robot, k, p, box: bool = False) -> str:
    """The tolerance margin in the need of pair ``p`` (``k`` None) or of leg ``p`` against
    keep-out ``k``, for messages: `` plus tolerance margin 0.0352`` (``box``: `` (with
    tolerance margin 0.0352)``); ``''`` when the tolerances add none."""
    needs = body_needs(robot)
    if needs is None:
        return ""
    m = float((needs.pair if k is None else needs.keepout[k])[2][p])
    return f" (with tolerance margin {m:.4g})" if box else f" plus tolerance margin {m:.4g}"


# ---------------------------------------------------------------------- point distances
#: poses per batch of the pairs' point distances: the temporaries of a batch stay in the
#: cache (on a loaded machine batches of 2048 poses were twice as fast per pose as one of
#: 20 000, on a quiet one about the same; the same operations on each element, so the same
#: numbers).  The keep-out distances are not batched: their close calls' search costs
#: the same per batch, whatever its size
CHUNK = 2048


class _PoseRows:
    """Poses ``a:b`` of a point context, as a context of their own for the distances of
    this module (its robot, ``n``, ``AB``, ``rho``, ``C`` and pose)."""

    def __init__(self, ctx, a, b):
        n = ctx.n
        self.robot, self.n = ctx.robot, b - a
        self.AB, self.rho = ctx.AB[a:b], ctx.rho[a:b]
        self.C = np.broadcast_to(ctx.C, (n, 3))[a:b]
        self.pose = {k: np.broadcast_to(np.asarray(v, float).reshape(-1), (n,))[a:b]
                     for k, v in ctx.pose.items() if k in ("psi", "theta")}


def _in_chunks(fn):
    """``fn(ctx)`` (arrays over the poses first) computed :data:`CHUNK` poses at a time."""
    def run(ctx):
        if ctx.n <= CHUNK:
            return fn(ctx)
        parts = [fn(_PoseRows(ctx, a, min(a + CHUNK, ctx.n))) for a in range(0, ctx.n, CHUNK)]
        return tuple(np.concatenate(col) for col in zip(*parts))
    run.__doc__, run.__name__ = fn.__doc__, fn.__name__
    return run


@_in_chunks
def pair_closest(ctx):
    """Distances (n, 15) between the checked pieces of the legs of each pair, and where:
    the fractions (n, 15) of each leg's length from its base joint at the closest points."""
    A = np.asarray(ctx.robot.base, float).T[:, None, :]  # (3, 1, 6)
    AB = np.moveaxis(ctx.AB, -1, 0)  # (3, n, 6)
    if not ctx.robot.legs.zones:  # whole legs: the pieces are the legs themselves
        s, t, d = _whole_leg_closest(A, AB, ctx.rho)
        return np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), s, t
    f0, f1 = pair_fractions(ctx.robot)
    Ai, Aj, ABi, ABj = A[..., PAIR_I], A[..., PAIR_J], AB[..., PAIR_I], AB[..., PAIR_J]
    P0, P1 = Ai + f0[:, 0] * ABi, Ai + f1[:, 0] * ABi
    Q0, Q1 = Aj + f0[:, 1] * ABj, Aj + f1[:, 1] * ABj
    s, t = closest_parameters_c(P0, P1, Q0, Q1)
    d = (Q0 + t * (Q1 - Q0)) - (P0 + s * (P1 - P0))
    fi = f0[:, 0] + s * (f1[:, 0] - f0[:, 0])
    fj = f0[:, 1] + t * (f1[:, 1] - f0[:, 1])
    return np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), fi, fj


def _whole_leg_closest(A, AB, rho):
    """:func:`~critera.kinematics.segment_gaps.closest_parameters_c` of the 15 pairs of
    whole legs (``A`` (3, 1, 6), ``AB`` (3, n, 6), ``rho`` (n, 6) the legs' lengths), and
    the vectors between the closest points (3, n, 15): the same formulas, with
    ``|AB_i|² = ρ_i²`` and the base joints' differences computed once."""
    d1, d2 = AB[..., PAIR_I], AB[..., PAIR_J]
    r = A[..., PAIR_I] - A[..., PAIR_J]  # (3, 1, 15)
    sq = rho * rho
    return _closest_of(d1, d2, r, sq[:, PAIR_I], sq[:, PAIR_J])


def _closest_of(d1, d2, r, a, e):
    """The closest parameters ``(s, t)`` of the segments ``A_i + s d1`` and ``A_j + t d2``
    (``r = A_i − A_j``, ``a = |d1|²``, ``e = |d2|²``; arrays broadcast elementwise, the
    vectors' components first) and the vectors between the closest points: the formulas of
    :func:`~critera.kinematics.segment_gaps.closest_parameters_c`, elementwise (the same
    numbers whatever the arrays' shapes)."""
    b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
    c = d1[0] * r[0] + d1[1] * r[1] + d1[2] * r[2]
    f = d2[0] * r[0] + d2[1] * r[1] + d2[2] * r[2]
    tiny = 1e-300
    with np.errstate(all="ignore"):
        denom = a * e - b * b
        s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0, np.clip(-c / a, 0.0, 1.0),
                     np.where(t > 1, np.clip((b - c) / a, 0.0, 1.0), s))
        s = np.where(a > tiny, s, 0.0)
        t = np.where(e > tiny, np.clip((b * s + f) / e, 0.0, 1.0), 0.0)
    s = np.where(np.isfinite(s), s, 0.0)
    t = np.where(np.isfinite(t), t, 0.0)
    return s, t, r + s * d1 - t * d2


def pairs_clear(ctx) -> np.ndarray:
    """Booleans (n,): every pair of legs at least :func:`pair_need` apart at each pose —
    the comparison of :func:`pair_distances` (the same floating-point distances, compared
    alike), computed only for the pairs that two cheap lower bounds of the distance leave
    close (:func:`_pairs_clear_chunk`)."""
    if ctx.robot.legs.zones:
        return np.all(pair_distances(ctx) >= pair_need(ctx.robot), axis=1)
    return _pairs_clear_chunk(ctx)[0]


#: the relative margin of the cheap lower bounds of :func:`_pairs_clear_chunk`: a bound
#: counts as proving a pair clear only above ``need·(1 + m) + m·(size of the machine)``,
#: far more than its and the distances' rounding errors (which are below 1e-13 of it)
PRE_MARGIN = 1e-9


#: the allowance of the line test for the rounding of the cross product ``d_i × d_j``,
#: per unit of ``ρ_i ρ_j`` (far above it: a few ulps of ``|d_i| |d_j|``)
LINE_SLACK = 1e-12

#: the pairs' legs, (15, 2), for the compiled tests
_PAIRS = np.stack([PAIR_I, PAIR_J], axis=1).astype(float)


@_in_chunks
def _pairs_clear_chunk(ctx):
    """``(clear,)``, booleans (n,), for whole legs.  Two lower bounds of each pair's
    segment distance come first (:func:`_pair_pretests`, or the compiled kernel's
    ``pair_tests``, the same floats); a pair either proves at least ``need`` plus
    :data:`PRE_MARGIN` is clear (its distance, computed, would be at least ``need`` too),
    the others get :func:`_closest_of`'s distance."""
    robot, n = ctx.robot, ctx.n
    need = pair_need(robot)
    A = np.asarray(robot.base, float)
    size = float(np.max(np.abs(A))) + float(np.max(ctx.rho, initial=0.0))
    need_m = need * (1.0 + PRE_MARGIN) + PRE_MARGIN * size
    u, uA_i, uA_j = _slab_directions(robot)
    proved = compiled_pair_tests(ctx.AB, ctx.rho, A, _PAIRS, u, uA_i, uA_j, need_m, LINE_SLACK)
    if proved is None:
        proved = _pair_pretests(ctx, A, need_m, u, uA_i, uA_j)
    pose, pair = np.nonzero(~proved)
    open_ = np.zeros((n, 15), bool)
    if pose.size:
        li, lj = PAIR_I[pair], PAIR_J[pair]
        d1 = ctx.AB[pose, li].T  # (3, m)
        d2 = ctx.AB[pose, lj].T
        r = (A[li] - A[lj]).T
        sq = ctx.rho * ctx.rho
        s, t, d = _closest_of(d1, d2, r, sq[pose, li], sq[pose, lj])
        dist = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        open_[pose, pair] = ~(dist >= need[pair])
    return (~open_.any(axis=1),)


def _pair_pretests(ctx, A, need_m, u, uA_i, uA_j):
    """Booleans (n, 15): the pairs proved at least ``need_m`` apart by one of two lower
    bounds of their segment distance: the gap between the two segments' projections on a
    horizontal direction fixed per pair (:func:`_slab_directions`), and, for the pairs it
    leaves close, the distance between the two legs' lines ``|(d_i × d_j)·(A_i − A_j)| /
    |d_i × d_j|`` (with :data:`LINE_SLACK` for the cross product's rounding)."""
    ABx, ABy = ctx.AB[:, :, 0], ctx.AB[:, :, 1]  # u_p is horizontal
    with np.errstate(all="ignore"):
        pb_i = ABx[:, PAIR_I] * u[:, 0] + ABy[:, PAIR_I] * u[:, 1] + uA_i
        pb_j = ABx[:, PAIR_J] * u[:, 0] + ABy[:, PAIR_J] * u[:, 1] + uA_j
        gap = np.maximum(np.minimum(uA_j, pb_j) - np.maximum(uA_i, pb_i),
                         np.minimum(uA_i, pb_i) - np.maximum(uA_j, pb_j))
    proved = gap >= need_m
    pose, pair = np.nonzero(~proved)
    if pose.size:
        li, lj = PAIR_I[pair], PAIR_J[pair]
        d1 = ctx.AB[pose, li].T  # (3, m)
        d2 = ctx.AB[pose, lj].T
        r = (A[li] - A[lj]).T
        with np.errstate(all="ignore"):
            cr = (d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                  d1[0] * d2[1] - d1[1] * d2[0])
            dot = np.abs(cr[0] * r[0] + cr[1] * r[1] + cr[2] * r[2])
            norm = np.sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2])
            slack = LINE_SLACK * ctx.rho[pose, li] * ctx.rho[pose, lj]  # ≫ the cross's error
            r_len = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
            proved[pose, pair] = (dot - slack * r_len) >= need_m[pair] * (norm + slack)
    return proved


def _slab_directions(robot):
    """``(u, uA_i, uA_j)``: for each pair p, a horizontal unit vector ``u_p`` (15, 3) (from
    the middle of leg i's joints to the middle of leg j's, the platform's joints taken in
    the mobile frame) and the floats ``u_p·A_i``, ``u_p·A_j`` (15,).  Any unit vector
    gives a lower bound; these are what separate most pairs of a hexapod's legs."""
    A = np.asarray(robot.base, float)
    b = np.asarray(robot.platform, float)
    key = (A.tobytes(), b.tobytes())
    if key not in _SLABS:
        mid = 0.5 * (A + b)
        u = mid[PAIR_J] - mid[PAIR_I]
        u[:, 2] = 0.0
        length = np.linalg.norm(u, axis=1)
        u = np.where(length[:, None] > 0, u / np.where(length > 0, length, 1.0)[:, None],
                     np.array([1.0, 0.0, 0.0]))
        _SLABS[key] = (u, np.einsum("pk,pk->p", u, A[PAIR_I]), np.einsum("pk,pk->p", u, A[PAIR_J]))
    return _SLABS[key]


_SLABS: dict = {}


def pair_distances(ctx) -> np.ndarray:
    """Distances between the checked pieces of the legs of each pair, floats (n, 15)."""
    return pair_closest(ctx)[0]


def tool_axis(pose):
    ps, th = np.asarray(pose["psi"], float), np.asarray(pose["theta"], float)
    return np.stack([np.sin(ps) * np.sin(th), -np.cos(ps) * np.sin(th), np.cos(th)], axis=-1)


def keepout_distances(ctx) -> np.ndarray:
    """Distances from each leg's segment to each keep-out volume, floats (n, 6, K)."""
    return keepout_closest(ctx)[0]


def keepout_closest(ctx):
    """Distances (n, 6, K) from each leg's segment to each keep-out volume, and the
    fractions (n, 6, K) of the legs' lengths from the base joints at the closest points.
    A leg whose distance to a cylinder's axis, less the radius, is at least 1.5 times
    what it needs gets that lower bound (clear either way), not its distance."""
    robot, n = ctx.robot, ctx.n
    A, Bp = _leg_ends(ctx)
    out = np.empty((n, 6, len(robot.keepouts)))
    where = np.empty_like(out)
    for k, ko in enumerate(robot.keepouts):
        C, w = _volume_axis(ctx, ko)
        need = np.broadcast_to(keepout_need(robot, k)[None, :], (n, 6))
        out[:, :, k], where[:, :, k] = _keepout_entries(A, Bp, C, w, ko, need)
    return out, where


def keepouts_clear(ctx) -> np.ndarray:
    """Booleans (n,): every leg at least :func:`keepout_need` from every keep-out volume at
    each pose — the comparison of :func:`keepout_distances` (the same floating-point
    distances, compared alike), computed only for the legs that a cheap lower bound of a
    cylinder's distance (:func:`_cylinder_clear`) leaves close."""
    robot, n = ctx.robot, ctx.n
    base = np.asarray(robot.base, float)
    size = 2.0 * (float(np.max(np.abs(base))) + float(np.max(ctx.rho, initial=0.0)))
    clear = np.ones(n, bool)
    for k, ko in enumerate(robot.keepouts):
        C, w = _volume_axis(ctx, ko)
        need = keepout_need(robot, k)  # (6,)
        if ko.kind == "box":
            open_ = np.ones((n, 6), bool)
        else:
            extent = max(abs(ko.start), abs(ko.stop)) + ko.radius
            need_m = need * (1.0 + PRE_MARGIN) + PRE_MARGIN * (size + extent)
            open_ = ~_cylinder_clear_chunks(ctx, C, w, ko, need_m)
        pose, leg = np.nonzero(open_)
        if pose.size:
            A = base[leg]
            Bp = A + ctx.AB[pose, leg]  # the floats of _leg_ends at those entries
            C, w = (None, None) if C is None else (C[pose, leg], w[pose, leg])
            d, _ = _keepout_entries(A, Bp, C, w, ko, need[leg])
            clear[pose[~(d >= need[leg])]] = False
    return clear


def _cylinder_clear_chunks(ctx, C, w, ko, need_m):
    """:func:`_cylinder_clear` of the legs at every pose (booleans (n, 6); ``C``, ``w``
    (n, 6, 3) views of (n, 1, 3) or (1, 1, 3) arrays; ``need_m`` (6,)), on components, :data:`CHUNK` poses at a time (the temporaries stay in the
    cache); or the compiled kernel's ``cylinder_tests`` (the same floats)."""
    n = ctx.n
    per_pose = C.strides[0] != 0 or w.strides[0] != 0
    got = compiled_cylinder_tests(ctx.AB, ctx.robot.base, C[:, 0] if per_pose else C[:1, 0],
                                  w[:, 0] if per_pose else w[:1, 0], need_m, ko.radius,
                                  ko.start, ko.stop)
    if got is not None:
        return got
    A = tuple(np.asarray(ctx.robot.base, float)[:, k] for k in range(3))
    out = np.empty((n, 6), bool)
    for a in range(0, n, CHUNK):
        b = min(a + CHUNK, n)
        AB = ctx.AB[a:b]
        Bp = tuple(A[k] + AB[:, :, k] for k in range(3))
        Cc = tuple(np.ascontiguousarray(C[a:b, :1, k]) for k in range(3))
        wc = tuple(np.ascontiguousarray(w[a:b, :1, k]) for k in range(3))
        out[a:b] = _cylinder_clear(A, Bp, Cc, wc, ko, need_m)
    return out


def _leg_ends(ctx):
    """The legs' base and platform joints, floats (n, 6, 3) each."""
    A = np.broadcast_to(ctx.robot.base, (ctx.n, 6, 3))
    return A, A + ctx.AB


def _volume_axis(ctx, ko):
    """A cylinder's point ``C`` and unit axis ``w`` at each pose, floats (n, 6, 3) each
    (broadcast views; ``None, None`` for a box)."""
    n = ctx.n
    if ko.kind == "box":
        return None, None
    if ko.frame == "platform":
        C = np.broadcast_to(ctx.C, (n, 3))[:, None, :]
        w = np.broadcast_to(tool_axis(ctx.pose), (n, 3))[:, None, :]
    else:
        C = np.array([ko.center[0], ko.center[1], 0.0])[None, None, :]
        w = np.array([0.0, 0.0, 1.0])[None, None, :]
    return tuple(np.broadcast_to(v, (n, 6, 3)) for v in (C, w))


def _keepout_entries(A, Bp, C, w, ko, need):
    """``(distance, fraction)`` of the segments ``A Bp`` (floats (..., 3)) to the keep-out
    volume ``ko`` (a cylinder's ``C``, ``w`` of the same shape; ``need`` (...)): the
    distances of :func:`keepout_closest`, elementwise (the same numbers for an entry
    whatever the other entries)."""
    if ko.kind == "box":
        lo, hi = np.array(ko.lo), np.array(ko.hi)
        d, s, _ = segment_box_distance(A, Bp, lo, hi)
    else:
        # legs far from the axis: their distance to it less the radius, a lower bound
        # at least 1.5 times what is needed (so the verdict, clear, is that of the
        # distance)
        d, s, _ = segment_cylinder_distance(A, Bp, C, w, ko.radius, ko.start, ko.stop,
                                            far=1.5 * need + 1e-9)
    # close calls are searched again over the whole leg (golden section)
    close = np.abs(d - need) <= 0.05 * need + 1e-9
    if close.any():
        if ko.kind == "box":
            nearest = lambda x, lo=lo, hi=hi: point_box_distance(x, lo, hi)  # noqa: E731
        else:
            nearest = (lambda x, C=C[close], w=w[close], ko=ko:  # noqa: E731
                       point_cylinder_distance(x, C, w, ko.radius, ko.start, ko.stop))
        d2, s2, _ = segment_body_distance(A[close], Bp[close], nearest)
        better = d2 < d[close]
        d, s = d.copy(), s.copy()
        d[close] = np.where(better, d2, d[close])
        s[close] = np.where(better, s2, s[close])
    return d, s


def _cylinder_clear(A, Bp, C, w, ko, need_m):
    """Booleans (...): the segments ``A Bp`` (floats (..., 3), or tuples of their three
    components, arrays that broadcast) proved at least ``need_m`` from the cylinder ``ko``
    (point ``C``, unit axis ``w``, alike), less rounding far below :data:`PRE_MARGIN` of
    the sizes, by a lower bound of their distance: a point of the segment whose axial
    coordinate ``h`` is ``need_m`` or more outside the cylinder's ``[start, stop]`` is that
    far from it; on the piece of the segment where ``h`` is within ``need_m`` of it (an
    interval of the segment's parameter: ``h`` is linear), the distance is at least the
    least distance from the axis (a convex quadratic's minimum over the interval, closed
    form) less the radius.  NaN gives ``False``."""
    A, Bp, C, w = (v if isinstance(v, tuple) else tuple(np.moveaxis(np.asarray(v), -1, 0))
                   for v in (A, Bp, C, w))
    with np.errstate(all="ignore"):
        xB = [Bp[k] - C[k] for k in range(3)]
        xA = [A[k] - C[k] for k in range(3)]
        h0 = xB[0] * w[0] + xB[1] * w[1] + xB[2] * w[2]
        h1 = xA[0] * w[0] + xA[1] * w[1] + xA[2] * w[2]
        lo_h, hi_h = ko.start - need_m, ko.stop + need_m
        apart = (np.maximum(h0, h1) < lo_h) | (np.minimum(h0, h1) > hi_h)
        dh = h1 - h0
        sa, sb = (lo_h - h0) / dh, (hi_h - h0) / dh  # ±inf where dh = 0 (h0 in the band)
        s_lo = np.clip(np.minimum(sa, sb), 0.0, 1.0)
        s_hi = np.clip(np.maximum(sa, sb), 0.0, 1.0)
        vB = [xB[k] - h0 * w[k] for k in range(3)]  # across the axis, at Bp (s = 0)
        e = [xA[k] - h1 * w[k] - vB[k] for k in range(3)]  # its change from Bp to A
        ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
        ve = vB[0] * e[0] + vB[1] * e[1] + vB[2] * e[2]
        s = np.clip(np.where(ee > 0, -ve / ee, 0.0), s_lo, s_hi)
        r = [vB[k] + s * e[k] for k in range(3)]
        rad = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        return apart | (rad >= ko.radius + need_m)
