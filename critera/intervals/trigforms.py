"""Fast enclosures of many forms ``α cos φ + β sin φ + γ`` over many φ-intervals.

The kinematics of a hexapod needs 42 such forms per box (the 36 entries of M
and the 6 squared leg lengths).  Their coefficients depend on the partial pose
only, so :func:`prepare` turns them once into ``r·cos(φ + s) + γ'`` with
enclosures of ``r ≥ 0``, of the shift ``s`` and of ``γ'`` (γ plus the bound of
the coefficients' own width); :meth:`PreparedForms.over` then bounds all forms
over a batch of φ-intervals with a handful of array operations.

Guarantee: for every α ∈ [α], β ∈ [β], γ ∈ [γ] and φ in the box, the value
``α cos φ + β sin φ + γ`` lies in the returned interval (libm's cos, atan2 and
hypot are widened by :data:`critera.intervals.rounding.ELEM_REL` beyond their
error; every other operation is rounded outward).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from critera.intervals.rounding import nudge_down, nudge_up, widen_hi, widen_lo

_PI = np.pi  # float nearest π (below it)


@dataclass
class PreparedForms:
    r_lo: np.ndarray
    r_hi: np.ndarray
    s_lo: np.ndarray
    s_hi: np.ndarray
    g_lo: np.ndarray
    g_hi: np.ndarray

    def take(self, rows) -> "PreparedForms":
        """The forms of the rows ``rows`` (axis 0), e.g. one row per box from one per cell."""
        return PreparedForms(*(np.asarray(a)[rows] for a in (self.r_lo, self.r_hi, self.s_lo,
                                                               self.s_hi, self.g_lo, self.g_hi)))

    def over(self, phi_lo: np.ndarray, phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of every form over every φ-interval (φ arrays broadcast against the forms)."""
        with np.errstate(all="ignore"):
            x_lo = nudge_down(phi_lo + self.s_lo)
            x_hi = nudge_up(phi_hi + self.s_hi)
            c_lo, c_hi = cos_range(x_lo, x_hi)
            # r ≥ 0: r·c over r ∈ [r_lo, r_hi], c ∈ [c_lo, c_hi]
            p_lo = np.where(c_lo >= 0, self.r_lo * c_lo, self.r_hi * c_lo)
            p_hi = np.where(c_hi >= 0, self.r_hi * c_hi, self.r_lo * c_hi)
            lo = nudge_down(nudge_down(p_lo) + self.g_lo)
            hi = nudge_up(nudge_up(p_hi) + self.g_hi)
        return lo, hi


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
    with np.errstate(all="ignore"):
        width = x_hi - x_lo
        if np.all(width <= THIN):  # also False for nan
            return _cos_range_thin(x_lo, x_hi, width)
        ca, cb = np.cos(x_lo), np.cos(x_hi)
        lo = np.minimum(ca, cb) - _COS_ABS
        hi = np.maximum(ca, cb) + _COS_ABS
        m = 1e-15 * (np.abs(x_lo) + np.abs(x_hi) + 8.0)
        k = np.ceil((x_lo - m) / _PI)
        top = x_hi + m
        in0 = k * _PI <= top
        in1 = (k + 1.0) * _PI <= top
        even = np.remainder(k, 2.0) == 0.0
        has_max = np.where(even, in0, in1) | ~(width < 6.0)  # width ≥ 6 (or nan): all of [-1, 1]
        has_min = np.where(even, in1, in0) | ~(width < 6.0)
        hi = np.where(has_max, 1.0, np.minimum(hi, 1.0))
        lo = np.where(has_min, -1.0, np.maximum(lo, -1.0))
    return lo, hi


_COS_ABS = 2e-15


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
    lo = np.where(mn <= -0.5, nudge_down(wlo - slack), wlo)
    hi = np.where(mx >= 0.5, nudge_up(whi + slack), whi)
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


def prepare(a_lo, a_hi, b_lo, b_hi, g_lo, g_hi) -> PreparedForms:
    """Rewrite ``α cos φ + β sin φ + γ`` (interval coefficients) as ``r cos(φ + s) + γ'``.

    With the midpoints ``a, b`` of α, β: ``a cos φ + b sin φ = r cos(φ − atan2(b, a))``,
    ``r = hypot(a, b)``; the rest ``(α − a) cos φ + (β − b) sin φ`` is bounded by
    ``rad α + rad β`` and moved into γ'.
    """
    with np.errstate(all="ignore"):
        a_lo, a_hi, b_lo, b_hi, g_lo, g_hi = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (a_lo, a_hi, b_lo, b_hi, g_lo, g_hi)))
        a = 0.5 * a_lo + 0.5 * a_hi
        b = 0.5 * b_lo + 0.5 * b_hi
        ra = nudge_up(np.maximum(a - a_lo, a_hi - a))
        rb = nudge_up(np.maximum(b - b_lo, b_hi - b))
        err = nudge_up(ra + rb)
        r = np.hypot(a, b)
        zero = r == 0
        r_lo = np.where(zero, 0.0, np.maximum(widen_lo(r), 0.0))
        r_hi = np.where(zero, 0.0, widen_hi(r))
        beta = np.arctan2(b, a)
        s_lo = np.where(zero, 0.0, widen_lo(-beta))
        s_hi = np.where(zero, 0.0, widen_hi(-beta))
        G_lo = nudge_down(g_lo - err)
        G_hi = nudge_up(g_hi + err)
    return PreparedForms(r_lo, r_hi, s_lo, s_hi, G_lo, G_hi)


@dataclass
class TrigPolynomial:
    """A trigonometric polynomial ``c0 + Σ_k a_k cos kφ + b_k sin kφ`` with interval
    coefficients; :meth:`over` encloses it over φ-intervals (each harmonic through
    the ``r cos(kφ + s)`` form, so the bound shrinks linearly with the box)."""

    c0_lo: float
    c0_hi: float
    harmonics: PreparedForms  # shape (degree,)
    degree: int

    def over(self, phi_lo, phi_hi) -> tuple[np.ndarray, np.ndarray]:
        phi_lo = np.asarray(phi_lo, float)[..., None]
        phi_hi = np.asarray(phi_hi, float)[..., None]
        k = np.arange(1, self.degree + 1, dtype=float)
        with np.errstate(all="ignore"):
            lo_k, hi_k = self.harmonics.over(nudge_down(k * phi_lo), nudge_up(k * phi_hi))
            # rigorous sums over the harmonics (see _sum_bounds), plus c0
            lo, hi = _sum_bounds(lo_k, hi_k)
            lo = nudge_down(lo + self.c0_lo)
            hi = nudge_up(hi + self.c0_hi)
        return lo, hi


def _sum_bounds(lo, hi):
    """Rigorous ``(lower, upper)`` bounds of ``Σ lo_i`` and ``Σ hi_i`` over the last axis.

    ``|fl(Σ xᵢ) − Σ xᵢ| ≤ γ_{N−1} Σ|xᵢ|`` (γ_k = k·u/(1 − k·u), u = 2⁻⁵³) in any
    summation order; the bound used, ``(N + 1)·2⁻⁵²·fl(Σ|xᵢ|)`` plus a subnormal
    margin, exceeds it even with the rounding of ``fl(Σ|xᵢ|)`` itself.
    """
    N = lo.shape[-1]
    f = (N + 1) * 2.0**-52
    with np.errstate(all="ignore"):
        s_lo = np.sum(lo, axis=-1) - (f * np.sum(np.abs(lo), axis=-1) + N * 5e-324)
        s_hi = np.sum(hi, axis=-1) + (f * np.sum(np.abs(hi), axis=-1) + N * 5e-324)
    return nudge_down(s_lo), nudge_up(s_hi)


def _sum_last(x):
    """Rigorous sum of an interval array over its last axis (see :func:`_sum_bounds`)."""
    from critera.intervals.interval import Interval

    return Interval(*_sum_bounds(x.lo, x.hi))


@functools.lru_cache(maxsize=8)
def _dft_nodes(degree: int):
    """Enclosures of the nodes ``2πj/N`` and of ``cos``/``sin(2πjk/N)`` (k = 1..degree)."""
    from fractions import Fraction

    from critera.intervals.functions import cos, sin
    from critera.intervals.interval import Interval

    N = 2 * degree + 1
    nodes = Interval.pi() * Interval.constant([Fraction(2 * j, N) for j in range(N)])
    k = np.arange(1, degree + 1)
    idx = (k[:, None] * np.arange(N)[None, :]) % N  # cos(2π jk/N) = cos(node[(jk) mod N])
    return nodes, cos(nodes)[idx], sin(nodes)[idx]


def trig_polynomial_from_samples(sample, degree: int) -> TrigPolynomial:
    """The trigonometric polynomial of degree ≤ ``degree`` through rigorous samples.

    ``sample(phi_lo, phi_hi) -> (lo, hi)`` must enclose the polynomial's values
    over thin φ-intervals (arrays of shape (N,)).  With ``N = 2·degree + 1``
    equispaced nodes ``φ_j = 2πj/N`` the discrete Fourier transform gives the
    coefficients exactly; here it is evaluated in interval arithmetic on
    enclosures of the nodes and of ``cos/sin(2πjk/N)``, so the returned
    coefficients contain the exact ones — provided the function sampled really
    is such a polynomial (det M of a hexapod is, of degree ≤ 6 in φ).
    """
    from fractions import Fraction

    from critera.intervals.interval import Interval

    N = 2 * degree + 1
    nodes, C, S = _dft_nodes(degree)
    d_lo, d_hi = sample(nodes.lo, nodes.hi)
    D = Interval(d_lo, d_hi)
    DC, DS = C * D.reshape((1, N)), S * D.reshape((1, N))
    c0, a, b = _sum_last(D.reshape((1, N)))[0], _sum_last(DC), _sum_last(DS)
    c0 = c0 * Interval.constant(Fraction(1, N))
    a = a * Interval.constant(Fraction(2, N))
    b = b * Interval.constant(Fraction(2, N))
    zeros = np.zeros(degree)
    return TrigPolynomial(float(c0.lo), float(c0.hi), prepare(a.lo, a.hi, b.lo, b.hi, zeros, zeros),
                          degree)


def trig_polynomials_from_samples(sample, degree: int):
    """Batched :func:`trig_polynomial_from_samples`: ``sample(phi_lo, phi_hi)`` takes the
    N = 2·degree + 1 nodes (arrays (N,)) and returns enclosures ``(lo, hi)`` of shape
    (m, N), the values of m polynomials at the nodes.  Returns ``(c0_lo, c0_hi,
    harmonics)`` with c0 of shape (m,) and the harmonics prepared, shape (m, degree);
    the same guarantee as the single version, for each of the m polynomials."""
    from fractions import Fraction

    from critera.intervals.interval import Interval

    N = 2 * degree + 1
    nodes, C, S = _dft_nodes(degree)
    d_lo, d_hi = sample(nodes.lo, nodes.hi)
    m = d_lo.shape[0]
    D = Interval(d_lo, d_hi).reshape((m, 1, N))
    DC, DS = C.reshape((1, degree, N)) * D, S.reshape((1, degree, N)) * D
    c0 = _sum_last(D.reshape((m, N))) * Interval.constant(Fraction(1, N))
    a = _sum_last(DC) * Interval.constant(Fraction(2, N))
    b = _sum_last(DS) * Interval.constant(Fraction(2, N))
    zeros = np.zeros((m, degree))
    return (np.asarray(c0.lo, float), np.asarray(c0.hi, float),
            prepare(a.lo, a.hi, b.lo, b.hi, zeros, zeros))
