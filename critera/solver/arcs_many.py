"""The workspace arcs of many partial poses at once: :func:`critera.solver.arcs.leg_arc_set`
and the intersection over the legs, as whole-array numpy operations.

Same construction and the same guarantee (*outward*) as :mod:`critera.solver.arcs`,
whose module docstring states them: for every pose (row) and every real φ in [−π, π]
at which all legs are within their limits for some coefficients in the given
intervals, φ is in that row's arcs.  Every rounding step of the scalar code is taken
here element-wise with the same direction (one float outward,
:func:`critera.intervals.rounding.step_down` / ``step_up``, for the one correctly
rounded ``+ − × ÷ √`` before it), so the two agree exactly except through the
elementary functions: numpy's ``arccos`` and ``arctan2`` (the C library's, or numpy's
own SIMD versions, documented within 4 ulp for float64) where the scalar code calls
``math``'s; both widen every value by 16 ulp plus ``2**-1000``
(:func:`critera.intervals.rounding.widen16_lo`).

Layout: each leg gives two *limit sets* (``ρ ≥ ρ_min`` and ``ρ ≤ ρ_max``), each a real
interval wrapped onto [−π, π] as up to ``P`` pieces (one per multiple of 2π), merged
where they overlap or touch.  The workspace set is the intersection of the 2L limit
sets, found by one sweep per row over their sorted ends (starts before ends at equal
angles, so a single common point of closed sets is kept, as ``intersect_two`` keeps
it): φ is in every set exactly where the count of open sets is 2L.
"""

from __future__ import annotations

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.rounding import step_down as _dn
from critera.intervals.rounding import step_up as _up
from critera.intervals.rounding import widen16_hi as _widen_hi
from critera.intervals.rounding import widen16_lo as _widen_lo
from critera.solver.arcs import (
    PI_HI,
    TWO_PI_HI,
    TWO_PI_LO,
    WorkspaceArcs,
    one_pose,
)

_INF = np.inf


def _beta_range(U_lo, U_hi, V_lo, V_hi):
    """Element-wise enclosure ``(b_lo, b_hi)`` of atan2(V, U) over each (U, V) box (valid
    where the box excludes the origin; may extend past ±π, as the scalar version)."""
    cross = (U_hi < 0.0) & (V_lo <= 0.0) & (V_hi >= 0.0)
    b_lo = np.full(U_lo.shape, _INF)
    b_hi = np.full(U_lo.shape, -_INF)
    for u in (U_lo, U_hi):
        for v in (V_lo, V_hi):
            a = np.arctan2(v, u)
            lo, hi = _widen_lo(a), _widen_hi(a)
            shift = cross & (a < 0.0)
            lo = np.where(shift, _dn(lo + TWO_PI_LO), lo)
            hi = np.where(shift, _up(hi + TWO_PI_HI), hi)
            b_lo, b_hi = np.minimum(b_lo, lo), np.maximum(b_hi, hi)
    return b_lo, b_hi


def _limit_intervals(U_lo, U_hi, V_lo, V_hi, W_lo, W_hi, rmin, rmax):
    """Per (pose, leg), the two limit sets as ``(state, s, e)`` each: state 0 empty,
    1 whole circle, 2 the real interval [s, e] to be wrapped (the scalar
    ``leg_arc_set``'s cases, in its order)."""
    with quiet():
        q_lo = np.where(rmin > 0.0, _dn(rmin * rmin), -_INF)
        Q_hi = _up(rmax * rmax)
        zero_u = (U_lo <= 0.0) & (U_hi >= 0.0)
        zero_v = (V_lo <= 0.0) & (V_hi >= 0.0)
        mig_u = np.where(zero_u, 0.0, np.minimum(np.abs(U_lo), np.abs(U_hi)))
        mig_v = np.where(zero_v, 0.0, np.minimum(np.abs(V_lo), np.abs(V_hi)))
        mag_u = np.maximum(np.abs(U_lo), np.abs(U_hi))
        mag_v = np.maximum(np.abs(V_lo), np.abs(V_hi))
        R_lo = np.maximum(_dn(np.sqrt(np.maximum(_dn(_dn(mig_u * mig_u) + _dn(mig_v * mig_v)),
                                                 0.0))), 0.0)
        R_hi = _up(np.sqrt(_up(_up(mag_u * mag_u) + _up(mag_v * mag_v))))
        no_beta = ((mig_u == 0.0) & (mig_v == 0.0)) | (R_lo == 0.0)
        b_lo, b_hi = _beta_range(U_lo, U_hi, V_lo, V_hi)

        # lower limit: R cos(φ − β) ≥ n
        n_lo = _dn(q_lo - W_hi)
        c_min = _dn(n_lo / np.where(n_lo >= 0.0, R_hi, R_lo))
        a = np.minimum(_widen_hi(np.arccos(np.clip(c_min, -1.0, 1.0))), PI_HI)
        low = np.select([q_lo == -_INF, n_lo > R_hi, no_beta, c_min <= -1.0], [1, 0, 1, 1], 2)
        low_s, low_e = _dn(b_lo - a), _up(b_hi + a)

        # upper limit: R cos(φ − β) ≤ m
        m_hi = _up(Q_hi - W_lo)
        c_max = _up(m_hi / np.where(m_hi >= 0.0, R_lo, R_hi))
        a = np.maximum(_widen_lo(np.arccos(np.clip(c_max, -1.0, 1.0))), 0.0)
        high = np.select([m_hi < -R_hi, no_beta, c_max >= 1.0], [0, 1, 1], 2)
        high_s, high_e = _dn(b_lo + a), _up(_up(b_hi - a) + TWO_PI_HI)

    # the input checks come first in the scalar code: they override both limits
    vals = (U_lo, U_hi, V_lo, V_hi, W_lo, W_hi)
    finite = np.logical_and.reduce([np.isfinite(v) for v in vals])
    inverted = (U_lo > U_hi) | (V_lo > V_hi) | (W_lo > W_hi)
    bad_rho = (rmin > rmax) | (rmax < 0.0)
    for state in (low, high):
        state[~finite] = 1
        state[inverted | (finite & bad_rho)] = 0
    return (low, low_s, low_e), (high, high_s, high_e)


def _wrapped_pieces(state, s, e):
    """The pieces of each limit set on [−π, π]: ``(lo, hi)`` of shape ``(..., P)``, an
    absent piece having ``lo = +inf`` (the scalar ``_wrap``, with one range of multiples
    of 2π for all rows; a multiple beyond a row's own range gives no piece)."""
    whole = (state == 1) | ((state == 2) & ~(np.isfinite(s) & np.isfinite(e)))
    with np.errstate(invalid="ignore"):
        whole |= (state == 2) & (e - s >= TWO_PI_LO)
    wrap = (state == 2) & ~whole
    if np.any(wrap):
        k0 = int(np.floor((np.min(s[wrap]) - np.pi) / (2 * np.pi))) - 1
        k1 = int(np.ceil((np.max(e[wrap]) + np.pi) / (2 * np.pi))) + 1
    else:
        k0 = k1 = 0
    los, his = [], []
    for k in range(k0, k1 + 1):
        if k == 0:
            lo, hi = s, e
        elif k > 0:
            lo, hi = _dn(s - _up(k * TWO_PI_HI)), _up(e - _dn(k * TWO_PI_LO))
        else:
            lo, hi = _dn(s + _dn(-k * TWO_PI_LO)), _up(e + _up(-k * TWO_PI_HI))
        lo, hi = np.maximum(lo, -PI_HI), np.minimum(hi, PI_HI)
        keep = wrap & (lo <= hi)
        los.append(np.where(keep, lo, _INF))
        his.append(np.where(keep, hi, -_INF))
    lo, hi = np.stack(los, axis=-1), np.stack(his, axis=-1)
    lo[..., 0] = np.where(whole, -PI_HI, lo[..., 0])
    hi[..., 0] = np.where(whole, PI_HI, hi[..., 0])
    return lo, hi


def _merged(lo, hi):
    """Each set's pieces (last axis) sorted and merged where they overlap or touch (as
    ``union_arc_sets``): absent pieces keep ``lo = +inf``."""
    order = np.argsort(lo, axis=-1, kind="stable")
    lo, hi = np.take_along_axis(lo, order, -1), np.take_along_axis(hi, order, -1)
    reach = np.maximum.accumulate(hi, axis=-1)  # the furthest end so far
    before = np.concatenate([np.full(lo.shape[:-1] + (1,), -_INF), reach[..., :-1]], axis=-1)
    start = np.isfinite(lo) & (lo > before)
    # a run ends where the next start begins (or at the last present piece)
    nxt = np.concatenate([start[..., 1:], np.ones(lo.shape[:-1] + (1,), bool)], axis=-1)
    present = np.isfinite(lo)
    end_here = present & (nxt | ~np.concatenate([present[..., 1:],
                                                  np.zeros(lo.shape[:-1] + (1,), bool)], -1))
    run_lo = np.where(start, lo, _INF)
    run_hi = np.full(hi.shape, -_INF)
    # the end of the run that starts at j is ``reach`` at the run's last piece
    idx = np.where(start, np.arange(lo.shape[-1]), -1)
    owner = np.maximum.accumulate(idx, axis=-1)  # the start each piece belongs to
    flat_rows = np.nonzero(end_here)
    run_hi[flat_rows[:-1] + (owner[end_here],)] = reach[end_here]
    return run_lo, run_hi


def workspace_arcs_many(U_lo, U_hi, V_lo, V_hi, W_lo, W_hi, rho_min, rho_max) -> list:
    """The workspace arc set of each row of ``(n, L)`` coefficient bounds (as
    :func:`critera.solver.arcs.workspace_arcs` gives for one row): a list of n
    ``(k, 2)`` arrays, sorted disjoint closed intervals in [−PI_HI, PI_HI]."""
    arrs = [np.asarray(a, dtype=np.float64) for a in (U_lo, U_hi, V_lo, V_hi, W_lo, W_hi)]
    n, L = arrs[0].shape
    rmin = np.broadcast_to(np.asarray(rho_min, np.float64), (L,))[None, :]
    rmax = np.broadcast_to(np.asarray(rho_max, np.float64), (L,))[None, :]
    sets = [_merged(*_wrapped_pieces(*lim)) for lim in _limit_intervals(*arrs, rmin, rmax)]
    lo = np.concatenate([s[0].reshape(n, -1) for s in sets], axis=1)
    hi = np.concatenate([s[1].reshape(n, -1) for s in sets], axis=1)
    present = np.isfinite(lo)
    # the sweep: starts (+1) before ends (−1) at equal angles; absent pieces at +inf, 0
    at = np.concatenate([lo, np.where(present, hi, _INF)], axis=1)
    kind = np.concatenate([np.zeros(lo.shape, np.int8), np.ones(lo.shape, np.int8)], axis=1)
    step = np.concatenate([present.astype(np.int16), -present.astype(np.int16)], axis=1)
    order = np.lexsort((kind, at), axis=-1)
    at, step = np.take_along_axis(at, order, 1), np.take_along_axis(step, order, 1)
    count = np.cumsum(step, axis=1)
    opens = (count == 2 * L) & (step > 0)
    rows, cols = np.nonzero(opens)
    pieces = np.stack([at[rows, cols], at[rows, cols + 1]], axis=1)
    bounds = np.searchsorted(rows, np.arange(n + 1))
    return [pieces[bounds[j]:bounds[j + 1]] for j in range(n)]


def workspace_arcs_rows(U_lo, U_hi, V_lo, V_hi, W_lo, W_hi, rho_min, rho_max) -> list:
    """:func:`critera.solver.arcs.workspace_arcs` for ``(n, L)`` bounds, all rows at once:
    a list of n :class:`~critera.solver.arcs.WorkspaceArcs`.  Where a row's arcs are
    empty, the scalar code is run on it, so that its ``legs`` and ``emptied_by`` say
    why; elsewhere ``legs`` is left empty."""
    arrs = [np.asarray(a, dtype=np.float64) for a in (U_lo, U_hi, V_lo, V_hi, W_lo, W_hi)]
    shape = np.broadcast_shapes(*(a.shape for a in arrs))
    if len(shape) != 2:
        raise ValueError("U, V, W must have shape (n, L)")
    arrs = [np.broadcast_to(a, shape) for a in arrs]
    L = shape[1]
    rmin = np.broadcast_to(np.asarray(rho_min, dtype=np.float64), (L,))
    rmax = np.broadcast_to(np.asarray(rho_max, dtype=np.float64), (L,))
    out = []
    for j, arcs in enumerate(workspace_arcs_many(*arrs, rmin, rmax)):
        out.append(WorkspaceArcs(arcs=arcs) if arcs.shape[0]
                   else one_pose(*(a[j] for a in arrs), rmin, rmax))
    return out
