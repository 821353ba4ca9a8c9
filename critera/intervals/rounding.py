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

Cheap outward rounding for hot kernels (a few array passes instead of
``np.nextafter``): :func:`nudge_down` / :func:`nudge_up` move a round-to-nearest
result by ``|x|·2⁻⁵² + 2⁻¹⁰⁷⁴`` (at least one ulp); :func:`nudge_down_normal` /
:func:`nudge_up_normal` by ``|x|·2⁻⁵² + 2⁻¹⁰²²`` (a zero is moved to a normal
number, so later products stay out of the slow subnormal range).  On them:
one rounded operation moved outward (:func:`add_down` … :func:`div_up`), sums
(:func:`sum_up`, sequential; :func:`sum_bounds`, a-priori), a relative widening
by ``k`` ulps (:func:`scale_up`) and the dot-product constants ``γ_m``
(:func:`gamma`).

For scalar code and hot array kernels that manage ``np.errstate`` themselves: one float
toward ±inf (:func:`down_float` / :func:`up_float` on Python floats, :func:`step_down` /
:func:`step_up` on arrays, without an ``errstate`` of their own), the loose widening of a
libm result by 16 ulps plus ``2⁻¹⁰⁰⁰`` that the workspace arcs use (:func:`widen16_lo`,
… ``_float`` on scalars), a φ taken as an interval a few ulps wide (:func:`ulps_around`),
a relative margin for a bound computed in floats (:func:`grow`), the floats around π
(:data:`PI_UP`) and exact rationals rounded to floats (:func:`fraction_down`,
:func:`fraction_up`, :func:`fraction_bounds`, :func:`sqrt_fraction_up`).

This module is the only place where bounds are moved outward: every other module of
critera (and of its plugins) calls it; ``tests/intervals/test_rounding_owner.py`` greps
for the primitives (``nextafter``, ``spacing``, ``ulp``, ``finfo(…).eps``, a factor
``1 ± 1e-k``) elsewhere.  The compiled kernel (:mod:`critera.kernel`) has its own one
rounding place, ``critera/kernel/rounding.h``: the same argument (``nudge_down`` /
``nudge_up`` after round-to-nearest, libm's cos widened by the absolute margin of
:mod:`critera.intervals.cosrange`), the same results bit for bit, written in C; the same
test greps the kernel's other C sources.

All functions are vectorised, preserve nan (except where stated), and never warn.

Every array function takes the array namespace as ``xp`` (keyword; numpy by default, and
with numpy the results are exactly those of numpy's own calls): another namespace that
has the array API's ``asarray``, ``float64``, ``nextafter``, ``abs``, ``where``,
``isnan``, ``isfinite``, ``any``, ``minimum``, ``maximum``, ``add``, ``subtract``,
``multiply``, ``divide``, ``sum`` and ``moveaxis`` gives the same bounds with the same
guarantees (:func:`array_namespace` finds an array's).  Only numpy's floating-point
warnings are silenced (``np.errstate``); the scalar helpers are for Python floats.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from critera.intervals.fpstate import quiet

__all__ = [
    "MAX",
    "TINY",
    "NORMAL_TINY",
    "U",
    "ULP",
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
#: The smallest positive normal number, 2**-1022.
NORMAL_TINY = float(np.finfo(np.float64).tiny)
#: The unit roundoff of round-to-nearest binary64, 2**-53.
U = 2.0**-53
#: The relative spacing of floats at 1 (one ulp of 1), 2**-52.
ULP = 2.0**-52
#: Relative margin added to libm results: 8 * 2**-52, twice a 4-ulp error bound
#: (an ulp of v is at most 2**-52 * |v|).
ELEM_REL = 8.0 * 2.0**-52
#: Absolute margin added to libm results, for results in the subnormal range
#: where the relative margin underflows: 8 subnormal ulps.
ELEM_ABS = 8.0 * TINY

_NEG_INF = -np.inf
_POS_INF = np.inf


def _f(x, xp=np):
    return xp.asarray(x, dtype=xp.float64)


def _spacing(xp, a):
    """The gap from each ``a ≥ 0`` to the next float above it (``np.spacing`` under numpy;
    ``nextafter(a, inf) − a``, an exact difference, elsewhere)."""
    return np.spacing(a) if xp is np else xp.nextafter(a, _POS_INF) - a


def array_namespace(*arrays):
    """The array namespace of ``arrays`` (their ``__array_namespace__()``, as scipy's
    ``array_namespace`` finds it): numpy for numpy arrays, Python scalars and lists."""
    for a in arrays:
        get = getattr(a, "__array_namespace__", None)
        if get is not None:
            return get()
    return np


#: The compiled pass of :func:`down`, :func:`up`, :func:`step_down` and :func:`step_up` on
#: numpy arrays: ``f(x, upward)`` returns ``np.nextafter(x, ±inf)`` bit for bit (the float
#: steps of the kernel's ``rounding.h``), or None for arrays it does not take.  None here
#: (this module depends on numpy only); the compiled kernel installs itself
#: (:func:`critera.kernel.hooks.install`) and follows ``CRITERA_KERNEL`` at each call.
compiled_steps = None


#: The compiled pass of :func:`nudge_down` (mode 0), :func:`nudge_up` (1),
#: :func:`nudge_down_normal` (2) and :func:`nudge_up_normal` (3) on numpy arrays: ``f(x,
#: mode)`` returns their floats bit for bit, or None (installed as :data:`compiled_steps`).
compiled_nudges = None


def _compiled_nudge(x, mode: int):
    """The compiled nudge of the numpy array ``x`` (see :data:`compiled_nudges`), or None."""
    if compiled_nudges is None or type(x) is not np.ndarray:
        return None
    return compiled_nudges(x, mode)


def _compiled_step(x, upward: bool):
    """The compiled steps of the numpy array ``x`` (see :data:`compiled_steps`), or None."""
    if compiled_steps is None or type(x) is not np.ndarray:
        return None
    return compiled_steps(x, upward)


def down(x, *, xp=np):
    """Largest float strictly below ``x`` (-inf stays -inf, +inf becomes MAX, nan stays)."""
    out = _compiled_step(x, False) if xp is np else None
    if out is not None:
        return out
    with quiet(xp):
        return xp.nextafter(_f(x, xp), _NEG_INF)


def up(x, *, xp=np):
    """Smallest float strictly above ``x`` (+inf stays +inf, -inf becomes -MAX, nan stays)."""
    out = _compiled_step(x, True) if xp is np else None
    if out is not None:
        return out
    with quiet(xp):
        return xp.nextafter(_f(x, xp), _POS_INF)


#: IEEE 754 ``nextDown`` / ``nextUp`` (the names of IntervalArithmetic.jl and mpmath).
next_down = down
next_up = up


def down_n(x, k: int, *, xp=np):
    """``down`` applied ``k`` times (``k`` ulps toward -inf)."""
    x = _f(x, xp)
    with quiet(xp):
        for _ in range(int(k)):
            x = xp.nextafter(x, _NEG_INF)
    return x


def up_n(x, k: int, *, xp=np):
    """``up`` applied ``k`` times (``k`` ulps toward +inf)."""
    x = _f(x, xp)
    with quiet(xp):
        for _ in range(int(k)):
            x = xp.nextafter(x, _POS_INF)
    return x


def _margin(x, xp=np):
    """Upper bound of ELEM_REL*|x| + ELEM_ABS for finite ``x`` (``x`` has no inf)."""
    with quiet(xp):
        return up(xp.abs(x) * ELEM_REL, xp=xp) + ELEM_ABS


def widen_lo(x, *, xp=np):
    """A lower bound of any exact value whose libm approximation is ``x``.

    ``x`` is a libm result within 4 ulp of the exact value ``v``; the result is
    ``<= v``.  A result of +inf (overflow, or an exact value just below MAX
    rounded up by the error) is treated as MAX; -inf and nan are preserved.
    """
    x = _f(x, xp)
    with quiet(xp):
        x = xp.where(x == _POS_INF, MAX, x)
        finite = xp.isfinite(x)
        m = xp.where(finite, _margin(xp.where(finite, x, 0.0), xp), 0.0)
        return down(x - m, xp=xp)


def widen_hi(x, *, xp=np):
    """An upper bound of any exact value whose libm approximation is ``x`` (see :func:`widen_lo`)."""
    return -widen_lo(-_f(x, xp), xp=xp)


def widen(lo, hi, *, xp=np):
    """``(widen_lo(lo), widen_hi(hi))``."""
    return widen_lo(lo, xp=xp), widen_hi(hi, xp=xp)


def check_environment() -> bool:
    """True when float64 arithmetic behaves as the guarantees above assume.

    Checks round-to-nearest-even and gradual underflow (no flush-to-zero /
    denormals-are-zero), which some native libraries switch on process-wide.
    """
    with quiet():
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


def nudge_down(x, *, xp=np):
    """A lower bound of the exact result of one correctly rounded operation ``x``.

    ``x − (|x|·2⁻⁵² + 2⁻¹⁰⁷⁴)`` is at least one ulp below ``x`` (more than the
    half ulp of round-to-nearest), and costs about a fifth of ``np.nextafter``.
    +inf becomes MAX; −inf and nan are preserved.
    """
    out = _compiled_nudge(x, 0) if xp is np else None
    if out is not None:
        return out
    with quiet(xp):
        y = x - (xp.abs(x) * _NUDGE + TINY)
        nan = xp.isnan(y)
        if nan.any() if xp is np else xp.any(nan):  # inf - inf: +inf becomes MAX, -inf, nan stay
            y = xp.where(y != y, xp.where(x == _POS_INF, MAX, x), y)
        return y


def nudge_up(x, *, xp=np):
    """An upper bound of the exact result of one correctly rounded operation ``x``
    (see :func:`nudge_down`).  −inf becomes −MAX; +inf and nan are preserved."""
    out = _compiled_nudge(x, 1) if xp is np else None
    if out is not None:
        return out
    with quiet(xp):
        y = x + (xp.abs(x) * _NUDGE + TINY)
        nan = xp.isnan(y)
        if nan.any() if xp is np else xp.any(nan):  # -inf + inf: -inf becomes -MAX, +inf, nan stay
            y = xp.where(y != y, xp.where(x == _NEG_INF, -MAX, x), y)
        return y


def nudge_down_normal(x, *, xp=np):
    """A lower bound of the exact result of one correctly rounded operation ``x``:
    ``min(x − (|x|·2⁻⁵² + 2⁻¹⁰²²), MAX)``.

    As :func:`nudge_down` with the smallest *normal* number as the absolute
    margin (a zero becomes ``−2⁻¹⁰²²``, not a subnormal).  The increment is at
    least the gap between ``x`` and its neighbour and ``x`` minus it is
    representable, so the result is at least one ulp below ``x``.  +inf becomes
    MAX; −inf gives nan (``−inf − inf``): callers that meet infinities replace
    nan bounds by the whole line.  Used by the linear-algebra kernels.
    """
    out = _compiled_nudge(x, 2) if xp is np else None
    if out is not None:
        return out
    return xp.minimum(x - (xp.abs(x) * _NUDGE + NORMAL_TINY), MAX)


def nudge_up_normal(x, *, xp=np):
    """An upper bound of the exact result of one correctly rounded operation ``x``
    (mirror of :func:`nudge_down_normal`): −inf becomes −MAX, +inf gives nan."""
    out = _compiled_nudge(x, 3) if xp is np else None
    if out is not None:
        return out
    return xp.maximum(x + (xp.abs(x) * _NUDGE + NORMAL_TINY), -MAX)


# -- one operation, rounded outward ---------------------------------------------
def add_down(a, b, *, xp=np):
    """A lower bound of the exact ``a + b`` (floats or arrays)."""
    with quiet(xp):
        return nudge_down(xp.add(a, b), xp=xp)


def add_up(a, b, *, xp=np):
    """An upper bound of the exact ``a + b``."""
    with quiet(xp):
        return nudge_up(xp.add(a, b), xp=xp)


def sub_down(a, b, *, xp=np):
    """A lower bound of the exact ``a − b``."""
    with quiet(xp):
        return nudge_down(xp.subtract(a, b), xp=xp)


def sub_up(a, b, *, xp=np):
    """An upper bound of the exact ``a − b``."""
    with quiet(xp):
        return nudge_up(xp.subtract(a, b), xp=xp)


def mul_down(a, b, *, xp=np):
    """A lower bound of the exact ``a · b`` (nan for ``0 · inf``)."""
    with quiet(xp):
        return nudge_down(xp.multiply(a, b), xp=xp)


def mul_up(a, b, *, xp=np):
    """An upper bound of the exact ``a · b`` (nan for ``0 · inf``)."""
    with quiet(xp):
        return nudge_up(xp.multiply(a, b), xp=xp)


def div_down(a, b, *, xp=np):
    """A lower bound of the exact ``a / b`` (``b ≠ 0``; nan for ``0/0``, ``inf/inf``)."""
    with quiet(xp):
        return nudge_down(xp.divide(a, b), xp=xp)


def div_up(a, b, *, xp=np):
    """An upper bound of the exact ``a / b`` (``b ≠ 0``)."""
    with quiet(xp):
        return nudge_up(xp.divide(a, b), xp=xp)


def scale_up(x, k: int, *, xp=np):
    """An upper bound of the exact ``x·(1 + k·2⁻⁵²)``: ``x`` widened by ``k`` ulps
    relative (a magnitude grown by ``k`` units of its last place), the product's
    own rounding included."""
    with quiet(xp):
        return nudge_up(x * (1.0 + k * _NUDGE), xp=xp)


# -- sums -------------------------------------------------------------------------
def sum_up(x, axis: int = -1, *, xp=np):
    """An upper bound of the exact sum along ``axis`` (summed in order, each partial
    sum moved up by :func:`nudge_up_normal`)."""
    x = xp.moveaxis(_f(x, xp), axis, -1)
    acc = xp.asarray(x[..., 0], copy=True)
    with quiet(xp):
        for j in range(1, x.shape[-1]):
            acc = nudge_up_normal(acc + x[..., j], xp=xp)
    return acc


def sum_bounds(lo, hi, *, xp=np):
    """``(s_lo, s_hi)`` with ``s_lo ≤ Σ lo_i`` and ``Σ hi_i ≤ s_hi`` (exact sums over
    the last axis), from numpy's sums in any order.

    ``|fl(Σ xᵢ) − Σ xᵢ| ≤ γ_{N−1} Σ|xᵢ|`` (``γ_k = k·u/(1 − k·u)``, Higham §4.2);
    the margin used, ``(N + 1)·2⁻⁵²·fl(Σ|xᵢ|)`` plus ``N`` subnormal ulps, exceeds
    it even with the rounding of ``fl(Σ|xᵢ|)`` and of the margin itself, and the
    final subtraction / addition is moved outward.
    """
    lo, hi = _f(lo, xp), _f(hi, xp)
    N = lo.shape[-1]
    f = (N + 1) * _NUDGE
    with quiet(xp):
        s_lo = xp.sum(lo, axis=-1) - (f * xp.sum(xp.abs(lo), axis=-1) + N * TINY)
        s_hi = xp.sum(hi, axis=-1) + (f * xp.sum(xp.abs(hi), axis=-1) + N * TINY)
    return nudge_down(s_lo, xp=xp), nudge_up(s_hi, xp=xp)


def gamma(m: int) -> tuple[float, float]:
    """Floats ``g ≥ γ_m = m·u/(1 − m·u)`` and ``f ≥ 1/(1 − γ_m)`` (``u = 2⁻⁵³``), the
    constants of the a-priori error bound of a dot product of length ``m``
    (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1)."""
    mu = m * U  # exact (a power of two times m)
    g = float(nudge_up_normal(np.float64(mu) / np.float64(1.0 - mu)))  # 1 - mu is exact
    f = float(nudge_up_normal(1.0 / nudge_down_normal(np.float64(1.0) - g)))
    return g, f


__all__ += [
    "next_down", "next_up", "nudge_down", "nudge_up", "nudge_down_normal", "nudge_up_normal",
    "add_down", "add_up", "sub_down", "sub_up", "mul_down", "mul_up", "div_down", "div_up",
    "scale_up", "sum_up", "sum_bounds", "gamma",
    "down_float", "up_float", "ulp_float", "step_down", "step_up", "PI_UP",
    "LOOSE_ULPS", "LOOSE_ABS", "widen16_lo", "widen16_hi", "widen16_lo_float",
    "widen16_hi_float", "ulps_around", "grow",
    "fraction_down", "fraction_up", "fraction_bounds", "sqrt_fraction_up", "array_namespace",
]


# -- scalars, and bare array steps for hot kernels ------------------------------
_nextafter = math.nextafter
_ulp = math.ulp
_NINF = -math.inf
_PINF = math.inf


def down_float(x: float) -> float:
    """The largest float strictly below ``x`` (a Python float; ``math.nextafter``): a lower
    bound of the exact result of the one correctly rounded operation that gave ``x``.
    −inf stays −inf, +inf becomes MAX, nan stays nan."""
    return _nextafter(x, _NINF)


def up_float(x: float) -> float:
    """The smallest float strictly above ``x`` (mirror of :func:`down_float`): an upper
    bound of the exact result of the one correctly rounded operation that gave ``x``."""
    return _nextafter(x, _PINF)


def ulp_float(x: float) -> float:
    """One unit in the last place of ``|x|`` (``math.ulp``: the gap from ``|x|`` to the next
    float away from zero; 2⁻¹⁰⁷⁴ at 0, inf at ±inf, nan at nan).  A measure, not a bound:
    the callers compare a width with it."""
    return _ulp(x)


def step_down(x, *, xp=np):
    """``nextafter(x, -inf)`` element-wise, with no ``errstate`` of its own (hot kernels
    that set it once): the guarantee of :func:`down` (the result is strictly below ``x``;
    −inf stays, +inf becomes MAX, nan stays).  May warn outside an ``errstate`` that
    silences overflow (``nextafter`` of ±MAX)."""
    out = _compiled_step(x, False) if xp is np else None
    if out is not None:
        return out
    return xp.nextafter(x, _NEG_INF)


def step_up(x, *, xp=np):
    """``nextafter(x, +inf)`` element-wise (mirror of :func:`step_down`): strictly above
    ``x``; +inf stays, −inf becomes −MAX, nan stays."""
    out = _compiled_step(x, True) if xp is np else None
    if out is not None:
        return out
    return xp.nextafter(x, _POS_INF)


#: The smallest float above π (``math.pi`` is below π): ``[-PI_UP, PI_UP]`` holds [−π, π].
PI_UP = _nextafter(math.pi, _PINF)

#: The loose margin of a libm result (``acos``, ``atan2``) in the workspace arcs: 16 ulps
#: (four times the 4 ulps numpy and the common C libraries document) …
LOOSE_ULPS = 16
#: … plus this absolute margin, for results near zero.
LOOSE_ABS = 2.0 ** -1000


def widen16_lo_float(x: float) -> float:
    """A lower bound of the exact value whose libm approximation is the float ``x`` (within
    16 ulps): ``x − (16·ulp(x) + 2⁻¹⁰⁰⁰)``, that subtraction's own rounding covered by the
    margin (it is at least 16 ulps, the rounding at most half of one)."""
    return float(x - (LOOSE_ULPS * _ulp(x) + LOOSE_ABS))


def widen16_hi_float(x: float) -> float:
    """An upper bound of the exact value whose libm approximation is ``x`` (mirror of
    :func:`widen16_lo_float`)."""
    return float(x + (LOOSE_ULPS * _ulp(x) + LOOSE_ABS))


def widen16_lo(x, *, xp=np):
    """:func:`widen16_lo_float` element-wise on an array (``spacing(|x|)`` is the ulp);
    no ``errstate`` of its own.  A non-finite ``x`` gives nan (``np.spacing(inf)``)."""
    return x - (LOOSE_ULPS * _spacing(xp, xp.abs(x)) + LOOSE_ABS)


def widen16_hi(x, *, xp=np):
    """:func:`widen16_hi_float` element-wise on an array (see :func:`widen16_lo`)."""
    return x + (LOOSE_ULPS * _spacing(xp, xp.abs(x)) + LOOSE_ABS)


def ulps_around(x, k: int, *, xp=np):
    """``(lo, hi)``: ``x`` widened by ``k`` ulps of ``max(|x|, 1)`` on each side, each end
    then rounded outward (:func:`nudge_down`, :func:`nudge_up`), so ``lo ≤ y ≤ hi`` for every
    real ``y`` within ``k·spacing(max(|x|, 1))`` of ``x``: a φ that went through a decimal
    text (a CSV) and back, or was lifted by a multiple of 2π, is still inside."""
    x = _f(x, xp)
    d = k * _spacing(xp, xp.maximum(xp.abs(x), 1.0))
    return nudge_down(x - d, xp=xp), nudge_up(x + d, xp=xp)


def grow(x, rel: float, absolute=None):
    """``x·(1 + rel) + absolute`` (``x·(1 + rel)`` without ``absolute``) in round-to-nearest:
    for ``x ≥ 0`` and ``absolute ≥ 0`` at least ``x``, and above ``x`` by about ``rel·x + absolute`` — the margin of a bound
    computed in a few float operations whose relative error is below ``rel`` and absolute
    error below ``absolute`` (``rel`` ≥ 1e-12 is thousands of ulps: the final rounding of
    this product and sum is far inside it)."""
    y = x * (1.0 + rel)
    return y if absolute is None else y + absolute


# -- exact rationals to floats --------------------------------------------------
def fraction_down(q) -> float:
    """The greatest float ≤ the exact rational ``q`` (a :class:`fractions.Fraction` or an
    int): ``float(q)`` (round to nearest), one float down if it fell above ``q``.  Raises
    :class:`OverflowError` as ``float(q)`` does when ``|q|`` is beyond the floats."""
    f = float(q)
    return _nextafter(f, _NINF) if Fraction(f) > q else f


def fraction_up(q) -> float:
    """The least float ≥ the exact rational ``q`` (mirror of :func:`fraction_down`)."""
    f = float(q)
    return _nextafter(f, _PINF) if Fraction(f) < q else f


def fraction_bounds(q) -> tuple[float, float]:
    """``(lo, hi)``, the tightest floats with ``lo ≤ q ≤ hi`` for the exact rational ``q``:
    ``lo == hi`` when ``q`` is a float, else one ulp apart.  Beyond the floats:
    ``(MAX, +inf)`` above them, ``(−inf, −MAX)`` below."""
    try:
        f = float(q)
    except OverflowError:
        return (MAX, _PINF) if q > 0 else (_NINF, -MAX)
    fq = Fraction(f)
    if fq == q:
        return f, f
    if fq > q:
        return _nextafter(f, _NINF), f
    return f, _nextafter(f, _PINF)


def sqrt_fraction_up(q) -> float:
    """A float ≥ √q for the exact rational ``q ≥ 0`` (``math.sqrt`` of ``float(q)``, moved up
    one float at a time until its square, computed exactly, is not below ``q``); beyond the
    floats, from integer square roots, ``+inf`` where √q itself is beyond them."""
    try:
        s = math.sqrt(float(q))
    except OverflowError:  # q beyond the floats: √q ≤ (isqrt(n) + 1) / isqrt(d)
        q = Fraction(q)
        s = fraction_bounds(Fraction(math.isqrt(q.numerator) + 1,
                                     math.isqrt(q.denominator)))[1]
    if s == _PINF:
        return s
    while Fraction(s) ** 2 < q:
        s = _nextafter(s, _PINF)
    return s
