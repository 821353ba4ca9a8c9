"""Interval backends as namespaces of operations.

A backend is an object with one attribute per name in :data:`REQUIRED_OPS` plus ``name``.
Solver code calls ``backend.add(x, y)``, ``backend.acos_bsin(a, b, phi)``, ... so that another
implementation (for example an arb-ball backend) can be swapped in.  All operations of
:data:`NUMPY_BACKEND` are vectorised over numpy arrays and rigorous (see
:mod:`critera.intervals.functions`).

* ``interval(lo, hi)``: construct; ``point(x)``: exact degenerate interval; ``constant(v)``:
  enclosure of an exact int / Fraction / float / decimal string; ``pi()``, ``e()``.
* ``add sub mul div neg sqr sqrt pown pow exp log sin cos tan atan abs min max acos_bsin
  hull intersect``: as in :mod:`critera.intervals.functions` (``min``/``max`` are variadic).
* ``concatenate(intervals, axis)``: join interval arrays along an axis.
"""

from __future__ import annotations

from types import SimpleNamespace

from . import functions as F
from .interval import Interval
from .trigforms import prepare as _prepare

__all__ = ["REQUIRED_OPS", "NUMPY_BACKEND", "check_backend"]

REQUIRED_OPS = (
    "interval", "point", "constant", "pi", "e",
    "add", "sub", "mul", "div", "neg",
    "sqr", "sqrt", "pown", "pow", "exp", "log",
    "sin", "cos", "tan", "atan", "abs", "min", "max",
    "acos_bsin", "hull", "intersect", "concatenate",
)

NUMPY_BACKEND = SimpleNamespace(
    name="numpy",
    interval=Interval,
    point=Interval.point,
    constant=Interval.constant,
    pi=Interval.pi,
    e=Interval.e,
    add=F.add,
    sub=F.sub,
    mul=F.mul,
    div=F.div,
    neg=F.neg,
    sqr=F.sqr,
    sqrt=F.sqrt,
    pown=F.pown,
    pow=F.pow,
    exp=F.exp,
    log=F.log,
    sin=F.sin,
    cos=F.cos,
    tan=F.tan,
    atan=F.atan,
    abs=F.iabs,
    min=F.imin,
    max=F.imax,
    acos_bsin=F.acos_bsin,
    hull=F.hull,
    intersect=F.intersect,
    concatenate=Interval.concatenate,
    # extras, not required of other backends
    recip=F.recip,
    cos_sin_bounds=F.cos_sin_bounds,
    wrap=Interval._make,  # bounds already valid: no normalisation (hot paths)
    prepare_trig_forms=lambda a, b, g: _prepare(a.lo, a.hi, b.lo, b.hi, g.lo, g.hi),
)


def check_backend(backend) -> list[str]:
    """Names of :data:`REQUIRED_OPS` (and ``name``) that ``backend`` lacks."""
    return [op for op in ("name",) + REQUIRED_OPS if not hasattr(backend, op)]
