"""Approximate inverses of batched point matrices: the preconditioners ``Y ≈ inv(mid A)``
of :mod:`.linear_system`.

``_approx_inverse`` (LAPACK, with the identity for matrices that are not finite or
have an exactly singular LU), ``_lapack_inv`` (LAPACK, falling back to
``_approx_inverse``) and ``_inv_gj_t`` (batched Gauss-Jordan on batch-last arrays).

Rounding guarantee: none is needed.  These are approximations in plain
round-to-nearest floating point; any approximation is fine: the rigour of what
uses them never depends on their accuracy (a poor ``Y`` only gives a wider
enclosure or ``ok = False`` in :class:`critera.intervals.linear_system.PreconditionedSystem`).
"""

from __future__ import annotations

import numpy as np

from critera.intervals.fpstate import quiet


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

