"""Rigorous batched interval matrix and vector products on plain ``lo``/``hi`` float64 arrays.

This module holds the products ``matmul_point_interval``, ``matmul_interval_point``,
``matmul_interval_interval`` and their matrix-vector forms ``matvec_*``, with the
private helpers that :mod:`.linear_system` (``_as_pair``) and :mod:`.determinant`
(``_as_pair``, ``_mid_rad``, ``_sanitize``) use too; the linear systems are in
:mod:`.linear_system`, the determinants in :mod:`.determinant`.

Every function here takes and returns pairs of numpy arrays ``(lo, hi)`` (no
interval class), with arbitrary leading batch dimensions, and is vectorised over
the batch (the only Python loops run over the matrix dimension, 6 here).

Guarantee (the one every docstring of the interval linear algebra modules refers
to as *rigorous*): for every
real matrix/vector whose entries lie in the input intervals, the exact real
result of the operation lies in the returned intervals, whatever the rounding
of the floating-point computation.  This relies only on IEEE-754 binary64
arithmetic with round-to-nearest for ``+ - * / sqrt`` (correctly rounded),
and on the classical a-priori error bound of a floating-point dot product of length ``m`` computed in *any* summation order, with or without
FMA (as BLAS does)::

    |fl(x . y) - x . y|  <=  gamma_m |x| . |y|  +  m * eta,
    gamma_m = m u / (1 - m u),   u = 2**-53,   eta = 2**-1074,

(Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., §3.1 and
§2.4 for underflow; Rump, *Verification methods*, Acta Numerica 2010, §3).  No
switching of the rounding mode is needed: every bound is computed in
round-to-nearest and pushed at least one ulp outward (``_rup`` / ``_rdown``
from :mod:`critera.intervals.rounding`), which gives an upper/lower bound of the
exact result of that one correctly rounded operation (also in the subnormal
range and on overflow).  The underflow term is over-estimated by using the smallest *normal* number
instead of ``eta``.

NaN never leaks out: any entry that comes out NaN (from infinite inputs,
``0 * inf``, ``inf - inf``) is replaced by the whole real line ``[-inf, inf]``,
which is trivially rigorous.
"""

from __future__ import annotations

import numpy as np

from .rounding import NORMAL_TINY, gamma, scale_up
from .rounding import nudge_down_normal as _rdown
from .rounding import nudge_up_normal as _rup

__all__ = [
    "matmul_point_interval",
    "matmul_interval_point",
    "matmul_interval_interval",
    "matvec_point_interval",
    "matvec_interval_point",
    "matvec_interval_interval",
]

_INF = np.inf
_TINY = NORMAL_TINY      # smallest normal, 2**-1022 >> eta = 2**-1074


# The outward rounding of one operation is rounding.nudge_up_normal /
# nudge_down_normal, imported as ``_rup`` / ``_rdown``: ``x ± (|x| 2**-52 +
# 2**-1022)``, at least one ulp; a zero is moved to a normal number, so the
# products that follow stay out of the slow subnormal range; NaN from
# infinities is replaced by :func:`_sanitize`.


def _sanitize(lo, hi):
    """Replace NaN bounds by the whole line (rigorous, never tighter)."""
    bad = np.isnan(lo) | np.isnan(hi)
    if np.any(bad):
        lo = np.where(bad, -_INF, lo)
        hi = np.where(bad, _INF, hi)
    return lo, hi


def _as_pair(lo, hi):
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    if lo.shape != hi.shape:
        lo, hi = np.broadcast_arrays(lo, hi)
    return lo, hi


#: The compiled :func:`_mid_rad`: ``f(lo, hi)`` returns its ``(c, r)`` bit for bit, or None
#: for arrays it does not take.  None here (critera.intervals depends on numpy only); the
#: compiled kernel installs itself (:func:`critera.kernel.hooks.install`) and then follows
#: ``CRITERA_KERNEL`` at each call.
compiled_mid_rad = None


def _mid_rad(lo, hi):
    """Midpoint-radius form: a float centre ``c`` and a float ``r`` with
    ``[lo, hi]`` contained in ``[c - r, c + r]`` exactly (``r`` rounded up)."""
    if compiled_mid_rad is not None:
        out = compiled_mid_rad(lo, hi)
        if out is not None:
            return out
    c = 0.5 * lo + 0.5 * hi
    d = np.maximum(hi - c, c - lo)
    # a float difference is 0 only when exact; otherwise round it up.
    r = np.where(d == 0.0, 0.0, _rup(d))
    return c, r


def _radius_bound(terms, F0, m):
    """Upper bound of ``sum_j S_j + gamma_m S_0 + m*eta`` where every
    ``S_j`` is an exact product of non-negative matrices, of inner
    dimension ``m``, and ``terms[j]``/``F0`` are their floating-point values.

    For a non-negative dot product ``S <= fl(S) + gamma_m S + m eta``, hence
    ``S <= (fl(S) + m eta) / (1 - gamma_m)``; summing ``k = len(terms)`` such
    bounds plus ``gamma_m S_0`` and the underflow term of the centre product
    gives at most ``(sum F_j + g F_0) f + (k + 3) m eta`` with ``g >= gamma_m``,
    ``f >= 1 / (1 - gamma_m)``.  The ``k + 1`` roundings of evaluating
    ``(sum F_j + g F_0) f`` in floating point (non-negative operands: each
    exact result is at most ``(1 + u)`` times the rounded one, plus ``eta``
    for an underflowing product) are absorbed by using ``f2 = f (1+u)**(k+2)``
    (rounded up) and adding ``(k + 3) eta``; the final addition of the
    absolute term is rounded up.  The absolute terms use ``tiny >> eta``.
    """
    g, f2, tiny = radius_constants(len(terms), m)
    acc = g * F0
    for F in terms:
        acc = acc + F
    return _rup(acc * f2 + tiny)


def radius_constants(k, m):
    """The floats ``(g, f2, t)`` of :func:`_radius_bound` for ``k`` terms of inner dimension
    ``m``: ``g >= gamma_m``, ``f2 >= f (1+u)**(k+2)`` and the absolute term ``t``."""
    g, f = gamma(m)
    f2 = float(scale_up(f, k + 3))    # >= f (1 + (k+3) 2**-52) >= f (1+u)**(k+2)
    return g, f2, 2 * (k + 3) * (m + 1) * _TINY


def _center_interval(C, rad):
    """``[C - rad, C + rad]`` rounded outward, NaN-sanitised."""
    return _sanitize(_rdown(C - rad), _rup(C + rad))


# ---------------------------------------------------------------------------
# Products
# ---------------------------------------------------------------------------

def matmul_point_interval(Y, A_lo, A_hi):
    """Rigorous enclosure of ``Y @ A`` for point ``Y`` (..., k, m) and every
    ``A`` in the interval matrix ``[A_lo, A_hi]`` (..., m, p).

    Midpoint-radius: ``Y A`` lies in ``<fl(Y Ac), |Y| Ar + gamma_m |Y||Ac| + eta>``
    (Rump), with the radius itself bounded from above (see ``_radius_bound``).
    Returns ``(lo, hi)`` of shape (..., k, p).
    """
    Y = np.asarray(Y, dtype=np.float64)
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    m = Y.shape[-1]
    with np.errstate(invalid="ignore", over="ignore"):
        Ac, Ar = _mid_rad(A_lo, A_hi)
        aY = np.abs(Y)
        C = Y @ Ac
        rad = _radius_bound([aY @ Ar], aY @ np.abs(Ac), m)
        return _center_interval(C, rad)


def matmul_interval_point(A_lo, A_hi, X):
    """Rigorous enclosure of ``A @ X`` for interval ``A`` (..., k, m) and
    point ``X`` (..., m, p); computed as ``(X^T A^T)^T`` with
    :func:`matmul_point_interval`."""
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    X = np.asarray(X, dtype=np.float64)
    lo, hi = matmul_point_interval(np.swapaxes(X, -1, -2),
                                   np.swapaxes(A_lo, -1, -2),
                                   np.swapaxes(A_hi, -1, -2))
    return np.swapaxes(lo, -1, -2), np.swapaxes(hi, -1, -2)


def matmul_interval_interval(A_lo, A_hi, B_lo, B_hi):
    """Rigorous enclosure of ``A @ B`` over two interval matrices
    (..., k, m) and (..., m, p).

    Midpoint-radius: ``A B - Ac Bc = Ac (B - Bc) + (A - Ac) B``, so
    ``|A B - Ac Bc| <= |Ac| Br + Ar (|Bc| + Br)``; plus the rounding of
    ``fl(Ac Bc)`` (at most 1.5 times wider than the exact interval product).
    """
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    B_lo, B_hi = _as_pair(B_lo, B_hi)
    m = A_lo.shape[-1]
    with np.errstate(invalid="ignore", over="ignore"):
        Ac, Ar = _mid_rad(A_lo, A_hi)
        Bc, Br = _mid_rad(B_lo, B_hi)
        aAc = np.abs(Ac)
        aBc = np.abs(Bc)
        C = Ac @ Bc
        rad = _radius_bound([aAc @ Br, Ar @ _rup(aBc + Br)], aAc @ aBc, m)
        return _center_interval(C, rad)


def matvec_point_interval(Y, a_lo, a_hi):
    """Rigorous enclosure of ``Y @ a``: point ``Y`` (..., k, m), interval
    vector ``a`` (..., m).  Returns (..., k)."""
    a_lo, a_hi = _as_pair(a_lo, a_hi)
    lo, hi = matmul_point_interval(Y, a_lo[..., None], a_hi[..., None])
    return lo[..., 0], hi[..., 0]


def matvec_interval_point(A_lo, A_hi, x):
    """Rigorous enclosure of ``A @ x``: interval ``A`` (..., k, m), point
    vector ``x`` (..., m).  Returns (..., k)."""
    x = np.asarray(x, dtype=np.float64)
    lo, hi = matmul_interval_point(A_lo, A_hi, x[..., None])
    return lo[..., 0], hi[..., 0]


def matvec_interval_interval(A_lo, A_hi, x_lo, x_hi):
    """Rigorous enclosure of ``A @ x`` over an interval matrix (..., k, m) and
    an interval vector (..., m).  Returns (..., k)."""
    x_lo, x_hi = _as_pair(x_lo, x_hi)
    lo, hi = matmul_interval_interval(A_lo, A_hi, x_lo[..., None], x_hi[..., None])
    return lo[..., 0], hi[..., 0]

