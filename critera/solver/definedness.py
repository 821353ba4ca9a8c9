"""Criteria undefined or unbounded on part of the feasible set (issue 6).

The interval backends follow IEEE 1788's set-based semantics: ``log``, ``sqrt`` and
``/`` enclose the values at the points of a box where they are defined.  Where the
criterion is defined is the built-in constraint ``criterion_domain``
(:mod:`critera.domain_conditions`): boxes on which it is defined nowhere are discarded,
certified answers have it defined everywhere.  An empty or unbounded enclosure on a
box is treated by the bounder as *unknown* (``[-inf, +inf]``): where it stays so on the
thinnest boxes no lower bound is claimed.

This module turns the two ways such a criterion stops a solve into clear messages:
:func:`check_defined` (the criterion is a number at no sampled feasible pose — it
overflows, say: an error of the criteria file, raised before the search) and
:func:`unbounded_reason` (why no lower bound was proved, naming where).  Whether an
accuracy is below what a double-precision enclosure can reach is the closing rule's
(:func:`critera.solver.bnb.closing.below_resolution`).
"""

from __future__ import annotations

import math

import numpy as np

from critera.errors import CriteraError
from critera.intervals.fpstate import quiet


class CriterionDomainError(CriteraError):
    """The criterion is not a finite number at any sampled feasible pose."""


def check_defined(feasible: np.ndarray, value: np.ndarray, phi: np.ndarray,
                  T: np.ndarray | None, filename: str | None, ctx=None,
                  problem_file: str | None = None) -> None:
    """Raise :class:`CriterionDomainError` when some sampled poses are feasible and the
    criterion is a finite number at none of them (``feasible``, ``value``, ``phi`` and
    ``T`` are arrays of the same shape; ``T`` None for a pose problem).

    Sampling cannot prove the criterion undefined everywhere, so nothing is claimed
    about the unsampled poses: the message says what was seen and where.  With the
    point context ``ctx`` of the samples (flattened like ``value``) the message names
    the real culprit when the criterion is not to blame: a load, or legs, beyond the
    floating-point range.
    """
    feasible = np.asarray(feasible, bool)
    value = np.asarray(value, float)
    bad = feasible & ~np.isfinite(value)
    if not bad.any() or (feasible & np.isfinite(value)).any():
        return
    k = tuple(np.argwhere(bad)[0])
    where = f"φ = {math.degrees(float(np.asarray(phi)[k])):.6g}°"
    if T is not None:
        where = f"T = {float(np.asarray(T)[k]):.6g}, {where}"
    culprit = _culprit(ctx, int(np.ravel_multi_index(k, value.shape)) if k else 0,
                       problem_file)
    if culprit is not None:
        raise CriterionDomainError(f"{culprit} at every sampled feasible pose (e.g. {where}), "
                                   "so no criterion can be evaluated")
    raise CriterionDomainError(
        f"the criterion is not a finite number at any sampled feasible pose (e.g. {where}: "
        f"{value[k]}); check its domain ({filename or 'criterion'}): a logarithm or square "
        "root of a negative quantity, a division by zero, or a constant out of range?")


def path_str(problem) -> str | None:
    """The problem file's path, for messages (None for a problem built in code)."""
    path = problem.path
    return None if path is None else str(path)


def _culprit(ctx, i: int, problem_file: str | None) -> str | None:
    """What, besides the criterion, is not a finite number at sample ``i`` of ``ctx``."""
    if ctx is None:
        return None
    where = f" ({problem_file})" if problem_file else ""
    with quiet():
        W = np.asarray(ctx.wrench, float).reshape(-1, 6)[i]
        if not np.all(np.isfinite(W)):
            return f"the load is not a finite number{where}: W = {W.tolist()}"
        rho = np.asarray(ctx.rho, float).reshape(-1, 6)[i]
        if not np.all(np.isfinite(rho)):
            return (f"the leg lengths overflow the floating-point range{where}: the pose or "
                    "the tool path is too far from the base")
        tau = np.asarray(ctx.tau, float).reshape(-1, 6)[i]
        if not np.all(np.isfinite(tau)):
            return (f"the leg forces τ overflow the floating-point range{where}: the load "
                    f"W = {W.tolist()} is too large (τ = {tau.tolist()})")
    return None


def unbounded_reason(phi_lo: float, phi_hi: float, sampled: float | None) -> str:
    """Why no lower bound exists: the enclosure was ``-inf`` (or empty) on a feasible box
    ``[phi_lo, phi_hi]`` narrower than ``width_min``; ``sampled`` is the point value at
    its middle (None where not a finite number)."""
    mid = math.degrees(0.5 * (phi_lo + phi_hi))
    seen = (f"; sampled there: {sampled:.6g}" if sampled is not None and math.isfinite(sampled)
            else "; the criterion is not a number there")
    return (f"no lower bound was proved: the criterion's enclosure is unbounded below or "
            f"undefined on a feasible φ-interval narrower than width_min at φ ≈ {mid:.6g}° "
            f"(width {phi_hi - phi_lo:.3g} rad){seen} — the criterion may be unbounded below "
            "there (a division by a quantity that crosses 0, a logarithm of one that reaches 0)")
