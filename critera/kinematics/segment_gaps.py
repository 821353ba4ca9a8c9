"""Certified distances from a segment to a segment, an axis-aligned box or a solid
cylinder, when the segments' end points are only known to lie in boxes.

The lower bound is a separating plane.  For two convex sets P and K and any vector
``n ≠ 0``::

    dist(P, K) ≥ (min_{x ∈ K} n·x − max_{p ∈ P} n·p) / |n|,

with equality when ``n`` is the vector between the closest points of P and K (then the
plane through them, normal to ``n``, supports both sets).  The support values are
closed forms: ``max(n·p0, n·p1)`` over a segment, ``Σ_k min(n_k lo_k, n_k hi_k)`` over a
box, ``n·C + min(a n·w, b n·w) − R √(|n|² − (n·w)²)`` over a cylinder (axis ``w``
through ``C``, from ``a`` to ``b`` along it, radius ``R``).  None of them is piecewise
in the end points, so one formula holds whichever pieces the closest points lie on
(interior–interior, end–segment, end–end): there are no cases to get wrong.  ``n`` is
chosen in floating point, at the centre of the boxes (the closest points of the
segments through the boxes' midpoints); any choice gives a valid bound, the centre's
makes it tight to first order in the boxes' widths.

The upper bound is the distance between one point of P and K: ``p(s) = (1 − s) p0 + s
p1`` for a fixed float ``s`` (the centre's closest point) is on the segment for every
end point of the boxes, so ``dist(P, K) ≤ dist(p(s), K)``: to a point ``q(t)`` of the
other segment, or the closed-form distance from a point to a box or to a cylinder.

Every bound is evaluated with the interval operations of a backend ``B`` (outward
rounding), so for every end point in the boxes ``lo ≤ dist ≤ hi``; ``lo`` is at least 0.
Vectors are tuples of three intervals (x, y, z) of one broadcast shape; the results are
float arrays of that shape.  A NaN or empty input gives ``lo = 0``, ``hi = inf``.
"""

from __future__ import annotations

import numpy as np

from critera.intervals.fpstate import quiet

__all__ = ["segment_segment_gap", "segment_box_gap", "segment_cylinder_gap",
           "closest_parameters", "closest_parameters_c", "point_segment_distance", "point_box_distance",
           "point_cylinder_distance", "segment_body_distance", "segment_body_projection",
           "segment_cylinder_distance", "segment_box_distance"]

_GOLDEN_STEPS = 36
_PROJECTION_STEPS = 8


# ---------------------------------------------------------------------- floating point
def _mid(V):
    """Float midpoints of a vector of intervals, shape (..., 3) (0 where not finite)."""
    out = []
    for c in V:
        lo, hi = np.asarray(c.lo, float), np.asarray(c.hi, float)
        with quiet():
            m = 0.5 * lo + 0.5 * hi
        out.append(np.where(np.isfinite(m), m, 0.0))
    return np.stack(np.broadcast_arrays(*out), axis=-1)


def closest_parameters(p0, p1, q0, q1):
    """Parameters ``(s, t)`` in [0, 1] of closest points of the segments p0p1 and q0q1
    (float arrays (..., 3)), in floating point: a heuristic, not a bound."""
    return closest_parameters_c(*(np.moveaxis(np.asarray(v, float), -1, 0)
                                  for v in (p0, p1, q0, q1)))


def _dot_c(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def closest_parameters_c(p0, p1, q0, q1):
    """:func:`closest_parameters` of points given component first (3, ...)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, b = _dot_c(d1, d1), _dot_c(d2, d2), _dot_c(d1, d2)
    c, f = _dot_c(d1, r), _dot_c(d2, r)
    tiny = 1e-300
    with quiet():
        denom = a * e - b * b
        s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = np.where(e > tiny, (b * s + f) / e, 0.0)
        s = np.where(t < 0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1, np.clip((b - c) / a, 0.0, 1.0), s))
        s = np.where(a > tiny, s, 0.0)
        t = np.where(e > tiny, np.clip((b * s + f) / e, 0.0, 1.0), 0.0)
    s = np.where(np.isfinite(s), s, 0.0)
    t = np.where(np.isfinite(t), t, 0.0)
    return s, t


def point_segment_distance(x, q0, q1):
    """Distance from points ``x`` to segments q0q1 (floats (..., 3)), in floating point."""
    d = q1 - q0
    e = np.einsum("...k,...k", d, d)
    with quiet():
        t = np.where(e > 0, np.einsum("...k,...k", x - q0, d) / np.where(e > 0, e, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(x - q0 - t[..., None] * d, axis=-1)


def point_box_distance(x, lo, hi):
    """Distance from points ``x`` to the boxes [lo, hi] (floats (..., 3)), and the
    closest points of the boxes."""
    c = np.minimum(np.maximum(x, lo), hi)
    return np.linalg.norm(x - c, axis=-1), c


def point_cylinder_distance(x, C, w, radius, start, stop):
    """Distance from points ``x`` to the solid cylinders of axis ``w`` (unit) through
    ``C``, from ``start`` to ``stop`` along it, of ``radius`` (floats), and the closest
    points of the cylinders."""
    d = x - C
    h = np.einsum("...k,...k", d, w)
    r = d - h[..., None] * w
    rad = np.linalg.norm(r, axis=-1)
    hc = np.clip(h, start, stop)
    with quiet():
        scale = np.where(rad > radius, radius / np.where(rad > 0, rad, 1.0), 1.0)
    c = C + hc[..., None] * w + scale[..., None] * r
    return np.linalg.norm(x - c, axis=-1), c


def segment_body_distance(p0, p1, nearest):
    """``(distance, s, closest body point)`` from the segments p0p1 (floats (..., 3)) to a
    convex body, by golden-section search of ``s`` on the convex function
    ``dist(p(s), body)``; ``nearest(x)`` returns ``(distance, closest point)`` of points.
    In floating point: a heuristic (the search's tolerance is about 1e-5 in ``s``)."""
    g = (np.sqrt(5.0) - 1.0) / 2.0
    shape = np.broadcast_shapes(p0.shape, p1.shape)[:-1]
    a, b = np.zeros(shape), np.ones(shape)
    d = p1 - p0

    def f(s):
        return nearest(p0 + s[..., None] * d)[0]

    x1, x2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = f(x1), f(x2)
    for _ in range(_GOLDEN_STEPS):
        left = f1 <= f2  # the minimum is in [a, x2]
        a, b = np.where(left, a, x1), np.where(left, x2, b)
        x1n = np.where(left, b - g * (b - a), x2)
        x2n = np.where(left, x1, a + g * (b - a))
        fn = f(np.where(left, x1n, x2n))
        f1, f2 = np.where(left, fn, f2), np.where(left, f1, fn)
        x1, x2 = x1n, x2n
    cands = [np.zeros(shape), np.ones(shape), 0.5 * (a + b)]
    vals = [f(s) for s in cands]
    k = np.argmin(np.stack(vals), axis=0)
    s = np.choose(k, cands)
    dist, c = nearest(p0 + s[..., None] * d)
    return dist, s, c


def segment_body_projection(p0, p1, nearest, s0, steps: int = _PROJECTION_STEPS):
    """``(distance, s, closest body point)`` from the segments p0p1 (floats (..., 3)) to a
    convex body by alternating projections from ``s0``: the point ``p(s)`` to the body
    (``nearest(x)``: distance and closest point), that point back to the segment, ``steps``
    times.  Each step brings the two points closer (projections onto convex sets); from a
    start near the closest pair a few steps give it to about the width of a float.  In
    floating point: a heuristic, much cheaper than :func:`segment_body_distance`."""
    d = p1 - p0
    dd = np.einsum("...k,...k", d, d)
    safe = np.where(dd > 0, dd, 1.0)
    s = np.clip(np.broadcast_to(s0, dd.shape), 0.0, 1.0)
    for _ in range(steps):
        _, c = nearest(p0 + s[..., None] * d)
        with quiet():
            s = np.where(dd > 0, np.clip(np.einsum("...k,...k", c - p0, d) / safe, 0.0, 1.0), 0.0)
        s = np.where(np.isfinite(s), s, 0.0)
    dist, c = nearest(p0 + s[..., None] * d)
    return dist, s, c


def segment_cylinder_distance(p0, p1, C, w, radius, start, stop, far=None):
    """``(distance, s, closest point)`` from the segments p0p1 to the solid cylinders of
    :func:`point_cylinder_distance` (floats), started at the segment's point nearest the
    cylinder's axis (:func:`segment_body_projection`): a heuristic.  ``far`` (optional,
    broadcast to the segments): where the distance to the axis less the radius is at least
    ``far``, that value is returned as it is (a lower bound of the distance; no
    projections).  ``C``, ``w`` are broadcast to the segments' shape."""
    p0, p1, C, w = np.broadcast_arrays(p0, p1, C, w)
    radius, start, stop = (np.broadcast_to(np.asarray(v, float), p0.shape[:-1])
                           for v in (radius, start, stop))
    a = C + start[..., None] * w
    b = C + stop[..., None] * w
    s0, t0 = closest_parameters(p0, p1, a, b)
    axis = np.linalg.norm(p0 + s0[..., None] * (p1 - p0) - a - t0[..., None] * (b - a), axis=-1)
    dist, s = axis - radius, s0
    c = a + t0[..., None] * (b - a)
    todo = np.ones(dist.shape, bool) if far is None else ~(dist >= np.broadcast_to(far, dist.shape))
    if todo.any():
        dist, s, c = dist.copy(), s.copy(), c.copy()
        C_, w_, r_, a_, b_ = C[todo], w[todo], radius[todo], start[todo], stop[todo]
        dist[todo], s[todo], c[todo] = segment_body_projection(
            p0[todo], p1[todo], lambda x: point_cylinder_distance(x, C_, w_, r_, a_, b_),
            s0[todo])
    return dist, s, c


def segment_box_distance(p0, p1, lo, hi):
    """``(distance, s, closest point)`` from the segments p0p1 to the boxes [lo, hi]
    (floats), by :func:`segment_body_distance` (alternating projections onto a box can
    crawl along a face): a heuristic."""
    return segment_body_distance(p0, p1, lambda x: point_box_distance(x, lo, hi))


def _direction(n, fallback):
    """``n`` (floats (..., 3)) where it is a usable direction, ``fallback`` elsewhere,
    then ``e_z`` where neither is; normalised (any nonzero vector is a valid choice)."""
    def ok(v):
        m = np.linalg.norm(v, axis=-1)
        return np.isfinite(m) & (m > 1e-200)

    n = np.where(ok(n)[..., None], n, fallback)
    n = np.where(ok(n)[..., None], n, np.array([0.0, 0.0, 1.0]))
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


# ---------------------------------------------------------------------- interval pieces
def _exact(B, x):
    x = np.asarray(x, float)
    return B.wrap(x, x.copy())


def _dot(B, n, V):
    """Enclosure of ``n·v`` for float ``n`` (..., 3) and a vector ``V`` of intervals."""
    n = np.ascontiguousarray(n)
    out = B.scale(V[0], n[..., 0])
    out = B.add(out, B.scale(V[1], n[..., 1]))
    return B.add(out, B.scale(V[2], n[..., 2]))


def _norm(B, n):
    """Enclosure of ``|n|`` for float ``n`` (..., 3)."""
    sq = [B.sqr(_exact(B, n[..., k])) for k in range(3)]
    return B.sqrt(B.add(B.add(sq[0], sq[1]), sq[2]))


def _on_segment(B, V0, V1, s):
    """The vector ``(1 − s) v0 + s v1`` (float ``s`` in [0, 1]) over the end points' boxes:
    each end point enters once, and ``1 − s`` is enclosed, so every point it holds is on
    a segment of the boxes."""
    S = _exact(B, s)
    one_minus = B.sub(_exact(B, np.ones_like(s)), S)
    return tuple(B.add(B.mul(V0[k], one_minus), B.mul(V1[k], S)) for k in range(3))


def _square_length(B, V):
    """Enclosure of ``|v|²`` for a vector of intervals."""
    sq = [B.sqr(V[k]) for k in range(3)]
    return B.add(B.add(sq[0], sq[1]), sq[2])


def _length(B, V):
    """Enclosure of ``|v|`` for a vector of intervals."""
    return B.sqrt(_square_length(B, V))


def _finish(B, gap_low, n, upper):
    """``(lo, hi)`` floats: ``lo = max(gap/|n|, 0)`` (lower bound), ``hi`` the upper bound
    (None: not computed, ``inf``); NaN bounds become 0 and inf."""
    with quiet():
        lo = np.asarray(B.div(gap_low, _norm(B, n)).lo, float)
        hi = np.full(lo.shape, np.inf) if upper is None else np.asarray(upper.hi, float)
    lo = np.where(np.isnan(lo), 0.0, np.maximum(lo, 0.0))
    hi = np.where(np.isnan(hi), np.inf, hi)
    return lo, hi


def _take(B, V, shape, mask):
    """The vector of intervals ``V`` broadcast to ``shape``, at ``mask`` (boolean, flat)."""
    return tuple(B.wrap(np.broadcast_to(np.asarray(c.lo, float), shape)[mask],
                        np.broadcast_to(np.asarray(c.hi, float), shape)[mask]) for c in V)


def _lower_only(lo, skip_upper):
    """Where ``lo ≥ skip_upper`` (the caller needs no more: proved far enough) the upper
    bound is left at ``inf`` (a valid one); the mask of the others."""
    if skip_upper is None:
        return np.ones(lo.shape, bool)
    return ~(lo >= np.broadcast_to(skip_upper, lo.shape))


def _segment_support(B, n, P0, P1):
    """Enclosure of ``max(n·p0, n·p1)``: the largest ``n·p`` over the segment."""
    return B.max(_dot(B, n, P0), _dot(B, n, P1))


# ---------------------------------------------------------------------- the three gaps
def segment_segment_gap(B, P0, P1, Q0, Q1, skip_upper=None):
    """``(lo, hi)``: ``lo ≤ dist(p0p1, q0q1) ≤ hi`` for every ``p0 ∈ P0, p1 ∈ P1,
    q0 ∈ Q0, q1 ∈ Q1`` (vectors of intervals), float arrays of their broadcast shape.
    ``skip_upper`` (floats, optional): where ``lo`` is at least that, ``hi`` is not
    computed (``inf``: the caller is answered by ``lo``).

    ``lo`` is the separating plane normal to the centre's closest-point vector (the
    cross product of the directions where the centre's segments meet); ``hi`` is
    ``|p(s) − q(t)|`` at the centre's closest parameters."""
    p0, p1, q0, q1 = _mid(P0), _mid(P1), _mid(Q0), _mid(Q1)
    s, t = closest_parameters(p0, p1, q0, q1)
    gap = (q0 + t[..., None] * (q1 - q0)) - (p0 + s[..., None] * (p1 - p0))
    cross = np.cross(p1 - p0, q1 - q0)
    side = np.einsum("...k,...k", cross, (q0 + q1 - p0 - p1))
    n = _direction(gap, np.where((side < 0)[..., None], -cross, cross))
    low = B.sub(B.neg(_segment_support(B, -n, Q0, Q1)), _segment_support(B, n, P0, P1))
    lo, _ = _finish(B, low, n, None)
    todo = _lower_only(lo, skip_upper)
    hi = np.full(lo.shape, np.inf)
    if todo.any():
        shape = lo.shape
        P0, P1, Q0, Q1 = (_take(B, V, shape, todo) for V in (P0, P1, Q0, Q1))
        P, Q = _on_segment(B, P0, P1, s[todo]), _on_segment(B, Q0, Q1, t[todo])
        upper = np.asarray(_length(B, tuple(B.sub(P[k], Q[k]) for k in range(3))).hi, float)
        hi[todo] = np.where(np.isnan(upper), np.inf, upper)
    return lo, hi


def segment_box_gap(B, P0, P1, lo, hi):
    """``(lo, hi)`` bounds of the distance from the segments p0p1 (end points in the
    boxes P0, P1) to the axis-aligned boxes ``[lo, hi]`` (exact floats (..., 3))."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    p0, p1 = _mid(P0), _mid(P1)
    _, s, c = segment_body_distance(p0, p1, lambda x: point_box_distance(x, lo, hi))
    ps = p0 + s[..., None] * (p1 - p0)
    n = _direction(c - ps, 0.5 * (lo + hi) - 0.5 * (p0 + p1))
    box_min = None  # min over the box of n·x
    for k in range(3):
        nk = _exact(B, n[..., k])
        term = B.min(B.mul(nk, _exact(B, lo[..., k])), B.mul(nk, _exact(B, hi[..., k])))
        box_min = term if box_min is None else B.add(box_min, term)
    low = B.sub(box_min, _segment_support(B, n, P0, P1))
    P = _on_segment(B, P0, P1, s)
    zero = _exact(B, np.zeros_like(s))
    out = [B.max(B.max(B.sub(_exact(B, lo[..., k]), P[k]), B.sub(P[k], _exact(B, hi[..., k]))),
                 zero) for k in range(3)]
    return _finish(B, low, n, _length(B, tuple(out)))


def segment_cylinder_gap(B, P0, P1, C, W, radius, start, stop, skip_upper=None):
    """``(lo, hi)`` bounds of the distance from the segments p0p1 (end points in the boxes
    P0, P1) to the solid cylinders of unit axis ``w ∈ W`` through ``c ∈ C`` (vectors of
    intervals), from ``start`` to ``stop`` along the axis, of ``radius`` (exact floats,
    ``start ≤ stop``, ``radius ≥ 0``).  ``skip_upper``: as for :func:`segment_segment_gap`;
    the separating plane's normal of a segment farther than ``radius`` from the cylinder
    (its axis's distance, less the radius) is the one of its closest points to the axis."""
    radius, start, stop = (np.asarray(v, float) for v in (radius, start, stop))
    p0, p1, c_m = _mid(P0), _mid(P1), _mid(C)
    w_m = _direction(_mid(W), np.array([0.0, 0.0, 1.0]))
    _, s, c = segment_cylinder_distance(p0, p1, c_m, w_m, radius, start, stop, far=radius)
    ps = p0 + s[..., None] * (p1 - p0)
    n = _direction(c - ps, c_m - 0.5 * (p0 + p1))
    nw = _dot(B, n, W)
    R, a, b = _exact(B, radius), _exact(B, start), _exact(B, stop)
    perp = B.sqrt(B.sub(B.sqr(_norm(B, n)), B.sqr(nw)))  # |n − (n·w) w|, w a unit vector
    cyl_min = B.sub(B.add(_dot(B, n, C), B.min(B.mul(nw, a), B.mul(nw, b))), B.mul(R, perp))
    low = B.sub(cyl_min, _segment_support(B, n, P0, P1))
    lo, _ = _finish(B, low, n, None)
    todo = _lower_only(lo, skip_upper)
    hi = np.full(lo.shape, np.inf)
    if not todo.any():
        return lo, hi
    shape = lo.shape
    P0, P1, C, W = (_take(B, V, shape, todo) for V in (P0, P1, C, W))
    R, a, b = (_exact(B, np.broadcast_to(v, shape)[todo]) for v in (radius, start, stop))
    P = _on_segment(B, P0, P1, s[todo])
    D = tuple(B.sub(P[k], C[k]) for k in range(3))
    h = B.add(B.add(B.mul(D[0], W[0]), B.mul(D[1], W[1])), B.mul(D[2], W[2]))
    zero = _exact(B, np.zeros(int(todo.sum())))
    rad = B.sqrt(B.sub(_square_length(B, D), B.sqr(h)))
    out_r = B.max(B.sub(rad, R), zero)
    out_h = B.max(B.max(B.sub(a, h), B.sub(h, b)), zero)
    upper = np.asarray(B.sqrt(B.add(B.sqr(out_r), B.sqr(out_h))).hi, float)
    hi[todo] = np.where(np.isnan(upper), np.inf, upper)
    return lo, hi
