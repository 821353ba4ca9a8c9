"""Rigorous, vectorised interval functions.

Each function takes :class:`Interval` arguments (anything :func:`as_interval` accepts) and
returns an Interval that contains the exact range of the real function over the argument
set, restricted to the function's domain (IEEE 1788 set-based semantics: ``sqrt([-1, 4]) =
[0, 2]``, ``log([-1, 0]) = empty``).  Bounds computed by numpy's libm are widened with
:func:`rounding.widen_lo` / :func:`rounding.widen_hi` (margin 8 * 2**-52 relative plus 8
subnormal ulps, covering a 4-ulp libm error); bounds of correctly rounded operations move
one ulp outward.  Nothing raises or warns.
"""

from __future__ import annotations

import numpy as np

from .arithmetic import _two_sum, add, div, mul, neg, scale, sub
from .cosrange import THIN, thin_range
from .fpstate import quiet
from .interval import Interval, _empty_mask, _finish, as_interval
from .rounding import down, up, widen_hi, widen_lo

__all__ = [
    "sqr",
    "sqrt",
    "pown",
    "pow",
    "exp",
    "log",
    "sin",
    "cos",
    "tan",
    "atan",
    "iabs",
    "imin",
    "imax",
    "recip",
    "hull",
    "intersect",
    "acos_bsin",
    "cos_sin_bounds",
]

_NAN = np.nan
_INF = np.inf

# pi/2 = _H + _L + e with |e| < 2**-109 (checked against mpmath in the tests).
_H = float.fromhex("0x1.921fb54442d18p+0")
_L = float.fromhex("0x1.1a62633145c07p-54")
_L_IV = Interval._make(down(_L - 2.0**-108), up(_L + 2.0**-108))
_TWO_OVER_PI = float.fromhex("0x1.45f306dc9c883p-1")
_PI2_HI = float(up(_H))  # > pi/2
_PI2_IV = Interval._make(_H, _PI2_HI)
_TWO_PI_LO = 2.0 * float.fromhex("0x1.921fb54442d18p+1")  # < 2 pi
#: Beyond this magnitude the quarter-period reduction below is not attempted.
_REDUCE_MAX = 2.0**48


def _iv(lo, hi, empty):
    return _finish(lo, hi, empty)


# ---------------------------------------------------------------------- simple functions
def hull(x, y) -> Interval:
    """Interval hull of the union (exact; empty is the identity)."""
    x, y = as_interval(x), as_interval(y)
    return Interval._make(np.fmin(x.lo, y.lo), np.fmax(x.hi, y.hi))


def intersect(x, y) -> Interval:
    """Intersection (exact; empty where disjoint)."""
    x, y = as_interval(x), as_interval(y)
    with quiet():
        lo = np.maximum(x.lo, y.lo)
        hi = np.minimum(x.hi, y.hi)
        bad = ~(lo <= hi)
        return Interval._make(np.where(bad, _NAN, lo), np.where(bad, _NAN, hi))


def iabs(x) -> Interval:
    """``|X|`` (exact)."""
    x = as_interval(x)
    return Interval._make(x.mig(), x.mag())


def _bound_wise(op, xs) -> Interval:
    """Apply ``op`` (np.minimum / np.maximum) to the lower and the upper bounds."""
    ivs = [as_interval(x) for x in xs]
    lo, hi = ivs[0].lo, ivs[0].hi
    for iv in ivs[1:]:
        lo, hi = op(lo, iv.lo), op(hi, iv.hi)
    return _iv(lo, hi, _empty_mask(*ivs))


def imin(*xs) -> Interval:
    """Elementwise ``min(X1, X2, ...)`` (exact; empty if any argument is empty)."""
    return _bound_wise(np.minimum, xs)


def imax(*xs) -> Interval:
    """Elementwise ``max(X1, X2, ...)`` (exact; empty if any argument is empty)."""
    return _bound_wise(np.maximum, xs)


def recip(x) -> Interval:
    """``1 / X`` (IEEE 1788: ``1/[0, 0]`` empty, ``1/[0, d] = [1/d, inf]``)."""
    return div(1.0, x)


def sqr(x) -> Interval:
    """``X**2`` = ``[mig**2, mag**2]`` rounded outward (lower bound clamped at 0)."""
    x = as_interval(x)
    m, M = x.mig(), x.mag()
    with quiet():
        lo = np.where(m == 0, 0.0, np.maximum(down(m * m), 0.0))
        hi = np.where(M == 0, 0.0, up(M * M))
    return Interval._make(lo, hi)


def sqrt(x) -> Interval:
    """``sqrt(X ∩ [0, inf])``; empty if ``X`` is entirely negative."""
    x = as_interval(x)
    with quiet():
        empty = np.isnan(x.lo) | (x.hi < 0)
        lo = np.maximum(x.lo, 0.0)
        hi = np.maximum(x.hi, 0.0)
        slo = np.sqrt(lo)
        shi = np.sqrt(hi)
        slo = np.where((lo == 0) | (lo == _INF), slo, np.maximum(down(slo), 0.0))
        shi = np.where((hi == 0) | (hi == _INF), shi, up(shi))
    return _iv(slo, shi, empty)


def exp(x) -> Interval:
    """``exp(X)``, lower bound clamped at 0."""
    x = as_interval(x)
    with quiet():
        lo = np.where(x.lo == 0, 1.0, np.maximum(widen_lo(np.exp(x.lo)), 0.0))
        hi = np.where(x.hi == 0, 1.0, widen_hi(np.exp(x.hi)))
    return _iv(lo, hi, np.isnan(x.lo))


def log(x) -> Interval:
    """``log(X ∩ (0, inf))``: lower bound -inf if ``X`` reaches 0; empty if ``X <= 0``."""
    x = as_interval(x)
    with quiet():
        empty = np.isnan(x.lo) | (x.hi <= 0)
        lo = np.where(x.lo <= 0, -_INF, widen_lo(np.log(np.maximum(x.lo, 0.0))))
        lhi = np.log(np.maximum(x.hi, 0.0))
        hi = np.where(x.hi == 1.0, 0.0, widen_hi(lhi))
        lo = np.where(x.lo == 1.0, 0.0, lo)
    return _iv(lo, hi, empty)


def atan(x) -> Interval:
    """``atan(X)``, clamped to ``[-pi/2, pi/2]`` (outward-rounded)."""
    x = as_interval(x)
    with quiet():
        lo = np.maximum(widen_lo(np.arctan(x.lo)), -_PI2_HI)
        hi = np.minimum(widen_hi(np.arctan(x.hi)), _PI2_HI)
        lo = np.where(x.lo == 0, 0.0, lo)
        hi = np.where(x.hi == 0, 0.0, hi)
    return _iv(lo, hi, np.isnan(x.lo))


# ---------------------------------------------------------------------- powers
def _chain(lo, hi, m: int):
    """Bounds of ``t**m`` for ``t`` in ``[lo, hi]``, ``0 <= lo``, by repeated directed multiplication."""
    plo, phi = lo, hi
    for _ in range(m - 1):
        plo = np.where((plo == 0) | (lo == 0), 0.0, np.maximum(down(plo * lo), 0.0))
        phi = np.where((phi == 0) | (hi == 0), 0.0, up(phi * hi))
    return plo, phi


def _abs_pow_bounds(v, n: int):
    """Bounds ``(lo, hi)`` of ``|v|**n`` for a float array ``v`` and an integer ``n != 0``.

    ``|0|**n`` and ``|inf|**n`` are the limits (0 or inf)."""
    a = np.abs(v)
    with quiet():
        special = (a == 0) | (a == 1) | np.isinf(a)
        if abs(n) <= 8:
            # Repeated multiplication with directed rounding (no libm; tighter for small n).
            plo, phi = _chain(a, a, abs(n))
            if n < 0:
                # Two rigorous enclosures, intersected: 1 / (a**|n|) and (1/a)**|n|.
                l1, h1 = np.maximum(down(1.0 / phi), 0.0), up(1.0 / plo)
                l2, h2 = _chain(np.maximum(down(1.0 / a), 0.0), up(1.0 / a), abs(n))
                plo, phi = np.maximum(l1, l2), np.minimum(h1, h2)
            p = np.power(a, float(n))  # exact limits 0, 1, inf for the special values
            return np.where(special, p, plo), np.where(special, p, phi)
        if abs(n) <= 2**53:
            p = np.power(a, float(n))
            exact = (a == 0) | (a == 1) | np.isinf(a)
            lo = np.where(exact, p, np.maximum(widen_lo(p), 0.0))
            hi = np.where(exact, p, widen_hi(p))
            return lo, hi
        # Huge exponents: exp(n log|v|) with n enclosed exactly.
        safe = np.where(special, 2.0, a)
        r = exp(mul(Interval.constant(n), log(Interval._make(safe, safe))))
        p = np.power(a, 1.0 if n > 0 else -1.0)  # limits for 0 / inf, 1 for 1
        lo = np.where(special, p, r.lo)
        hi = np.where(special, p, r.hi)
        return lo, hi


def pown(x, n: int) -> Interval:
    """``X**n`` for an integer ``n`` (IEEE 1788 ``pown``).

    ``n = 0`` gives ``[1, 1]``; even ``n`` gives a non-negative result; negative ``n`` uses the
    reciprocal semantics (``pown([0, 0], -k)`` is empty, ``pown([-1, 1], -2) = [1, inf]``).
    """
    x = as_interval(x)
    n = int(n)
    empty = np.isnan(x.lo)
    if n == 0:
        return _iv(np.ones(x.shape), np.ones(x.shape), empty)
    if n == 1:
        return x
    if n == 2:
        return sqr(x)
    if n == -1:
        return recip(x)
    lo_x, hi_x = x.lo, x.hi
    if n % 2 == 0:
        m, M = x.mig(), x.mag()
        if n > 0:
            lo = _abs_pow_bounds(m, n)[0]
            hi = _abs_pow_bounds(M, n)[1]
        else:
            lo = _abs_pow_bounds(M, n)[0]
            hi = _abs_pow_bounds(m, n)[1]
            empty = empty | ((lo_x == 0) & (hi_x == 0))
        return _iv(lo, hi, empty)
    # odd n
    llo, lhi = _abs_pow_bounds(lo_x, n)
    hlo, hhi = _abs_pow_bounds(hi_x, n)
    if n > 0:  # increasing
        lo = np.where(lo_x >= 0, llo, -lhi)
        hi = np.where(hi_x >= 0, hhi, -hlo)
        return _iv(lo, hi, empty)
    # n < 0 odd: decreasing on each side of the pole at 0
    pos = lo_x > 0
    negv = hi_x < 0
    lo = np.select(
        [pos, negv, lo_x == 0],
        [hlo, -hhi, hlo],
        -_INF,
    )
    hi = np.select(
        [pos, negv, hi_x == 0],
        [lhi, -llo, -llo],
        _INF,
    )
    empty = empty | ((lo_x == 0) & (hi_x == 0))
    return _iv(lo, hi, empty)


def pow(x, y) -> Interval:
    """``X**Y`` for real ``Y`` (IEEE 1788 ``pow``): the range of ``x**y`` over ``x in X, x >= 0``,
    ``y in Y``, excluding ``x = 0`` with ``y <= 0``.

    ``x**y = exp(y log x)`` and ``y log x`` is bilinear in ``(log x, y)``, so the range is the
    hull of the four corner values (limits at 0 and inf), evaluated with libm ``pow`` and widened.
    """
    x, y = as_interval(x), as_interval(y)
    with quiet():
        xl, xh, yl, yh = np.broadcast_arrays(x.lo, x.hi, y.lo, y.hi)
        empty = np.isnan(xl) | np.isnan(yl) | (xh < 0)
        xl = np.maximum(xl, 0.0)
        zero_x = xh == 0
        empty = empty | (zero_x & (yh <= 0))
        los = []
        his = []
        for a in (xl, xh):
            for b in (yl, yh):
                p = np.power(a, b)
                exact = (a == 0) | (a == 1) | np.isinf(a) | (b == 0) | (b == 1) | np.isinf(b)
                los.append(np.where(exact, p, widen_lo(p)))
                his.append(np.where(exact, p, widen_hi(p)))
        lo = np.maximum(np.minimum(np.minimum(los[0], los[1]), np.minimum(los[2], los[3])), 0.0)
        hi = np.maximum(np.maximum(his[0], his[1]), np.maximum(his[2], his[3]))
        lo = np.where(zero_x, 0.0, lo)
        hi = np.where(zero_x, 0.0, hi)
    return _iv(lo, hi, empty)


# ---------------------------------------------------------------------- trigonometry
def _split(a):
    c = 134217729.0 * a
    h = c - (c - a)
    return h, a - h


def _two_prod(a, b):
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _quarter(x):
    """Reduce float array ``x`` modulo pi/2.

    Returns ``(k, D, ok)``: ``k`` an integer-valued float array, ``D`` an Interval enclosing
    ``x - k*pi/2``, and ``ok`` where the reduction is valid (``|x| <= 2**48`` and
    ``|D| <= 1.5 < pi/2``).  Uses exact error-free transformations (TwoSum, Dekker TwoProduct)
    for ``x - k*H`` and interval arithmetic for the tail ``k*(pi/2 - H)``.
    """
    with quiet():
        finite = np.isfinite(x) & (np.abs(x) <= _REDUCE_MAX)
        xs = np.where(finite, x, 0.0)
        k = np.rint(xs * _TWO_OVER_PI)
        p, e = _two_prod(k, _H)  # k*H = p + e exactly
        s, t = _two_sum(xs, -p)  # x - p = s + t exactly
        # x - k pi/2 = s + (t - e) - k (pi/2 - H), the last factor enclosed by _L_IV > 0
        d = t - e
        d_lo, d_hi = down(d), up(d)
        kl_lo = down(np.where(k >= 0, k * _L_IV.lo, k * _L_IV.hi))
        kl_hi = up(np.where(k >= 0, k * _L_IV.hi, k * _L_IV.lo))
        tail_lo = down(d_lo - kl_hi)
        tail_hi = up(d_hi - kl_lo)
        D = Interval._make(down(s + tail_lo), up(s + tail_hi))
        ok = finite & (D.lo >= -1.5) & (D.hi <= 1.5)
    return k, D, ok


def _critical(x):
    """For an interval ``x``, the index range ``[first, last]`` of the multiples ``j*pi/2`` that
    may lie in ``x`` (a superset: borderline multiples are included), and ``ok`` where valid."""
    ka, Da, oka = _quarter(x.lo)
    kb, Db, okb = _quarter(x.hi)
    first = np.where(Da.lo > 0, ka + 1.0, ka)
    last = np.where(Db.hi < 0, kb - 1.0, kb)
    return first, last, oka & okb


def _has(first, last, r):
    """Whether some integer ``j = r (mod 4)`` lies in ``[first, last]``."""
    return np.floor((last - r) / 4.0) >= np.ceil((first - r) / 4.0)


def _sincos_thin(lo_x, hi_x, f):
    """sin/cos over intervals of width ``≤ THIN``: the end values ± ``w²/2`` near ±1."""
    return Interval._make(*thin_range(f(lo_x), f(hi_x), hi_x - lo_x))


def _sincos(x, max_r, min_r, f):
    x = as_interval(x)
    lo_x, hi_x = x.lo, x.hi
    empty = np.isnan(lo_x)
    with quiet():
        if not empty.any() and np.all(hi_x - lo_x <= THIN) and np.all(np.abs(lo_x) <= 1e6):
            return _sincos_thin(lo_x, hi_x, f)
        first, last, ok = _critical(x)
        point = lo_x == hi_x
        fa = f(lo_x)
        fb = f(hi_x)
        # sin(0) = 0 and cos(0) = 1 are exact; every other libm value is widened.
        ea, eb = lo_x == 0, hi_x == 0
        vlo = np.minimum(np.where(ea, fa, widen_lo(fa)), np.where(eb, fb, widen_lo(fb)))
        vhi = np.maximum(np.where(ea, fa, widen_hi(fa)), np.where(eb, fb, widen_hi(fb)))
        vlo = np.clip(vlo, -1.0, 1.0)
        vhi = np.clip(vhi, -1.0, 1.0)
        has_max = _has(first, last, max_r)
        has_min = _has(first, last, min_r)
        full = ~(ok | (point & np.isfinite(lo_x))) | ~(hi_x - lo_x < _TWO_PI_LO)
        # A point interval contains no critical point except 0 (handled: k = 0, D = [0, 0]).
        has_max = np.where(ok, has_max, False) | full
        has_min = np.where(ok, has_min, False) | full
        lo = np.where(has_min, -1.0, vlo)
        hi = np.where(has_max, 1.0, vhi)
    return _iv(lo, hi, empty)


def sin(x) -> Interval:
    """``sin(X)``: the range over ``X``; an extremum ``±1`` is included whenever the interval may
    contain ``pi/2 + 2k pi`` / ``-pi/2 + 2k pi`` (borderline cases included).  Width >= 2 pi,
    infinite bounds, or bounds beyond 2**48 (non-point) give ``[-1, 1]``."""
    return _sincos(x, 1.0, 3.0, np.sin)


def cos(x) -> Interval:
    """``cos(X)``: as :func:`sin`, extrema at ``2k pi`` (max) and ``(2k+1) pi`` (min)."""
    return _sincos(x, 0.0, 2.0, np.cos)


def cos_sin_bounds(phi):
    """``(cos(PHI), sin(PHI))`` as a pair of Intervals."""
    return cos(phi), sin(phi)


def tan(x) -> Interval:
    """``tan(X)``: entire if ``X`` may contain a pole ``pi/2 + k pi`` (borderline included),
    is unbounded, wider than pi, or has a bound beyond 2**48 (non-point); otherwise
    ``[tan(lo), tan(hi)]`` widened (tan is increasing between poles)."""
    x = as_interval(x)
    lo_x, hi_x = x.lo, x.hi
    empty = np.isnan(lo_x)
    with quiet():
        first, last, ok = _critical(x)
        point = (lo_x == hi_x) & np.isfinite(lo_x)
        pole = _has(first, last, 1.0) | _has(first, last, 3.0)
        pole = np.where(ok, pole, ~point)
        lo = np.where(pole, -_INF, widen_lo(np.tan(lo_x)))
        hi = np.where(pole, _INF, widen_hi(np.tan(hi_x)))
        lo = np.where(~pole & (lo_x == 0), 0.0, lo)
        hi = np.where(~pole & (hi_x == 0), 0.0, hi)
    return _iv(lo, hi, empty)


# ---------------------------------------------------------------------- a cos phi + b sin phi
def acos_bsin(a, b, phi) -> Interval:
    """Tight enclosure of ``{a cos(phi) + b sin(phi) : a in A, b in B, phi in PHI}``.

    With the midpoints ``a_m, b_m`` and ``r = hypot(a_m, b_m)``:

    * if ``|a_m| >= |b_m|``: ``a_m cos phi + b_m sin phi = sign(a_m) r cos(phi - beta)`` with
      ``beta = atan(b_m / a_m)`` in ``[-pi/4, pi/4]``;
    * else: ``= sign(b_m) r sin(phi + gamma) = sign(b_m) r cos(phi + gamma - pi/2)`` with
      ``gamma = atan(a_m / b_m)``.

    ``r``, ``beta``/``gamma`` (through an outward-rounded quotient) and ``pi/2`` are enclosed
    rigorously, and ``cos`` is bounded over the single interval ``PHI - beta`` so the dependency
    on ``phi`` cancels: for point ``a, b`` the result exceeds the true range by a few libm
    margins times ``r``.  The remainder ``(a - a_m) cos phi + (b - b_m) sin phi`` is bounded by
    ``min(rad A + rad B, sqrt(rad A**2 + rad B**2))`` (Cauchy-Schwarz).
    """
    A, B, P = as_interval(a), as_interval(b), as_interval(phi)
    empty = _empty_mask(A, B, P)
    with quiet():
        am, bm = A.mid(), B.mid()
        am, bm = np.where(np.isnan(am), 0.0, am), np.where(np.isnan(bm), 0.0, bm)
        ra, rb = A.rad(), B.rad()
        use_a = np.abs(am) >= np.abs(bm)
        num = np.where(use_a, bm, am)
        den = np.where(use_a, am, bm)
        sign = np.where(den < 0, -1.0, 1.0)
        # r = hypot(a_m, b_m), exact when one of them is 0
        r = np.hypot(am, bm)
        exact_r = num == 0  # then r = |den| exactly (mid() is always finite)
        R = Interval._make(
            np.where(exact_r, r, np.maximum(widen_lo(r), 0.0)), np.where(exact_r, r, widen_hi(r))
        )
        # angle shift: -atan(num/den) or atan(num/den) - pi/2
        t = div(Interval._make(num, num), Interval._make(np.where(den == 0, 1.0, den), np.where(den == 0, 1.0, den)))
        ang = atan(t)
        shift_a = neg(ang)
        shift_b = sub(ang, _PI2_IV)
        shift = Interval._make(np.where(use_a, shift_a.lo, shift_b.lo), np.where(use_a, shift_a.hi, shift_b.hi))
        c = cos(add(P, shift))
        c = Interval._make(np.where(sign < 0, -c.hi, c.lo), np.where(sign < 0, -c.lo, c.hi))
        main = mul(R, c)
        main = Interval._make(np.where(r == 0, 0.0, main.lo), np.where(r == 0, 0.0, main.hi))
        e1 = up(ra + rb)
        e2 = up(np.sqrt(up(up(ra * ra) + up(rb * rb))))
        err = np.where((ra == 0) & (rb == 0), 0.0, np.fmin(e1, e2))
        res = add(main, Interval._make(-err, err))
    return _iv(res.lo, res.hi, empty)


__all__ += ["add", "sub", "mul", "div", "neg", "scale"]
