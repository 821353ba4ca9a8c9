"""τ's mean-value form through the compiled kernel (``tau.h``): the derivative magnitudes.

:func:`dtau_magnitude` is :func:`critera.kinematics.leg_forces.dtau_magnitude` on the
compiled path for the numpy backend, in one call per batch of boxes: the interval product
``[∂M]ᵀ[σ]`` (:func:`~critera.intervals.matrix_products.matvec_interval_interval`), the
right-hand side, the preconditioned solve for ``σ'`` (``krawczyk.h``), ``ρ'``, ``τ'`` and
their magnitudes, by the numpy code's floating-point operations: the same magnitudes, bit
for bit, hence its guarantee (each bounds its derivative over the box).  It returns None
where the compiled path is off, the build has no ``tau_dmag``, the backend is not numpy's,
the shapes are not the pose solver's (6 legs, one batch axis), or this numpy's products sum
otherwise than the kernel (numpy's matmul calls BLAS, whose order ``tau.h`` follows; checked
once per process by :func:`_check`, the whole function against the numpy code on boxes with
special values): the numpy code then runs.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from . import kernel
from .draws import Draws

_F64 = np.float64
_agrees = None  # whether the kernel's magnitudes are the numpy code's here (checked once)
_CONST = None   # (g, f2, tiny term) of matrix_products._radius_bound for m = 6, two terms


def _fn():
    k = kernel()
    return None if k is None else getattr(k, "tau_dmag", None)


def _consts():
    global _CONST
    if _CONST is None:
        from critera.intervals.matrix_products import _TINY
        from critera.intervals.rounding import gamma, scale_up

        g, f = gamma(6)
        _CONST = (g, float(scale_up(f, 2 + 3)), 2 * (2 + 3) * (6 + 1) * _TINY)
    return _CONST


def _c(a, shape):
    a = np.asarray(a, dtype=_F64)
    if a.shape != shape:
        a = np.broadcast_to(a, shape)
    return a if a.flags.c_contiguous else np.ascontiguousarray(a)


def _call(fn, ctx, d_lo, d_hi, dW, s, rho, half_inv):
    """The kernel's magnitudes (no checks of the environment)."""
    n, sy = ctx.n, ctx._system
    v = (n, 6)
    w_lo = w_hi = None
    if dW is not None:
        w_lo, w_hi = _c(dW[0], v), _c(dW[1], v)
    out = np.empty((3, n, 6))
    fn(n, sy._n, *_consts(), sy._g0, sy._g0u, sy._K, sy._YY, sy._s, sy._D, sy._ok,
       _c(d_lo, (n, 7, 6)), _c(d_hi, (n, 7, 6)), w_lo, w_hi, _c(s.lo, v), _c(s.hi, v),
       _c(rho.lo, v), _c(rho.hi, v), _c(half_inv.lo, v), _c(half_inv.hi, v),
       out[0], out[1], out[2])
    return out[0], out[1], out[2]


def dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, half_inv, reference):
    """``leg_forces.dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, half_inv)`` through the
    kernel, the same floats (see the module), or None.  ``reference`` is that function (the
    numpy code, which the first call checks the kernel against)."""
    global _agrees
    from critera.intervals.backend import NUMPY_BACKEND

    sy = getattr(ctx, "_system", None)
    if (ctx.B is not NUMPY_BACKEND or sy is None or sy.m != 6 or sy.batch != (ctx.n,)
            or _agrees is False):
        return None
    fn = _fn()
    if fn is None:
        return None
    if _agrees is None:
        _agrees = _check(fn, reference)
        if not _agrees:
            return None
    return _call(fn, ctx, d_lo, d_hi, dW, s, rho, half_inv)


def _case(rng, n):
    """A context (backend, batch size, system) and the inputs of one call, with signed
    zeros, infinities, NaNs, empty and unbounded intervals and unverified systems."""
    from critera.intervals.backend import NUMPY_BACKEND as B
    from critera.intervals.linear_system import PreconditionedSystem

    A = 0.4 * rng.standard_normal((n, 6, 6)) + 3.0 * np.eye(6)
    if n > 3:
        A[0] = 0.0
        A[1, 2, 3] = np.nan
    r = np.abs(rng.standard_normal((n, 6, 6))) * 10.0 ** rng.integers(-9, -2, (n, 1, 1))
    ctx = SimpleNamespace(B=B, n=n, _system=PreconditionedSystem(A - r, A + r))
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e300, -1e-310])

    def iv(shape, scale, spread):
        c = rng.standard_normal(shape) * 10.0 ** rng.integers(-scale, scale + 1, shape)
        w = np.abs(rng.standard_normal(shape)) * 10.0 ** rng.integers(-12, spread, shape)
        lo, hi = c - w, c + w
        k = n - n // 3  # special values in the last third of the boxes only
        flat, top = lo[k:].reshape(-1), hi[k:].reshape(-1)
        flat[::7] = special[np.arange(flat.size)[::7] % special.size]
        top[::7] = np.maximum(flat[::7], top[::7])
        top[5::11] = np.inf
        return lo, hi

    d_lo, d_hi = iv((n, 7, 6), 2, 0)
    s, rho, h = (B.wrap(*iv((n, 6), 2, -1)) for _ in range(3))
    dW = iv((n, 6), 1, -3)
    return ctx, d_lo, d_hi, dW, s, rho, h


def _check(fn, reference) -> bool:
    """Whether the kernel's magnitudes are ``reference``'s (the numpy code's) here (several
    batch sizes, with and without a derivative of the wrench); the reference runs the numpy
    code meanwhile."""
    global _agrees
    was, _agrees = _agrees, False
    try:
        return _compare(fn, reference)
    finally:
        _agrees = was


def _compare(fn, reference) -> bool:
    rng = Draws(20261225)
    with np.errstate(all="ignore"):
        for n in (1, 2, 5, 40):
            ctx, d_lo, d_hi, dW, s, rho, h = _case(rng, n)
            for w in (None, dW):
                want = reference(ctx, d_lo, d_hi, w, s, rho, h)
                got = _call(fn, ctx, d_lo, d_hi, w, s, rho, h)
                if not all(np.array_equal(a, b, equal_nan=True) for a, b in zip(got, want)):
                    return False
    return True
