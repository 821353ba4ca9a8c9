"""Directed rounding: the only place where bounds are moved outward.

Every interval operation computes its bounds in IEEE-754 round-to-nearest (the
mode numpy always runs in) and then calls one of the functions below to move the
lower bound toward -inf and the upper bound toward +inf.

Guarantees (float64, round-to-nearest, no flush-to-zero; see :func:`check_environment`):

* If ``r`` is the round-to-nearest result of one correctly rounded operation
  (``+ - * /`` and ``sqrt``) with exact value ``v``, then ``down(r) <= v <= up(r)``.
  This includes overflow (``r = +inf`` means ``v > MAX``, and ``down(+inf) = MAX``)
  and underflow (``r = 0`` gives ``down(0) = -2**-1074``).
* If ``r`` is a libm result (exp, log, sin, cos, tan, atan, atan2, hypot, power)
  whose error is at most 4 ulp of the exact value ``v`` (numpy's SVML and glibc
  kernels are specified to be within 4 ulp; measured below 1 ulp), then
  ``widen_lo(r) <= v <= widen_hi(r)``.

All functions are vectorised, preserve nan, and never warn.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "MAX",
    "TINY",
    "ELEM_REL",
    "ELEM_ABS",
    "down",
    "up",
    "down_n",
    "up_n",
    "widen_lo",
    "widen_hi",
    "widen",
    "check_environment",
]

MAX = float(np.finfo(np.float64).max)
#: The smallest positive subnormal, 2**-1074.
TINY = 5e-324
#: Relative margin added to libm results: 8 * 2**-52, twice a 4-ulp error bound
#: (an ulp of v is at most 2**-52 * |v|).
ELEM_REL = 8.0 * 2.0**-52
#: Absolute margin added to libm results, for results in the subnormal range
#: where the relative margin underflows: 8 subnormal ulps.
ELEM_ABS = 8.0 * TINY

_NEG_INF = -np.inf
_POS_INF = np.inf


def _f(x):
    return np.asarray(x, dtype=np.float64)


def down(x):
    """Largest float strictly below ``x`` (-inf stays -inf, +inf becomes MAX, nan stays)."""
    with np.errstate(all="ignore"):
        return np.nextafter(_f(x), _NEG_INF)


def up(x):
    """Smallest float strictly above ``x`` (+inf stays +inf, -inf becomes -MAX, nan stays)."""
    with np.errstate(all="ignore"):
        return np.nextafter(_f(x), _POS_INF)


def down_n(x, k: int):
    """``down`` applied ``k`` times (``k`` ulps toward -inf)."""
    x = _f(x)
    with np.errstate(all="ignore"):
        for _ in range(int(k)):
            x = np.nextafter(x, _NEG_INF)
    return x


def up_n(x, k: int):
    """``up`` applied ``k`` times (``k`` ulps toward +inf)."""
    x = _f(x)
    with np.errstate(all="ignore"):
        for _ in range(int(k)):
            x = np.nextafter(x, _POS_INF)
    return x


def _margin(x):
    """Upper bound of ELEM_REL*|x| + ELEM_ABS for finite ``x`` (``x`` has no inf)."""
    with np.errstate(all="ignore"):
        return up(np.abs(x) * ELEM_REL) + ELEM_ABS


def widen_lo(x):
    """A lower bound of any exact value whose libm approximation is ``x``.

    ``x`` is a libm result within 4 ulp of the exact value ``v``; the result is
    ``<= v``.  A result of +inf (overflow, or an exact value just below MAX
    rounded up by the error) is treated as MAX; -inf and nan are preserved.
    """
    x = _f(x)
    with np.errstate(all="ignore"):
        x = np.where(x == _POS_INF, MAX, x)
        finite = np.isfinite(x)
        m = np.where(finite, _margin(np.where(finite, x, 0.0)), 0.0)
        return down(x - m)


def widen_hi(x):
    """An upper bound of any exact value whose libm approximation is ``x`` (see :func:`widen_lo`)."""
    return -widen_lo(-_f(x))


def widen(lo, hi):
    """``(widen_lo(lo), widen_hi(hi))``."""
    return widen_lo(lo), widen_hi(hi)


def check_environment() -> bool:
    """True when float64 arithmetic behaves as the guarantees above assume.

    Checks round-to-nearest-even and gradual underflow (no flush-to-zero /
    denormals-are-zero), which some native libraries switch on process-wide.
    """
    with np.errstate(all="ignore"):
        one = np.float64(1.0)
        eps = np.float64(2.0**-53)
        nearest = (one + eps == one) and (one + np.float64(2.0**-52) != one) and (
            -one - eps == -one
        ) and (one + eps * np.float64(1.5) != one)
        sub = np.float64(2.2250738585072014e-308) / np.float64(4.0)
        gradual = bool(sub != 0.0) and bool(sub * np.float64(4.0) == np.float64(2.2250738585072014e-308))
        tiny_ok = bool(np.float64(TINY) > 0.0) and bool(np.float64(TINY) * 0.5 == 0.0)
    return bool(nearest and gradual and tiny_ok)


# -- cheap outward rounding for hot kernels ------------------------------------
_NUDGE = 2.0**-52


def nudge_down(x):
    """A lower bound of the exact result of one correctly rounded operation ``x``.

    ``x − (|x|·2⁻⁵² + 2⁻¹⁰⁷⁴)`` is at least one ulp below ``x`` (more than the
    half ulp of round-to-nearest), and costs about a fifth of ``np.nextafter``.
    +inf becomes MAX; −inf and nan are preserved.
    """
    with np.errstate(all="ignore"):
        y = x - (np.abs(x) * _NUDGE + TINY)
        if np.isnan(y).any():  # inf - inf: +inf becomes MAX, -inf and nan stay
            y = np.where(y != y, np.where(x == _POS_INF, MAX, x), y)
        return y


def nudge_up(x):
    """An upper bound of the exact result of one correctly rounded operation ``x``
    (see :func:`nudge_down`).  −inf becomes −MAX; +inf and nan are preserved."""
    with np.errstate(all="ignore"):
        y = x + (np.abs(x) * _NUDGE + TINY)
        if np.isnan(y).any():  # -inf + inf: -inf becomes -MAX, +inf and nan stay
            y = np.where(y != y, np.where(x == _NEG_INF, -MAX, x), y)
        return y


__all__ += ["nudge_down", "nudge_up"]
