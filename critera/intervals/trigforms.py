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
from fractions import Fraction

import numpy as np

from .cosrange import THIN, cos_range, thin_range  # noqa: F401  (THIN, thin_range: re-exported)
from .fpstate import quiet
from .functions import cos, sin
from .interval import Interval
from .rounding import add_down, add_up, mul_down, mul_up, nudge_down, nudge_up, sub_down, sum_bounds
from .rounding import widen_hi, widen_lo


#: The compiled pass of :meth:`PreparedForms.over`: ``f(forms, phi_lo, phi_hi)`` returns
#: ``(lo, hi)`` with the guarantee of :meth:`PreparedForms.over_numpy`, or None for arrays it
#: does not take.  None here (critera.intervals depends on numpy only); the compiled kernel
#: installs itself (:func:`critera.kernel.hooks.install`, called by
#: :mod:`critera.kinematics.interval`), and then follows ``CRITERA_KERNEL`` at each call.
compiled_over = None
#: The compiled pass of :meth:`IndexedForms.over`: ``f(base, rows, phi_lo, phi_hi)`` returns
#: the floats of ``compiled_over(base.take_copy(rows), phi_lo, phi_hi)`` without the copy, or
#: None for arrays it does not take; installed as :data:`compiled_over` is.
compiled_over_rows = None

#: what :func:`prepare` and :meth:`PreparedForms.over` compute for a zero coefficient: the
#: bound ``rad α + rad β`` of α = β = [0, 0], and the nudged product ``r·c`` of r = 0
_ZERO_ERR = add_up(nudge_up(np.float64(0.0)), nudge_up(np.float64(0.0)))
_ZERO_LO = nudge_down(np.float64(0.0))
_ZERO_HI = nudge_up(np.float64(0.0))


@dataclass
class PreparedForms:
    r_lo: np.ndarray
    r_hi: np.ndarray
    s_lo: np.ndarray
    s_hi: np.ndarray
    g_lo: np.ndarray
    g_hi: np.ndarray

    @property
    def shape(self) -> tuple:
        """The forms' shape (that of ``r_lo``)."""
        return np.shape(self.r_lo)

    def take(self, rows) -> "IndexedForms":
        """The forms of the rows ``rows`` (axis 0), e.g. one row per box from one per cell,
        as a view that copies nothing where the compiled kernel bounds them
        (:class:`IndexedForms`: the bounds of :meth:`take_copy`'s forms, the same floats)."""
        return IndexedForms(self, rows)

    def take_copy(self, rows) -> "PreparedForms":
        """The forms of the rows ``rows`` (axis 0), copied."""
        return PreparedForms(*(np.asarray(a)[rows] for a in (self.r_lo, self.r_hi, self.s_lo,
                                                               self.s_hi, self.g_lo, self.g_hi)))

    def over(self, phi_lo: np.ndarray, phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of every form over every φ-interval (φ arrays broadcast against the forms).

        Through :data:`compiled_over` where one is installed and it takes these arrays
        (the compiled kernel, :mod:`critera.kernel`: the same guarantee, bounds inside
        :meth:`over_numpy`'s); otherwise :meth:`over_numpy`."""
        if compiled_over is not None:
            out = compiled_over(self, phi_lo, phi_hi)
            if out is not None:
                return out
        return self.over_numpy(phi_lo, phi_hi)

    def over_numpy(self, phi_lo: np.ndarray, phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`over` on the numpy path (the reference), whatever is installed."""
        with quiet():
            x_lo = add_down(phi_lo, self.s_lo)
            x_hi = add_up(phi_hi, self.s_hi)
            c_lo, c_hi = cos_range(x_lo, x_hi)
            # r ≥ 0: r·c over r ∈ [r_lo, r_hi], c ∈ [c_lo, c_hi]
            p_lo = np.where(c_lo >= 0, self.r_lo * c_lo, self.r_hi * c_lo)
            p_hi = np.where(c_hi >= 0, self.r_hi * c_hi, self.r_lo * c_hi)
            lo = add_down(nudge_down(p_lo), self.g_lo)
            hi = add_up(nudge_up(p_hi), self.g_hi)
        return lo, hi


class IndexedForms:
    """The prepared forms of the rows ``rows`` (axis 0) of ``base``, without the copy.

    :meth:`over` gives the floats of ``base.take_copy(rows).over``: the compiled kernel
    (:data:`compiled_over_rows`) reads each box's row of ``base`` in place; otherwise the
    rows are copied once, at the first use, and kept (the numpy path's floats are those
    of the copy's).  Reading ``r_lo`` … ``g_hi`` gives the copy's arrays."""

    __slots__ = ("base", "rows", "_copy")

    def __init__(self, base: PreparedForms, rows):
        self.base = base
        self.rows = _row_index(rows, base.shape[0])
        self._copy = None

    def copy_rows(self) -> PreparedForms:
        """The forms of the rows, copied (once)."""
        if self._copy is None:
            self._copy = self.base.take_copy(self.rows)
        return self._copy

    @property
    def shape(self) -> tuple:
        return np.shape(self.rows) + self.base.shape[1:]

    def take(self, rows) -> "IndexedForms":
        """The forms of the rows ``rows`` of these, still without a copy."""
        return IndexedForms(self.base, self.rows[rows])

    def take_copy(self, rows) -> PreparedForms:
        return self.base.take_copy(self.rows[rows])

    def over(self, phi_lo: np.ndarray, phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`PreparedForms.over` of the forms of the rows (the same floats)."""
        if compiled_over_rows is not None and self._copy is None:
            out = compiled_over_rows(self.base, self.rows, phi_lo, phi_hi)
            if out is not None:
                return out
        return self.copy_rows().over(phi_lo, phi_hi)

    def over_numpy(self, phi_lo: np.ndarray, phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.copy_rows().over_numpy(phi_lo, phi_hi)

    r_lo = property(lambda self: self.copy_rows().r_lo)
    r_hi = property(lambda self: self.copy_rows().r_hi)
    s_lo = property(lambda self: self.copy_rows().s_lo)
    s_hi = property(lambda self: self.copy_rows().s_hi)
    g_lo = property(lambda self: self.copy_rows().g_lo)
    g_hi = property(lambda self: self.copy_rows().g_hi)


def _row_index(rows, m: int) -> np.ndarray:
    """``rows`` as an integer index array of rows in ``[0, m)`` (numpy's indexing rules:
    boolean masks, negative indices; IndexError beyond ``m``)."""
    r = np.asarray(rows)
    if r.dtype.kind in "iu" and r.ndim == 1 and (r.size == 0 or (r.min() >= 0 and r.max() < m)):
        return r.astype(np.intp, copy=False)
    return np.arange(m)[rows]


def prepare(a_lo, a_hi, b_lo, b_hi, g_lo, g_hi) -> PreparedForms:
    """Rewrite ``α cos φ + β sin φ + γ`` (interval coefficients) as ``r cos(φ + s) + γ'``.

    With the midpoints ``a, b`` of α, β: ``a cos φ + b sin φ = r cos(φ − atan2(b, a))``,
    ``r = hypot(a, b)``; the rest ``(α − a) cos φ + (β − b) sin φ`` is bounded by
    ``rad α + rad β`` and moved into γ'.
    """
    with quiet():
        a_lo, a_hi, b_lo, b_hi, g_lo, g_hi = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (a_lo, a_hi, b_lo, b_hi, g_lo, g_hi)))
        a = 0.5 * a_lo + 0.5 * a_hi
        b = 0.5 * b_lo + 0.5 * b_hi
        ra = nudge_up(np.maximum(a - a_lo, a_hi - a))
        rb = nudge_up(np.maximum(b - b_lo, b_hi - b))
        err = add_up(ra, rb)
        r = np.hypot(a, b)
        zero = r == 0
        r_lo = np.where(zero, 0.0, np.maximum(widen_lo(r), 0.0))
        r_hi = np.where(zero, 0.0, widen_hi(r))
        beta = np.arctan2(b, a)
        s_lo = np.where(zero, 0.0, widen_lo(-beta))
        s_hi = np.where(zero, 0.0, widen_hi(-beta))
        G_lo = sub_down(g_lo, err)
        G_hi = add_up(g_hi, err)
    return PreparedForms(r_lo, r_hi, s_lo, s_hi, G_lo, G_hi)


def prepare_constant(g_lo, g_hi) -> PreparedForms:
    """:func:`prepare` of forms with ``α = β = 0`` exactly (forms constant in φ), bit for
    bit, without its trigonometry: ``r = s = 0`` and ``γ' = γ`` moved outward by the
    bound ``rad α + rad β`` that :func:`prepare` computes for zero coefficients (the
    same floats, so the same enclosures and the same verdicts downstream)."""
    with quiet():
        g_lo, g_hi = np.broadcast_arrays(np.asarray(g_lo, dtype=float),
                                         np.asarray(g_hi, dtype=float))
        err = _ZERO_ERR
        zeros = np.zeros(g_lo.shape)
        return PreparedForms(zeros, zeros, zeros, zeros, sub_down(g_lo, err), add_up(g_hi, err))


def constant_over(prep: PreparedForms) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`PreparedForms.over` of forms prepared by :func:`prepare_constant`, bit for
    bit, for any φ-box (``r = 0``: ``r·cos`` is a zero whatever the cosine's bounds, which
    :meth:`~PreparedForms.over` then nudges by the smallest subnormal): ``(lo, hi)`` of
    the forms' shape."""
    with quiet():
        return add_down(_ZERO_LO, prep.g_lo), add_up(_ZERO_HI, prep.g_hi)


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
        with quiet():
            lo_k, hi_k = self.harmonics.over(mul_down(k, phi_lo), mul_up(k, phi_hi))
            # rigorous sums over the harmonics (rounding.sum_bounds), plus c0
            lo, hi = sum_bounds(lo_k, hi_k)
            lo = add_down(lo, self.c0_lo)
            hi = add_up(hi, self.c0_hi)
        return lo, hi


def _sum_last(x):
    """Rigorous sum of an interval array over its last axis (:func:`rounding.sum_bounds`)."""
    return Interval(*sum_bounds(x.lo, x.hi))


@functools.lru_cache(maxsize=8)
def _dft_nodes(degree: int):
    """Enclosures of the nodes ``2πj/N`` and of ``cos``/``sin(2πjk/N)`` (k = 1..degree)."""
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
