"""critera-dexterity: the condition number of the inverse kinematic Jacobian.

A critera plugin (entry point ``dexterity`` of the group ``critera``) that adds

* the quantity ``cond``, usable in criteria files
  (``Max(abs(tau1),...,abs(tau6)) + 5*cond``), and
* the constraint ``cond_max``, enabled by a ``[dexterity]`` table with
  ``cond_max = value`` in the problem file.

The index and its guarantee
---------------------------
``cond = κ_F(A) = ‖A‖_F · ‖A⁻¹‖_F`` (+inf at a singular pose), the Frobenius-norm
condition number of ``A = J⁻¹ · diag(1, 1, 1, 1/L, 1/L, 1/L)``: ``J⁻¹`` the inverse
kinematic Jacobian of docs/conventions.md (row ``i`` = ``M_i / ρ_i``), ``L`` an optional
characteristic length (``[dexterity] length``, mm, default 1).  ``κ_F ≥ 6`` for every
nonsingular 6×6 matrix.  Point value: ``numpy.linalg.cond(A, "fro")`` in floating point.

Interval value over a box (φ-range, or φ-range × T-cell): ``[lower, upper]`` containing
``cond`` at every pose of the box, rounding included — from ``‖A‖_F² = 6 + Σ_i |CB_i ×
AB_i|² / (L² ρ_i²)`` bounded by the box's M and ρ² (each term capped by ``|b_i|²``), and
``‖A⁻¹‖_F² = Σ_kj s_k² (M⁻¹)_kj² ρ_j²`` bounded by a verified enclosure of ``M⁻¹`` (six
Krawczyk solves through the box's preconditioned system, which also prove every matrix of
the box nonsingular); every operation rounded outward
(``critera.intervals.rounding``).  Where the inverse is not verified, ``upper = +inf``
and ``lower = 6``.  On verified boxes the direct bound is intersected with the mean-value
form ``κ(c) + [∂_φκ](φ − φ_c) + [∂_Tκ](T − T_c)`` (:func:`_mean_value`).  The package's
README.md derives each bound.

Under tolerances (``[tolerance]`` on the joints, ``[tracking]``), the constraint reads the
context's view over every robot within the tolerances at every pose within the tracking
box (``ictx.actual``): its M, ρ² and verified inverse hold all of them, ``|b_i|`` is taken
as ``|b_i| + c_i`` (``c_i`` the most ``CB_i`` moves), and only the direct bound is used.
The quantity ``cond`` is the nominal robot's in the criterion's bracket and the view's in
the criterion over the tolerance box.

Both bounds hold over the whole box, so the constraint can answer ``FALSE`` (violated on
the whole box) where ``lower > cond_max``, ``TRUE`` where ``upper ≤ cond_max``.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from critera.errors import InputError
from critera.intervals import compare
from critera.intervals.rounding import nudge_down, nudge_up
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Constraint, Quantity

__version__ = "0.1.0"
__all__ = ["TABLE", "KAPPA_MIN", "Settings", "settings", "scaled_jacobian_inverse",
           "cond_point", "cond_bounds", "cond_interval", "register_quantities",
           "register_constraints"]

#: The problem-file table this plugin reads.
TABLE = "dexterity"
#: ``κ_F(A) ≥ n = 6`` for every nonsingular 6×6 matrix: the trivial lower bound.
KAPPA_MIN = 6.0
#: Iterations of the Krawczyk solves that enclose ``M⁻¹``.
SOLVE_ITERATIONS = 3
_KEYS = ("cond_max", "length")
_CACHE_ATTR = "_critera_dexterity_bounds"


# ---------------------------------------------------------------------------
# Settings: the [dexterity] table of the problem file
# ---------------------------------------------------------------------------

class Settings:
    """The ``[dexterity]`` table: ``cond_max`` (None when absent) and ``length`` (L, mm)."""

    __slots__ = ("cond_max", "length")

    def __init__(self, cond_max: float | None = None, length: float = 1.0):
        self.cond_max = cond_max
        self.length = length

    def __repr__(self):
        return f"Settings(cond_max={self.cond_max!r}, length={self.length!r})"


_DEFAULT = Settings()


def _positive(value, key: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(f"[{TABLE}] {key} must be a number, got {value!r}", where)
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"[{TABLE}] {key} must be a finite number > 0, got {value!r}", where)
    return v


def settings(problem) -> Settings:
    """The validated ``[dexterity]`` table of ``problem`` (defaults without one).

    Raises :class:`critera.errors.InputError` naming the problem file for an
    unknown key or a value that is not a finite positive number.
    """
    extra = getattr(problem, "extra", None) or {}
    table = extra.get(TABLE)
    if table is None:
        return _DEFAULT
    where = str(getattr(problem, "path", None) or "<problem>")
    if not isinstance(table, dict):
        raise InputError(f"[{TABLE}] must be a table with cond_max and/or length", where)
    unknown = sorted(set(table) - set(_KEYS))
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(unknown)} in [{TABLE}] "
                         f"(known: {', '.join(_KEYS)})", where)
    cond_max = table.get("cond_max")
    if cond_max is not None:
        cond_max = _positive(cond_max, "cond_max", where)
    length = _positive(table.get("length", 1.0), "length", where)
    return Settings(cond_max, length)


def _length(ctx) -> float:
    return settings(getattr(ctx, "problem", None)).length


# ---------------------------------------------------------------------------
# Point values
# ---------------------------------------------------------------------------

def scaled_jacobian_inverse(ctx, length: float = 1.0) -> np.ndarray:
    """``A = J⁻¹ · diag(1, 1, 1, 1/L, 1/L, 1/L)`` at the poses of a PointContext, (n, 6, 6)."""
    A = ctx.M / ctx.rho[:, :, None]
    if length != 1.0:
        A = A.copy()
        A[:, :, 3:] /= length
    return A


def cond_point(ctx) -> np.ndarray:
    """``κ_F(A)`` at each pose, in floating point (``numpy.linalg.cond``; inf where singular)."""
    A = scaled_jacobian_inverse(ctx, _length(ctx))
    with np.errstate(all="ignore"):
        return np.asarray(np.linalg.cond(A, "fro"), dtype=float)


# ---------------------------------------------------------------------------
# Rigorous bounds over boxes
# ---------------------------------------------------------------------------

def _sum(x, nudge, axis=-1, start=None):
    """A bound of the exact sum of ``x`` along ``axis`` (plus ``start``): upper with
    ``nudge = nudge_up`` (each addition rounded up), lower with ``nudge_down``."""
    x = np.moveaxis(np.asarray(x, float), axis, -1)
    acc = x[..., 0].copy() if start is None else nudge(start + x[..., 0])
    for j in range(1, x.shape[-1]):
        acc = nudge(acc + x[..., j])
    return acc


def _squares(lo, hi):
    """Bounds ``(s_lo, s_hi)`` of ``x²`` for every ``x ∈ [lo, hi]`` (nan bounds: [0, inf])."""
    with np.errstate(all="ignore"):
        mag = np.maximum(np.abs(lo), np.abs(hi))
        mig = np.where((lo > 0) | (hi < 0), np.minimum(np.abs(lo), np.abs(hi)), 0.0)
        bad = np.isnan(lo) | np.isnan(hi)
        s_hi = nudge_up(mag * mag)
        s_lo = np.maximum(nudge_down(mig * mig), 0.0)
    return np.where(bad, 0.0, s_lo), np.where(bad, np.inf, s_hi)


def _platform_norms_up(robot) -> np.ndarray:
    """Upper bounds of ``|b_i|²`` (6,)."""
    P = np.asarray(robot.platform, float)
    return _sum(nudge_up(P * P), nudge_up, axis=1)


def _rho2_arrays(ictx):
    r2 = ictx.rho2
    n = ictx.n
    lo = np.broadcast_to(np.asarray(r2.lo, float), (n, 6))
    hi = np.broadcast_to(np.asarray(r2.hi, float), (n, 6))
    bad = np.isnan(lo) | np.isnan(hi)
    lo = np.where(bad | ~(lo > 0.0), 0.0, lo)   # ρ² ≥ 0 always
    hi = np.where(bad, np.inf, hi)
    return lo, hi


def _inverse_enclosure(ictx, A_lo=None, A_hi=None, iterations=SOLVE_ITERATIONS):
    """``(X_lo, X_hi, ok)``: ``M⁻¹`` over each box ((n, 6, 6), ``[k, j] = (M⁻¹)[k, j]``) and
    where it was verified (then every matrix of the box is nonsingular).

    With ``A_lo, A_hi`` (``[column, leg]`` = ``Mᵀ``, matrices that also lie in the
    box's enclosure, e.g. the box's centre) the solves are for those matrices,
    with the box's preconditioner (see ``PreconditionedSystem.solve``)."""
    # the system is Mᵀ (shared with σ, τ): Mᵀ x = e_k <=> x = M⁻ᵀ e_k = row k of M⁻¹
    X_lo, X_hi, ok = ictx.system.inverse_rows(iterations=iterations, A_lo=A_lo, A_hi=A_hi)
    ok &= np.all(np.isfinite(X_lo) & np.isfinite(X_hi), axis=(1, 2))
    return X_lo, X_hi, ok


def _norm_bounds(M_lo, M_hi, r2_lo, r2_hi, X_lo, X_hi, ok, L, b2_hi):
    """Bounds ``(FA_lo, FA_hi, FI_lo, FI_hi)`` (n,) of ``‖A‖_F²`` and ``‖A⁻¹‖_F²`` from
    enclosures of M (row = leg), of ρ² ((n, 6), ``lo ≥ 0``) and of ``M⁻¹`` (verified
    where ``ok``; elsewhere ``‖A⁻¹‖_F² ∈ [0, inf]``)."""
    L2_lo, L2_hi = (1.0, 1.0) if L == 1.0 else (nudge_down(L * L), nudge_up(L * L))
    # ‖A‖_F² = 6 + Σ_i |CB_i × AB_i|² / (L² ρ_i²)
    sq_lo, sq_hi = _squares(M_lo[:, :, 3:], M_hi[:, :, 3:])
    m2_lo = np.maximum(_sum(sq_lo, nudge_down, axis=2), 0.0)   # |CB_i × AB_i|², (n, 6)
    m2_hi = _sum(sq_hi, nudge_up, axis=2)
    q_hi = np.where(r2_lo > 0.0, nudge_up(m2_hi / r2_lo), np.inf)
    q_hi = np.minimum(q_hi, b2_hi[None, :])             # ≤ |b_i|²
    q_lo = np.where(np.isfinite(r2_hi) & (r2_hi > 0.0),
                    np.maximum(nudge_down(m2_lo / r2_hi), 0.0), 0.0)
    if L != 1.0:
        q_hi = nudge_up(q_hi / L2_lo)
        q_lo = np.maximum(nudge_down(q_lo / L2_hi), 0.0)
    FA_hi = _sum(q_hi, nudge_up, axis=1, start=6.0)
    FA_lo = np.maximum(_sum(q_lo, nudge_down, axis=1, start=6.0), 6.0)
    # ‖A⁻¹‖_F² = Σ_kj s_k² (M⁻¹)_kj² ρ_j²
    x2_lo, x2_hi = _squares(X_lo, X_hi)                 # (n, 6, 6)
    t_hi = _sum(nudge_up(x2_hi * r2_hi[:, None, :]), nudge_up, axis=2)   # per row k, (n, 6)
    t_lo = np.maximum(_sum(np.maximum(nudge_down(x2_lo * r2_lo[:, None, :]), 0.0),
                           nudge_down, axis=2), 0.0)
    rot_hi, rot_lo = _sum(t_hi[:, 3:], nudge_up, axis=1), _sum(t_lo[:, 3:], nudge_down, axis=1)
    if L != 1.0:
        rot_hi = nudge_up(rot_hi * L2_hi)
        rot_lo = np.maximum(nudge_down(rot_lo * L2_lo), 0.0)
    FI_hi = nudge_up(_sum(t_hi[:, :3], nudge_up, axis=1) + rot_hi)
    FI_lo = np.maximum(nudge_down(_sum(t_lo[:, :3], nudge_down, axis=1) + rot_lo), 0.0)
    FI_hi = np.where(ok & ~np.isnan(FI_hi), FI_hi, np.inf)
    FI_lo = np.where(ok & ~np.isnan(FI_lo), FI_lo, 0.0)
    # F_A F_I = κ_F² ≥ 36
    FI_lo = np.maximum(FI_lo, np.where(np.isfinite(FA_hi), nudge_down(36.0 / FA_hi), 0.0))
    return FA_lo, FA_hi, FI_lo, FI_hi


def _kappa_bounds(FA_lo, FA_hi, FI_lo, FI_hi):
    """``κ_F = sqrt(‖A‖_F² ‖A⁻¹‖_F²)``, bounds (sqrt is correctly rounded)."""
    upper = nudge_up(np.sqrt(nudge_up(FA_hi * FI_hi)))
    lower = nudge_down(np.sqrt(np.maximum(nudge_down(FA_lo * FI_lo), 0.0)))
    upper = np.where(np.isnan(upper), np.inf, upper)
    lower = np.where(np.isnan(lower), KAPPA_MIN, np.maximum(lower, KAPPA_MIN))
    return lower, upper


def _iv(lo, hi):
    from critera.intervals.interval import Interval

    return Interval(lo, hi)


def _isum(ivs):
    out = ivs[0]
    for v in ivs[1:]:
        out = out + v
    return out


def _dkappa(M, r2, X, dM, dr2, L, FA, FI, kappa):
    """Enclosure (Interval (n,)) of a directional derivative ``κ'`` over the boxes.

    ``M, dM``: Interval (n, 6, 6) of M and of its derivative (row = leg); ``r2, dr2``:
    (n, 6) of ρ² and its derivative; ``X``: M⁻¹ over the boxes (verified); ``FA``,
    ``FI``, ``kappa``: Intervals (n,) of ‖A‖_F², ‖A⁻¹‖_F², κ over the boxes.

    ``κ² = F_A F_I`` gives ``κ' = κ (F_A'/(2F_A) + F_I'/(2F_I))`` with, for
    ``q_i = (ρ_i²)'/(2ρ_i²) = ρ_i'/ρ_i`` and ``m_i`` the moment part of row i of M,
    ``F_A'/2 = Σ_i (m_i·m_i' − q_i|m_i|²)/(L²ρ_i²)`` (the unit vectors u_i contribute
    nothing) and, from ``(A⁻¹)' = −S⁻¹(X M' X − X Q)D`` (``X M = I`` removes ``M``),
    ``F_I'/2 = −Σ_kj s_k² ρ_j² X_kj G_kj``, ``G = X M' X − X Q``.
    """
    from critera.intervals import functions as F
    from critera.intervals.matrix_products import matmul_interval_interval

    q = dr2 / (r2 * 2.0)                                     # (n, 6)
    m, dm = M[:, :, 3:], dM[:, :, 3:]
    mdm = _isum([m[:, :, c] * dm[:, :, c] for c in range(3)])
    mm = _isum([F.sqr(m[:, :, c]) for c in range(3)])
    terms = (mdm - q * mm) / r2
    hFA = _isum([terms[:, i] for i in range(6)])
    if L != 1.0:
        hFA = hFA / (_iv(np.float64(L), np.float64(L)) ** 2)
    P_lo, P_hi = matmul_interval_interval(X.lo, X.hi, dM.lo, dM.hi)
    G_lo, G_hi = matmul_interval_interval(P_lo, P_hi, X.lo, X.hi)
    G = _iv(G_lo, G_hi) - X * q[:, None, :]
    W = X * G * r2[:, None, :]                               # (n, 6, 6)
    rows = [_isum([W[:, k, j] for j in range(6)]) for k in range(6)]
    rot = _isum(rows[3:])
    if L != 1.0:
        rot = rot * (_iv(np.float64(L), np.float64(L)) ** 2)
    hFI = -(_isum(rows[:3]) + rot)
    return kappa * (hFA / FA + hFI / FI)


def _mean_value(ictx, L, b2_hi, M_lo, M_hi, r2_lo, r2_hi, X_lo, X_hi, ok, FA, FI, kappa):
    """``κ(c) + [∂_φκ](φ − φ_c) + [∂_Tκ](T − T_c)`` over each box: ``(lo, hi, valid)``,
    or None where the context offers no prepared trigonometric forms.

    On a box whose matrices are all nonsingular (the verified inverse), κ is smooth
    and the mean-value theorem along the segment from the centre c = (φ_c, T_c)
    holds with the derivatives enclosed over the whole box (:func:`_dkappa`); κ(c)
    is the bound of the thin centre box ({φ_c} × {T_c}, or × the box's T-cell when
    the context has no time data), whose inverse is verified with the box's
    preconditioner.  Asymptotically exact for narrow boxes, where the direct
    bound overestimates by a first-order term.
    """
    prep = getattr(ictx, "prepared_forms", None)
    dprep = getattr(ictx, "prepared_derivatives", None)
    if prep is None or dprep is None:
        return None
    n, time = ictx.n, ictx.time
    phi = ictx.pose["phi"]
    plo = np.broadcast_to(np.asarray(phi.lo, float), (n,))
    phi_hi = np.broadcast_to(np.asarray(phi.hi, float), (n,))
    c = 0.5 * plo + 0.5 * phi_hi
    r = nudge_up(np.maximum(c - plo, phi_hi - c))
    dT = None
    if time is not None:
        dT = ictx.prepared_time_derivatives
        if dT is None:
            return None
        centre = ictx.prepared_centre_forms
    else:
        centre = prep

    def bcast(pair):
        return tuple(np.ascontiguousarray(np.broadcast_to(a, (n, 7, 6))) for a in pair)

    # the centre: a thin box, bounded directly
    f_lo, f_hi = bcast(centre.over(c[:, None, None], c[:, None, None]))
    Xc_lo, Xc_hi, okc = _inverse_enclosure(ictx, f_lo[:, :6, :], f_hi[:, :6, :], iterations=2)
    rc_lo = np.maximum(f_lo[:, 6, :], 0.0)
    parts = _norm_bounds(f_lo[:, :6, :].transpose(0, 2, 1), f_hi[:, :6, :].transpose(0, 2, 1),
                         rc_lo, f_hi[:, 6, :], Xc_lo, Xc_hi, okc, L, b2_hi)
    kc_lo, kc_hi = _kappa_bounds(*parts)
    valid = ok & okc & np.all(r2_lo > 0.0, axis=1)
    if not valid.any():
        return None
    # the derivatives over the whole box
    sel = np.flatnonzero(valid)
    Mi = _iv(M_lo[sel], M_hi[sel])
    r2 = _iv(r2_lo[sel], r2_hi[sel])
    Xi = _iv(X_lo[sel], X_hi[sel])
    FA, FI, kappa = FA[sel], FI[sel], kappa[sel]
    lo_s, hi_s = plo[sel, None, None], phi_hi[sel, None, None]

    def derivative(prepared):
        if np.ndim(prepared.r_lo) and np.shape(prepared.r_lo)[0] == n and n > 1:
            prepared = prepared.take(sel)
        d_lo, d_hi = prepared.over(lo_s, hi_s)
        d_lo = np.broadcast_to(d_lo, (sel.size, 7, 6))
        d_hi = np.broadcast_to(d_hi, (sel.size, 7, 6))
        dM = _iv(d_lo[:, :6, :].transpose(0, 2, 1), d_hi[:, :6, :].transpose(0, 2, 1))
        dr2 = _iv(d_lo[:, 6, :], d_hi[:, 6, :])
        return _dkappa(Mi, r2, Xi, dM, dr2, L, FA, FI, kappa)

    total = _iv(kc_lo[sel], kc_hi[sel]) + derivative(dprep) * _iv(-r[sel], r[sel])
    if dT is not None:
        tr = np.broadcast_to(np.asarray(time.T_rad, float), (n,))[sel]
        total = total + derivative(dT) * _iv(-tr, tr)
    lo = np.full(n, -np.inf)
    hi = np.full(n, np.inf)
    t_lo, t_hi = np.asarray(total.lo, float), np.asarray(total.hi, float)
    good = ~(np.isnan(t_lo) | np.isnan(t_hi))
    lo[sel[good]] = t_lo[good]
    hi[sel[good]] = t_hi[good]
    valid = np.zeros(n, bool)
    valid[sel[good]] = True
    return lo, hi, valid


def _actual_box(ictx):
    """The tolerance box where ``ictx`` is the view over it (``ictx.actual is ictx``: its
    M, ρ² and system hold every robot within the tolerances at every pose within the
    tracking box), else None."""
    box = getattr(ictx, "tolerance_box", None)
    return box if box is not None and getattr(ictx, "actual", None) is ictx else None


def _over_tolerances(ictx):
    """The context over the tolerance and tracking boxes where there is one (``ictx.actual``),
    else ``ictx`` itself."""
    return getattr(ictx, "actual", ictx)


def cond_bounds(ictx, length: float | None = None, mean_value: bool = True):
    """``(lower, upper)`` float arrays (n,): ``lower ≤ κ_F(A) ≤ upper`` at every pose of
    every box of the IntervalContext ``ictx`` (see the module docstring); for every robot
    within the tolerances at every pose within the tracking box where ``ictx`` is the view
    over them (``ictx.actual``: the direct bound, from its M, ρ² and system).

    ``mean_value=False`` gives the direct bound only (for tests and comparisons).
    Cached on the context (the criterion and the constraint share one computation).
    """
    L = _length(ictx) if length is None else float(length)
    cache = ictx.__dict__.setdefault(_CACHE_ATTR, {})
    key = (L, bool(mean_value))
    if key in cache:
        return cache[key]
    n = ictx.n
    b2_hi = _platform_norms_up(ictx.robot)
    box = _actual_box(ictx)
    if box is not None:  # every robot of the tolerance box: |b'_i| ≤ |b_i| + c_i
        reach = nudge_up(np.asarray(box.norm_b, float) + np.asarray(box.platform_shift, float))
        b2_hi = nudge_up(reach * reach)
        mean_value = False  # the derivatives are the nominal robot's
    with np.errstate(all="ignore"):
        M_lo, M_hi = ictx.M_arrays                      # (n, 6, 6), row = leg
        r2_lo, r2_hi = _rho2_arrays(ictx)               # (n, 6)
        X_lo, X_hi, ok = _inverse_enclosure(ictx)
        parts = _norm_bounds(M_lo, M_hi, r2_lo, r2_hi, X_lo, X_hi, ok, L, b2_hi)
        lower, upper = _kappa_bounds(*parts)
        if mean_value and ok.any():
            FA_lo, FA_hi, FI_lo, FI_hi = parts
            mv = _mean_value(ictx, L, b2_hi, M_lo, M_hi, r2_lo, r2_hi, X_lo, X_hi, ok,
                             _iv(FA_lo, FA_hi), _iv(FI_lo, FI_hi), _iv(lower, upper))
            if mv is not None:
                mv_lo, mv_hi, valid = mv
                lower = np.where(valid, np.maximum(lower, mv_lo), lower)
                upper = np.where(valid, np.minimum(upper, mv_hi), upper)
        lower = np.minimum(lower, upper)  # both are valid bounds: never inverted
    out = (np.broadcast_to(lower, (n,)).copy(), np.broadcast_to(upper, (n,)).copy())
    cache[key] = out
    return out


def cond_interval(ictx):
    """``cond`` over each box as an interval of the context's backend, shape (n,)."""
    lo, hi = cond_bounds(ictx)
    return ictx.B.interval(lo, hi)


# ---------------------------------------------------------------------------
# The cond_max constraint
# ---------------------------------------------------------------------------

def _cond_max(ctx) -> float:
    c = settings(ctx.problem).cond_max
    if c is None:  # pragma: no cover - the constraint is enabled only with cond_max
        raise InputError(f"[{TABLE}] cond_max is not set", str(getattr(ctx.problem, "path", "")))
    return c


def _enabled(problem) -> bool:
    return settings(problem).cond_max is not None


def _constraint_point(ctx) -> np.ndarray:
    c = cond_point(ctx)
    return np.asarray(c <= _cond_max(ctx), bool)  # nan: violated


def _constraint_classify(ictx) -> np.ndarray:
    cmax = _cond_max(ictx)
    lo, hi = cond_bounds(_over_tolerances(ictx))
    out = np.where(hi <= cmax, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[lo > cmax] = compare.FALSE
    return out


def _constraint_explain(ctx, i: int) -> str:
    c = float(cond_point(ctx)[i])
    L = _length(ctx)
    scale = "" if L == 1.0 else f", rotations scaled by length {L:g}"
    return (f"dexterity: cond = {c:.6g} > cond_max {_cond_max(ctx):g} "
            f"(Frobenius condition number of J⁻¹{scale})")


# ---------------------------------------------------------------------------
# Hooks
# ---------------------------------------------------------------------------

@hookimpl
def register_quantities(register):
    register(Quantity(
        "cond",
        point=cond_point,
        interval=cond_interval,
        description="Frobenius-norm condition number ‖J⁻¹‖_F·‖J‖_F of the inverse Jacobian "
                    "(rotational columns / [dexterity] length); the interval is rigorous, "
                    "+inf where the inverse is not verified",
        problem_tables=(TABLE,),
    ))


@hookimpl
def register_constraints(register):
    register(Constraint(
        "cond_max",
        point=_constraint_point,
        classify=_constraint_classify,
        explain=_constraint_explain,
        description="cond ≤ [dexterity] cond_max (Frobenius condition number of J⁻¹)",
        enabled=_enabled,
        problem_tables=(TABLE,),
    ))
