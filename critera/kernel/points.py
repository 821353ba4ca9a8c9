"""The point kinematics' leg vectors through the compiled kernel (``point_legs.h``):
:func:`legs` (``R·b_i`` and ``C + R·b_i − A_i``), :func:`lengths` (ρ) and :func:`m_rows`
(the rows of M) give the floats of the numpy code of
:class:`critera.kinematics.point.PointContext`, bit for bit, or None where the compiled
path is off, the build has no such function, the operands are not laid out as that code's
numpy calls need for the same floats, or (for :func:`legs`) this numpy's ``einsum`` sums
otherwise than the kernel (checked once, on operands with special values): the numpy code
then runs.
"""

from __future__ import annotations

import numpy as np

from .buffers import function as _fn
from .draws import Draws

_F64 = np.float64
_agrees = None  # whether the kernel's R·b_i is numpy's einsum here (checked once)


def _plain(a, shape_tail) -> bool:
    """True for a C-contiguous float64 array of shape (n, *shape_tail)."""
    return (isinstance(a, np.ndarray) and a.dtype == _F64 and a.flags.c_contiguous
            and a.ndim == 1 + len(shape_tail) and a.shape[1:] == shape_tail)


def einsum_reference(R, b):
    """``R·b_i`` as :class:`~critera.kinematics.point.PointContext` computes it in numpy."""
    return np.einsum("njk,ik->nij", R, b)


def _check(fn) -> bool:
    """Whether ``fn`` gives numpy's einsum of R·b_i (and (C + R·b_i) − A_i) here, on random
    operands with zeros of both signs, infinities and NaNs among them."""
    rng = Draws(20261225)
    R = rng.standard_normal((64, 3, 3)) * 10.0 ** rng.integers(-3, 4, (64, 3, 3))
    b = rng.standard_normal((6, 3))
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308])
    R.reshape(-1)[::7] = special[np.arange(R.size)[::7] % special.size]
    b[1] = [-0.0, 0.0, -0.0]
    b[2, 0] = np.inf
    C = rng.standard_normal((64, 3))
    A = rng.standard_normal((6, 3))
    CB, AB = np.empty((64, 6, 3)), np.empty((64, 6, 3))
    fn(64, R, C, b, A, CB, AB)
    ref = einsum_reference(R, b)
    ref_ab = C[:, None, :] + ref - A[None, :, :]
    return all(np.array_equal(x, y, equal_nan=True)
               and np.array_equal(np.signbit(x), np.signbit(y)) for x, y in
               ((CB, ref), (AB, ref_ab)))


def legs(R, C, platform, base):
    """``(CB, AB)`` (n, 6, 3): ``R·b_i`` (numpy's ``einsum("njk,ik->nij", R, b)``) and
    ``C[:, None] + CB − A[None]``, the same floats, for ``R`` (n, 3, 3), ``C`` (n, 3) and
    ``platform``, ``base`` (6, 3); or None."""
    global _agrees
    fn = _fn("point_legs")
    if fn is None or not (_plain(R, (3, 3)) and _plain(C, (3,)) and R.shape[0] == C.shape[0]
                          and _plain(platform, (3,)) and platform.shape[0] == 6
                          and np.shape(base) == (6, 3)):
        return None
    if _agrees is None:
        _agrees = _check(fn)
    if not _agrees:
        return None
    n = R.shape[0]
    CB, AB = np.empty((n, 6, 3)), np.empty((n, 6, 3))
    fn(n, R, C, platform, np.ascontiguousarray(base, dtype=_F64), CB, AB)
    return CB, AB


def lengths(AB):
    """ρ (n, 6): ``np.linalg.norm(AB, axis=-1)`` for ``AB`` (n, 6, 3), the same floats; or
    None."""
    fn = _fn("point_rho")
    if fn is None or not _plain(AB, (6, 3)):
        return None
    out = np.empty(AB.shape[:2])
    fn(AB.shape[0], AB, out)
    return out


def m_rows(CB, AB):
    """M (n, 6, 6): ``np.concatenate([AB, np.cross(CB, AB)], axis=-1)`` for ``CB``, ``AB``
    (n, 6, 3), the same floats; or None."""
    fn = _fn("point_m")
    if fn is None or not (_plain(CB, (6, 3)) and _plain(AB, (6, 3))
                          and CB.shape[0] == AB.shape[0]):
        return None
    out = np.empty(AB.shape[:2] + (6,))
    fn(AB.shape[0], CB, AB, out)
    return out
