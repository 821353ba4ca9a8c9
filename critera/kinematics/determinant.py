"""det M over the boxes of an interval context: the computations behind ``IntervalContext.det``.

Each function takes the :class:`~critera.kinematics.interval.IntervalContext` ``ctx``
and reads its cached forms, matrix and linear system; the context's thin methods
``det``, ``_det_mean_value`` and ``det_polynomial`` call them (this module does not
import :mod:`critera.kinematics.interval`, which imports it).  det M is one evaluation
of its trigonometric polynomial in φ where that is known, otherwise interval
elimination on the box's matrix, refined by a mean-value form (Jacobi's formula) on the
boxes where a singularity threshold is undecided.  Guarantee: each bound returned
contains det M at every pose of its box.
"""

from __future__ import annotations

import numpy as np

from critera.intervals.determinant import det_enclosure
from critera.intervals.fpstate import quiet
from critera.intervals.rounding import nudge_up, sum_bounds
from critera.intervals.trigforms import trig_polynomial_from_samples
from critera.kinematics.forms import interval_rows


def det_over_boxes(ctx):
    """The enclosure of det M over each box of ``ctx``, an interval (n,) (see
    :attr:`IntervalContext.det <critera.kinematics.interval.IntervalContext.det>`)."""
    boxes_poly = ctx.det_poly_boxes
    if boxes_poly is not None:  # one polynomial per box (thin times, cached)
        phi = ctx.pose["phi"]
        return ctx.B.wrap(*boxes_poly.over(phi.lo, phi.hi))
    det_poly = ctx.shared.get("det_poly")
    if (det_poly is None and "det_poly" not in ctx.shared and ctx.cells is None
            and interval_rows(ctx.forms[0]) == 1):
        det_poly = ctx.shared["det_poly"] = ctx.det_polynomial()
    if det_poly is not None:
        phi = ctx.pose["phi"]
        return ctx.B.wrap(*det_poly.over(phi.lo, phi.hi))

    lo, hi = det_enclosure(*ctx.M_arrays)
    if (ctx.cells is not None and ctx.mean_value
            and (ctx.det_min > 0 or ctx.det_rel_min > 0)
            and ctx.B.prepare_trig_forms is not None):
        undecided = np.zeros(lo.shape, bool)
        for m_lo, m_hi in det_thresholds(ctx):
            undecided |= ~((lo >= m_hi) | (hi <= -m_hi) | ((lo > -m_lo) & (hi < m_lo)))
        idx = np.flatnonzero(undecided)
        if idx.size:  # the mean-value form, on the boxes that need it
            mv_lo, mv_hi = det_mean_value(ctx._subset(idx))
            lo, hi = lo.copy(), hi.copy()
            lo[idx] = np.maximum(lo[idx], mv_lo)
            hi[idx] = np.minimum(hi[idx], mv_hi)
    return ctx.B.wrap(lo, hi)


def det_thresholds(ctx):
    """The thresholds on |det M| in force, as ``(m_lo, m_hi)`` bounds per box: det_min
    itself, and ``det_rel_min · L³ · Π ρ_i`` over the box (|det J_n| ≥ det_rel_min is
    |det M| ≥ that product).  Used only to pick the boxes the mean-value form refines."""
    out = []
    if ctx.det_min > 0:
        out.append((ctx.det_min, ctx.det_min))
    if ctx.det_rel_min > 0:
        t = ctx._rel_threshold
        out.append((np.asarray(t.lo, float), np.asarray(t.hi, float)))
    return out


def det_mean_value(ctx):
    """``det M(c) · exp(tr(M⁻¹∂_φM)[φ − φ_c] + tr(M⁻¹∂_TM)[T − T_c])`` over each box,
    as ``(lo, hi)`` arrays (entire where the box's matrices were not proved
    nonsingular).

    Jacobi's formula ``∂ log|det A| = tr(A⁻¹ ∂A)`` (A = Mᵀ, same determinant):
    on a box whose matrices are all nonsingular, ``log|det|`` is smooth and
    the mean-value theorem along the segment from the centre (T_c, φ_c)
    gives ``det A(T, φ) = det A(c) · exp(δ)`` with δ in the bound above;
    ``[A⁻¹]`` over the box comes from verified solves ``A x = e_j`` (which
    also prove every matrix of the box nonsingular).  The bound is relative:
    it keeps the correlation of the 36 entries as the box moves, where
    interval elimination on the box's matrix overestimates by orders of
    magnitude.
    """
    B, n, time = ctx.B, ctx.n, ctx.time
    phi = ctx.pose["phi"]
    plo, phi_hi = np.asarray(phi.lo, float), np.asarray(phi.hi, float)
    c = 0.5 * plo + 0.5 * phi_hi
    r = nudge_up(np.maximum(c - plo, phi_hi - c))
    centre = ctx._prepared_centre if time is not None else ctx.prepared_forms
    f_lo, f_hi = centre.over(c[:, None, None], c[:, None, None])
    f_lo, f_hi = np.broadcast_to(f_lo, (n, 7, 6)), np.broadcast_to(f_hi, (n, 7, 6))
    dc_lo, dc_hi = det_enclosure(np.ascontiguousarray(f_lo[:, :6, :]),
                                 np.ascontiguousarray(f_hi[:, :6, :]))
    # rows of inv(A)ᵀ: x_k solves A x = e_k, and (A⁻¹)ᵀ[k, j] = x_k[j]
    X_lo, X_hi, ok = ctx._system.inverse_rows(iterations=2)
    Xt = B.wrap(X_lo, X_hi)

    def trace(d_lo, d_hi):  # tr(A⁻¹ ∂A) = Σ_kj (A⁻¹)ᵀ[k, j] ∂A[k, j]
        d_lo, d_hi = np.broadcast_to(d_lo, (n, 7, 6)), np.broadcast_to(d_hi, (n, 7, 6))
        p = Xt * B.wrap(np.ascontiguousarray(d_lo[:, :6, :]), np.ascontiguousarray(d_hi[:, :6, :]))
        return B.wrap(*sum_bounds(np.asarray(p.lo).reshape(n, 36), np.asarray(p.hi).reshape(n, 36)))

    delta = trace(*ctx.prepared_derivatives.over(plo[:, None, None], phi_hi[:, None, None])) \
        * B.wrap(-r, r)
    if time is not None and ctx._prepared_dT is not None:
        delta = delta + trace(*ctx._prepared_dT.over(plo[:, None, None], phi_hi[:, None, None])) \
            * B.wrap(-time.T_rad, time.T_rad)
    with quiet():
        mv = B.wrap(dc_lo, dc_hi) * B.exp(delta)
    lo, hi = np.asarray(mv.lo, float).copy(), np.asarray(mv.hi, float).copy()
    bad = ~ok | np.isnan(lo) | np.isnan(hi)
    lo[bad], hi[bad] = -np.inf, np.inf
    return lo, hi


def det_polynomial(ctx):
    """det M of ``ctx`` as a trigonometric polynomial in φ, or None (see
    :meth:`IntervalContext.det_polynomial
    <critera.kinematics.interval.IntervalContext.det_polynomial>`)."""
    prepared = ctx.prepared_forms
    if prepared is None or ctx.cells is not None or interval_rows(ctx.forms[0]) != 1:
        return None
    def sample(phi_lo, phi_hi):
        lo, hi = prepared.over(phi_lo[:, None, None], phi_hi[:, None, None])
        return det_enclosure(np.ascontiguousarray(lo[:, :6, :].transpose(0, 2, 1)),
                             np.ascontiguousarray(hi[:, :6, :].transpose(0, 2, 1)))

    return trig_polynomial_from_samples(sample, 6)
