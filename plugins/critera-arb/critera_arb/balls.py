"""The arb backend itself, on python-flint's arb balls (imported by
:func:`critera_arb.build_backend`, the first time a problem asks for the backend ``arb``).

What is arb's own is here: the balls of FLINT's arb at :data:`PREC` bits of working
precision, their rigorous elementary functions (argument reduction of sin, cos and tan
at any magnitude included), the outward conversion of a ball to float64 bounds
(:func:`lower_float`, :func:`upper_float`), the extrema and poles of the trigonometric
functions decided with balls, and the ``acos_bsin`` kernel.  Everything generic comes
from critera's core, :func:`critera.intervals.ball_backend.ball_backend`: the element
loops over numpy arrays (broadcasting, shapes, empty elements), the coercion of
operands, the IEEE 1788 case analysis of every operation (corners, signs, poles,
limits at 0 and infinity), and the exact operations (``neg abs min max hull intersect
concatenate interval point``, numpy's, exact in floating point).  Results are
:class:`ArbInterval` objects: critera's :class:`~critera.intervals.interval.Interval`
(float64 ``lo`` / ``hi`` arrays, which critera's linear algebra and comparisons read)
whose operators call this backend.

The guarantee
-------------
For every operation ``op`` and operands ``X, Y``, the returned interval contains the
exact set ``{op(x, y) : x in X, y in Y}`` (IEEE 1788 set-based semantics, the same as
critera's numpy backend: ``sqrt([-1, 4]) = [0, 2]``, ``[1, 2] / [0, 1] = [1, +inf]``,
empty as ``(nan, nan)`` ...).  It rests on:

1. the float endpoints of the operands are exact real numbers and are turned into exact
   arb balls (``arb(float)`` is exact);
2. every arb operation returns a ball that contains the exact result (arb's guarantee,
   at any precision);
3. the ranges are assembled from endpoint values by interval reasoning (the core's;
   for sin, cos and tan, the extrema and poles ``c + k*pi`` that the argument interval
   *may* contain, decided with arb and counted as present unless arb proves them absent);
4. each ball is converted to float64 bounds rounded **outward** (:func:`lower_float` /
   :func:`upper_float`).

Rounding: arb's balls, the exact ``arf`` end of a ball and the exact comparison of a
float with it decide whether a converted float is a bound.  The one step of a float
toward ±inf, when it is not, is critera's (:func:`critera.intervals.rounding.down_float`
/ ``up_float``): like critera itself, the plugin moves no bound outward by its own
primitives.
"""

from __future__ import annotations

import math
import sys
from types import SimpleNamespace

import flint
from flint import arb, fmpq

from critera.intervals.ball_backend import ball_backend
from critera.intervals.interval import Interval
from critera.intervals.rounding import down_float, up_float

from critera_arb import PREC

__all__ = ["PREC", "ArbInterval", "ARB_BACKEND", "BALLS", "lower_float", "upper_float"]

_INF = math.inf
_MAX = sys.float_info.max


class _Precision:
    """Run a block at :data:`PREC` bits, restoring python-flint's global precision after."""

    __slots__ = ("old",)

    def __enter__(self):
        self.old = flint.ctx.prec
        flint.ctx.prec = PREC

    def __exit__(self, *exc):
        flint.ctx.prec = self.old
        return False


with _Precision():
    _PI = arb.pi()
    _HALF_PI = _PI / 2
    _INV_PI = 1 / _PI
    _INV_TWO_PI = 1 / (2 * _PI)
    _E = arb.const_e()
    _HALF = arb(0.5)


# ---------------------------------------------------------------------- ball -> float
def lower_float(x: arb) -> float:
    """The largest float64 ``f`` that we can prove is ``<=`` every real of the ball ``x``.

    ``x.lower()`` is an exact arb number (an ``arf``) below every point of ``x``
    (FLINT's ``arb_get_lbound_arf``, rounded toward -inf).  Its conversion
    ``f = float(lower)`` may be rounded either way (or overflow, or underflow to 0),
    so it is *checked*: ``arb(f)`` is exact and ``arb(f) > lower`` compares two exact
    numbers, hence is decided exactly; while ``f`` lies above the bound it is moved
    one float toward -inf (:func:`critera.intervals.rounding.down_float`).  The conversion is within an ulp, so
    this loop runs at most a couple of times; a conversion that was exact is kept
    (no gratuitous widening).  An overflow to +inf becomes MAX (a valid lower bound
    of a number above MAX); a ball that is not finite (infinite radius or nan)
    gives -inf.  ``-0.0`` is returned as ``+0.0``.
    """
    if not x.is_finite():
        return -_INF
    lo = x.lower()
    f = float(lo)
    if f != f:
        return -_INF
    if f == _INF:
        f = _MAX
    elif f == -_INF:
        return -_INF
    while arb(f) > lo:
        f = down_float(f)
    return f + 0.0


def upper_float(x: arb) -> float:
    """The smallest float64 that we can prove is ``>=`` every real of ``x`` (mirror of
    :func:`lower_float`: ``x.upper()`` exact, conversion checked exactly, nudged one ulp
    toward +inf while below; -inf becomes -MAX; a non-finite ball gives +inf)."""
    if not x.is_finite():
        return _INF
    hi = x.upper()
    f = float(hi)
    if f != f:
        return _INF
    if f == -_INF:
        f = -_MAX
    elif f == _INF:
        return _INF
    while arb(f) < hi:
        f = up_float(f)
    return f + 0.0


_lo = lower_float
_hi = upper_float


# ---------------------------------------------------------------------- trigonometry
def _may_contain(t1: arb, t2: arb) -> bool:
    """Whether an integer ``k`` may satisfy ``t1 <= k <= t2`` (balls ``t1``, ``t2``):
    False only when arb proves ``floor(upper t2) < ceil(lower t1)``."""
    k1 = t1.lower().ceil()
    k2 = t2.upper().floor()
    return not (k2 < k1)


def _cos_range(L: arb, U: arb):
    """Balls ``(c_lo, c_hi)`` with ``c_lo <= cos(t) <= c_hi`` for every real ``t`` in the
    interval ``[lower L, upper U]``: cos at the ends, ±1 where ``2k pi`` / ``(2k+1) pi``
    may lie in between."""
    L, U = L.lower(), U.upper()
    cl, cu = L.cos(), U.cos()
    t1, t2 = L * _INV_TWO_PI, U * _INV_TWO_PI
    c_hi = arb(1) if _may_contain(t1, t2) else cl.max(cu)
    c_lo = arb(-1) if _may_contain(t1 - _HALF, t2 - _HALF) else cl.min(cu)
    return c_lo, c_hi


# ---------------------------------------------------------------------- a cos phi + b sin phi
def _mid(lo: float, hi: float) -> float:
    m = 0.5 * lo + 0.5 * hi
    return min(max(m, lo), hi)


def _form_prep(al, ah, bl, bh):
    """The ``acos_bsin`` kernel, once per coefficient pair.

    With the midpoints ``a, b`` of ``A, B``: ``a cos phi + b sin phi = r cos(phi - beta)``
    with ``r = hypot(a, b)``, ``beta = atan2(b, a)`` (arb balls), and the cosine is bounded
    over the single interval ``[lower(PHI.lo - beta), upper(PHI.hi - beta)]`` (ends, and ±1
    where a multiple of pi may lie in it), so the dependency on phi cancels.  The remainder
    ``(A - a) cos phi + (B - b) sin phi`` is at most ``min(rad A + rad B, hypot(rad A,
    rad B))`` in absolute value (Cauchy-Schwarz).

    Returns ``(r, beta, err)`` for coefficients ``A = [al, ah]``, ``B = [bl, bh]`` (finite):
    the midpoints ``a, b`` (floats inside), ``r = hypot(a, b)`` and ``beta = atan2(b, a)``
    as balls (``r = None`` when ``a = b = 0``), and a ball ``err`` above
    ``min(rad A + rad B, hypot(rad A, rad B))``."""
    a, b = _mid(al, ah), _mid(bl, bh)
    A, B = arb(a), arb(b)
    ra = arb(_hi((arb(ah) - A).max(A - arb(al))))
    rb = arb(_hi((arb(bh) - B).max(B - arb(bl))))
    err = (ra + rb).min((ra * ra + rb * rb).sqrt())
    if a == 0.0 and b == 0.0:
        return None, None, err
    return (A * A + B * B).sqrt(), arb.atan2(B, A), err


def _acos_bsin_e(prep, pl, ph):
    """Bounds of ``{a cos phi + b sin phi}`` over ``phi in [pl, ph]`` from :func:`_form_prep`."""
    r, beta, err = prep
    if r is None:
        main_lo = main_hi = arb(0)
    else:
        if math.isinf(pl) or math.isinf(ph):
            c_lo, c_hi = arb(-1), arb(1)
        else:
            # a cos phi + b sin phi = r cos(phi - beta); phi - beta ranges in [L, U]
            c_lo, c_hi = _cos_range(arb(pl) - beta, arb(ph) - beta)
        # r ranges over its ball, and r >= 0 (a norm): for r >= 0, r*c is increasing
        # in c, so its extremes over the rectangle are at c_lo and at c_hi
        r_lo, r_hi = arb(r.lower()), arb(r.upper())
        if r_lo < 0:
            r_lo = arb(0)
        c_lo, c_hi = c_lo.lower(), c_hi.upper()
        main_lo = (r_lo * c_lo).min(r_hi * c_lo)
        main_hi = (r_lo * c_hi).max(r_hi * c_hi)
    return _lo(main_lo - err), _hi(main_hi + err)


# ---------------------------------------------------------------------- the backend
class ArbInterval(Interval):
    """critera's interval container (float64 ``lo`` / ``hi`` arrays, empty = nan) whose
    operators (``+ - * / ** abs``, ``hull``, ``intersect``, ``constant``, ``pi``, ``e``)
    are the arb backend's (``ops`` = :data:`ARB_BACKEND`); indexing, ``reshape``,
    ``broadcast_to``, ``copy`` keep the type.  Operands may be ArbIntervals, numpy
    Intervals (an operation with one runs here), floats / float arrays (exact points),
    ints and Fractions (enclosed exactly)."""

    __slots__ = ()


#: arb as the ball arithmetic of :func:`critera.intervals.ball_backend.ball_backend`.
BALLS = SimpleNamespace(
    exact=arb,
    rational=lambda q: arb(fmpq(q.numerator, q.denominator)),
    lower=lower_float,
    upper=upper_float,
    sqrt=arb.sqrt, exp=arb.exp, log=arb.log, atan=arb.atan,
    sin=arb.sin, cos=arb.cos, tan=arb.tan,
    pi=_PI, half_pi=_HALF_PI, inv_pi=_INV_PI, e=_E,
    cos_range=_cos_range,
    may_contain_integer=_may_contain,
    form_prep=_form_prep,
    form_bounds=_acos_bsin_e,
    context=_Precision,
)

ARB_BACKEND = ball_backend("arb", ArbInterval, BALLS, prec=PREC)

