"""Interval addition, multiplication and division over arrays through the compiled kernel,
and the float steps of :mod:`critera.intervals.rounding` (:func:`steps`).

:func:`interval_op` is :func:`critera.intervals.arithmetic.add` / ``mul`` / ``div`` on the compiled
path, bit for bit (``rounding.h`` holds the same argument in C; the signs of zero bounds
aside), for operands of any shapes that broadcast (one of a single element, or both
broadcast to the result's shape first); other shapes return None and the numpy code runs.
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
    else:  # operands broadcast against each other (a column and a row …): both made full
        try:
            shape = np.broadcast_shapes(xl.shape, yl.shape)
        except ValueError:
            return None
        xl, xh, yl, yh = (_full(a, shape) for a in (xl, x.hi, yl, y.hi))
        x, y = _Bounds(xl, xh), _Bounds(yl, yh)
    n = yl.size if xl.size == 1 else xl.size
    lo = np.empty(shape)
    hi = np.empty(shape)
    fn = k.interval_add if op == "add" else k.interval_mul if op == "mul" else k.interval_div
    fn(n, _c(xl), _c(x.hi), _c(yl), _c(y.hi), lo, hi)
    return lo, hi


def _full(a, shape):
    """``a`` broadcast to ``shape`` as a C-contiguous float64 array (``a`` itself where it
    is one already): the floats of ``np.broadcast_to``, copied by one assignment."""
    if a.shape == shape:
        return _c(a)
    out = np.empty(shape)
    out[...] = a
    return out


class _Bounds:
    """``lo`` and ``hi`` arrays, as an interval's."""

    __slots__ = ("lo", "hi")

    def __init__(self, lo, hi):
        self.lo, self.hi = lo, hi


#: arrays smaller than this are stepped by numpy (the call's own cost would dominate)
STEPS_MIN = 64


def steps(x, upward: bool):
    """``np.nextafter(x, +inf)`` (``upward``) or ``(x, -inf)`` of the float64 array ``x``
    through the kernel, bit for bit (``ck_up`` / ``ck_down``, tested against nextafter), or
    None (the compiled path is off, the build has no ``steps``, or ``x`` is not a
    float64 array of at least :data:`STEPS_MIN` elements, one dimension or more: numpy's
    own call then runs).  The result is laid out in memory as numpy lays out a ufunc's
    (``empty_like``: the order of ``x``'s axes in memory), so what follows runs as on the
    numpy path."""
    return _compiled_elementwise("steps", x, upward)


def nudges(x, mode: int):
    """rounding's ``nudge_down`` (``mode`` 0), ``nudge_up`` (1), ``nudge_down_normal`` (2)
    or ``nudge_up_normal`` (3) of the float64 array ``x`` through the kernel, bit for bit
    (rounding.h's ``ck_nudge_*``), or None (as :func:`steps`: numpy's code then runs)."""
    return _compiled_elementwise("nudges", x, mode)


def _compiled_elementwise(name: str, x, arg):
    """The kernel's elementwise function ``name`` of ``x`` (see :func:`_elementwise`), or
    None where it is not to be used: ``x`` not a float64 array of at least
    :data:`STEPS_MIN` elements, the compiled path off, or a build without ``name``."""
    if x.dtype != _F64 or x.ndim == 0 or x.size < STEPS_MIN:
        return None
    k = kernel()
    fn = None if k is None else getattr(k, name, None)
    return None if fn is None else _elementwise(fn, x, arg)


def _elementwise(fn, x, arg):
    """``fn(x, out, arg)`` into an ``out`` laid out as numpy lays out a ufunc's result, or
    None where that layout is not one buffer."""
    if x.flags.c_contiguous:
        out = np.empty(x.shape)
        fn(x, out, arg)
        return out
    out = np.empty_like(x)
    order = sorted(range(x.ndim), key=lambda a: -out.strides[a])  # outermost axis first
    view = out.transpose(order)
    if not view.flags.c_contiguous:
        return None
    fn(np.ascontiguousarray(x.transpose(order)), view, arg)
    return out


def det_mul(a_lo, a_hi, b_lo, b_hi):
    """``critera.intervals.determinant._imul`` through the kernel, bit for bit (``det_mul``:
    the same products, numpy's minimum / maximum, ``nudge_*_normal`` and the whole line for
    a nan bound), the operands broadcast against each other first; or None (the compiled
    path is off, the build has no ``det_mul``, a result of fewer than :data:`STEPS_MIN`
    elements or not float64: numpy's code then runs)."""
    k = kernel()
    fn = None if k is None else getattr(k, "det_mul", None)
    if fn is None:
        return None
    ops = [np.asarray(a) for a in (a_lo, a_hi, b_lo, b_hi)]
    if any(a.dtype != _F64 for a in ops):
        return None
    try:
        shape = np.broadcast_shapes(*(a.shape for a in ops))
    except ValueError:
        return None
    if len(shape) == 0 or _size(shape) < STEPS_MIN:
        return None
    ops = [_c(np.broadcast_to(a, shape)) for a in ops]
    lo, hi = np.empty(shape), np.empty(shape)
    fn(lo.size, *ops, lo, hi)
    return lo, hi


def _size(shape) -> int:
    out = 1
    for d in shape:
        out *= int(d)
    return out


def mid_rad(lo, hi):
    """``critera.intervals.matrix_products._mid_rad`` through the kernel, bit for bit
    (``mid_rad``), or None (the compiled path is off, the build has none, or ``lo`` and
    ``hi`` are not C-contiguous float64 arrays of one shape and at least :data:`STEPS_MIN`
    elements: the results are laid out as numpy's would be, so that the products taking
    them run as on the numpy path)."""
    if (type(lo) is not np.ndarray or type(hi) is not np.ndarray or lo.shape != hi.shape
            or lo.dtype != _F64 or hi.dtype != _F64 or lo.ndim == 0 or lo.size < STEPS_MIN
            or not (lo.flags.c_contiguous and hi.flags.c_contiguous)):
        return None
    k = kernel()
    fn = None if k is None else getattr(k, "mid_rad", None)
    if fn is None:
        return None
    c, r = np.empty(lo.shape), np.empty(lo.shape)
    fn(lo, hi, c, r)
    return c, r
