"""Interval kinematics on a segment as the controller executes it (x y z + roll pitch yaw).

Between two blocks ``q0`` and ``q1`` (six world coordinates: x y z of the platform
origin, roll A, pitch B, yaw C in degrees) the controller passes through
``q(s) = q0 + s·(q1 − q0)``, ``s ∈ [0, 1]``, with ``R(s) = Rz(C)·Ry(B)·Rx(A)``.
:func:`segment_forms` encloses, over boxes ``s ∈ [s_lo, s_hi]`` of many segments at
once, the 42 quantities the kinematics is built from (docs/conventions.md): for each
leg i the three components of ``AB_i = D_i + CB_i`` (``D_i = P − A_i``,
``CB_i = R·b_i``), the three of ``CB_i × AB_i = CB_i × D_i`` and
``ρ_i² = |D_i|² + |b_i|² + 2 D_i·CB_i`` — each as the intersection of its direct
enclosure over the box and its centred form ``f(s_c) + f'([s])·([s] − s_c)`` (the
derivative in s by the chain rule through the three angles), so the bounds tighten
quadratically as the boxes are bisected.

:func:`segment_context` turns them into an
:class:`~critera.kinematics.IntervalContext` (the forms given as constants in φ), whose
``rho``, ``det``, ``det_n``, ``tau`` — and every constraint and criterion built on them —
then enclose the values at every pose of the box.  Every operation is one of the
interval backend's (outward rounding); the program's numbers, the robot's joints and
π/180 enter as enclosures.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from critera.evaluation import broadcast_interval
from critera.kinematics import IntervalContext
from critera.intervals.rounding import nudge_up
from critera.intervals.trigforms import constant_over, prepare_constant


def _col(iv):
    """(n,) -> (n, 1), to broadcast against the six legs."""
    return iv.reshape((-1, 1))


def _rotation(B, ang, derivatives: bool = True):
    """``R = Rz(c)·Ry(b)·Rx(a)`` and its three partial derivatives, entry by entry
    (3 × 3 nested lists of intervals (n,)), from the angle enclosures ``ang = (a, b, c)``
    (not ``derivatives``: R alone)."""
    a, b, c = ang
    ca, sa, cb, sb, cc, sc = B.cos(a), B.sin(a), B.cos(b), B.sin(b), B.cos(c), B.sin(c)
    sbsa, sbca = sb * sa, sb * ca
    R = [[cc * cb, cc * sbsa - sc * ca, cc * sbca + sc * sa],
         [sc * cb, sc * sbsa + cc * ca, sc * sbca - cc * sa],
         [-sb, cb * sa, cb * ca]]
    if not derivatives:
        return R
    zero = ca * 0.0
    # ∂R/∂a = R·[e_x]×: column 0 zero, column 1 = R[:, 2], column 2 = −R[:, 1]
    Ra = [[zero, R[r][2], -R[r][1]] for r in range(3)]
    # ∂R/∂b, by hand
    cbsa, cbca = cb * sa, cb * ca
    Rb = [[-(cc * sb), cc * cbsa, cc * cbca],
          [-(sc * sb), sc * cbsa, sc * cbca],
          [-cb, -sbsa, -sbca]]
    # ∂R/∂c = [e_z]×·R: row 0 = −R[1, :], row 1 = R[0, :], row 2 zero
    Rc = [[-R[1][k] for k in range(3)], [R[0][k] for k in range(3)], [zero, zero, zero]]
    return R, Ra, Rb, Rc


def _select(B, mask, a, b):
    """``a`` where ``mask`` (n,), else ``b`` (intervals (n,))."""
    return B.interval(np.where(mask, np.asarray(a.lo), np.asarray(b.lo)),
                      np.where(mask, np.asarray(a.hi), np.asarray(b.hi)))


def _pose(B, Q0, DQ, S, k, arcs=None):
    """Position (3 intervals (n,)) and angles in radians over ``S`` (interval (n,)):
    ``Q0 + S·DQ`` (Q0, DQ lists of six intervals (n,)); ``k`` encloses π/180.  Rows of
    ``arcs`` (float (n, 6), nan rows: lines) follow their arc in x, y
    (:func:`critera.verify.arcs.arc_position`).  Also the derivatives of x, y, z in s."""
    P = [Q0[j] + S * DQ[j] for j in range(3)]
    dP = [DQ[j] for j in range(3)]
    ang = [(Q0[j] + S * DQ[j]) * k for j in range(3, 6)]
    if arcs is not None:
        is_arc = np.isfinite(arcs[:, 0])
        if is_arc.any():
            from critera.verify.arcs import arc_position

            x, y, dx, dy = arc_position(B, np.where(is_arc[:, None], arcs, 1.0), S)
            P[0], P[1] = _select(B, is_arc, x, P[0]), _select(B, is_arc, y, P[1])
            dP[0], dP[1] = _select(B, is_arc, dx, dP[0]), _select(B, is_arc, dy, dP[1])
    return P, ang, dP


def _quantities(B, robot, P, ang, DQ=None, k=None, dPs=None):
    """The 42 quantities over the boxes (lists ``ab``, ``cross`` of three (n, 6)
    intervals and ``rho2`` (n, 6)); with ``DQ`` (and ``dPs``, the derivatives of the
    position) also their derivatives in s."""
    if DQ is None:
        R = _rotation(B, ang, derivatives=False)
    else:
        R, Ra, Rb, Rc = _rotation(B, ang)
    b = np.asarray(robot.platform, float)  # (6, 3): exact points
    A = np.asarray(robot.base, float)
    CB = [sum((_col(R[r][j]) * b[None, :, j] for j in range(1, 3)), _col(R[r][0]) * b[None, :, 0])
          for r in range(3)]
    D = [_col(P[r]) - A[None, :, r] for r in range(3)]
    i1, i2 = (1, 2, 0), (2, 0, 1)
    cross = [CB[i1[r]] * D[i2[r]] - CB[i2[r]] * D[i1[r]] for r in range(3)]
    ab = [D[r] + CB[r] for r in range(3)]
    bi = B.interval(b, b)
    norm_b = B.sqr(bi[:, 0]) + B.sqr(bi[:, 1]) + B.sqr(bi[:, 2])  # |b_i|², (6,)
    rho2 = (B.sqr(D[0]) + B.sqr(D[1]) + B.sqr(D[2])) + norm_b[None, :] \
        + (D[0] * CB[0] + D[1] * CB[1] + D[2] * CB[2]) * 2.0
    if DQ is None:
        return ab, cross, rho2, None
    ka, kb, kc = (DQ[j] * k for j in range(3, 6))
    dR = [[ka * Ra[r][j] + kb * Rb[r][j] + kc * Rc[r][j] for j in range(3)] for r in range(3)]
    dCB = [sum((_col(dR[r][j]) * b[None, :, j] for j in range(1, 3)),
               _col(dR[r][0]) * b[None, :, 0]) for r in range(3)]
    dP = [_col(DQ[r] if dPs is None else dPs[r]) for r in range(3)]
    dcross = [dCB[i1[r]] * D[i2[r]] - dCB[i2[r]] * D[i1[r]]
              + CB[i1[r]] * dP[i2[r]] - CB[i2[r]] * dP[i1[r]] for r in range(3)]
    dab = [dP[r] + dCB[r] for r in range(3)]
    drho2 = ((ab[0] * dP[0] + ab[1] * dP[1] + ab[2] * dP[2])
             + (D[0] * dCB[0] + D[1] * dCB[1] + D[2] * dCB[2])) * 2.0
    return ab, cross, rho2, (dab, dcross, drho2)


def _stack(B, ab, cross, rho2):
    """The 42 quantities as one interval (n, 7, 6): rows AB, CB × AB, ρ² (the layout of
    :func:`critera.kinematics.trig_forms`)."""
    parts = [q.reshape((-1, 1, 6)) for q in (*ab, *cross, rho2)]
    return B.concatenate(parts, axis=1)


def segment_forms(B, robot, q0, q1, s_lo, s_hi, parts: bool = False, arcs=None,
                  centred: bool = True):
    """Enclosures (interval (n, 7, 6)) of the 42 quantities over each box
    ``s ∈ [s_lo[i], s_hi[i]]`` of the segment from ``q0[i]`` to ``q1[i]`` (float
    arrays (n, 6): x y z, A B C in degrees; ``0 ≤ s_lo ≤ s_hi ≤ 1``); the rows of
    ``arcs`` that are not nan follow their arc in x, y (:mod:`critera.verify.arcs`).

    Guarantee: for every s in the box, the exact quantities at the pose ``q0 + s(q1 − q0)``
    (real arithmetic on the floats given) lie in the intervals returned: the direct
    enclosure and the centred form both contain them, hence their intersection.

    With ``parts``: ``(forms, centre, slope, r)``, also the quantities at the boxes'
    midpoints ``s_c``, their derivatives in s over the boxes and ``r ≥ |s − s_c|``.
    ``centred`` False: the direct enclosure alone (no derivatives, no centred form; not
    with ``parts``), which holds as well, only looser."""
    q0 = np.asarray(q0, float)
    q1 = np.asarray(q1, float)
    s_lo = np.asarray(s_lo, float)
    s_hi = np.asarray(s_hi, float)
    Q0 = [B.interval(q0[:, j].copy(), q0[:, j].copy()) for j in range(6)]
    Q1 = [B.interval(q1[:, j].copy(), q1[:, j].copy()) for j in range(6)]
    DQ = [Q1[j] - Q0[j] for j in range(6)]  # outward: the exact difference inside
    k = B.pi() / B.constant(180)
    S = B.interval(s_lo, s_hi)
    P, ang, dP = _pose(B, Q0, DQ, S, k, arcs)
    if not centred:
        return _stack(B, *_quantities(B, robot, P, ang)[:3])
    ab, cross, rho2, d = _quantities(B, robot, P, ang, DQ, k, dP)
    direct = _stack(B, ab, cross, rho2)
    thin = s_lo == s_hi
    if np.all(thin):
        if parts:
            return direct, direct, direct * 0.0, np.zeros(s_lo.shape)
        return direct
    mid = 0.5 * s_lo + 0.5 * s_hi
    r = nudge_up(np.maximum(mid - s_lo, s_hi - mid))  # [s] − s_c ⊆ [−r, r]
    Pc, angc, _ = _pose(B, Q0, DQ, B.interval(mid, mid), k, arcs)
    centre = _stack(B, *_quantities(B, robot, Pc, angc)[:3])
    slope = _stack(B, *d)
    spread = B.interval(-r, r).reshape((-1, 1, 1))
    centred = centre + slope * spread
    if parts:
        return B.intersect(direct, centred), centre, slope, r
    return B.intersect(direct, centred)


def segment_axis_components(B, robot, q0, q1, s_lo, s_hi, axes, arcs=None, rho2=None):
    """Enclosures (interval (n, 6)) of ``f_i = AB_i·(R a_i) / ρ_i`` (``a_i``: float (6, 3),
    fixed in the platform frame) over each box ``s ∈ [s_lo[i], s_hi[i]]`` of the segments
    (as :func:`segment_forms`).

    Guarantee: for every s of the box the exact value at the pose ``q0 + s(q1 − q0)``
    lies in the result: the direct enclosure (``AB_i·(R a_i) = (P − A_i)·(R a_i) + b_i·a_i``,
    R being orthogonal, over ``ρ_i``) and the centred form ``f(s_c) + f'([s])·([s] − s_c)``,
    ``f' = d'/ρ − d·(ρ²)'/(2ρ³)`` with ``d' = P'·(R a) + (P − A)·(R' a)``, both contain
    it, hence their intersection (the centred form tightens quadratically as the boxes
    are halved).  ``rho2``: ``(box, centre, slope)`` of ``ρ²`` (intervals (n, 6), as
    :func:`segment_forms` with ``parts`` gives them), computed here when not given."""
    q0 = np.asarray(q0, float)
    q1 = np.asarray(q1, float)
    s_lo = np.asarray(s_lo, float)
    s_hi = np.asarray(s_hi, float)
    a = np.asarray(axes, float)
    Q0 = [B.interval(q0[:, j].copy(), q0[:, j].copy()) for j in range(6)]
    DQ = [B.interval(q1[:, j].copy(), q1[:, j].copy()) - Q0[j] for j in range(6)]
    k = B.pi() / B.constant(180)
    A = np.asarray(robot.base, float)
    b = B.interval(np.asarray(robot.platform, float), np.asarray(robot.platform, float))
    ai = B.interval(a.copy(), a.copy())
    ba = b[:, 0] * ai[:, 0] + b[:, 1] * ai[:, 1] + b[:, 2] * ai[:, 2]  # b_i·a_i, (6,)

    def rotate(M):  # M·a_i per component: three (n, 6)
        return [sum((_col(M[r][j]) * a[None, :, j] for j in range(1, 3)),
                    _col(M[r][0]) * a[None, :, 0]) for r in range(3)]

    def value(S, with_slope):
        P, ang, dP = _pose(B, Q0, DQ, S, k, arcs)
        R, Ra, Rb, Rc = _rotation(B, ang)
        Rv = rotate(R)
        D = [_col(P[r]) - A[None, :, r] for r in range(3)]
        dot = D[0] * Rv[0] + D[1] * Rv[1] + D[2] * Rv[2] + ba[None, :]
        if rho2 is None:
            _, _, r2, d = _quantities(B, robot, P, ang, DQ if with_slope else None, k,
                                      dP if with_slope else None)
            dr2 = None if d is None else d[2]
        else:
            r2, dr2 = (rho2[0], rho2[2]) if with_slope else (rho2[1], None)
        rho = B.sqrt(r2)
        f = B.div(dot, rho)
        if not with_slope:
            return f, None
        ka, kb, kc = (DQ[j] * k for j in range(3, 6))
        dR = [[ka * Ra[r][j] + kb * Rb[r][j] + kc * Rc[r][j] for j in range(3)] for r in range(3)]
        dRv = rotate(dR)
        dPc = [_col(dP[r]) for r in range(3)]
        ddot = (dPc[0] * Rv[0] + dPc[1] * Rv[1] + dPc[2] * Rv[2]) \
            + (D[0] * dRv[0] + D[1] * dRv[1] + D[2] * dRv[2])
        slope = B.div(ddot, rho) - B.div(dot * dr2, (r2 * rho) * 2.0)
        return f, slope

    with np.errstate(all="ignore"):
        direct, slope = value(B.interval(s_lo, s_hi), True)
        if np.all(s_lo == s_hi):
            return direct
        mid = 0.5 * s_lo + 0.5 * s_hi
        r = nudge_up(np.maximum(mid - s_lo, s_hi - mid))
        centre, _ = value(B.interval(mid, mid), False)
        centred = centre + slope * B.interval(-r, r).reshape((-1, 1))
    c_lo, c_hi = np.asarray(centred.lo, float), np.asarray(centred.hi, float)
    undefined = np.isnan(c_lo) | np.isnan(c_hi)  # no centred form there: the direct one alone
    centred = B.interval(np.where(undefined, -np.inf, c_lo), np.where(undefined, np.inf, c_hi))
    return B.intersect(direct, centred)


def segment_pose(B, q0, q1, s_lo, s_hi, arcs=None) -> dict:
    """Enclosures of critera's pose names over the boxes, for the quantities and the
    wrench that read them: ``x y z`` the interpolated position; ``psi`` and ``phi``
    in ``[−π, π]``, ``theta`` in ``[0, π]`` (a program fixes the z-x-z angles only
    through R: every pose has angles there)."""
    q0 = np.asarray(q0, float)
    q1 = np.asarray(q1, float)
    n = q0.shape[0]
    S = B.interval(np.asarray(s_lo, float), np.asarray(s_hi, float))
    out = {}
    Q0 = [B.interval(q0[:, j].copy(), q0[:, j].copy()) for j in range(3)]
    DQ = [B.interval(q1[:, j].copy(), q1[:, j].copy()) - Q0[j] for j in range(3)]
    P = [Q0[j] + S * DQ[j] for j in range(3)]
    if arcs is not None and np.isfinite(arcs[:, 0]).any():
        from critera.verify.arcs import arc_position

        is_arc = np.isfinite(arcs[:, 0])
        x, y, _, _ = arc_position(B, np.where(is_arc[:, None], arcs, 1.0), S)
        P[0], P[1] = _select(B, is_arc, x, P[0]), _select(B, is_arc, y, P[1])
    for j, name in enumerate("xyz"):
        out[name] = P[j]
    hi_pi = float(np.asarray(B.pi().hi))
    out["psi"] = B.interval(np.full(n, -hi_pi), np.full(n, hi_pi))
    out["phi"] = B.interval(np.full(n, -hi_pi), np.full(n, hi_pi))
    out["theta"] = B.interval(np.zeros(n), np.full(n, hi_pi))
    return out


class SegmentContext(IntervalContext):
    """An :class:`~critera.kinematics.IntervalContext` whose forms do not depend on φ and
    whose "time" is the segment parameter s: the forms at the boxes' midpoints and their
    derivatives in s (prepared, constant in φ) are given, so its mean-value form of τ in
    (T, φ) is the mean-value form in s (the φ-derivatives are zero)."""

    def __init__(self, *args, centre=None, slope=None, boxes=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._segment = (centre, slope)  # raw intervals (n, 7, 6), prepared on first use
        self._segment_prepared: dict = {}
        #: ``(q0, q1, s_lo, s_hi, arcs)``: the segments and their boxes of s
        self.boxes = boxes

    def leg_along_platform(self, axes):
        """``u_i·(R a_i)`` over each box of s (:func:`segment_axis_components`): the
        orientation comes from the interpolated roll, pitch and yaw, not from z-x-z
        angles (which a program does not fix)."""
        q0, q1, s_lo, s_hi, arcs = self.boxes
        centre, slope = self._segment
        rho2 = None
        if centre is not None and slope is not None:
            rho2 = (self.rho2, centre[:, 6, :], slope[:, 6, :])
        return segment_axis_components(self.B, self.robot, q0, q1, s_lo, s_hi, axes, arcs, rho2)

    @property
    def _constant_forms(self) -> bool:
        """True where the forms' preparation is the numpy backend's (:func:`prepare`):
        then forms constant in φ are prepared, and bounded, without its trigonometry
        (:func:`~critera.intervals.trigforms.prepare_constant`, the same floats)."""
        return self.B.name == "numpy" and self.B.prepare_trig_forms is not None

    def _prepare_constant(self, iv):
        """``B.prepare_trig_forms(0, 0, iv)``: the forms ``iv`` (constant in φ) prepared."""
        if self._constant_forms:
            return prepare_constant(iv.lo, iv.hi)
        zeros = np.zeros(np.shape(iv.lo))
        zero = self.B.interval(zeros, zeros)
        return self.B.prepare_trig_forms(zero, zero, iv)

    @cached_property
    def prepared_forms(self):
        """The forms (α = β = 0: constant in φ) prepared, as the base class prepares
        them, bit for bit (or None without ``prepare_trig_forms``)."""
        if not self._constant_forms or "prepared" in self.shared:
            return self._prepared("prepared", derivative=False)
        return self._prepare_constant(self.forms[2])

    @cached_property
    def prepared_derivatives(self):
        """Their derivatives in φ (zero), prepared the same way (or None)."""
        if not self._constant_forms or "prepared_d" in self.shared:
            return self._prepared("prepared_d", derivative=True)
        return self._prepare_constant(self.forms[2] * 0.0)

    @cached_property
    def _trig_all(self):
        """The 42 forms over the φ boxes (n, 7, 6): constant in φ, so the prepared
        forms' bounds over any φ-box (:func:`~critera.intervals.trigforms.constant_over`,
        the bounds :meth:`~critera.intervals.trigforms.PreparedForms.over` gives)."""
        if not self._constant_forms:
            return IntervalContext._trig_all.func(self)
        return self.B.wrap(*constant_over(self.prepared_forms))

    def _segment_forms(self, which: int):
        if which not in self._segment_prepared:
            iv = self._segment[which]
            self._segment_prepared[which] = None if iv is None else self._prepare_constant(iv)
        return self._segment_prepared[which]

    @property
    def _prepared_dT(self):
        return self._segment_forms(1)

    @property
    def _prepared_centre(self):
        return self._segment_forms(0)


def segment_context(funcs, q0, q1, s_lo, s_hi, T=None, arcs=None,
                    centred: bool = True, nominal: bool = False) -> IntervalContext:
    """An :class:`~critera.kinematics.IntervalContext` over the boxes (see
    :func:`segment_forms`), with the problem's wrench and thresholds; its cached
    quantities enclose the point kinematics at every pose of each box.  With a constant
    load, τ is also bounded by its mean-value form in s (σ' from ``Mᵀσ' = −M'ᵀσ``).
    ``centred`` False: the forms are the direct enclosures alone (cheaper, looser, as
    rigorous), and τ has no mean-value form.  ``nominal``: without the tolerance and
    tracking boxes (``actual`` is the context itself: the nominal robot at the poses)."""
    from critera.kinematics import TimeData

    B = funcs.backend
    problem = funcs.problem
    n = np.asarray(q0).shape[0]
    if centred:
        gamma, centre, slope, r = segment_forms(B, problem.robot, q0, q1, s_lo, s_hi,
                                                parts=True, arcs=arcs)
    else:
        gamma = segment_forms(B, problem.robot, q0, q1, s_lo, s_hi, arcs=arcs, centred=False)
    zeros = np.zeros(np.shape(gamma.lo))
    zero = B.interval(zeros, zeros)
    pose = segment_pose(B, q0, q1, s_lo, s_hi, arcs)
    if T is None:
        T = B.interval(np.asarray(s_lo, float), np.asarray(s_hi, float))
    env = dict(pose, T=T)
    W = [broadcast_interval(B, w.interval(env, B), n) for w in funcs.wrench]
    prep = B.prepare_trig_forms
    constant_load = centred and problem.wrench.is_constant and prep is not None
    time = None
    extra = {}
    if constant_load:  # dW/ds = 0: the mean-value form of τ in s
        zero_n = B.interval(np.zeros(n), np.zeros(n))
        time = TimeData({}, {}, np.asarray(r, float), W, [zero_n] * 6)
        extra = dict(centre=centre, slope=slope)
    # the forms do not depend on φ (α = β = 0): det M by elimination
    return SegmentContext(problem.robot, pose, W, T, B, problem.det_min, problem,
                          shared={"det_poly": None}, mean_value=constant_load, time=time,
                          det_rel_min=problem.det_rel_min, forms=(zero, zero, gamma),
                          boxes=(np.asarray(q0, float), np.asarray(q1, float),
                                 np.asarray(s_lo, float), np.asarray(s_hi, float), arcs),
                          tolerance_box=None if nominal else funcs.geometry_box, **extra)
