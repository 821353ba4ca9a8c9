"""The determinant enclosures of :mod:`critera.intervals.determinant` through the compiled
kernel (``det.h``): :func:`enclosure_tail` (the interval part of ``det_enclosure`` after
its point preconditioners and its two rigorous products: the elimination of ``[B]``, the
division by the preconditioner's diagonal, the elimination of ``[A]`` with pivoting where
that one stopped early, Hadamard's bound), :func:`ige_det` (``_ige_det``) and
:func:`hadamard` (``hadamard_bound``).

Each gives the numpy code's floats (its operations one by one in its order, every bound
moved outward by ``rounding.h``), so the enclosures are the numpy path's, bit for bit, and
their guarantee is its: every determinant of a matrix of the box lies inside.  Each returns
None where the compiled path is off, the build has no such function, or the matrices are
larger than :data:`MAXM` (the numpy code then runs).
"""

from __future__ import annotations

import numpy as np

from . import kernel

_F64 = np.float64
#: the largest matrices the kernel takes (det.h's CKD_MAXM)
MAXM = 8


def _fn(name):
    k = kernel()
    return None if k is None else getattr(k, name, None)


def _c(a):
    a = np.asarray(a)
    if a.dtype != _F64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=_F64)
    return a


def _batch(lo):
    """``(N, m)`` of a stack of square matrices the kernel takes, or None."""
    if lo.ndim != 3 or lo.shape[1] != lo.shape[2] or not 1 <= lo.shape[-1] <= MAXM:
        return None
    return lo.shape[0], lo.shape[-1]


def enclosure_tail(B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok):
    """``(lo, hi)`` (N,): ``critera.intervals.determinant._tail`` of the boxes ``[A]``
    (N, m, m) with ``[B]`` (N, m, m), ``sign`` (N,), ``dg`` (N, m) and ``xu_ok`` (N,), the
    same floats; or None."""
    fn = _fn("det_tail")
    nm = None if fn is None else _batch(A_lo)
    if nm is None or B_lo.shape != A_lo.shape:
        return None
    n, m = nm
    lo, hi = np.empty(n), np.empty(n)
    fn(n, m, _c(B_lo), _c(B_hi), _c(A_lo), _c(A_hi), _c(sign), _c(dg),
       np.asarray(xu_ok, dtype=_F64), lo, hi)
    return lo, hi


def ige_det(lo, hi, pivot: bool):
    """``(dlo, dhi, early)``: ``critera.intervals.determinant._ige_det`` of the interval
    matrices (N, m, m), the same floats (``early`` boolean); or None."""
    fn = _fn("det_ige")
    nm = None if fn is None else _batch(lo)
    if nm is None or hi.shape != lo.shape:
        return None
    n, m = nm
    dlo, dhi, early = np.empty(n), np.empty(n), np.empty(n)
    fn(n, m, _c(lo), _c(hi), bool(pivot), dlo, dhi, early)
    return dlo, dhi, early != 0.0


def hadamard(lo, hi):
    """``critera.intervals.determinant.hadamard_bound`` of the interval matrices
    (N, m, m), the same floats; or None."""
    fn = _fn("det_hadamard")
    nm = None if fn is None else _batch(lo)
    if nm is None or hi.shape != lo.shape:
        return None
    n, m = nm
    out = np.empty(n)
    fn(n, m, _c(lo), _c(hi), out)
    return out
