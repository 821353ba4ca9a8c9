"""Interval addition, multiplication and division over arrays through the compiled kernel.

:func:`interval_op` is :func:`critera.intervals.arithmetic.add` / ``mul`` / ``div`` on the compiled
path, bit for bit (``rounding.h`` holds the same argument in C; the signs of zero bounds
aside), for operands of the same shape or with one of a single element; other shapes
return None and the numpy code runs.
"""

from __future__ import annotations

import numpy as np

from . import kernel

_F64 = np.float64


def _c(a):
    if a.dtype != _F64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=_F64)
    return a


def interval_op(op: str, x, y):
    """``(lo, hi)`` of ``x + y`` (``op == "add"``), ``x * y`` (``"mul"``) or ``x / y``
    (``"div"``) for the
    intervals ``x``, ``y`` (objects with ``lo``, ``hi`` arrays), or None (the compiled path
    is off, or the shapes are not ones the kernel takes)."""
    k = kernel()
    if k is None:
        return None
    xl, yl = x.lo, y.lo
    if xl.shape == yl.shape:
        shape = xl.shape
    elif xl.size == 1 and xl.ndim <= yl.ndim:
        shape = yl.shape
    elif yl.size == 1 and yl.ndim <= xl.ndim:
        shape = xl.shape
    else:
        return None
    n = yl.size if xl.size == 1 else xl.size
    lo = np.empty(shape)
    hi = np.empty(shape)
    fn = k.interval_add if op == "add" else k.interval_mul if op == "mul" else k.interval_div
    fn(n, _c(xl), _c(x.hi), _c(yl), _c(y.hi), lo, hi)
    return lo, hi
