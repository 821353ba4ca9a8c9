"""The four rigorous arithmetic operations of the numpy backend, and negation.

Each takes anything :func:`~critera.intervals.interval.as_interval` accepts and returns an
:class:`~critera.intervals.interval.Interval` containing ``{x op y : x in X, y in Y}``
(IEEE 1788 set-based semantics), rounding included; nothing raises or warns.  The
outward rounding is :mod:`critera.intervals.rounding`'s.  :func:`add`, :func:`mul` and
:func:`div` go through the compiled kernel where it is installed (:data:`compiled`), with the
same bounds.
"""

from __future__ import annotations

import numpy as np

from .fpstate import quiet
from .interval import Interval, _empty_mask, _finish, as_interval
from .rounding import down, nudge_down, nudge_up, up

__all__ = ["add", "sub", "mul", "div", "neg", "scale"]

_NAN = np.nan
_INF = np.inf

#: The compiled :func:`add`, :func:`mul` and :func:`div`: ``f(op, x, y)`` (``op`` "add",
#: "mul" or "div", ``x`` and ``y`` intervals) returns the bounds ``(lo, hi)`` this module's
#: numpy code gives, or None for operands it does not take.  None here (critera.intervals
#: depends on numpy only); the compiled kernel installs itself
#: (:func:`critera.kernel.hooks.install`) and then follows ``CRITERA_KERNEL`` at each call.
compiled = None


def neg(x) -> Interval:
    """``-X`` (exact)."""
    x = as_interval(x)
    return Interval._make(-x.hi + 0.0, -x.lo + 0.0)


def _two_sum(a, b):
    """Knuth's TwoSum: ``s = fl(a + b)`` and the exact residual ``a + b - s`` (finite inputs,
    no overflow); nan residual when an input is infinite or an intermediate overflows."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def add(x, y) -> Interval:
    """``X + Y``, tightest: each bound is the round-to-nearest sum, moved one ulp outward only
    when Knuth's TwoSum residual shows that the rounding went inward (or is unknown because of
    an infinity or an overflow)."""
    x, y = as_interval(x), as_interval(y)
    if compiled is not None:
        out = compiled("add", x, y)
        if out is not None:
            return Interval._make(*out)
    with quiet():
        lo, elo = _two_sum(x.lo, y.lo)
        hi, ehi = _two_sum(x.hi, y.hi)
        # err is the exact residual (true sum - rounded sum) unless an infinity or an
        # overflow occurred, in which case it is nan and we round outward unconditionally.
        lo = np.where(elo >= 0, lo, down(lo))
        hi = np.where(ehi <= 0, hi, up(hi))
        return _finish(lo, hi, _empty_mask(x, y))


def sub(x, y) -> Interval:
    """``X - Y`` = ``X + (-Y)`` (tightest, see :func:`add`)."""
    return add(x, neg(y))


def mul(x, y) -> Interval:
    """``X * Y`` (IEEE 1788: ``0 * [entire] = [0, 0]``): min/max of the four endpoint
    products, moved outward (``nudge``: at least one ulp).

    A float product is nan only for ``0 * ±inf`` (non-empty operands), whose
    interval value is 0; ``fmin``/``fmax`` skip those, and 0 is then still in
    the hull (the other products cover it), except when all four are nan
    (``[0, 0] * [entire]``), where the result is exactly ``[0, 0]``.
    """
    x, y = as_interval(x), as_interval(y)
    if compiled is not None:
        out = compiled("mul", x, y)
        if out is not None:
            return Interval._make(*out)
    with quiet():
        p1, p2, p3, p4 = x.lo * y.lo, x.lo * y.hi, x.hi * y.lo, x.hi * y.hi
        lo = np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))
        hi = np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))
        lo = np.where(lo != lo, 0.0, nudge_down(lo))
        hi = np.where(hi != hi, 0.0, nudge_up(hi))
        # the sign of the product is known exactly from the operands' signs
        xp, xn, yp, yn = x.lo >= 0, x.hi <= 0, y.lo >= 0, y.hi <= 0
        lo = np.where((xp & yp) | (xn & yn), np.maximum(lo, 0.0), lo)
        hi = np.where((xp & yn) | (xn & yp), np.minimum(hi, 0.0), hi)
        return _finish(lo, hi, _empty_mask(x, y))


def scale(x, c) -> Interval:
    """``X * c`` for exact finite floats ``c`` (an array broadcast with ``X``): two endpoint
    products instead of :func:`mul`'s four, moved outward.  A nan product (``0 * ±inf``)
    is 0, as in :func:`mul`."""
    x = as_interval(x)
    c = np.asarray(c, float)
    with quiet():
        a, b = x.lo * c, x.hi * c
        pos = c >= 0
        lo, hi = np.where(pos, a, b), np.where(pos, b, a)
        lo = np.where(lo != lo, 0.0, nudge_down(lo))
        hi = np.where(hi != hi, 0.0, nudge_up(hi))
        return _finish(lo, hi, _empty_mask(x))


def _q(a, b):
    """Quotient a/b (b != 0 or the limit value) and a mask of exact results."""
    q = a / b
    exact = (a == 0) | np.isinf(a) | np.isinf(b)
    return q, exact


def _qdown(a, b):
    q, exact = _q(a, b)
    d = np.where((a > 0) == (b > 0), np.maximum(down(q), 0.0), down(q))
    return np.where(exact, np.where(q == 0, 0.0, q), d)


def _qup(a, b):
    q, exact = _q(a, b)
    u = np.where((a > 0) == (b > 0), up(q), np.minimum(up(q), 0.0))
    return np.where(exact, np.where(q == 0, 0.0, q), u)


def div(x, y) -> Interval:
    """``X / Y`` with IEEE 1788 semantics: ``{x / y : x in X, y in Y, y != 0}``.

    Divisor ``[0, 0]`` gives empty; a divisor with 0 in its interior gives entire (``[0, 0]``
    if ``X = [0, 0]``); a divisor ``[0, d]`` or ``[c, 0]`` gives the half-unbounded result
    (e.g. ``[1, 2] / [0, 1] = [1, +inf]``).  Bounds are rounded outward by one ulp.
    """
    x, y = as_interval(x), as_interval(y)
    if compiled is not None:
        out = compiled("div", x, y)
        if out is not None:
            return Interval._make(*out)
    with quiet():
        xl, xh, yl, yh = np.broadcast_arrays(x.lo, x.hi, y.lo, y.hi)
        empty = np.isnan(xl) | np.isnan(yl) | ((yl == 0) & (yh == 0))
        zero_num = (xl == 0) & (xh == 0)

        # 0 not in Y: extremes at the endpoints; inf/inf (nan) is never the extreme -> fmin/fmax.
        lo_n = np.fmin(np.fmin(_qdown(xl, yl), _qdown(xl, yh)), np.fmin(_qdown(xh, yl), _qdown(xh, yh)))
        hi_n = np.fmax(np.fmax(_qup(xl, yl), _qup(xl, yh)), np.fmax(_qup(xh, yl), _qup(xh, yh)))

        pos0 = (yl == 0) & (yh > 0)  # Y = [0, d]
        neg0 = (yl < 0) & (yh == 0)  # Y = [c, 0]
        inner = (yl < 0) & (yh > 0)
        xnonpos = xh <= 0
        xnonneg = xl >= 0

        lo = np.full(xl.shape, -_INF)
        hi = np.full(xl.shape, _INF)
        normal = ~(pos0 | neg0 | inner)
        lo = np.where(normal, lo_n, lo)
        hi = np.where(normal, hi_n, hi)
        # Y = [0, d]
        hi = np.where(pos0 & xnonpos, _qup(xh, yh), hi)
        lo = np.where(pos0 & xnonneg, _qdown(xl, yh), lo)
        # Y = [c, 0]
        lo = np.where(neg0 & xnonpos, _qdown(xh, yl), lo)
        hi = np.where(neg0 & xnonneg, _qup(xl, yl), hi)
        # 0 / Y = 0 whenever Y has a non-zero element
        lo = np.where(zero_num, 0.0, lo)
        hi = np.where(zero_num, 0.0, hi)
        return _finish(lo, hi, empty)
