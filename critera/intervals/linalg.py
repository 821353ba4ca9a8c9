"""Rigorous batched interval linear algebra on plain ``lo``/``hi`` float64 arrays.

Every function here takes and returns pairs of numpy arrays ``(lo, hi)`` (no
interval class), with arbitrary leading batch dimensions, and is vectorised over
the batch (the only Python loops run over the matrix dimension, 6 here).

Guarantee (the one every docstring below refers to as *rigorous*): for every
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
round-to-nearest and pushed at least one ulp outward (``_up`` / ``_down``
below, the local rounding helpers), which gives an upper/lower bound of the
exact result of that one correctly rounded operation (also in the subnormal
range and on overflow).  The underflow term is over-estimated by using the smallest *normal* number
instead of ``eta``.

NaN never leaks out: any entry that comes out NaN (from infinite inputs,
``0 * inf``, ``inf - inf``) is replaced by the whole real line ``[-inf, inf]``,
which is trivially rigorous.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "matmul_point_interval",
    "matmul_interval_point",
    "matmul_interval_interval",
    "matvec_point_interval",
    "matvec_interval_point",
    "matvec_interval_interval",
    "solve_interval_system",
    "det_enclosure",
    "hadamard_bound",
]

_U = 2.0 ** -53                       # unit roundoff of binary64
_TINY = np.finfo(np.float64).tiny     # smallest normal, 2**-1022 >> eta = 2**-1074
_INF = np.inf


# ---------------------------------------------------------------------------
# Local rounding helpers (documented here; the project's rounding module is
# written elsewhere and these kernels deliberately do not depend on it).
# ---------------------------------------------------------------------------

_MAX = np.finfo(np.float64).max
_ULP_FACTOR = 2.0 ** -52


def _up(x):
    """Upper bound of the exact result of the one correctly rounded
    (round-to-nearest) operation that produced ``x``.

    ``x + (|x| 2**-52 + tiny)``: for normal ``x`` in ``[2**e, 2**(e+1))`` the
    increment is at least the gap ``2**(e-52)`` above ``|x|`` (the scaling by
    a power of two is exact, or rounds to a multiple of ``2**-1074`` that is
    still at least that gap), for subnormal ``x`` the ``tiny`` term exceeds the
    gap; ``x + gap`` is a float, so the rounded sum is ``>= x + gap``, which
    is above the exact result (within half a gap of ``x``).  ``-inf`` (an
    overflow) becomes ``-max``; NaN stays NaN.  Five cheap passes instead of
    ``np.nextafter`` (which is several times slower); at most two ulps wide.
    """
    return np.maximum(x + (np.abs(x) * _ULP_FACTOR + _TINY), -_MAX)


def _down(x):
    """Lower bound of the exact result of the one correctly rounded operation
    that produced ``x`` (mirror image of :func:`_up`)."""
    return np.minimum(x - (np.abs(x) * _ULP_FACTOR + _TINY), _MAX)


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


def _mid_rad(lo, hi):
    """Midpoint-radius form: a float centre ``c`` and a float ``r`` with
    ``[lo, hi]`` contained in ``[c - r, c + r]`` exactly (``r`` rounded up)."""
    c = 0.5 * lo + 0.5 * hi
    d = np.maximum(hi - c, c - lo)
    # a float difference is 0 only when exact; otherwise round it up.
    r = np.where(d == 0.0, 0.0, _up(d))
    return c, r


def _gamma_up(m):
    """Float upper bounds ``g >= gamma_m`` and ``f >= 1 / (1 - gamma_m)``."""
    mu = m * _U                                  # exact (power of two times m)
    g = float(_up(np.float64(mu) / np.float64(1.0 - mu)))   # 1 - mu is exact
    f = float(_up(1.0 / _down(np.float64(1.0) - g)))
    return g, f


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
    k = len(terms)
    g, f = _gamma_up(m)
    f2 = float(_up(f * (1.0 + 2.0 * (k + 3) * _U)))    # >= f (1+u)**(k+2)
    acc = g * F0
    for F in terms:
        acc = acc + F
    return _up(acc * f2 + 2 * (k + 3) * (m + 1) * _TINY)


def _center_interval(C, rad):
    """``[C - rad, C + rad]`` rounded outward, NaN-sanitised."""
    return _sanitize(_down(C - rad), _up(C + rad))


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
        rad = _radius_bound([aAc @ Br, Ar @ _up(aBc + Br)], aAc @ aBc, m)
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


# ---------------------------------------------------------------------------
# Scalar interval arithmetic (elementwise, outward rounded)
# ---------------------------------------------------------------------------

def _imul(a_lo, a_hi, b_lo, b_hi):
    p1 = a_lo * b_lo
    p2 = a_lo * b_hi
    p3 = a_hi * b_lo
    p4 = a_hi * b_hi
    lo = _down(np.minimum(np.minimum(p1, p2), np.minimum(p3, p4)))
    hi = _up(np.maximum(np.maximum(p1, p2), np.maximum(p3, p4)))
    return _sanitize(lo, hi)


def _idiv(a_lo, a_hi, b_lo, b_hi):
    """``a / b``; the caller guarantees ``0 not in b``."""
    q1 = a_lo / b_lo
    q2 = a_lo / b_hi
    q3 = a_hi / b_lo
    q4 = a_hi / b_hi
    lo = _down(np.minimum(np.minimum(q1, q2), np.minimum(q3, q4)))
    hi = _up(np.maximum(np.maximum(q1, q2), np.maximum(q3, q4)))
    return _sanitize(lo, hi)


def _isub(a_lo, a_hi, b_lo, b_hi):
    return _sanitize(_down(a_lo - b_hi), _up(a_hi - b_lo))


def _sum_up(x, axis=-1):
    """Upper bound of the exact sum of non-negative entries along ``axis``
    (sequential, each addition rounded up)."""
    x = np.moveaxis(x, axis, -1)
    acc = x[..., 0].copy()
    for j in range(1, x.shape[-1]):
        acc = _up(acc + x[..., j])
    return acc


# ---------------------------------------------------------------------------
# Approximate inverse / LU of the midpoint (any approximation is fine: the
# rigour of what follows never depends on their accuracy)
# ---------------------------------------------------------------------------

def _approx_inverse(M):
    """Batched approximate inverse; ``good`` is False where ``M`` is not
    finite or has an exactly singular LU (those get the identity)."""
    shape = M.shape
    m = shape[-1]
    M = M.reshape((-1, m, m))
    eye = np.eye(m)
    good = np.all(np.isfinite(M), axis=(-2, -1))
    M = np.where(good[:, None, None], M, eye)
    with np.errstate(all="ignore"):
        try:
            Y = np.linalg.inv(M)
        except np.linalg.LinAlgError:
            d = np.linalg.det(M)      # same getrf as inv: 0 exactly at a zero pivot
            sing = ~(np.isfinite(d) & (d != 0.0))
            good &= ~sing
            M = np.where(sing[:, None, None], eye, M)
            try:
                Y = np.linalg.inv(M)
            except np.linalg.LinAlgError:   # pragma: no cover - defensive
                Y = np.empty_like(M)
                for i in range(M.shape[0]):
                    try:
                        Y[i] = np.linalg.inv(M[i])
                    except np.linalg.LinAlgError:
                        Y[i] = eye
                        good[i] = False
    good &= np.all(np.isfinite(Y), axis=(-2, -1))
    return Y.reshape(shape), good.reshape(shape[:-2])


def _lu_batched(M):
    """Batched LU with partial pivoting of point matrices (..., m, m).

    Returns ``perm`` (row permutation: ``M[perm] ~ L U``), ``sign`` (its
    parity, exactly +-1), unit lower ``L`` and upper ``U``.  Exact zero (or
    non-finite) pivots are left in ``U``; the caller regularises them.
    """
    shape = M.shape
    m = shape[-1]
    A = M.reshape((-1, m, m)).copy()
    n = A.shape[0]
    rows = np.arange(n)
    perm = np.tile(np.arange(m), (n, 1))
    sign = np.ones(n)
    with np.errstate(all="ignore"):
        for k in range(m):
            piv = k + np.argmax(np.abs(A[:, k:, k]), axis=1)
            sign = np.where(piv != k, -sign, sign)
            tmp = A[rows, k].copy()
            A[rows, k] = A[rows, piv]
            A[rows, piv] = tmp
            tp = perm[rows, k].copy()
            perm[rows, k] = perm[rows, piv]
            perm[rows, piv] = tp
            if k == m - 1:
                break
            pk = A[:, k, k]
            pk = np.where((pk == 0.0) | ~np.isfinite(pk), 1.0, pk)
            A[:, k + 1:, k] /= pk[:, None]
            A[:, k + 1:, k + 1:] -= A[:, k + 1:, k:k + 1] @ A[:, k:k + 1, k + 1:]
    eye = np.eye(m)
    L = np.tril(A, -1) + eye
    U = np.triu(A)
    return (perm.reshape(shape[:-1]), sign.reshape(shape[:-2]),
            L.reshape(shape), U.reshape(shape))


def _inv_upper(U):
    """Approximate inverse of batched upper triangular matrices (N, m, m)
    by back substitution, vectorised over the batch (faster than batched
    LAPACK for 6x6).  Zero diagonals give non-finite entries."""
    N, m, _ = U.shape
    X = np.zeros_like(U)
    with np.errstate(all="ignore"):
        for i in range(m - 1, -1, -1):
            xi = 1.0 / U[:, i, i]
            X[:, i, i] = xi
            if i < m - 1:
                X[:, i, i + 1:] = -xi[:, None] * np.einsum(
                    "nk,nkj->nj", U[:, i, i + 1:], X[:, i + 1:, i + 1:])
    return X


# ---------------------------------------------------------------------------
# Verified linear systems
# ---------------------------------------------------------------------------

def solve_interval_system(A_lo, A_hi, b_lo, b_hi, iterations=3):
    """Rigorous enclosure of the solution set of interval linear systems.

    Parameters: ``A_lo, A_hi`` of shape (..., m, m), ``b_lo, b_hi`` of shape
    (..., m).  Returns ``(x_lo, x_hi, ok)`` with ``x`` of shape (..., m) and
    ``ok`` of shape (...).

    Guarantee: where ``ok`` is True, every ``A`` in ``[A]`` is nonsingular and
    for every ``A in [A]``, ``b in [b]`` the exact solution of ``A x = b`` lies
    in ``[x_lo, x_hi]``.  Where ``ok`` is False nothing is claimed and the
    enclosure is ``(-inf, +inf)``.

    Method (Krawczyk / Rump ``verifylss`` with an a-priori start): ``Y ~
    inv(mid A)`` (batched LAPACK; an exactly singular or non-finite midpoint
    gives ``ok = False``), ``x~ = Y mid b`` plus one step of floating-point
    iterative refinement.  With rigorous enclosures ``[G] ⊇ I - Y[A]`` and
    ``[r] ⊇ Y([b] - [A] x~)``, every error ``e = x - x~`` satisfies
    ``e = Y(b - A x~) + (I - Y A) e ∈ [r] + [G] e``.  If
    ``g = ‖mag [G]‖∞ < 1`` (an upper bound), ``Y A`` and hence every ``A`` is
    nonsingular and ``‖e‖∞ <= ‖mag [r]‖∞ / (1 - g)``; starting from that box,
    ``iterations`` Krawczyk steps ``e <- ([r] + [G] e) ∩ e`` tighten it
    (each step keeps every true ``e``).  For thin boxes the width is the
    first-order width of the hull, ``|Y| (rad b + rad A |x~|)``, plus rounding.
    """
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    b_lo, b_hi = _as_pair(b_lo, b_hi)
    batch = np.broadcast_shapes(A_lo.shape[:-2], b_lo.shape[:-1])
    m = A_lo.shape[-1]
    solver = PreconditionedSystem(np.broadcast_to(A_lo, batch + (m, m)),
                                  np.broadcast_to(A_hi, batch + (m, m)))
    return solver.solve(b_lo, b_hi, iterations=iterations)


class PreconditionedSystem:
    """Interval matrices ``[A]`` (…, m, m) with a preconditioner ``Y ≈ inv(mid A)``,
    for several right-hand sides and for nearby matrices.

    ``solve(b_lo, b_hi)`` is :func:`solve_interval_system` for ``[A]``;
    ``solve(b_lo, b_hi, A_lo=…, A_hi=…)`` solves with an enclosure ``[A']`` of
    matrices that also lie in ``[A]`` (e.g. the exact matrix at the centre of a
    box, which both the box's and the centre's enclosures contain), with the
    same ``Y`` and ``[G] ⊇ I − Y[A]``: Krawczyk's bound holds for any ``G`` that
    contains ``I − YA*`` for the matrix ``A*`` of interest, and its width is set
    by the residual ``Y([b] − [A']x̃)``, tiny for a thin ``[A']``.  The caller
    guarantees that every matrix of interest lies in both.
    """

    def __init__(self, A_lo, A_hi):
        self.A_lo, self.A_hi = A_lo, A_hi
        self.batch, self.m = A_lo.shape[:-2], A_lo.shape[-1]
        with np.errstate(all="ignore"):
            self.Ac, _ = _mid_rad(A_lo, A_hi)
            self.Y, self.good = _approx_inverse(self.Ac)
        self._G = None

    def _contraction(self, A_lo, A_hi):
        """``[G] ⊇ I − Y[A]`` and ``‖[G]‖∞`` rounded up."""
        YA_lo, YA_hi = matmul_point_interval(self.Y, A_lo, A_hi)
        eye = np.eye(self.m)
        G_lo = _down(eye - YA_hi)
        G_hi = _up(eye - YA_lo)
        magG = np.maximum(np.abs(G_lo), np.abs(G_hi))
        g = np.max(_sum_up(magG, axis=-1), axis=-1)
        return G_lo, G_hi, g

    def solve(self, b_lo, b_hi, iterations=3, A_lo=None, A_hi=None):
        own = A_lo is None
        if own:
            A_lo, A_hi, Ac = self.A_lo, self.A_hi, self.Ac
        batch, m, Y = self.batch, self.m, self.Y
        b_lo = np.broadcast_to(b_lo, batch + (m,))
        b_hi = np.broadcast_to(b_hi, batch + (m,))
        with np.errstate(all="ignore"):
            if not own:
                Ac, _ = _mid_rad(A_lo, A_hi)
            bc, _ = _mid_rad(b_lo, b_hi)
            good = self.good & np.all(np.isfinite(bc), axis=-1)
            bcs = np.where(np.isfinite(bc), bc, 0.0)
            xt = (Y @ bcs[..., None])[..., 0]
            xt = xt + (Y @ (bcs - (Ac @ xt[..., None])[..., 0])[..., None])[..., 0]
            bad_x = ~np.all(np.isfinite(xt), axis=-1)
            good &= ~bad_x
            xt = np.where(bad_x[..., None], 0.0, xt)

            if self._G is None:
                self._G = self._contraction(self.A_lo, self.A_hi)
            G_lo, G_hi, g = self._G
            # [r] = Y ([b] - [A] x~)
            Ax_lo, Ax_hi = matvec_interval_point(A_lo, A_hi, xt)
            d_lo, d_hi = _isub(b_lo, b_hi, Ax_lo, Ax_hi)
            r_lo, r_hi = matvec_point_interval(Y, d_lo, d_hi)

            magr = np.maximum(np.abs(r_lo), np.abs(r_hi))
            rn = np.max(magr, axis=-1)
            ok = good & (g < 1.0) & np.isfinite(rn)
            delta = _up(rn / _down(1.0 - g))
            ok &= np.isfinite(delta)
            delta = np.where(ok, delta, 0.0)

            e_hi = np.broadcast_to(delta[..., None], batch + (m,)).copy()
            e_lo = -e_hi
            for _ in range(iterations):
                Ge_lo, Ge_hi = matvec_interval_interval(G_lo, G_hi, e_lo, e_hi)
                e_lo = np.maximum(e_lo, _down(r_lo + Ge_lo))
                e_hi = np.minimum(e_hi, _up(r_hi + Ge_hi))

            x_lo = _down(xt + e_lo)
            x_hi = _up(xt + e_hi)
        ok &= np.all(np.isfinite(x_lo) & np.isfinite(x_hi) & (x_lo <= x_hi), axis=-1)
        x_lo = np.where(ok[..., None], x_lo, -_INF)
        x_hi = np.where(ok[..., None], x_hi, _INF)
        return x_lo, x_hi, ok


# ---------------------------------------------------------------------------
# Determinants
# ---------------------------------------------------------------------------

def hadamard_bound(A_lo, A_hi):
    """Rigorous upper bound of ``|det A|`` over the interval matrix:
    Hadamard's inequality ``|det A| <= prod_i ‖A_i‖_2``, applied to the rows
    and to the columns (``det A = det A^T``), the smaller of the two; the norms
    are those of the magnitudes, every operation rounded up."""
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    mag = np.maximum(np.abs(A_lo), np.abs(A_hi))
    with np.errstate(all="ignore"):
        sq = _up(mag * mag)
        best = None
        for axis in (-1, -2):
            rn = _up(np.sqrt(_sum_up(sq, axis=axis)))
            h = rn[..., 0]
            for i in range(1, rn.shape[-1]):
                h = _up(h * rn[..., i])
            best = h if best is None else np.minimum(best, h)
    return np.where(np.isnan(best), _INF, best)


def _ige_det(lo, hi, pivot):
    """Interval Gaussian elimination determinant, batched over (N, m, m).

    ``pivot``: partial pivoting by the largest midpoint magnitude (row swaps
    flip the sign exactly).  Each elementary operation is outward rounded, so
    for every ``A`` in the box the exact elimination of ``A`` with the same
    pivot order stays inside the intervals: after ``k`` steps, ``det A`` is
    (sign) ``p_1 ... p_k det S_k`` with each pivot ``p_j`` and every entry of
    the Schur complement ``S_k`` inside their intervals.  When the next pivot
    (a divisor) contains 0, elimination stops for that matrix and
    ``det S_k`` is bounded by Hadamard's inequality on ``[S_k]``; the last
    pivot is only multiplied, so it may contain 0.  This is how boxes around
    singular matrices get a small enclosure around 0 instead of a failure.

    Returns ``(dlo, dhi, early)``: ``early`` marks the matrices that stopped
    before the last step (still rigorous, usually wider).
    """
    lo = lo.copy()
    hi = hi.copy()
    N, m, _ = lo.shape
    rows = np.arange(N)
    dlo = np.ones(N)
    dhi = np.ones(N)
    sign = np.ones(N)
    active = np.ones(N, dtype=bool)
    with np.errstate(all="ignore"):
        for k in range(m):
            if pivot and k < m - 1:
                midk = np.abs(0.5 * lo[:, k:, k] + 0.5 * hi[:, k:, k])
                piv = k + np.argmax(np.where(np.isnan(midk), -1.0, midk), axis=1)
                piv = np.where(active, piv, k)
                sign = np.where(piv != k, -sign, sign)
                for arr in (lo, hi):
                    tmp = arr[rows, k].copy()
                    arr[rows, k] = arr[rows, piv]
                    arr[rows, piv] = tmp
            p_lo = lo[:, k, k]
            p_hi = hi[:, k, k]
            if k == m - 1:
                t_lo, t_hi = _imul(dlo, dhi, p_lo, p_hi)
                dlo = np.where(active, t_lo, dlo)
                dhi = np.where(active, t_hi, dhi)
                break
            nz = (p_lo > 0.0) | (p_hi < 0.0)
            stop = active & ~nz
            if np.any(stop):
                idx = np.nonzero(stop)[0]
                h = hadamard_bound(lo[idx, k:, k:], hi[idx, k:, k:])
                s_lo, s_hi = _imul(dlo[idx], dhi[idx], -h, h)
                dlo[idx] = s_lo
                dhi[idx] = s_hi
                active &= nz
            t_lo, t_hi = _imul(dlo, dhi, p_lo, p_hi)
            dlo = np.where(active, t_lo, dlo)
            dhi = np.where(active, t_hi, dhi)
            p_lo = np.where(active, p_lo, 1.0)
            p_hi = np.where(active, p_hi, 1.0)
            l_lo, l_hi = _idiv(lo[:, k + 1:, k], hi[:, k + 1:, k],
                               p_lo[:, None], p_hi[:, None])
            q_lo, q_hi = _imul(l_lo[:, :, None], l_hi[:, :, None],
                               lo[:, None, k, k + 1:], hi[:, None, k, k + 1:])
            s_lo, s_hi = _isub(lo[:, k + 1:, k + 1:], hi[:, k + 1:, k + 1:], q_lo, q_hi)
            lo[:, k + 1:, k + 1:] = s_lo
            hi[:, k + 1:, k + 1:] = s_hi
    neg = sign < 0
    dlo, dhi = np.where(neg, -dhi, dlo), np.where(neg, -dlo, dhi)
    dlo, dhi = _sanitize(dlo, dhi)
    return dlo, dhi, ~active


def det_enclosure(A_lo, A_hi):
    """Rigorous enclosure ``(lo, hi)`` of ``{det A : A in [A_lo, A_hi]}``,
    batched over (..., m, m).

    Guarantee: ``lo <= det A <= hi`` for every real ``A`` in the box; a sign is
    claimed (``lo > 0`` or ``hi < 0``) only when proved.  The result is always
    also inside the Hadamard bound ``[-H, H]``.

    Method (Rump's LU-preconditioned determinant, extended to interval
    matrices): with the LU factorisation with partial pivoting of the
    midpoint, ``P Ac ~ L U``, take the point matrices ``XL`` = approximate
    inverse of ``L`` forced to be *exactly* unit lower triangular and ``XU`` =
    approximate inverse of ``U`` forced to be *exactly* upper triangular (an
    exactly zero pivot of ``U`` is replaced by a small non-zero one — any
    triangular ``XU`` keeps the identity below true).  Then exactly
    ``det B = sign(P) det A prod(diag XU)`` for ``B = XL (P A) XU``, so
    ``det A = sign(P) det B / prod(diag XU)``.  ``[B]`` is enclosed with the
    rigorous midpoint-radius products; it is close to the identity, so interval
    Gaussian elimination without pivoting on ``[B]`` gives an enclosure of
    ``det B`` of width ``O(rad)`` (no exponential blow-up), and
    ``prod(diag XU)`` is a product of 6 floats enclosed with outward rounding.
    For a thin box around a regular matrix the relative width is a few
    ``cond * u`` plus the first-order effect of the radius, and it shrinks
    linearly with the box.  When a pivot used as a divisor contains 0 (wide
    boxes, singular midpoints), the elimination stops and the determinant of
    the remaining Schur complement is bounded by Hadamard's inequality (see
    ``_ige_det``); for those matrices interval Gaussian elimination with
    midpoint partial pivoting on ``[A]`` itself is also run and the two
    enclosures intersected.  Why not ``det(Y A)/det(Y)`` with
    a full inverse ``Y``: ``det Y`` would need its own verified determinant;
    with triangular preconditioners the determinant of the preconditioner is
    exact (``1``) or a plain product.
    """
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    shape = A_lo.shape
    m = shape[-1]
    A_lo = A_lo.reshape((-1, m, m))
    A_hi = A_hi.reshape((-1, m, m))
    N = A_lo.shape[0]
    eye = np.eye(m)
    rows = np.arange(N)

    with np.errstate(all="ignore"):
        Ac, _ = _mid_rad(A_lo, A_hi)
        finite = np.all(np.isfinite(Ac), axis=(-2, -1))
        Ac = np.where(finite[:, None, None], Ac, eye)
        perm, sign, L, U = _lu_batched(Ac)
        # regularise exactly-zero / tiny / non-finite pivots of U
        d = np.diagonal(U, axis1=-2, axis2=-1)
        scale = np.max(np.abs(np.where(np.isfinite(U), U, 0.0)), axis=(-2, -1))
        scale = np.where(scale > 0.0, scale, 1.0)
        small = ~(np.abs(d) > scale[:, None] * 2.0 ** -40) | ~np.isfinite(d)
        d_new = np.where(small, np.where(d < 0, -1.0, 1.0) * scale[:, None] * 2.0 ** -40, d)
        U = np.triu(np.where(np.isfinite(U), U, 0.0), 1) + d_new[:, :, None] * eye
        XL = np.swapaxes(_inv_upper(np.swapaxes(L, -1, -2)), -1, -2)
        XL = np.tril(XL, -1) + eye                 # exactly unit lower: det = 1
        XU = np.triu(_inv_upper(U))                # exactly upper triangular
        dg = np.diagonal(XU, axis1=-2, axis2=-1)
        xu_ok = np.all(np.isfinite(XU), axis=(-2, -1)) & np.all(dg != 0.0, axis=-1)
        XL = np.where(xu_ok[:, None, None], XL, eye)
        XU = np.where(xu_ok[:, None, None], XU, eye)
        dg = np.where(xu_ok[:, None], dg, 1.0)

        PA_lo = A_lo[rows[:, None], perm]
        PA_hi = A_hi[rows[:, None], perm]
        T_lo, T_hi = matmul_point_interval(XL, PA_lo, PA_hi)
        B_lo, B_hi = matmul_interval_point(T_lo, T_hi, XU)
        dB_lo, dB_hi, early = _ige_det(B_lo, B_hi, pivot=False)
        # prod(diag XU), enclosed
        p_lo = dg[:, 0].copy()
        p_hi = dg[:, 0].copy()
        for i in range(1, m):
            p_lo, p_hi = _imul(p_lo, p_hi, dg[:, i], dg[:, i])
        ok = xu_ok & ((p_lo > 0.0) | (p_hi < 0.0))
        p_lo = np.where(ok, p_lo, 1.0)
        p_hi = np.where(ok, p_hi, 1.0)
        q_lo, q_hi = _idiv(dB_lo, dB_hi, p_lo, p_hi)
        neg = sign < 0
        det_lo = np.where(neg, -q_hi, q_lo)
        det_hi = np.where(neg, -q_lo, q_hi)
        det_lo = np.where(ok, det_lo, -_INF)
        det_hi = np.where(ok, det_hi, _INF)

        # where the preconditioned elimination stopped early (wide boxes),
        # also run direct interval elimination with pivoting and intersect
        # (both are rigorous, so is their intersection)
        redo = np.nonzero(early | ~ok)[0]
        if redo.size:
            f_lo, f_hi, _ = _ige_det(A_lo[redo], A_hi[redo], pivot=True)
            det_lo[redo] = np.maximum(det_lo[redo], f_lo)
            det_hi[redo] = np.minimum(det_hi[redo], f_hi)

        H = hadamard_bound(A_lo, A_hi)
        det_lo = np.maximum(det_lo, -H)
        det_hi = np.minimum(det_hi, H)
    return det_lo.reshape(shape[:-2]), det_hi.reshape(shape[:-2])
