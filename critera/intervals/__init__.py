"""Rigorous interval arithmetic for critera (numpy, structure of arrays).

``Interval`` stores ``lo``/``hi`` float64 arrays; every operation returns an enclosure of the
exact range, rounding included.  Directed rounding lives in :mod:`.rounding`, tri-state
comparisons in :mod:`.compare`, the backend namespace in :mod:`.backend`.
"""

from .interval import Interval, as_interval
from .functions import (
    acos_bsin,
    add,
    atan,
    cos,
    cos_sin_bounds,
    div,
    exp,
    hull,
    iabs,
    imax,
    imin,
    intersect,
    log,
    mul,
    neg,
    pow,
    pown,
    recip,
    sin,
    sqr,
    sqrt,
    sub,
    tan,
)
from .compare import FALSE, TRUE, UNDECIDED, ge, gt, le, lt, tri_and, tri_not, tri_or
from .backend import NUMPY_BACKEND, REQUIRED_OPS

__all__ = [
    "Interval", "as_interval",
    "add", "sub", "mul", "div", "neg", "recip",
    "sqr", "sqrt", "pown", "pow", "exp", "log",
    "sin", "cos", "tan", "atan", "iabs", "imin", "imax",
    "hull", "intersect", "acos_bsin", "cos_sin_bounds",
    "TRUE", "FALSE", "UNDECIDED", "le", "lt", "ge", "gt", "tri_and", "tri_or", "tri_not",
    "NUMPY_BACKEND", "REQUIRED_OPS",
]
