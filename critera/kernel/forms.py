"""The prepared forms over φ-boxes through the compiled kernel (numpy arrays in and out).

:func:`forms_over_rows` is :meth:`critera.intervals.trigforms.IndexedForms.over` on the
compiled path (each box's row of the shared forms read in place, no copy of the rows).
:func:`forms_over` is :meth:`critera.intervals.trigforms.PreparedForms.over` on the
compiled path, for the layouts the hot pass uses: forms of shape ``(..., F)`` with one row
shared by every box or one row per box, and φ with one interval per box (broadcast over the
forms) or one per box and form (the harmonics of det M).  Other layouts return None and
the numpy path runs.  Guarantee: every returned interval contains the form's value at every
φ of the box, for every coefficient in the prepared enclosures (the argument of
``rounding.h`` and of :mod:`critera.intervals.cosrange`).
"""

from __future__ import annotations

import numpy as np

from . import kernel
from .buffers import c_float64 as _c


def forms_over(prep, phi_lo, phi_hi):
    """``(lo, hi)`` as ``prep.over(phi_lo, phi_hi)`` from the kernel, or None (the compiled
    path is off, or the arrays' layout is not one the kernel takes)."""
    k = kernel()
    if k is None:
        return None
    phi_lo, phi_hi = np.asarray(phi_lo), np.asarray(phi_hi)
    parts = [np.asarray(getattr(prep, a)) for a in ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi")]
    fshape = parts[0].shape
    if phi_lo.shape != phi_hi.shape or any(p.shape != fshape for p in parts):
        return None
    try:
        shape = np.broadcast_shapes(fshape, phi_lo.shape)
    except ValueError:
        return None
    nd = len(shape)
    fpad = (1,) * (nd - len(fshape)) + fshape
    ppad = (1,) * (nd - phi_lo.ndim) + phi_lo.shape
    if nd == 0 or 0 in shape:
        return None
    if ppad == shape:  # one φ per box and form: the forms are shared by leading axes
        j = _lead_ones(fpad)
        if fpad[j:] != shape[j:]:
            return None
    else:  # one φ per leading index, the trailing axes of size 1
        j = nd - _lead_ones(ppad[::-1])
        if ppad[:j] != shape[:j] or fpad[j:] != shape[j:] or not (
                fpad[:j] == shape[:j] or all(d == 1 for d in fpad[:j])):
            return None
    F = _prod(shape[j:])
    n = _prod(shape) // F
    lo = np.empty(shape)
    hi = np.empty(shape)
    k.forms_over(n, F, *(_c(p) for p in parts), _c(phi_lo), _c(phi_hi), lo, hi)
    return lo, hi


def forms_over_rows(base, rows, phi_lo, phi_hi):
    """``(lo, hi)`` as ``base.take_copy(rows).over(phi_lo, phi_hi)`` from the kernel, the same
    floats, reading each box's row of ``base`` in place (``rows``: integers in
    ``[0, len(base))``, one per box); None where the compiled path is off, the build has no
    such function, or the layout is not one box per row of ``rows`` with φ one interval per
    box (broadcast over the forms) or one per box and form."""
    k = kernel()
    fn = None if k is None else getattr(k, "forms_over_rows", None)
    if fn is None:
        return None
    rows = np.asarray(rows)
    phi_lo, phi_hi = np.asarray(phi_lo), np.asarray(phi_hi)
    parts = [np.asarray(getattr(base, a)) for a in ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi")]
    bshape = parts[0].shape
    if (rows.ndim != 1 or rows.dtype.kind not in "iu" or len(bshape) == 0
            or any(p.shape != bshape for p in parts) or phi_lo.shape != phi_hi.shape):
        return None
    shape = rows.shape + bshape[1:]
    if 0 in shape or phi_lo.ndim > len(shape):
        return None
    ppad = (1,) * (len(shape) - phi_lo.ndim) + phi_lo.shape
    if ppad != shape and not (ppad[0] == shape[0] and all(d == 1 for d in ppad[1:])):
        return None
    F = _prod(shape[1:])
    lo = np.empty(shape)
    hi = np.empty(shape)
    fn(shape[0], F, np.ascontiguousarray(rows, dtype=np.int64), *(_c(p) for p in parts),
       _c(phi_lo), _c(phi_hi), lo, hi)
    return lo, hi


def _lead_ones(shape) -> int:
    """The number of leading axes of size 1 (all but the last may count)."""
    j = 0
    while j < len(shape) - 1 and shape[j] == 1:
        j += 1
    return j


def _prod(shape) -> int:
    out = 1
    for d in shape:
        out *= int(d)
    return out
