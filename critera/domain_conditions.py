"""Where an expression is defined: the domain conditions of its partial operations.

The interval operations follow IEEE 1788's set-based semantics: ``log X`` encloses
``log`` over ``X ∩ (0, ∞)``, ``X / Y`` the quotients with ``y ≠ 0``, and so on.  An
enclosure therefore says nothing about *whether* the expression is defined on a
box.  This module lists, for every partial operation of a sympy expression, the
condition its argument must satisfy —

=====================================  ===========================
operation                              condition on the argument g
=====================================  ===========================
``log(g)``                             ``g > 0``
``g^(p/q)``, q even or p/q > 0 (sqrt)  ``g ≥ 0`` (``g > 0`` when p/q < 0)
``g^(-n)``, n a positive integer        ``g ≠ 0``
``g^h``, h not a number                 ``g > 0`` (``g ≥ 0`` refuted only)
``tan(g)``                              ``cos(g) ≠ 0``
=====================================  ===========================

— and decides each condition on boxes from an interval enclosure of ``g``
(:func:`classify`): ``TRUE`` only if the enclosure proves it on the whole box,
``FALSE`` only if it proves it fails at every point of the box where ``g`` itself
is defined (so the expression is defined nowhere on the box), ``UNDECIDED``
otherwise.  Functions defined everywhere (``exp``, ``sin``, ``cos``, ``atan``,
``abs``, ``Max``, ``Min``, polynomials) add no condition; plugin functions define
their own domains and add none.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from critera.compiler import CompiledExpression, compile_form, form_of
from critera.intervals import compare


@dataclass(frozen=True)
class Condition:
    """``g > 0`` (``kind='pos'``), ``g ≥ 0`` (``'nonneg'``), ``g ≠ 0`` (``'nonzero'``) or
    ``g > 0`` refuted only by ``g < 0`` (``'base'``: a power with a variable exponent)."""

    kind: str
    operation: str  # the partial operation, in words ("log(rho1 - 58.5)")
    argument: Any  # g, a sympy expression (None: built from its form, :func:`from_forms`)
    compiled: CompiledExpression
    #: g written in the DSL, cut to 60 characters (what :func:`describe` shows)
    words: str = ""


_WORDS = {"pos": "> 0", "nonneg": "≥ 0", "nonzero": "≠ 0", "base": "> 0"}


def _short(e, n: int = 60) -> str:
    """``e`` written in the DSL, cut to ``n`` characters."""
    from critera.dsl.printer import dsl_str

    s = dsl_str(e)
    return s if len(s) <= n else s[: n - 1] + "…"


def _found(expr) -> dict:
    """(kind, g) -> (operation in words, g) of every partial operation of ``expr``, once,
    outermost first."""
    import sympy  # here: the conditions of a cached criterion come from their forms

    found: dict[tuple, tuple[str, Any]] = {}
    for e in sympy.preorder_traversal(expr):
        cond = None
        if e.func is sympy.log:
            cond = ("pos", e.args[0], f"log({_short(e.args[0])})")
        elif e.func is sympy.tan:
            cond = ("nonzero", sympy.cos(e.args[0]), f"tan({_short(e.args[0])})")
        elif e.is_Pow:
            base, ex = e.args
            if base.is_number and base.is_positive:
                continue  # 2^tau1, E^x: defined everywhere
            if ex.is_Integer:
                if ex < 0:
                    cond = ("nonzero", base, f"division by {_short(base)}")
            elif ex.is_Rational:
                cond = ("nonneg" if ex > 0 else "pos", base, f"({_short(base)})^({ex})")
            else:
                cond = ("base", base, f"({_short(base)})^({_short(ex)})")
        if cond is not None and not cond[1].is_number:
            found.setdefault((cond[0], cond[1]), (cond[2], cond[1]))
    return found


def conditions(expr, functions: Mapping[str, Any] | None = None) -> list[Condition]:
    """The domain conditions of ``expr`` (each partial operation once, outermost first)."""
    return [Condition(kind, words, g, compile_form(form_of(g, functions), functions, g),
                      _short(g))
            for (kind, _), (words, g) in _found(expr).items()]


def condition_forms(expr, functions: Mapping[str, Any] | None = None) -> tuple:
    """The domain conditions of ``expr`` as plain data: ``(kind, operation, words, form)``
    per condition (:class:`Condition`'s fields, ``g`` as its compiler form), in the order of
    :func:`conditions`; what the cache on disk keeps of a criterion."""
    return tuple((kind, words, _short(g), form_of(g, functions))
                 for (kind, _), (words, g) in _found(expr).items())


def from_forms(forms, functions: Mapping[str, Any] | None = None) -> list[Condition]:
    """The conditions of :func:`condition_forms`, compiled without sympy: the same kinds,
    words and closures (bit for bit) as :func:`conditions` of the expression."""
    return [Condition(kind, operation, None, compile_form(form, functions), words)
            for kind, operation, words, form in forms]


def classify(cond: Condition, value) -> np.ndarray:
    """int8 per box: the condition on the whole box from an enclosure ``value`` of ``g``
    (nan bounds: an empty enclosure, undecided)."""
    lo, hi = np.asarray(value.lo, float), np.asarray(value.hi, float)
    with np.errstate(invalid="ignore"):
        if cond.kind == "pos":
            ok, bad = lo > 0, hi <= 0
        elif cond.kind == "nonneg":
            ok, bad = lo >= 0, hi < 0
        elif cond.kind == "base":
            ok, bad = lo > 0, hi < 0
        else:  # nonzero
            ok, bad = (lo > 0) | (hi < 0), (lo == 0) & (hi == 0)
    out = np.where(ok, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[bad] = compare.FALSE
    return out


def holds(cond: Condition, value) -> np.ndarray:
    """bool per point: the condition at point values ``value`` of ``g``."""
    v = np.asarray(value, float)
    with np.errstate(invalid="ignore"):
        if cond.kind in ("pos", "base"):
            return v > 0
        if cond.kind == "nonneg":
            return v >= 0
        return (v != 0) & np.isfinite(v)


def describe(cond: Condition, value: float) -> str:
    """Why a point violates the condition, in words."""
    words = cond.words or _short(cond.argument)
    return f"{cond.operation}: {words} = {value:.6g}, not {_WORDS[cond.kind]}"

