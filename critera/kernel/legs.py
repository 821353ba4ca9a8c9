"""The cheap tests of the legs' point checks through the compiled kernel (``leg_checks.h``):
:func:`pair_tests` and :func:`cylinder_tests` give the booleans of the numpy tests of
:mod:`critera.builtin.leg_points` (the pairs' slab and line tests, a cylinder's test), by
the same floating-point operations, or None where the compiled path is off or the build
has no such function (the numpy code runs).  The same for the bounds computed from them:
the whole legs' boxes and their pairs' distances (:func:`leg_boxes`,
:func:`box_pair_gaps`), and the separating planes between segments in boxes
(:func:`segment_gaps`, ``segment_gaps.h``).
"""

from __future__ import annotations

import numpy as np

from .buffers import c_float64 as _c
from .buffers import function as _fn

_F64 = np.float64


def pair_tests(AB, rho, A, pairs, u, uA_i, uA_j, need_m, slack):
    """Booleans (n, 15): the pairs (``pairs`` (15, 2), leg indices) that the slab test
    (directions ``u`` (15, 3), ``u·A_i``, ``u·A_j``) or the line test (allowance ``slack``
    per unit of ``ρ_i ρ_j``) proves at least ``need_m`` (15,) apart, for the leg vectors
    ``AB`` (n, 6, 3) and lengths ``rho`` (n, 6) of legs based at ``A`` (6, 3); or None."""
    fn = _fn("pair_tests")
    if fn is None:
        return None
    n = AB.shape[0]
    out = np.empty((n, 15))
    fn(n, _c(AB), _c(rho), _c(A), _c(pairs), _c(u), _c(uA_i), _c(uA_j), _c(need_m),
       float(slack), out)
    return out != 0.0


def cylinder_tests(AB, A, C, w, need_m, radius, start, stop):
    """Booleans (n, 6): the legs (``A`` (6, 3) + ``AB`` (n, 6, 3)) that the cylinder test
    proves at least ``need_m`` (6,) from the cylinder of point ``C`` and unit axis ``w``
    ((n, 3) or (1, 3) each), ``radius``, from ``start`` to ``stop`` along it; or None."""
    fn = _fn("cylinder_tests")
    if fn is None:
        return None
    n = AB.shape[0]
    out = np.empty((n, 6))
    fn(n, _c(AB), _c(A), _c(C), _c(w), _c(need_m), float(radius), float(start), float(stop), out)
    return out != 0.0


def leg_boxes(M_lo, M_hi, A):
    """``(lo, hi)`` floats (n, 6, 3): the boxes holding each whole leg ``A_i + f·AB_i``,
    ``f ∈ [0, 1]``, over boxes of poses whose ``M`` is bounded by ``M_lo``, ``M_hi``
    (n, 6, 6; ``AB_i`` in row i's first three columns) — the floats of
    :func:`critera.builtin.leg_gaps._leg_boxes` — or None."""
    fn = _fn("leg_boxes")
    if fn is None:
        return None
    n = M_lo.shape[0]
    lo, hi = np.empty((n, 6, 3)), np.empty((n, 6, 3))
    fn(n, _c(M_lo), _c(M_hi), _c(A), lo, hi)
    return lo, hi


def box_pair_gaps(lo, hi, pairs):
    """Floats (n, 15): :func:`critera.builtin.leg_gaps.box_distance` between the boxes
    ``lo``, ``hi`` (n, 6, 3) of the two legs of each pair (``pairs`` (15, 2)), the same
    floats, or None."""
    fn = _fn("box_pair_gaps")
    if fn is None:
        return None
    n = lo.shape[0]
    out = np.empty((n, 15))
    fn(n, _c(lo), _c(hi), _c(pairs), out)
    return out


def segment_gaps(P0, P1, Q0, Q1, skip_upper=None):
    """``(lo, hi)`` floats of the vectors' broadcast shape: the bounds that
    :func:`critera.kinematics.segment_gaps.segment_segment_gap` gives over the numpy
    backend for the segments with end points in the boxes ``P0``, ``P1``, ``Q0``, ``Q1``
    (three intervals each), the same floats (``skip_upper`` as there), or None."""
    fn = _fn("segment_gaps")
    if fn is None:
        return None
    X, skip, shape = _stacked((P0, P1, Q0, Q1), skip_upper)
    n = X.shape[1]
    out = np.empty((2, n))
    fn(n, X, skip, out)
    return out[0].reshape(shape), out[1].reshape(shape)


def _stacked(vectors, skip_upper):
    """The 24 bounds of four vectors of intervals broadcast to one shape, as rows of a
    (24, n) array, the skip bounds (n,) (NaN: none), and the shape."""
    bounds = [b for V in vectors for c in V for b in (c.lo, c.hi)]
    if skip_upper is not None:
        bounds.append(np.asarray(skip_upper, _F64))
    shape = np.broadcast_shapes(*(np.shape(b) for b in bounds))
    n = int(np.prod(shape))
    X = np.empty((24, n))
    rows = X.reshape((24,) + tuple(shape))  # a view of X: assignment broadcasts each bound
    for j in range(24):
        rows[j] = bounds[j]
    skip = np.full(n, np.nan) if skip_upper is None else \
        np.ascontiguousarray(np.broadcast_to(bounds[24], shape), _F64).reshape(-1)
    return X, skip, shape


def cylinder_gaps(P0, P1, C, W, radius, start, stop, skip_upper=None):
    """``(lo, hi)`` floats of the vectors' broadcast shape: the bounds that
    :func:`critera.kinematics.segment_gaps.segment_cylinder_gap` gives over the numpy
    backend for one cylinder (``radius``, ``start``, ``stop`` floats), the same floats, or
    None (also for array-valued cylinder sizes)."""
    fn = _fn("cylinder_gaps")
    if fn is None or any(np.ndim(v) for v in (radius, start, stop)):
        return None
    X, skip, shape = _stacked((P0, P1, C, W), skip_upper)
    out = np.empty((2, X.shape[1]))
    fn(X.shape[1], X, float(radius), float(start), float(stop), skip, out)
    return out[0].reshape(shape), out[1].reshape(shape)
