"""Rigorous enclosures of the determinants of batched interval matrices.

This module holds :func:`hadamard_bound` (an upper bound of ``|det A|``),
:func:`det_enclosure` (Rump's LU-preconditioned determinant, extended to interval
matrices) and ``_ige_det`` (interval Gaussian elimination), with their private
helpers: the outward-rounded scalar interval operations ``_imul``, ``_idiv``,
``_isub`` and the approximate LU and triangular inverses of the midpoint
(``_lu_batched``, ``_inv_upper``; any approximation is fine there), and ``_tail``, the
interval part of :func:`det_enclosure` after its preconditioners and products.  Where the
compiled kernel is in use it runs :func:`det_enclosure` in one pass, or its preconditioners
and ``_tail`` (the hooks ``compiled_enclosure``, ``compiled_preconditioners``,
``compiled_tail``; :mod:`critera.kernel.det`): the same floats, this code the reference.

Inputs and outputs are pairs of numpy arrays ``(lo, hi)`` (no interval class),
with arbitrary leading batch dimensions, vectorised over the batch.

Guarantee (*rigorous*, as in :mod:`.matrix_products`): for every real matrix whose
entries lie in the input intervals, its exact determinant lies in the returned
interval, whatever the rounding of the floating-point computation.  No switching
of the rounding mode is needed: every bound is computed in round-to-nearest and
pushed at least one ulp outward (``_rup`` / ``_rdown`` from
:mod:`critera.intervals.rounding`), and the products go through the rigorous
midpoint-radius products of :mod:`.matrix_products`.  NaN never leaks out: an
entry that comes out NaN is replaced by the whole real line ``[-inf, inf]``.
"""

from __future__ import annotations

import numpy as np

from .fpstate import quiet
from .matrix_products import (
    _as_pair,
    _mid_rad,
    _sanitize,
    matmul_interval_point,
    matmul_point_interval,
)
from .rounding import nudge_down_normal as _rdown
from .rounding import nudge_up_normal as _rup
from .rounding import sum_up

__all__ = [
    "det_enclosure",
    "hadamard_bound",
]

_INF = np.inf


# ---------------------------------------------------------------------------
# Scalar interval arithmetic (elementwise, outward rounded)
# ---------------------------------------------------------------------------

#: The compiled :func:`_imul`: ``f(a_lo, a_hi, b_lo, b_hi)`` returns its ``(lo, hi)`` bit for
#: bit, or None for operands it does not take.  None here (critera.intervals depends on
#: numpy only); the compiled kernel installs itself (:func:`critera.kernel.hooks.install`)
#: and then follows ``CRITERA_KERNEL`` at each call.
compiled_imul = None


def _imul(a_lo, a_hi, b_lo, b_hi):
    if compiled_imul is not None:
        out = compiled_imul(a_lo, a_hi, b_lo, b_hi)
        if out is not None:
            return out
    p1 = a_lo * b_lo
    p2 = a_lo * b_hi
    p3 = a_hi * b_lo
    p4 = a_hi * b_hi
    lo = _rdown(np.minimum(np.minimum(p1, p2), np.minimum(p3, p4)))
    hi = _rup(np.maximum(np.maximum(p1, p2), np.maximum(p3, p4)))
    return _sanitize(lo, hi)


def _idiv(a_lo, a_hi, b_lo, b_hi):
    """``a / b``; the caller guarantees ``0 not in b``."""
    q1 = a_lo / b_lo
    q2 = a_lo / b_hi
    q3 = a_hi / b_lo
    q4 = a_hi / b_hi
    lo = _rdown(np.minimum(np.minimum(q1, q2), np.minimum(q3, q4)))
    hi = _rup(np.maximum(np.maximum(q1, q2), np.maximum(q3, q4)))
    return _sanitize(lo, hi)


def _isub(a_lo, a_hi, b_lo, b_hi):
    return _sanitize(_rdown(a_lo - b_hi), _rup(a_hi - b_lo))


# ---------------------------------------------------------------------------
# Approximate LU of the midpoint (any approximation is fine: the rigour of
# what follows never depends on its accuracy)
# ---------------------------------------------------------------------------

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
    with quiet():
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
    with quiet():
        for i in range(m - 1, -1, -1):
            xi = 1.0 / U[:, i, i]
            X[:, i, i] = xi
            if i < m - 1:
                X[:, i, i + 1:] = -xi[:, None] * np.einsum(
                    "nk,nkj->nj", U[:, i, i + 1:], X[:, i + 1:, i + 1:])
    return X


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
    with quiet():
        sq = _rup(mag * mag)
        best = None
        for axis in (-1, -2):
            rn = _rup(np.sqrt(sum_up(sq, axis=axis)))
            h = rn[..., 0]
            for i in range(1, rn.shape[-1]):
                h = _rup(h * rn[..., i])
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
    with quiet():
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


#: The compiled :func:`det_enclosure` of (N, m, m) boxes, all of it in one pass:
#: ``f(A_lo, A_hi)`` returns its ``(lo, hi)`` bit for bit, or None.  None here; the compiled
#: kernel installs itself (:func:`critera.kernel.det.enclosure`).
compiled_enclosure = None

#: The compiled preconditioners of :func:`det_enclosure`: ``f(A_lo, A_hi)`` returns
#: ``(A_lo[perm], A_hi[perm], sign, XL, XU, dg, xu_ok)`` with the values of
#: :func:`_triangular_preconditioners`, or None.  None here; the compiled kernel installs
#: itself (:func:`critera.kernel.det.preconditioners`).
compiled_preconditioners = None


def _triangular_preconditioners(A_lo, A_hi):
    """The point preconditioners of :func:`det_enclosure` for (N, m, m) boxes:
    ``(perm, sign, XL, XU, dg, xu_ok)`` with ``P Ac ~ L U`` (``perm``, its parity
    ``sign``), ``XL`` exactly unit lower triangular, ``XU`` exactly upper
    triangular with diagonal ``dg``; where ``xu_ok`` is False (a non-finite or
    zero diagonal) both are the identity and ``dg`` is 1.  Approximations only;
    :func:`det_enclosure` calls it with all floating-point errors ignored."""
    m = A_lo.shape[-1]
    eye = np.eye(m)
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
    return perm, sign, XL, XU, dg, xu_ok


#: The compiled :func:`_tail`: ``f(B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok)`` returns its
#: ``(lo, hi)`` bit for bit, or None for operands it does not take.  None here; the
#: compiled kernel installs itself (:func:`critera.kernel.hooks.install`,
#: :func:`critera.kernel.det.enclosure_tail`) and then follows ``CRITERA_KERNEL`` at each call.
compiled_tail = None


def _tail(B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok):
    """The interval part of :func:`det_enclosure` for (N, m, m) boxes ``[A]``, after its
    preconditioners (``sign``, ``dg``, ``xu_ok``) and its products (``[B]`` encloses
    ``XL (P A) XU``): ``(lo, hi)`` (N,) enclosing ``det A`` for every ``A`` in the box
    (the argument of :func:`det_enclosure`); run by the compiled kernel where it is in use
    (the same floats), by numpy otherwise."""
    if compiled_tail is not None:
        out = compiled_tail(B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok)
        if out is not None:
            return out
    m = A_lo.shape[-1]
    with quiet():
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
    return det_lo, det_hi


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
    rows = np.arange(N)
    out = None if compiled_enclosure is None else compiled_enclosure(A_lo, A_hi)
    if out is not None:
        return out[0].reshape(shape[:-2]), out[1].reshape(shape[:-2])

    with quiet():
        pre = None if compiled_preconditioners is None else compiled_preconditioners(A_lo, A_hi)
        if pre is None:
            perm, sign, XL, XU, dg, xu_ok = _triangular_preconditioners(A_lo, A_hi)
            PA_lo = A_lo[rows[:, None], perm]
            PA_hi = A_hi[rows[:, None], perm]
        else:
            PA_lo, PA_hi, sign, XL, XU, dg, xu_ok = pre
        T_lo, T_hi = matmul_point_interval(XL, PA_lo, PA_hi)
        B_lo, B_hi = matmul_interval_point(T_lo, T_hi, XU)
        det_lo, det_hi = _tail(B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok)
    return det_lo.reshape(shape[:-2]), det_hi.reshape(shape[:-2])
