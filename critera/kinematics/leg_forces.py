"""τ over the boxes of an interval context: the mean-value form behind ``IntervalContext.tau``.

Each function takes the :class:`~critera.kinematics.interval.IntervalContext` ``ctx``
and reads its prepared forms, its σ and ρ and its linear system; the context's thin
methods ``_tau_mean_value`` and ``smear`` call them (this module does not import
:mod:`critera.kinematics.interval`, which imports it).  They give the mean-value form of
τ in (T, φ), which ``IntervalContext.tau`` intersects with the direct product
``[ρ]·[σ]``, and the smear of a box (a heuristic, not a bound).  Guarantee: the
mean-value form contains τ at every pose of its box (where one of its bounds is NaN,
from ``0·∞``, ``IntervalContext.tau`` takes the entire line instead).
"""

from __future__ import annotations

import numpy as np

from critera.intervals.matrix_products import matvec_interval_interval
from critera.intervals.rounding import nudge_down, nudge_up, scale_up
from critera.kernel import tau as _compiled


def tau_mean_value(ctx):
    """``τ(c) + [∂τ/∂φ](φ − φ_c) + [∂τ/∂T](T − T_c)`` over each box, or None.

    For (T, φ) in the box, each τ_i(T, φ) = τ_i(c) + ∂_φτ_i(ξ)(φ − φ_c) +
    ∂_Tτ_i(ξ)(T − T_c) for some ξ in the box (mean-value theorem), with
    τ' = ρ'σ + ρσ', ρ' = (ρ²)'/(2ρ) and σ' solving ``Mᵀσ' = W' − M'ᵀσ`` (W' = 0
    in φ: the form is used only for wrenches that do not depend on φ).  The
    centre values come from a verified solve at the centre (the degenerate
    box {φ_c} × {T_c}, or × the box's T-range when there is no time data);
    the derivatives are enclosed over the whole box.

    Returns ``(enclosure, (s_φ, s_T))``, the second the box's smear (``|∂τ/∂φ|·r_φ``
    and ``|∂τ/∂T|·r_T``, maxima over the legs), or None where there is no such form.
    """
    dprep, prep = ctx.prepared_derivatives, ctx.prepared_forms
    if not ctx.mean_value or dprep is None or prep is None:
        return None
    if not np.any(ctx.sigma_ok):  # no verified box: nothing to refine
        return None

    B, n = ctx.B, ctx.n
    phi = ctx.pose["phi"]
    plo, phi_hi = np.asarray(phi.lo, float), np.asarray(phi.hi, float)
    c = 0.5 * plo + 0.5 * phi_hi  # a point of the box
    r = nudge_up(np.maximum(c - plo, phi_hi - c))
    time = ctx.time
    # centre: forms at {φ_c} (× {T_c}), verified solve
    if time is None:
        centre_prep, W_c = prep, ctx._wrench_arrays
    else:
        centre_prep = ctx._prepared_centre
        W_c = _interval_arrays(time.centre_wrench, n)
    f_lo, f_hi = centre_prep.over(c[:, None, None], c[:, None, None])
    f_lo, f_hi = np.broadcast_to(f_lo, (n, 7, 6)), np.broadcast_to(f_hi, (n, 7, 6))
    Mc_lo, Mc_hi = f_lo[:, :6, :], f_hi[:, :6, :]  # [column, leg] = Mᵀ
    # the centre's matrix lies inside the box's: same preconditioner and [G]
    sc_lo, sc_hi, _ = ctx._system.solve(*W_c, iterations=1, A_lo=Mc_lo, A_hi=Mc_hi)
    rho_c = B.sqrt(B.wrap(f_lo[:, 6, :], f_hi[:, 6, :]))  # ρ at the centre, once
    sigma_c = B.wrap(sc_lo, sc_hi)
    tau_c = rho_c * sigma_c
    # derivatives over the box, in φ and (with time data) in T
    d_phi = dprep.over(plo[:, None, None], phi_hi[:, None, None])
    W_T = None
    if time is not None:
        dT = ctx._prepared_dT
        if dT is None:
            return None
        d_T = dT.over(plo[:, None, None], phi_hi[:, None, None])
        W_T = _interval_arrays(time.dwrench, n)
    sigma, rho = ctx.sigma, ctx.rho
    for refine in (True, False):
        half_inv = _half_inverse(B, rho)
        mag, ds, dr = dtau_magnitude(ctx, *d_phi, None, sigma, rho, half_inv)
        mag, ds, dr = mag * r[:, None], ds * r[:, None], dr * r[:, None]
        mag_phi = mag
        if time is not None:
            magT, dsT, drT = dtau_magnitude(ctx, *d_T, W_T, sigma, rho, half_inv)
            tr = time.T_rad[:, None]
            magT, dsT, drT = magT * tr, dsT * tr, drT * tr
            mag, ds, dr = mag + magT, ds + dsT, dr + drT
        if not refine:
            break
        # σ and ρ over the box by their own mean-value forms: the derivatives
        # computed again with these (tighter) enclosures are tighter too
        ds, dr = (np.where(np.isnan(v), np.inf, scale_up(nudge_up(v), 4))
                  for v in (ds, dr))
        sigma = B.intersect(sigma, sigma_c + B.wrap(-ds, ds))
        rho = B.intersect(rho, rho_c + B.wrap(-dr, dr))
    smear = (mag_phi.max(axis=1),
             magT.max(axis=1) if time is not None else np.zeros(n))
    mag = scale_up(nudge_up(mag), 4)  # 4 ulps: the sum's and products' rounding
    return tau_c + B.wrap(-mag, mag), smear


def box_smear(ctx):
    """``(s_φ, s_T)`` per box of ``ctx`` (see :meth:`IntervalContext.smear
    <critera.kinematics.interval.IntervalContext.smear>`)."""
    ctx.tau  # noqa: B018  (computes the mean-value form and its smear)
    n = ctx.n
    s_phi = np.full(n, np.nan)
    s_T = np.full(n, np.nan)
    ts = ctx._tau_smear
    if ts is not None:
        s_phi, s_T = (np.asarray(a, float).copy() for a in ts)
    todo = np.flatnonzero(~(np.isfinite(s_phi) & np.isfinite(s_T)))
    if todo.size:
        phi = ctx.pose["phi"]
        plo, phi_hi = np.asarray(phi.lo, float)[todo], np.asarray(phi.hi, float)[todo]
        r = 0.5 * (phi_hi - plo)
        dprep = ctx.prepared_derivatives
        f_phi = np.zeros(todo.size)
        if dprep is not None:
            if len(dprep.shape) and dprep.shape[0] == n:
                dprep = dprep.take(todo)
            lo, hi = dprep.over(plo[:, None, None], phi_hi[:, None, None])
            mag = np.maximum(np.abs(lo), np.abs(hi))[:, :6, :]
            f_phi = np.broadcast_to(mag, (todo.size, 6, 6)).sum(axis=(1, 2)) * r
        if ctx.time is None:
            f_T = np.zeros(todo.size)
        else:  # the rest of the width of the box's matrix comes from its T-width
            M_lo, M_hi = ctx.M_arrays
            width = (M_hi[todo] - M_lo[todo]).sum(axis=(1, 2))
            f_phi = 2.0 * f_phi
            f_T = np.maximum(width - f_phi, 0.0)
        s_phi[todo] = f_phi
        s_T[todo] = f_T
    return np.nan_to_num(s_phi, nan=np.inf), np.nan_to_num(s_T, nan=np.inf)


def dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, half_inv):
    """``(max |τ'|, max |σ'|, max |ρ'|)`` per box and leg (float (n, 6)), from the
    enclosures ``[d_lo, d_hi]`` (n, 7, 6) of the derivatives of the 42 forms
    and of the wrench (``dW``: (lo, hi) arrays (n, 6), or None for a zero
    derivative), with enclosures ``s`` of σ and ``rho`` of ρ over the boxes (the compiled
    kernel's one call where it runs: the same floats, critera.kernel.tau)."""
    out = _compiled.dtau_magnitude(ctx, d_lo, d_hi, dW, s, rho, half_inv, dtau_magnitude)
    if out is not None:
        return out
    B, n = ctx.B, ctx.n
    d_lo, d_hi = np.broadcast_to(d_lo, (n, 7, 6)), np.broadcast_to(d_hi, (n, 7, 6))
    rhs_lo, rhs_hi = matvec_interval_interval(np.ascontiguousarray(d_lo[:, :6, :]),
                                              np.ascontiguousarray(d_hi[:, :6, :]), s.lo, s.hi)
    if dW is None:
        b_lo, b_hi = -rhs_hi, -rhs_lo
    else:
        rhs = B.wrap(*dW) - B.wrap(rhs_lo, rhs_hi)
        b_lo, b_hi = np.asarray(rhs.lo), np.asarray(rhs.hi)
    ds_lo, ds_hi, _ = ctx._system.solve(b_lo, b_hi, iterations=1)
    drho = B.wrap(d_lo[:, 6, :], d_hi[:, 6, :]) * half_inv
    dtau = drho * s + rho * B.wrap(ds_lo, ds_hi)

    def mag(iv):
        return np.maximum(np.abs(np.asarray(iv.lo)), np.abs(np.asarray(iv.hi)))

    return mag(dtau), np.maximum(np.abs(ds_lo), np.abs(ds_hi)), mag(drho)


def _half_inverse(B, rho):
    """An enclosure of ``1/(2ρ)`` from one of ρ."""
    r_lo = np.asarray(rho.lo)
    if np.all(r_lo > 0):  # from the bounds of ρ > 0: cheaper than an interval division
        return B.wrap(nudge_down(0.5 / np.asarray(rho.hi)), nudge_up(0.5 / r_lo))
    one = B.interval(np.ones(1), np.ones(1))
    return one / (rho * 2.0)


def _interval_arrays(ivs, n):
    """Six intervals (n,) as ``(lo, hi)`` arrays of shape (n, 6)."""
    lo = np.stack([np.broadcast_to(np.asarray(w.lo, float), (n,)) for w in ivs], axis=-1)
    hi = np.stack([np.broadcast_to(np.asarray(w.hi, float), (n,)) for w in ivs], axis=-1)
    return lo, hi
