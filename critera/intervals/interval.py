"""The :class:`Interval` type (structure of arrays) and the four rigorous arithmetic operations.

An ``Interval`` holds two float64 arrays ``lo`` and ``hi`` of the same shape; element ``i``
denotes the closed set of reals ``{x : lo[i] <= x <= hi[i]}`` (an infinite bound means the
set is unbounded on that side; the infinities themselves are never members).  The empty
interval is stored as ``(nan, nan)``.  Every operation returns an interval that contains
the exact set ``{x op y : x in X, y in Y}`` (IEEE 1788 set-based semantics), rounding
included; operations never raise and never emit numpy warnings.

Python floats and numpy float arrays used as operands are taken as exact point intervals;
Python ints and :class:`fractions.Fraction` are enclosed exactly by :meth:`Interval.constant`.
"""

from __future__ import annotations

import numbers
from fractions import Fraction

import numpy as np

from .rounding import MAX, down, nudge_down, nudge_up, up

__all__ = ["Interval", "add", "sub", "mul", "div", "neg", "as_interval"]

_NAN = np.nan
_INF = np.inf
_F64 = np.float64

# pi = 0x1.921fb54442d18469898cc51701b8...p+1 ; the float nearest pi is below it, e likewise.
_PI_LO = float.fromhex("0x1.921fb54442d18p+1")
_PI_HI = float.fromhex("0x1.921fb54442d19p+1")
_E_LO = float.fromhex("0x1.5bf0a8b145769p+1")
_E_HI = float.fromhex("0x1.5bf0a8b14576ap+1")


def _arr(x):
    return np.asarray(x, dtype=_F64)


class Interval:
    """A (possibly multi-dimensional) array of closed real intervals.

    ``Interval(lo, hi)`` broadcasts ``lo`` and ``hi`` to a common shape.  Elements whose bounds
    do not describe a non-empty set of reals (``lo > hi``, a nan bound, ``lo = +inf`` or
    ``hi = -inf``) become empty.  ``-0.0`` bounds are normalised to ``+0.0``.
    """

    __slots__ = ("lo", "hi")
    # Make numpy arrays/scalars on the left defer to our reflected operators.
    __array_ufunc__ = None

    def __init__(self, lo, hi=None):
        with np.errstate(all="ignore"):
            lo = _arr(lo)
            hi = lo if hi is None else _arr(hi)
            lo, hi = np.broadcast_arrays(lo, hi)
            bad = ~(lo <= hi) | (lo == _INF) | (hi == -_INF)
            self.lo = np.where(bad, _NAN, lo + 0.0)
            self.hi = np.where(bad, _NAN, hi + 0.0)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def _make(cls, lo, hi):
        """Internal: wrap bounds already known to satisfy the invariants (no checks)."""
        obj = object.__new__(cls)
        obj.lo = _arr(lo)
        obj.hi = _arr(hi)
        return obj

    @classmethod
    def point(cls, x):
        """The degenerate interval ``[x, x]`` (``x`` float array taken as exact; inf/nan -> empty)."""
        x = _arr(x)
        return cls(x, x)

    @classmethod
    def constant(cls, value):
        """The tightest float enclosure of an exact number.

        ``value`` may be an ``int``, a :class:`fractions.Fraction`, a ``float`` (taken as exact),
        a decimal string such as ``"0.1"`` (read exactly), or a (nested) list / array of those.
        The result contains the exact value and each bound is at most one ulp away from it.
        """
        if isinstance(value, Interval):
            return value
        if isinstance(value, np.ndarray) and value.dtype.kind == "f":
            return cls.point(value)
        if isinstance(value, (list, tuple, np.ndarray)):
            items = [cls.constant(v) for v in value]
            if not items:
                return cls.empty((0,))
            return cls._make(np.stack([i.lo for i in items]), np.stack([i.hi for i in items]))
        if isinstance(value, (float, np.floating)):
            return cls.point(float(value))
        try:
            q = Fraction(value)
        except (TypeError, ValueError, OverflowError, ZeroDivisionError):
            return cls.empty(())
        try:
            f = float(q)
        except OverflowError:
            return cls._make(MAX, _INF) if q > 0 else cls._make(-_INF, -MAX)
        fq = Fraction(f)
        if fq == q:
            return cls._make(f, f)
        if fq > q:
            return cls._make(down(f), f)
        return cls._make(f, up(f))

    @classmethod
    def pi(cls):
        """An enclosure of pi, one ulp wide."""
        return cls._make(_PI_LO, _PI_HI)

    @classmethod
    def e(cls):
        """An enclosure of Euler's number e, one ulp wide."""
        return cls._make(_E_LO, _E_HI)

    @classmethod
    def entire(cls, shape=()):
        """``[-inf, +inf]`` everywhere."""
        return cls._make(np.full(shape, -_INF), np.full(shape, _INF))

    @classmethod
    def empty(cls, shape=()):
        """The empty interval everywhere."""
        return cls._make(np.full(shape, _NAN), np.full(shape, _NAN))

    @classmethod
    def concatenate(cls, intervals, axis=0):
        """Concatenate a sequence of intervals along an existing axis."""
        ivs = [as_interval(i) for i in intervals]
        return cls._make(
            np.concatenate([np.atleast_1d(i.lo) for i in ivs], axis=axis),
            np.concatenate([np.atleast_1d(i.hi) for i in ivs], axis=axis),
        )

    @classmethod
    def stack(cls, intervals, axis=0):
        """Stack a sequence of same-shape intervals along a new axis."""
        ivs = [as_interval(i) for i in intervals]
        return cls._make(np.stack([i.lo for i in ivs], axis=axis), np.stack([i.hi for i in ivs], axis=axis))

    # ------------------------------------------------------------------ array protocol
    @property
    def shape(self):
        return self.lo.shape

    @property
    def ndim(self):
        return self.lo.ndim

    @property
    def size(self):
        return self.lo.size

    def __len__(self):
        return len(self.lo)

    def __getitem__(self, key):
        return Interval._make(self.lo[key], self.hi[key])

    def __setitem__(self, key, value):
        v = as_interval(value)
        self.lo[key] = v.lo
        self.hi[key] = v.hi

    def reshape(self, *shape):
        return Interval._make(self.lo.reshape(*shape), self.hi.reshape(*shape))

    def broadcast_to(self, shape):
        return Interval._make(np.broadcast_to(self.lo, shape).copy(), np.broadcast_to(self.hi, shape).copy())

    def copy(self):
        return Interval._make(self.lo.copy(), self.hi.copy())

    def __repr__(self):
        if self.lo.ndim == 0:
            if np.isnan(self.lo):
                return "Interval(empty)"
            return f"Interval([{float(self.lo)!r}, {float(self.hi)!r}])"
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"

    # ------------------------------------------------------------------ set queries
    def is_empty(self):
        """Boolean array: the element is the empty set."""
        return np.isnan(self.lo)

    def is_entire(self):
        return (self.lo == -_INF) & (self.hi == _INF)

    def is_bounded(self):
        """Boolean array: both bounds finite (empty counts as bounded)."""
        return ~((self.lo == -_INF) | (self.hi == _INF))

    def mid(self):
        """A float inside each non-empty interval (IEEE 1788 ``mid``; nan for empty).

        Finite whenever the interval is non-empty: ``[-inf, inf] -> 0``, ``[-inf, b] -> -MAX``,
        ``[a, inf] -> MAX``.
        """
        lo, hi = self.lo, self.hi
        with np.errstate(all="ignore"):
            m = lo + (hi - lo) * 0.5
            m = np.where(np.isfinite(m), m, lo * 0.5 + hi * 0.5)
            m = np.where(lo == -_INF, np.where(hi == _INF, 0.0, -MAX), m)
            m = np.where((hi == _INF) & (lo > -_INF), MAX, m)
            return np.minimum(np.maximum(m, lo), hi)

    def rad(self):
        """An upper bound of ``max(hi - mid, mid - lo)`` (so ``[mid - rad, mid + rad]`` covers it)."""
        m = self.mid()
        with np.errstate(all="ignore"):
            r = np.maximum(self.hi - m, m - self.lo)
            return np.where(r == 0.0, 0.0, up(r))

    def width(self):
        """An upper bound of ``hi - lo`` (inf if unbounded, nan if empty)."""
        with np.errstate(all="ignore"):
            w = self.hi - self.lo
            return np.where(w == 0.0, 0.0, up(w))

    def mag(self):
        """``max |x|`` over the interval (exact; nan if empty)."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def mig(self):
        """``min |x|`` over the interval (exact; nan if empty)."""
        lo, hi = self.lo, self.hi
        return np.where(lo > 0, lo, np.where(hi < 0, -hi, np.where(np.isnan(lo), _NAN, 0.0)))

    def contains(self, x):
        """Boolean array: the real number ``x`` (float, exact) lies in the interval."""
        x = _arr(x)
        return (self.lo <= x) & (x <= self.hi) & np.isfinite(x)

    def subset(self, other):
        """Boolean array: ``self`` is a subset of ``other`` (empty is a subset of everything)."""
        o = as_interval(other)
        return self.is_empty() | ((o.lo <= self.lo) & (self.hi <= o.hi))

    def interior(self, other):
        """Boolean array: ``self`` lies in the interior of ``other`` (IEEE 1788 ``interior``)."""
        o = as_interval(other)
        left = (o.lo < self.lo) | (o.lo == -_INF)
        right = (self.hi < o.hi) | (o.hi == _INF)
        return self.is_empty() | (left & right)

    def hull(self, other):
        """Smallest interval containing both (exact)."""
        o = as_interval(other)
        return Interval._make(np.fmin(self.lo, o.lo), np.fmax(self.hi, o.hi))

    def intersect(self, other):
        """Intersection (exact; empty where disjoint)."""
        o = as_interval(other)
        with np.errstate(all="ignore"):
            lo = np.maximum(self.lo, o.lo)
            hi = np.minimum(self.hi, o.hi)
            bad = ~(lo <= hi)
            return Interval._make(np.where(bad, _NAN, lo), np.where(bad, _NAN, hi))

    # ------------------------------------------------------------------ operators
    def __add__(self, other):
        return add(self, other)

    def __radd__(self, other):
        return add(other, self)

    def __sub__(self, other):
        return sub(self, other)

    def __rsub__(self, other):
        return sub(other, self)

    def __mul__(self, other):
        return mul(self, other)

    def __rmul__(self, other):
        return mul(other, self)

    def __truediv__(self, other):
        return div(self, other)

    def __rtruediv__(self, other):
        return div(other, self)

    def __neg__(self):
        return neg(self)

    def __pos__(self):
        return self

    def __abs__(self):
        from .functions import iabs

        return iabs(self)

    def __pow__(self, other):
        from .functions import pow as ipow, pown

        if isinstance(other, numbers.Integral) and not isinstance(other, bool):
            return pown(self, int(other))
        return ipow(self, other)

    def __rpow__(self, other):
        from .functions import pow as ipow

        return ipow(other, self)


def as_interval(x) -> Interval:
    """Coerce an operand: Interval as is; floats/float arrays exact points; ints and Fractions
    enclosed exactly (integer arrays: exact up to 2**53, outward-rounded beyond)."""
    if isinstance(x, Interval):
        return x
    if isinstance(x, (bool, np.bool_)):
        return Interval.point(float(x))
    if isinstance(x, (int, np.integer, Fraction)):
        return Interval.constant(int(x) if isinstance(x, np.integer) else x)
    a = np.asarray(x)
    if a.dtype.kind in "iu":
        f = a.astype(_F64)
        big = np.abs(f) > 2.0**53
        return Interval._make(np.where(big, down(f), f), np.where(big, up(f), f))
    return Interval.point(a)


def _empty_mask(*ivs):
    m = np.isnan(ivs[0].lo)
    for iv in ivs[1:]:
        m = m | np.isnan(iv.lo)
    return m


def _finish(lo, hi, empty):
    """Apply the empty mask (both bounds nan)."""
    return Interval._make(np.where(empty, _NAN, lo), np.where(empty, _NAN, hi))


# ---------------------------------------------------------------------- arithmetic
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
    with np.errstate(all="ignore"):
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
    with np.errstate(all="ignore"):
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
    with np.errstate(all="ignore"):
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
