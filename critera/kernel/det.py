"""The determinant enclosures of :mod:`critera.intervals.determinant` through the compiled
kernel (``det.h``): :func:`preconditioners` (the point preconditioners of ``det_enclosure``,
``_triangular_preconditioners``, and the boxes' rows permuted), :func:`enclosure_tail` (the
interval part of ``det_enclosure`` after its two rigorous products: the elimination of
``[B]``, the division by the preconditioner's diagonal, the elimination of ``[A]`` with
pivoting where that one stopped early, Hadamard's bound), :func:`ige_det` (``_ige_det``)
and :func:`hadamard` (``hadamard_bound``); :func:`enclosure` runs the three of them and
the two rigorous products in one pass.

Each gives the numpy code's floats (its operations one by one in its order, every bound
moved outward by ``rounding.h``), so the enclosures are the numpy path's, bit for bit, and
their guarantee is its: every determinant of a matrix of the box lies inside.  Each returns
None where the compiled path is off, the build has no such function, or the matrices are
larger than :data:`MAXM` (the numpy code then runs).

The preconditioners are approximations (the guarantee does not depend on them), but the
enclosures do: to be the numpy path's bit for bit they must be its values.  The kernel
sums ``_inv_upper``'s einsum in order and takes numpy's matmul of a column by a row as
``0 + l·u``; :func:`preconditioners` checks once for each size of matrix, on boxes with
special values, that this numpy computes the same values, and leaves the preconditioners
to numpy where it does not.
The signs of zero entries may differ (a BLAS dot of one term may give ``-0`` where
``0 + l·u`` gives ``+0``): they reach no bound, since ``XL`` and ``XU`` enter the
products only through ``fl(Y·Ac)``, whose sign of zero is lost in ``fl(Y·Ac) ∓ rad``
(``rad`` at least a normal number, or inf or nan), and through ``|Y|``; and ``dg`` is never
zero.

The same for the products (``fl(Y·Ac)``, ``|Y|·Ar``, ``|Y|·|Ac|``): numpy's matmul calls
BLAS, whose dgemm here sums each entry by fused multiply-adds in the order of the inner
index (OpenBLAS's kernels for 6 x 6); the kernel does the same (C99 ``fma``, exact then
rounded once), and :func:`enclosure` checks once for each size that the two give the same
floats, leaving the products to numpy otherwise.  Their error bound (``gamma_m``,
:mod:`critera.intervals.matrix_products`) holds for any order, with or without FMA, so the
guarantee does not depend on the check; the "same floats" does.
"""

from __future__ import annotations

import numpy as np

from .buffers import c_float64 as _c
from .buffers import function as _fn
from .draws import Draws

_F64 = np.float64
#: the largest matrices the kernel takes (det.h's CKD_MAXM)
MAXM = 8


def _batch(lo):
    """``(N, m)`` of a stack of square matrices the kernel takes, or None."""
    if lo.ndim != 3 or lo.shape[1] != lo.shape[2] or not 1 <= lo.shape[-1] <= MAXM:
        return None
    return lo.shape[0], lo.shape[-1]


#: per size m: whether the kernel's preconditioners are this numpy's (checked once)
_agrees: dict = {}


def _agreed(cache: dict, check, fn, m: int) -> bool:
    """``cache[m]``, from ``check(fn, m)`` the first time (False without ``fn``)."""
    ok = cache.get(m)
    if ok is None:
        ok = cache[m] = fn is not None and bool(check(fn, m))
    return ok


def _check(fn, m: int) -> bool:
    """Whether ``fn`` (``det_preconditioners``) gives the values of the numpy code of
    ``_triangular_preconditioners`` for m x m boxes here, on boxes of every kind (thin, wide, singular,
    overflowing, with infinities, nan and subnormals among the bounds)."""
    from critera.intervals.determinant import _triangular_preconditioners

    rng = Draws(20261225)
    n = 96
    A = rng.standard_normal((n, m, m)) * 10.0 ** rng.integers(-4, 5, (n, 1, 1))
    A[:8, :, -1] = A[:8, :, 0]
    A[8:16, m // 2] = 0.0
    A[16:24] *= 1e300
    A[24:32] *= 1e-310
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -1e-320])
    A.reshape(-1)[::29] = special[np.arange(A.size)[::29] % special.size]
    r = 10.0 ** rng.integers(-16, 0, (n, 1, 1)) * rng.random((n, m, m))
    with np.errstate(all="ignore"):
        lo, hi = A - r, A + r
        got = _call(fn, lo, hi)
        perm, *want = _triangular_preconditioners(lo, hi)
    rows = np.arange(n)[:, None]
    want = [lo[rows, perm], hi[rows, perm]] + want
    return all(np.array_equal(g, np.asarray(w, dtype=_F64), equal_nan=True)
               for g, w in zip(got, want))


def _call(fn, lo, hi):
    n, m = lo.shape[0], lo.shape[-1]
    out = [np.empty((n, m, m)), np.empty((n, m, m)), np.empty(n), np.empty((n, m, m)),
           np.empty((n, m, m)), np.empty((n, m)), np.empty(n)]
    fn(n, m, _c(lo), _c(hi), *out)
    return out


def preconditioners(A_lo, A_hi):
    """``(PA_lo, PA_hi, sign, XL, XU, dg, xu_ok)`` for the boxes (N, m, m): the rows of each
    box permuted by ``critera.intervals.determinant._triangular_preconditioners``'s
    ``perm`` and its other results, the same values (see the module); or None (also where
    this numpy computes them otherwise than the kernel)."""
    fn = _fn("det_preconditioners")
    nm = None if fn is None else _batch(A_lo)
    if nm is None or A_hi.shape != A_lo.shape or not _agreed(_agrees, _check, fn, nm[1]):
        return None
    out = _call(fn, A_lo, A_hi)
    out[-1] = out[-1] != 0.0
    return tuple(out)


#: per size m: whether the kernel's products are this numpy's (checked once)
_products_agree: dict = {}


def _constants(m):
    from critera.intervals.matrix_products import radius_constants

    return np.array(radius_constants(1, m), dtype=_F64)


def _check_products(fn, m: int) -> bool:
    """Whether ``fn`` (``det_products``) gives the floats of det_enclosure's two products
    (``matmul_point_interval``, ``matmul_interval_point``: numpy's matmul, BLAS's sums)
    for m x m matrices here, on preconditioners and boxes of every kind (special values among them)."""
    from critera.intervals.matrix_products import matmul_interval_point, matmul_point_interval

    rng = Draws(20261226)
    n = 96
    Y = rng.standard_normal((2, n, m, m)) * 10.0 ** rng.integers(-30, 30, (2, n, m, m))
    A = rng.standard_normal((n, m, m)) * 10.0 ** rng.integers(-30, 30, (n, m, m))
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -1e-320])
    A.reshape(-1)[::31] = special[np.arange(A.size)[::31] % special.size]
    Y.reshape(-1)[::37] = special[np.arange(Y.size)[::37] % special.size]
    with np.errstate(all="ignore"):
        lo, hi = A - 1e-9 * np.abs(A), A + 1e-9 * np.abs(A)
        lo[::5], hi[::5] = A[::5], A[::5]
        got = np.empty((n, m, m)), np.empty((n, m, m))
        fn(n, m, _c(Y[0]), _c(Y[1]), _c(lo), _c(hi), _constants(m), *got)
        T = matmul_point_interval(Y[0], lo, hi)
        want = matmul_interval_point(*T, Y[1])
    return all(np.array_equal(g, w, equal_nan=True) for g, w in zip(got, want))


def enclosure(A_lo, A_hi):
    """``(lo, hi)`` (N,): ``critera.intervals.determinant.det_enclosure`` of the boxes
    (N, m, m) in one pass of the kernel (preconditioners, products and elimination), the
    same floats; or None (also where this numpy computes the preconditioners or the
    products otherwise than the kernel: see the module)."""
    fn = _fn("det_enclosure")
    nm = None if fn is None else _batch(A_lo)
    if nm is None or A_hi.shape != A_lo.shape:
        return None
    n, m = nm
    if not (_agreed(_agrees, _check, _fn("det_preconditioners"), m)
            and _agreed(_products_agree, _check_products, _fn("det_products"), m)):
        return None
    lo, hi = np.empty(n), np.empty(n)
    fn(n, m, _c(A_lo), _c(A_hi), _constants(m), lo, hi)
    return lo, hi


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
