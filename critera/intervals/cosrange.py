"""Enclosures of ``cos`` over many intervals from libm's end values (array kernels).

:func:`cos_range` bounds cos over ``[x_lo, x_hi]`` with a few array passes (end
values widened beyond libm's error, the extrema ±1 included wherever a multiple
of π may lie inside); :func:`thin_range` is the variant for intervals of width
at most :data:`THIN`.  Used by the interval functions and by the prepared
trigonometric forms; depends on :mod:`.rounding` only.
"""

from __future__ import annotations

import numpy as np

from .fpstate import quiet
from .rounding import add_down, add_up, nudge_up, widen_hi, widen_lo

__all__ = ["THIN", "cos_range", "thin_range"]

_PI = np.pi  # float nearest π (below it)


def cos_range(x_lo: np.ndarray, x_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Enclosure of ``cos`` over ``[x_lo, x_hi]`` (finite, moderate arguments, |x| < 2**40).

    The end values come from libm, widened by :data:`_COS_ABS` (more than a
    4-ulp error of a value in [−1, 1] plus the rounding of the subtraction).
    The extrema ``cos(jπ) = ±1`` are included whenever ``jπ`` may lie in the
    interval: with the margin ``m`` (which covers the rounding of ``x/π`` and of
    ``j·π``), every multiple of π in the interval is ``≥ k = ceil((x_lo − m)/π)``,
    and a width below 6 leaves room for at most ``k`` and ``k + 1``; a borderline
    extremum is included (over-approximation), never missed.
    """
    with quiet():
        width = x_hi - x_lo
        if np.all(width <= THIN):  # also False for nan
            return _cos_range_thin(x_lo, x_hi, width)
        ca, cb = np.cos(x_lo), np.cos(x_hi)
        lo = np.minimum(ca, cb) - _COS_ABS
        hi = np.maximum(ca, cb) + _COS_ABS
        m = 1e-15 * (np.abs(x_lo) + np.abs(x_hi) + 8.0)
        k = np.ceil((x_lo - m) / _PI)
        top = x_hi + m
        if np.all(width <= NARROW):  # also False for nan
            return _narrow_extrema(ca, cb, lo, hi, k * _PI <= top)
        in0 = k * _PI <= top
        in1 = (k + 1.0) * _PI <= top
        even = np.remainder(k, 2.0) == 0.0
        has_max = np.where(even, in0, in1) | ~(width < 6.0)  # width ≥ 6 (or nan): all of [-1, 1]
        has_min = np.where(even, in1, in0) | ~(width < 6.0)
        hi = np.where(has_max, 1.0, np.minimum(hi, 1.0))
        lo = np.where(has_min, -1.0, np.maximum(lo, -1.0))
    return lo, hi


_COS_ABS = 2e-15

#: widths up to which :func:`cos_range` takes the narrow path (below π/2 with room)
NARROW = 1.0


def _narrow_extrema(ca, cb, lo, hi, inside):
    """The extrema of ``cos`` over intervals of width ``w ≤ NARROW``: ``inside`` is True
    wherever a multiple ``jπ`` of π may lie in the interval (never False where one
    does; the next one, ``(j+1)π``, is more than π − w away).  Which one it is follows
    from the sign of either end value: an end within ``w ≤ 1 < π/2`` of ``jπ`` has
    ``|cos| ≥ cos 1 > 0.54`` with the sign of ``cos(jπ) = ±1``, far beyond libm's
    error.  Where ``inside`` is True without an extremum, adding ±1 only widens."""
    up = ca + cb > 0.0
    hi = np.where(inside & up, 1.0, np.minimum(hi, 1.0))
    lo = np.where(inside & ~up, -1.0, np.maximum(lo, -1.0))
    return lo, hi


THIN = 1e-7


def _cos_range_thin(x_lo, x_hi, width):
    """``cos`` over intervals of width ``w ≤ THIN`` (see :func:`thin_range`)."""
    return thin_range(np.cos(x_lo), np.cos(x_hi), width, absolute=True)


def thin_range(fa, fb, width, absolute: bool = False):
    """Range of sin or cos over ``[a, b]`` of width ``w`` from the end values ``fa, fb``.

    Either the function is monotone on the interval (the extremes are at the
    ends) or an extremum ξ lies inside, and then ``|f(a) − f(ξ)| ≤ (ξ − a)²/2 ≤
    w²/2``; an extremum ±1 can only be inside when the ends are within w²/2 of
    it (so of size ≥ 1/2 for the widths this is used for).  Tight to ``w²`` only
    for thin intervals: callers use it below ``THIN``.  ``absolute`` widens the
    libm values by :data:`_COS_ABS` instead of a relative margin (cheaper; looser
    only for values near 0).
    """
    slack = nudge_up(width * width)  # ≥ w²/2 with room for the rounding of w
    mn, mx = np.minimum(fa, fb), np.maximum(fa, fb)
    if absolute:
        wlo, whi = mn - _COS_ABS, mx + _COS_ABS
    else:
        wlo, whi = widen_lo(mn), widen_hi(mx)
    lo = np.where(mn <= -0.5, add_down(wlo, -slack), wlo)
    hi = np.where(mx >= 0.5, add_up(whi, slack), whi)
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)
