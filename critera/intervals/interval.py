"""The :class:`Interval` type (structure of arrays): the container, its constants and coercion.

An ``Interval`` holds two float64 arrays ``lo`` and ``hi`` of the same shape; element ``i``
denotes the closed set of reals ``{x : lo[i] <= x <= hi[i]}`` (an infinite bound means the
set is unbounded on that side; the infinities themselves are never members).  The empty
interval is stored as ``(nan, nan)``.  Every operation returns an interval that contains
the exact set ``{x op y : x in X, y in Y}`` (IEEE 1788 set-based semantics), rounding
included; operations never raise and never emit numpy warnings.

Python floats and numpy float arrays used as operands are taken as exact point intervals;
Python ints and :class:`fractions.Fraction` are enclosed exactly by :func:`constant`.

The operators (``+ - * / ** abs``), :meth:`Interval.hull`, :meth:`Interval.intersect` and
the constructors :meth:`Interval.constant`, :meth:`Interval.pi`, :meth:`Interval.e` call
the operations of the class attribute ``ops``, a backend (:mod:`critera.intervals.backend`
sets ``Interval.ops`` to the numpy backend; another backend's interval type is a subclass
that sets its own ``ops``).  This module depends on :mod:`.rounding` only.
"""

from __future__ import annotations

import numbers
from fractions import Fraction

import numpy as np

from .fpstate import quiet
from .rounding import MAX, down, fraction_bounds, up

__all__ = ["Interval", "as_interval", "constant", "pi", "e"]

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
    #: The backend whose operations the operators call (set by critera.intervals.backend).
    ops = None

    def __init_subclass__(cls, **kwargs):
        """A subclass (a backend's interval type) gets operator functions of its own, so
        that in ``Interval op Subclass`` Python tries the subclass's reflected operator
        first (it does so only for an overriding method): its backend's operation runs."""
        super().__init_subclass__(**kwargs)
        for name, fn in _operators().items():
            if name not in cls.__dict__:
                setattr(cls, name, fn)

    def __init__(self, lo, hi=None):
        with quiet():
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
        """An enclosure of an exact number, by the class's backend (:func:`constant` for
        numpy)."""
        return cls.ops.constant(value)

    @classmethod
    def pi(cls):
        """An enclosure of pi, by the class's backend (one ulp wide for numpy)."""
        return cls.ops.pi()

    @classmethod
    def e(cls):
        """An enclosure of Euler's number e, by the class's backend."""
        return cls.ops.e()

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
        return self._make(self.lo[key], self.hi[key])

    def __setitem__(self, key, value):
        v = as_interval(value)
        self.lo[key] = v.lo
        self.hi[key] = v.hi

    def reshape(self, *shape):
        return self._make(self.lo.reshape(*shape), self.hi.reshape(*shape))

    def broadcast_to(self, shape):
        return self._make(np.broadcast_to(self.lo, shape).copy(), np.broadcast_to(self.hi, shape).copy())

    def copy(self):
        return self._make(self.lo.copy(), self.hi.copy())

    def __repr__(self):
        name = type(self).__name__
        if self.lo.ndim == 0:
            if np.isnan(self.lo):
                return f"{name}(empty)"
            return f"{name}([{float(self.lo)!r}, {float(self.hi)!r}])"
        return f"{name}(lo={self.lo!r}, hi={self.hi!r})"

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
        with quiet():
            m = lo + (hi - lo) * 0.5
            m = np.where(np.isfinite(m), m, lo * 0.5 + hi * 0.5)
            m = np.where(lo == -_INF, np.where(hi == _INF, 0.0, -MAX), m)
            m = np.where((hi == _INF) & (lo > -_INF), MAX, m)
            return np.minimum(np.maximum(m, lo), hi)

    def rad(self):
        """An upper bound of ``max(hi - mid, mid - lo)`` (so ``[mid - rad, mid + rad]`` covers it)."""
        m = self.mid()
        with quiet():
            r = np.maximum(self.hi - m, m - self.lo)
            return np.where(r == 0.0, 0.0, up(r))

    def width(self):
        """An upper bound of ``hi - lo`` (inf if unbounded, nan if empty)."""
        with quiet():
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
        """Smallest interval containing both (the backend's ``hull``, exact)."""
        return self.ops.hull(self, other)

    def intersect(self, other):
        """Intersection (the backend's ``intersect``, exact; empty where disjoint)."""
        return self.ops.intersect(self, other)


def _operators() -> dict:
    """The operator methods, as new function objects (see ``__init_subclass__``):
    each calls the operation of ``self.ops``."""

    def __add__(self, other):
        return self.ops.add(self, other)

    def __radd__(self, other):
        return self.ops.add(other, self)

    def __sub__(self, other):
        return self.ops.sub(self, other)

    def __rsub__(self, other):
        return self.ops.sub(other, self)

    def __mul__(self, other):
        return self.ops.mul(self, other)

    def __rmul__(self, other):
        return self.ops.mul(other, self)

    def __truediv__(self, other):
        return self.ops.div(self, other)

    def __rtruediv__(self, other):
        return self.ops.div(other, self)

    def __neg__(self):
        return self.ops.neg(self)

    def __pos__(self):
        return self

    def __abs__(self):
        return self.ops.abs(self)

    def __pow__(self, other):
        if isinstance(other, numbers.Integral) and not isinstance(other, bool):
            return self.ops.pown(self, int(other))
        return self.ops.pow(self, other)

    def __rpow__(self, other):
        return self.ops.pow(other, self)

    return {f.__name__: f for f in (__add__, __radd__, __sub__, __rsub__, __mul__, __rmul__,
                                    __truediv__, __rtruediv__, __neg__, __pos__, __abs__,
                                    __pow__, __rpow__)}


for _name, _fn in _operators().items():
    setattr(Interval, _name, _fn)
del _name, _fn


# ---------------------------------------------------------------------- numpy constants
def constant(value) -> Interval:
    """The tightest float enclosure of an exact number (the numpy backend's ``constant``).

    ``value`` may be an ``int``, a :class:`fractions.Fraction`, a ``float`` (taken as exact),
    a decimal string such as ``"0.1"`` (read exactly), or a (nested) list / array of those.
    The result contains the exact value and each bound is at most one ulp away from it.
    """
    if isinstance(value, Interval):
        return value
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        return Interval.point(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        items = [constant(v) for v in value]
        if not items:
            return Interval.empty((0,))
        return Interval._make(np.stack([i.lo for i in items]), np.stack([i.hi for i in items]))
    if isinstance(value, (float, np.floating)):
        return Interval.point(float(value))
    try:
        q = Fraction(value)
    except (TypeError, ValueError, OverflowError, ZeroDivisionError):
        return Interval.empty(())
    return Interval._make(*fraction_bounds(q))


def pi() -> Interval:
    """An enclosure of pi, one ulp wide."""
    return Interval._make(_PI_LO, _PI_HI)


def e() -> Interval:
    """An enclosure of Euler's number e, one ulp wide."""
    return Interval._make(_E_LO, _E_HI)


def as_interval(x) -> Interval:
    """Coerce an operand: Interval as is; floats/float arrays exact points; ints and Fractions
    enclosed exactly (integer arrays: exact up to 2**53, outward-rounded beyond)."""
    if isinstance(x, Interval):
        return x
    if isinstance(x, (bool, np.bool_)):
        return Interval.point(float(x))
    if isinstance(x, (int, np.integer, Fraction)):
        return constant(int(x) if isinstance(x, np.integer) else x)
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


def _empty_mask(*ivs):
    """Boolean array: some operand is empty there."""
    m = np.isnan(ivs[0].lo)
    for iv in ivs[1:]:
        m = m | np.isnan(iv.lo)
    return m


def _finish(lo, hi, empty):
    """Apply the empty mask (both bounds nan)."""
    return Interval._make(np.where(empty, _NAN, lo), np.where(empty, _NAN, hi))
