"""Tri-state comparisons of intervals.

Each comparison returns an ``np.int8`` array: ``TRUE`` (1) when the relation holds for every
pair of points of the two boxes, ``FALSE`` (-1) when it fails for every pair, ``UNDECIDED`` (0)
otherwise.  Float operands are exact points.

**Empty intervals compare as UNDECIDED.**  "For all x in the empty set" would be vacuously TRUE,
but in critera an empty enclosure means the expression is undefined on the box (for example the
square root of a negative quantity); certifying a constraint there would be unsound for the
caller, so an empty operand never yields a decided answer.  ``tri_and`` / ``tri_or`` /
``tri_not`` are Kleene's strong three-valued logic (min, max, negation), so UNDECIDED
propagates unless the other operands decide the result.
"""

from __future__ import annotations

import numpy as np

from .interval import as_interval

__all__ = ["TRUE", "FALSE", "UNDECIDED", "le", "lt", "ge", "gt", "tri_and", "tri_or", "tri_not"]

TRUE = np.int8(1)
FALSE = np.int8(-1)
UNDECIDED = np.int8(0)


def _tri(certain_true, certain_false):
    out = np.where(certain_true, TRUE, np.where(certain_false, FALSE, UNDECIDED))
    return np.asarray(out, dtype=np.int8)


def le(a, b):
    """``a <= b``: TRUE if ``a.hi <= b.lo``, FALSE if ``a.lo > b.hi``, else UNDECIDED."""
    a, b = as_interval(a), as_interval(b)
    return _tri(a.hi <= b.lo, a.lo > b.hi)


def lt(a, b):
    """``a < b``: TRUE if ``a.hi < b.lo``, FALSE if ``a.lo >= b.hi``, else UNDECIDED."""
    a, b = as_interval(a), as_interval(b)
    return _tri(a.hi < b.lo, a.lo >= b.hi)


def ge(a, b):
    """``a >= b`` (same as ``le(b, a)``)."""
    return le(b, a)


def gt(a, b):
    """``a > b`` (same as ``lt(b, a)``)."""
    return lt(b, a)


def tri_and(*xs):
    """Three-valued AND: elementwise minimum."""
    out = np.asarray(xs[0], dtype=np.int8)
    for x in xs[1:]:
        out = np.minimum(out, np.asarray(x, dtype=np.int8))
    return out


def tri_or(*xs):
    """Three-valued OR: elementwise maximum."""
    out = np.asarray(xs[0], dtype=np.int8)
    for x in xs[1:]:
        out = np.maximum(out, np.asarray(x, dtype=np.int8))
    return out


def tri_not(x):
    """Three-valued NOT: negation (TRUE <-> FALSE, UNDECIDED stays)."""
    return np.negative(np.asarray(x, dtype=np.int8))
