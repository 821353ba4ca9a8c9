"""Approximate inverses of batched point matrices: the preconditioners ``Y ≈ inv(mid A)``
of :mod:`.linear_system`.

``_approx_inverse`` (LAPACK, with the identity for matrices that are not finite or
have an exactly singular LU), ``_lapack_inv`` (LAPACK, falling back to
``_approx_inverse``) and ``_inv_gj_t`` (batched Gauss-Jordan on batch-last arrays).
With them the floating-point helpers of :class:`.linear_system.PreconditionedSystem`:
``_m0`` / ``_m0_t`` (``M0 = fl(|fl(I - fl(Y Ac))| + GTOL)``, which the system's lemma
makes a bound of ``|I - Y Ac|``), ``_mv`` / ``_mv2`` (batch-last matrix-vector products,
any summation order) and ``_gamma_float`` (a float ``>= gamma_k``).

Rounding guarantee: none is needed.  These are approximations in plain
round-to-nearest floating point; any approximation is fine: the rigour of what
uses them never depends on their accuracy (a poor ``Y`` only gives a wider
enclosure or ``ok = False`` in :class:`critera.intervals.linear_system.PreconditionedSystem`).
"""

from __future__ import annotations

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.rounding import gamma


def _approx_inverse(M):
    """Batched approximate inverse; ``good`` is False where ``M`` is not
    finite or has an exactly singular LU (those get the identity)."""
    shape = M.shape
    m = shape[-1]
    M = M.reshape((-1, m, m))
    eye = np.eye(m)
    good = np.all(np.isfinite(M), axis=(-2, -1))
    M = np.where(good[:, None, None], M, eye)
    with quiet():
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



def _inv_gj_t(At):
    """Approximate inverses of batch-last matrices (m, m, N) by in-place
    Gauss-Jordan elimination; the pivot row of each step is shared by the
    whole batch (the row whose worst ratio to the best available pivot is
    largest), so that every row exchange is a plain slice.  Only an
    approximation: the caller checks it (and nothing rigorous depends on it)."""
    m = At.shape[0]
    M = At.copy()
    tmp = np.empty_like(M)
    swaps = []
    for k in range(m):
        if k < m - 1:
            a = np.abs(M[k:, k])
            a /= a.max(axis=0)
            p = k + int(np.argmax(a.min(axis=1)))
            if p != k:
                row = M[k].copy()
                M[k] = M[p]
                M[p] = row
            swaps.append(p)
        ip = 1.0 / M[k, k]
        r = M[k] * ip
        r[k] = ip
        f = M[:, k].copy()
        np.multiply(f[:, None, :], r[None, :, :], out=tmp)
        M -= tmp
        np.multiply(f, -ip, out=M[:, k])
        M[k] = r
    for k in range(m - 2, -1, -1):         # undo the row exchanges on columns
        p = swaps[k]
        if p != k:
            col = M[:, k].copy()
            M[:, k] = M[:, p]
            M[:, p] = col
    return M


def _lapack_inv(Ac1):
    """``(Y, good)``: LAPACK inverse, ``good`` None unless a midpoint was
    exactly singular (then per matrix, see ``_approx_inverse``)."""
    try:
        return np.linalg.inv(Ac1), None
    except np.linalg.LinAlgError:
        return _approx_inverse(Ac1)


# ---------------------------------------------------------------------------
# Batch-last products and the bound M0 of |I - Y Ac| (used by linear_system)
# ---------------------------------------------------------------------------

_GTOL = 2.0 ** -600   # linear_system's ATOL in the dimensionless bound M0 of |I - YA|


_GAMMAS = {}


def _gamma_float(k):
    """A float ``>= gamma_k`` (cached)."""
    g = _GAMMAS.get(k)
    if g is None:
        g = _GAMMAS[k] = gamma(k)[0]
    return g


def _mv(M, x, out=None):
    """``M x`` for batch-last ``M`` (m, p, N) and contiguous ``x`` (p, N),
    in floating point (any summation order)."""
    return np.einsum("ijn,jn->in", M, x, out=out)


def _mv2(M, x, out=None):
    """Two products at once: ``M[k] x[k]`` for (2, m, p, N) and (2, p, N)."""
    return np.einsum("kijn,kjn->kin", M, x, out=out)


def _m0(Y1, Ac1):
    """Batch-first ``M0 = fl(|fl(I - fl(Y Ac))| + GTOL)`` (see the class)."""
    m = Ac1.shape[-1]
    C = np.matmul(Y1, Ac1)
    np.negative(C, out=C)
    C.reshape((-1, m * m))[:, ::m + 1] += 1.0
    np.abs(C, out=C)
    C += _GTOL
    return C


def _m0_t(Y, Ac, out):
    """:func:`_m0` for batch-last ``Y, Ac`` (m, m, N), into ``out``."""
    m = Ac.shape[0]
    C = np.einsum("ijn,jkn->ikn", Y, Ac, out=out)
    np.negative(C, out=C)
    C.reshape((m * m, -1))[::m + 1] += 1.0
    np.abs(C, out=C)
    C += _GTOL
    return C
