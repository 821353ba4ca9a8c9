"""The kinematics and statics over the tolerance and tracking boxes: :class:`ActualView`.

A robot with ``[tolerance]`` on its joints, or a problem with ``[tracking]``, is certified
for every *actual* robot ``r`` of the tolerance box (each coordinate of ``A_i`` within
``± ta_i``, of ``b_i`` within ``± tb_i``) at every *actual* pose ``p'`` of the tracking box
of the commanded pose ``p`` (each of x, y, z within ``± tp``, each of ψ, θ, φ within
``± δ``).  The context ``ctx`` encloses the quantities of the nominal robot ``r0`` at the
commanded poses of its boxes; the actual ones are enclosed as those plus a perturbation
bounded over the boxes, which keeps them nearly as tight as the nominal ones whatever the
width of the boxes.  With ``A = Mᵀ`` (column i: leg i's ``AB_i`` and ``CB_i × AB_i``) and
``E = A(r, p') − A(r0, p)`` (:class:`~critera.model.tolerance.GeometryBox` holds the bounds,
each rounded up):

- ``AB'_i − AB_i = dC − dA_i + R'·db_i + (R' − R)·b_i``: each coordinate within
  ``a_i = tp + ta_i + √3·tb_i + 3δ·|b_i|`` (``|(R' − R)·b_i| ≤ 3δ·|b_i|``,
  :mod:`critera.model.tolerance`), its norm within ``m_i = √3·(ta_i + tb_i + tp) +
  3δ·|b_i|``;
- the moment column ``CB × AB = CB × D`` (``D = C − A_i``): ``CB'×D' − CB×D = δCB × D' +
  CB × δD`` with ``|δCB| = |R'·db_i + (R' − R)·b_i| ≤ c_i = √3·tb_i + 3δ·|b_i|`` and
  ``δD = dC − dA_i``, two coordinates of which have norm at most ``d_i = √2·(tp + ta_i)``;
  since ``|(u × v)_k| ≤ |u|·|v_⊥k|`` (``v_⊥k``: v without its coordinate k), coordinate k
  is within ``n_ik = c_i·(|D_⊥k| + d_i) + |b_i|·d_i``, ``|D_⊥k|`` bounded from the box's
  partial pose.  So each entry of column i of ``E`` lies in ``[−a_i, a_i]`` (rows 0..2)
  or ``[−n_ik, n_ik]`` (rows 3..5), and ``A_r ∈ [A_rob] = [A_nom] + [E]``;
- ρ: ``|ρ_i(r, p') − ρ_i(r0, p)| ≤ m_i``, so ``ρ_act = ρ_nom + [−m_i, m_i]``;
- σ: with the same wrench ``W`` (the load as the problem states it, at the commanded
  pose), ``A_r (σ_r − σ_0) = W − A_r σ_0 = −E σ_0``, so ``σ_r − σ_0`` lies in the verified
  solution set ``Δσ`` of ``[A_rob] x = −[E][σ_nom]`` and ``σ_act = σ_nom + Δσ``;
- τ: ``τ_r − τ_0 = (ρ_r − ρ_0) σ_r + ρ_0 (σ_r − σ_0)``, so
  ``τ_act = τ_nom + [−m, m]·σ_act + ρ_nom·Δσ`` (intersected with ``ρ_act·σ_act``);
- det M: along ``A_t = A_0 + t·E`` (t ∈ [0, 1]; each ``A_t`` lies in the interval matrix
  ``[A_rob]``, which holds ``A_0`` and ``A_r`` and is convex), Jacobi's formula gives
  ``det A_r = det A_0 · exp(∫ tr(A_t⁻¹ E) dt)``, so ``det_act = det_nom ·
  exp(tr([A_rob⁻¹][E]))`` where the inverse of every matrix of ``[A_rob]`` is verified
  (entire elsewhere); det J_n from it and ``ρ_act``;
- the pose: x … φ widened by the tracking box.

Nothing above reads how the context's boxes of commanded poses are made: only its
enclosures of the nominal quantities over them and of x, y, z (for ``|D_⊥k|``), and that
``R`` is a product of three rotations about fixed axes whose angles the tracking box moves
by at most δ each.  So the same view serves ``verify``'s segment contexts
(:mod:`critera.verify.segments`: boxes of the segment parameter, the tracking box on x y z
and the controller's A B C, ``R = Rz(C)·Ry(B)·Rx(A)``), whose ψ, θ, φ are already enclosed
by their whole ranges.

Guarantee: each enclosure contains the quantity of every robot of the tolerance box at
every pose of the tracking box of every commanded pose of the context's boxes (outward
rounding throughout).  Where a solve is not verified the enclosure is the entire line.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.linear_system import PreconditionedSystem
from critera.intervals.matrix_products import matvec_interval_interval
from critera.intervals.rounding import add_down, add_up, mul_up, nudge_up, sub_up, sum_bounds
from critera.kinematics.forms import widen_pose


def _trace_bounds(B, system, e_lo, e_hi):
    """``(lo, hi, ok)``: ``tr(A⁻¹E)`` enclosed for every matrix ``A`` of ``system`` and every
    ``E`` of ``[e_lo, e_hi]`` ((m, 6, 6), the systems' layout), (m,) arrays; ``ok`` where
    every such ``A`` is proved nonsingular (elsewhere the bounds are not valid).  The inverse
    is computed only on the systems proved nonsingular (the same enclosures as over all of
    them: :meth:`PreconditionedSystem.subset`)."""
    m = e_lo.shape[0]
    proved = np.asarray(system.proved, bool)
    if proved.all():
        X_lo, X_hi, ok = system.inverse_rows(iterations=2)
    else:  # the inverse only where [A] is proved nonsingular (elsewhere it is entire)
        X_lo, X_hi = np.full((m, 6, 6), -np.inf), np.full((m, 6, 6), np.inf)
        ok = np.zeros(m, bool)
        idx = np.flatnonzero(proved)
        if idx.size:
            X_lo[idx], X_hi[idx], ok[idx] = system.subset(idx).inverse_rows(iterations=2)
    with quiet():  # tr(A⁻¹E) = Σ_kj (A⁻¹)ᵀ[k, j] E[k, j]
        p = B.wrap(X_lo, X_hi) * B.wrap(e_lo, e_hi)
        lo, hi = sum_bounds(np.asarray(p.lo).reshape(m, 36), np.asarray(p.hi).reshape(m, 36))
    ok = np.asarray(ok, bool) & ~np.isnan(lo) & ~np.isnan(hi)
    return np.asarray(lo, float), np.asarray(hi, float), ok


def _entire_where_nan(B, iv):
    lo, hi = np.asarray(iv.lo, float), np.asarray(iv.hi, float)
    bad = np.isnan(lo) | np.isnan(hi)
    if not bad.any():
        return iv
    return B.wrap(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))


class ActualView:
    """The actual robot's and pose's enclosures over the boxes of ``ctx`` (see the module
    docstring): ``pose``, ``rho``, ``sigma``, ``tau``, ``det``, ``det_n`` — what the
    built-in quantities read — with ``rho2``, ``M_arrays`` and ``system`` (M and the
    preconditioned ``Mᵀ`` over the boxes), and everything else read from ``ctx`` itself (n, B,
    robot, wrench, T, thresholds, and the nominal matrix, forms … for a plugin's own
    quantities: those are the nominal robot's)."""

    actual = property(lambda self: self)

    def __init__(self, ctx, box):
        self._ctx, self.box = ctx, box

    def __getattr__(self, name):
        return getattr(self._ctx, name)

    @cached_property
    def pose(self):
        """The pose widened by the tracking box (every actual pose of each box)."""
        return widen_pose(self._ctx.B, self._ctx.pose, self.box)

    @cached_property
    def _shift(self):
        m = np.asarray(self.box.leg_shift, float)[None, :]
        return self._ctx.B.wrap(-m, m.copy())

    @cached_property
    def rho(self):
        """``ρ_nom + [−m_i, m_i]``, (n, 6)."""
        return self._ctx.rho + self._shift

    @cached_property
    def _E(self):
        """``[E]`` as ``(lo, hi)`` arrays (n, 6, 6), ``[row of A = Mᵀ, leg]`` (see the
        module docstring): ``± a_i`` on rows 0..2 and ``± n_ik`` on rows 3..5 of leg i's
        column, every bound rounded up."""
        ctx, box = self._ctx, self.box
        n = ctx.n
        base = np.asarray(ctx.robot.base, float)  # (6, 3)
        # |C_j − A_ij| over each box, from above: (n, 3, 6) [coordinate, leg]
        far = np.empty((n, 3, 6))
        for j, k in enumerate(("x", "y", "z")):
            lo = np.broadcast_to(np.asarray(ctx.pose[k].lo, float), (n,))[:, None]
            hi = np.broadcast_to(np.asarray(ctx.pose[k].hi, float), (n,))[:, None]
            far[:, j, :] = np.maximum(sub_up(hi, base[None, :, j]), sub_up(base[None, :, j], lo))
        sq = mul_up(far, far)
        c, d = np.asarray(box.platform_shift, float), np.asarray(box.d_shift, float)
        nb = np.asarray(box.norm_b, float)
        hi = np.empty((n, 6, 6))
        hi[:, :3, :] = np.asarray(box.ab_shift, float)[None, None, :]
        for k in range(3):  # |(δCB × D')_k| + |(CB × δD)_k| ≤ c·(|D_⊥k| + d) + |b|·d
            i, j = [m for m in range(3) if m != k]
            perp = nudge_up(np.sqrt(add_up(sq[:, i, :], sq[:, j, :])))
            hi[:, 3 + k, :] = add_up(mul_up(c, add_up(perp, d)), mul_up(nb, d))
        hi[np.isnan(hi)] = np.inf
        return -hi, hi

    @cached_property
    def _system(self):
        """``[A_rob] = [A_nom] + [E]``, preconditioned (every ``A_r`` of the boxes)."""
        ctx = self._ctx
        t = ctx._trig_all
        a_lo = np.broadcast_to(t.lo, (ctx.n, 7, 6))[:, :6, :]
        a_hi = np.broadcast_to(t.hi, (ctx.n, 7, 6))[:, :6, :]
        e_lo, e_hi = self._E
        return PreconditionedSystem(np.ascontiguousarray(add_down(a_lo, e_lo)),
                                    np.ascontiguousarray(add_up(a_hi, e_hi)))

    @cached_property
    def rho2(self):
        """``ρ_act²``, (n, 6)."""
        with quiet():
            return self._ctx.B.sqr(self.rho)

    @cached_property
    def M_arrays(self):
        """``(lo, hi)`` arrays (n, 6, 6) of M (row = leg) holding every actual robot's at
        every actual pose of the boxes: ``[M_nom] + [E]ᵀ``."""
        m_lo, m_hi = self._ctx.M_arrays
        e_lo, e_hi = self._E
        return (np.ascontiguousarray(add_down(m_lo, e_lo.transpose(0, 2, 1))),
                np.ascontiguousarray(add_up(m_hi, e_hi.transpose(0, 2, 1))))

    @property
    def system(self):
        """``[A_rob] = [Mᵀ_nom] + [E]`` preconditioned, as the context's ``system`` is for
        the nominal robot: its solves enclose every solution for every actual robot at
        every actual pose, and where ``ok`` every such matrix is nonsingular."""
        return self._system

    @cached_property
    def delta_sigma(self):
        """An enclosure of ``σ_r − σ_0`` over the boxes, (n, 6) (entire where not verified)."""
        ctx, B = self._ctx, self._ctx.B
        s = ctx.sigma
        e_lo, e_hi = self._E
        s_lo = np.broadcast_to(np.asarray(s.lo, float), (ctx.n, 6))
        s_hi = np.broadcast_to(np.asarray(s.hi, float), (ctx.n, 6))
        with quiet():
            q_lo, q_hi = matvec_interval_interval(e_lo, e_hi, np.ascontiguousarray(s_lo),
                                                  np.ascontiguousarray(s_hi))
            d_lo, d_hi, ok = self._system.solve(-q_hi, -q_lo)
        d_lo, d_hi = np.asarray(d_lo, float).copy(), np.asarray(d_hi, float).copy()
        bad = ~np.asarray(ok, bool)[:, None] | np.isnan(d_lo) | np.isnan(d_hi)
        d_lo[bad], d_hi[bad] = -np.inf, np.inf
        return B.wrap(d_lo, d_hi)

    @cached_property
    def sigma(self):
        """``σ_nom + Δσ``, (n, 6)."""
        with quiet():
            return _entire_where_nan(self._ctx.B, self._ctx.sigma + self.delta_sigma)

    @cached_property
    def tau(self):
        """``τ_nom + [−m, m]·σ_act + ρ_nom·Δσ``, intersected with ``ρ_act·σ_act``, (n, 6)."""
        ctx, B = self._ctx, self._ctx.B
        with quiet():
            pert = _entire_where_nan(B, ctx.tau + self._shift * self.sigma
                                     + ctx.rho * self.delta_sigma)
            direct = _entire_where_nan(B, self.rho * self.sigma)
        return B.intersect(pert, direct)

    @cached_property
    def det(self):
        """``det_nom · exp(tr([A_rob⁻¹][E]))``, (n,) (entire where ``[A_rob]`` is not
        proved nonsingular)."""
        ctx, B, n = self._ctx, self._ctx.B, self._ctx.n
        e_lo, e_hi = self._E
        tr_lo, tr_hi, ok = _trace_bounds(B, self._system, e_lo, e_hi)
        with quiet():
            out = ctx.det * B.exp(B.wrap(tr_lo, tr_hi))
        lo = np.broadcast_to(np.asarray(out.lo, float), (n,)).copy()
        hi = np.broadcast_to(np.asarray(out.hi, float), (n,)).copy()
        bad = ~ok | np.isnan(lo) | np.isnan(hi)
        lo[bad], hi[bad] = -np.inf, np.inf
        return B.wrap(lo, hi)

    @cached_property
    def det_n(self):
        """``det_act / (Π ρ_act · L³)``, (n,)."""
        rho = self.rho
        prod = rho[:, 0]
        for i in range(1, 6):
            prod = prod * rho[:, i]
        with quiet():
            return self.det / (prod * self._ctx._scale_cube)


def point_ranges(funcs, phi: float, T: float) -> dict:
    """The criterion's, det M's, det J_n's and τ's certified ranges at (T, φ) over every
    robot within the tolerances and every pose within the tracking box (interval
    enclosures, ``(lo, hi)``; τ's as arrays (6,)), for ``critera eval`` (``funcs``: a problem's ``ProblemFunctions``)."""
    B = funcs.backend
    one = lambda v: B.wrap(np.full(1, float(v)), np.full(1, float(v)))  # noqa: E731
    with quiet():
        ictx = funcs.interval_context(one(phi), one(T))
        act = ictx.actual
        c = funcs.criterion_interval(ictx, actual=True)

        def pair(iv):
            return float(np.asarray(iv.lo).ravel()[0]), float(np.asarray(iv.hi).ravel()[0])

        return {"criterion": pair(c), "det": pair(act.det), "det_n": pair(act.det_n),
                "tau": (np.asarray(act.tau.lo, float).reshape(-1, 6)[0].copy(),
                        np.asarray(act.tau.hi, float).reshape(-1, 6)[0].copy())}
