"""The preconditioned Krawczyk solve through the compiled kernel (``krawczyk.h``).

:func:`solve` is :meth:`critera.intervals.linear_system.PreconditionedSystem.solve` on the
compiled path, bit for bit: the same binary64 operations in the same order, so the same
enclosures and ``ok`` (and the guarantee of that method: where ``ok`` is True every matrix
of interest is nonsingular and its solution lies in the enclosure).  It returns None where
the compiled path is off, the build has no ``ps_solve``, the systems are larger than the
kernel takes (m > 8), or this numpy's ``einsum`` sums otherwise than the kernel (checked
once per process by :func:`_check`, the whole solve against the numpy code on systems with
special values): the numpy code then runs.
"""

from __future__ import annotations

import numpy as np

from . import kernel
from .draws import Draws

_F64 = np.float64
_M_MAX = 8  # krawczyk.h's CK_PS_MAX
_agrees = None  # whether the kernel's solve is the numpy code's here (checked once)


def _fn():
    k = kernel()
    return None if k is None else getattr(k, "ps_solve", None)


def _rows_c(system, v, tail):
    """``v`` as the numpy code reads it (``PreconditionedSystem._rows``), C-contiguous
    float64 (n, *tail), batch-first."""
    if not (type(v) is np.ndarray and v.dtype == _F64 and v.flags.c_contiguous
            and v.shape == (system._n,) + tail and system._n == system.N
            and len(system.batch) == 1):
        v = np.ascontiguousarray(system._rows(np.asarray(v, dtype=_F64), tail))
    return v


def _call(fn, system, b_lo, b_hi, iterations, A_lo, A_hi):
    """The kernel's solve of ``system`` (no checks of the environment)."""
    m, n, N = system.m, system._n, system.N
    bl = _rows_c(system, b_lo, (m,))
    bh = None if b_lo is b_hi else _rows_c(system, b_hi, (m,))
    al = ah = None
    if A_lo is not None:
        al = _rows_c(system, A_lo, (m, m))
        ah = al if A_lo is A_hi else _rows_c(system, A_hi, (m, m))
    x_lo, x_hi = np.empty((N, m)), np.empty((N, m))
    ok = np.empty(N, dtype=bool)
    fn(m, n, N, int(iterations), int(A_lo is not None and A_lo is A_hi), system._g0,
       system._g0u, system._K, system._YY, system._s, system._D, system._ok, bl, bh, al, ah,
       x_lo, x_hi, ok)
    shape = system.batch + (m,)
    return x_lo.reshape(shape), x_hi.reshape(shape), ok.reshape(system.batch)


def solve(system, b_lo, b_hi, iterations=3, A_lo=None, A_hi=None):
    """``system.solve(b_lo, b_hi, iterations, A_lo, A_hi)`` through the kernel, the same
    floats (see the module), or None."""
    global _agrees
    if system.m > _M_MAX or (A_lo is None) != (A_hi is None):
        return None
    fn = _fn()
    if fn is None or _agrees is False:
        return None
    if _agrees is None:
        _agrees = _check(fn)
        if not _agrees:
            return None
    return _call(fn, system, b_lo, b_hi, iterations, A_lo, A_hi)


def _cases(rng):
    """Systems and right-hand sides for :func:`_check`: random ones of several sizes,
    thin and wide, with signed zeros, infinities, NaNs and singular matrices among them."""
    from critera.intervals.linear_system import PreconditionedSystem

    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308])
    for N, m in ((1, 6), (3, 6), (24, 6), (5, 3)):
        A = 0.5 * rng.standard_normal((N, m, m)) + 4.0 * np.eye(m)
        A[0] = 0.0 if N > 2 else A[0]  # an exactly singular midpoint
        if N > 3:
            A[1, 0] = A[1, 1]          # singular
            A[2, 1, 2] = np.nan
            A[3, 0, 0] = np.inf
        r = np.abs(rng.standard_normal((N, m, m))) * 10.0 ** rng.integers(-12, -2, (N, 1, 1))
        system = PreconditionedSystem(A - r, A + r)
        b = rng.standard_normal((N, m)) * 10.0 ** rng.integers(-3, 4, (N, m))
        b.reshape(-1)[::11] = special[np.arange(b.size)[::11] % special.size]
        b[-1] = [-0.0] * m
        br = np.abs(b) * 1e-9
        Ap = A + 0.25 * r
        yield system, b, b, None, None
        yield system, b - br, b + br, None, None
        yield system, b - br, b + br, Ap, Ap
        yield system, b, b, A - 0.5 * r, A + 0.5 * r


def _same(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    return (x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
            and np.array_equal(np.signbit(x), np.signbit(y)))


def _check(fn) -> bool:
    """Whether the kernel's solve gives the numpy code's floats here (every iteration
    count 0, 1 and 3, own and other matrices, point and interval right-hand sides); the
    reference solves run the numpy code meanwhile."""
    global _agrees
    was, _agrees = _agrees, False
    try:
        return _compare(fn)
    finally:
        _agrees = was


def _compare(fn) -> bool:
    rng = Draws(20261225)
    with np.errstate(all="ignore"):
        cases = list(_cases(rng))
    for system, bl, bh, al, ah in cases:
        for it in (0, 1, 3):
            ref = system.solve(bl, bh, iterations=it, A_lo=al, A_hi=ah)
            got = _call(fn, system, bl, bh, it, al, ah)
            if not all(_same(x, y) for x, y in zip(ref, got)):
                return False
    return True
